#pragma once
// Between the time axis of a run and the distance axis of the road.
//
// A run is sampled in time; the road, IRI and ISO classes live in distance
// (DESIGN.md, "Growing into the field"). Speed links them: the front axle is
// at x(t_k) = x_m[k], increasing. Two maps:
//
//  - ToDistance: a column sampled at the run's positions x_k to a regular
//    grid x_j = x0 + j dx as the mean over each bin [x_j - dx/2, x_j + dx/2]
//    of the piecewise-linear signal (the integral of the signal in x is
//    accumulated by trapezoids and differenced). The bin mean is the
//    anti-alias step: at 8 m/s and 200 Hz the run holds 2.5 samples per
//    0.1 m bin, at 30 m/s fewer than one, where it becomes interpolation.
//  - ToRunPositions: a grid column back to the run's positions by linear
//    interpolation.
//
// BandIntegrate: a zero-phase band-limited operator in distance, applied by
// one DFT of the (zero-padded, mean-removed) record:
//    Y(n) = B(n) (i 2 pi n)^-p X(n),
//    B(n) = [1 + (n_min/n)^8]^-1/2 [1 + (n/n_max)^8]^-1/2
// (the magnitude of 4th-order Butterworth high- and low-pass, no phase), p
// = 0 band-passes, p = 1 integrates once (a gyro's rate / v to its angle),
// p = 2 integrates twice: a/v^2 ~ d^2z/dx^2 at the slow
// accelerations of a drive (a = v^2 z'' + (dv/dt) z', the second term is the
// slope times the longitudinal acceleration, under 1 %). The zero padding
// (at least two longest wavelengths) keeps the DFT's circular wrap off the
// record.
#include <functional>
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/road/profile.h"

namespace roadprof::field {

// Sizes that follow from a run, checked before anything is allocated: a
// grid holds at most a road's samples (road::kMaxRoadSamples, 400 km at
// 0.1 m), and BandIntegrate's padded DFT at most 2^23 points (three complex
// buffers of 128 MiB).
inline constexpr double kMaxGridPoints = road::kMaxRoadSamples;
inline constexpr double kMaxBandDftLength = 8388608;

struct DistanceGrid {
  double x0_m = 0;         // first grid point
  double spacing_m = 0.1;  // > 0
  long size = 0;
  double At(long j) const { return x0_m + spacing_m * static_cast<double>(j); }
};

// The grid of whole bins inside [x.front(), x.back()] (x increasing).
// InputError naming `source` and x_m if it would hold more than
// kMaxGridPoints.
DistanceGrid GridInside(const Vec& x_m, double spacing_m, const std::string& source = "");

// GridInside of a run from first_x_m to last_x_m, without its size limit
// (a grid that is never held whole: DistanceStream).
DistanceGrid GridBetween(double first_x_m, double last_x_m, double spacing_m);

// columns [n x c] at positions x_m [n] (strictly increasing) -> [grid.size x c].
Mat ToDistance(const Vec& x_m, const Mat& columns, const DistanceGrid& grid);

// ToDistance fed one row at a time: the same grid values, bit for bit (the
// same running integral and bin edges, in the same order), each grid point
// sent as soon as a row past its bin's right edge has come (the last ones
// at Finish). Memory: two rows.
class DistanceStream {
 public:
  // point: the grid index and its `columns` values.
  using PointSink = std::function<void(long j, const double* values)>;
  DistanceStream(const DistanceGrid& grid, int columns, PointSink sink);
  // The next row: its position (increasing, else ToDistance's InputError)
  // and `columns` values.
  void Push(double x_m, const double* values);
  // InputError for fewer than two rows, as ToDistance.
  void Finish();

 private:
  double Edge(long q) const;  // bin edge q: the left edge of point 0, then right edges
  void Resolve(long q);

  DistanceGrid grid_;
  int c_;
  PointSink sink_;
  long rows_ = 0, next_ = 0;  // rows pushed; the next bin edge to integrate to
  double xa_ = 0, xb_ = 0;    // the last two rows' positions (xb_ the newest)
  std::vector<double> sa_, sb_, cum_, left_, out_;  // [c] values at xa_, xb_; integral to xa_
};

// grid columns [grid.size x c] -> values at positions x_m [n]; positions
// outside the grid take the end values.
Mat ToRunPositions(const DistanceGrid& grid, const Mat& columns, const Vec& x_m);

// Y = B(n) (i 2 pi n)^-power X, per column; power 0, 1 or 2. 0 < n_min < n_max.
// InputError naming band_min_cycle_per_m if the padded record would be
// longer than kMaxBandDftLength.
Mat BandIntegrate(const Mat& columns, double spacing_m, double n_min_cycle_per_m,
                  double n_max_cycle_per_m, int power);

}  // namespace roadprof::field
