#pragma once
// International Roughness Index, ASTM E1926 (Sayers' golden quarter car).
//
// The quarter car, per unit sprung mass ms (k1 = kt/ms, k2 = ks/ms,
// c = cs/ms, mu = mu_mass/ms), runs along the profile at v = 80 km/h. Written with slopes as
// states (Sayers 1995), Z = [zs', zs'' , zu', zu''] / v with ' = d/dt, the
// model is Z' = A Z + B s(t), s the road slope, and
//   A = [   0      1      0        0
//          -k2    -c     k2        c
//           0      0      0        1
//         k2/mu  c/mu -(k1+k2)/mu -c/mu ],   B = [0 0 0 k1/mu]^T.
// A profile sampled every dx is linear between samples, so s is constant
// over each step dt = dx/v and the exact state transition is
//   Z_{i+1} = S Z_i + P s_i,  S = exp(A dt),  P = A^-1 (S - I) B,
// computed here from the exponential of the augmented matrix [[A, B], [0, 0]] dt
// (no truncated series). IRI over a segment of length L is the mean of the
// rectified suspension slope |Z1 - Z3| over its steps, weighted by step
// length, in m/m; reported in m/km (= mm/m).
//
// Pre-processing and start (ASTM E1926-08):
//  - 250 mm moving average: a centred mean of the 2h + 1 samples within
//    +-125 mm, h = floor(0.125/dx) (ASTM's k = nint(0.25/dx) for odd k; a
//    spacing above 125 mm means no averaging), the window shrunk
//    symmetrically at the profile ends so no length is lost and a straight
//    line stays straight; the step slope is that of the averaged profile;
//  - initialisation: Z1 = Z3 = (y(x_start + 11 m) - y(x_start)) / 11 m,
//    Z2 = Z4 = 0 (the slope over the first 11 m, about 0.5 s at 80 km/h).
// The simulation runs continuously from the start position; segments of
// length L start every step_m (default L: consecutive; shorter: overlapping,
// each the sum of the pieces between all segment boundaries) and only whole
// segments are reported. A segment boundary between two samples splits that step (exact
// transition for the shorter step, heights linearly interpolated), as in the
// reference implementation of Sroubek and Sorel (Int. J. Pavement Res.
// Technol., 2021), whose results for data/profile_1.txt this matches.
//
// References: M. W. Sayers, Transp. Res. Rec. 1501 (1995); ASTM E1926-08;
// M. W. Sayers, T. D. Gillespie, W. D. O. Paterson, World Bank Tech. Paper 46
// (1986).
#include <cmath>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/types.h"

namespace roadprof::road {

struct GoldenCar {
  double k1 = 653.0;  // tyre stiffness / sprung mass, 1/s^2
  double k2 = 63.3;   // suspension stiffness / sprung mass, 1/s^2
  double c = 6.0;     // suspension damping / sprung mass, 1/s
  double mu = 0.15;   // unsprung / sprung mass
  double speed_m_per_s = 80.0 / 3.6;
};

struct IriOptions {
  double segment_m = 100.0;        // segment length, > 0
  double start_m = NAN;            // start of the first segment; NaN: the first sample
  double step_m = NAN;             // distance between segment starts; NaN: segment_m (consecutive)
  double moving_average_m = 0.25;  // base of the moving average (0: none)
  double init_length_m = 11.0;     // initial slope taken over this distance
  GoldenCar car;
  void Validate() const;
};

struct IriSegment {
  double start_m = 0.0;
  double end_m = 0.0;
  double iri_m_per_km = 0.0;
};

// At most 1e6 segments per call (the segment count is checked before any work).
inline constexpr double kMaxIriSegments = 1e6;

// IRI per segment of an evenly spaced profile (heights in m starting at x0_m).
// Throws InputError if no whole segment fits after the start, if a segment is
// shorter than the spacing, or if there would be more than kMaxIriSegments.
// Positions are computed relative to x0_m, so a profile that starts at any
// chainage (1e7 m) gives the same result as one that starts at 0.
std::vector<IriSegment> ComputeIri(const Vec& height_m, double x0_m, double spacing_m,
                                   const IriOptions& options);

// ComputeIri fed one height at a time, for consecutive segments (step_m
// unset): the same segments, bit for bit (the same prefix sums, moving
// average, start slope and steps, in the same order), each as soon as the
// car has passed its end. Memory: the moving average's window and the
// start slope's init_length_m, not the profile. The profile's sample count
// is given first (the layout and the window shrunk at the end depend on
// it); the constructor throws what ComputeIri's layout throws.
class IriStream {
 public:
  IriStream(long samples, double x0_m, double spacing_m, const IriOptions& options);
  IriStream(const IriStream&) = delete;
  IriStream& operator=(const IriStream&) = delete;
  // The next height; InputError (RequireFiniteIri's) for a segment whose IRI overflows.
  void Push(double height_m);
  // The whole segments the profile holds, and segment k's start and end
  // (its IRI left 0): known from the layout, before any height.
  long segments() const { return count_; }
  IriSegment Layout(long k) const;
  // The segments finished since the last call, in order.
  std::vector<IriSegment> Take();
  // After the last height: checks that every segment was sent.
  void Finish() const;

 private:
  double Cut(long k) const;
  void Run();

  long n_, count_ = 0, intervals_ = 0;
  double x0_, dx_, length_ = 0, start_ = 0, offset_m_ = 0, u_start_ = 0, seg_u_ = 0;
  IriOptions o_;
  long h_ = 0;                 // moving-average half window, samples
  std::deque<double> prefix_;  // prefix sums from index prefix_base_
  long prefix_base_ = 0, pushed_ = 0;
  std::deque<double> height_;  // averaged heights from index height_base_
  long height_base_ = 0, heights_ = 0;
  bool started_ = false;    // the start state is known
  Eigen::Matrix4d full_s_;  // the exact transition over one spacing
  Eigen::Vector4d full_p_, z_;
  long piece_ = 0, i_ = 0;  // the segment and sample interval being run
  double u_ = 0, sum_ = 0;
  std::vector<IriSegment> done_;
};

// IRI per segment of a profile sampled at any increasing positions x_m,
// taken as piecewise linear between its samples (Sroubek, Sorel and Zak,
// "Precise International Roughness Index Calculation", Int. J. Pavement Res.
// Technol., 2021): the moving average of base b of the piecewise-linear
// profile has the slope s(x) = (y(x + b/2) - y(x - b/2)) / b, itself
// piecewise linear with breakpoints at the samples +-b/2 (without averaging,
// s is the profile's slope, constant between samples). Over each piece the
// golden car's response to the linear input is exact (modal form: e^{lambda t}
// and its first two integrals, no series truncation beyond 1e-16, no ODE
// solver). IRI is the integral of |Z1 - Z3| over the segment divided by its
// length, the integral taken by the exact rule for a linear |.| over
// sub-steps of at most 2 cm. Segments start at start_m + k step_m
// (overlapping if step_m < segment_m); the simulation runs once, from the
// first segment's start, initialised as ComputeIri. The profile is extended
// linearly by its end slopes for the moving average near its ends.
std::vector<IriSegment> ComputeIriUneven(const Vec& x_m, const Vec& height_m,
                                         const IriOptions& options);

// How a profile's IRI is computed: ASTM discrete steps on an evenly spaced
// profile and the exact method on an uneven one (kAuto), the ASTM steps
// only (kAstm: uneven samples are refused), or the exact method on any
// profile (kExact). ParseIriMethod reads "auto", "astm" and "exact".
enum class IriMethod { kAuto, kAstm, kExact };
IriMethod ParseIriMethod(std::string_view text, std::string_view field);

// IRI per segment of an evenly spaced profile by `method`: ASTM steps
// (ComputeIri) or, for kExact, ComputeIriUneven at its positions
// x0_m + i spacing_m.
std::vector<IriSegment> ComputeIriEvenly(const Vec& height_m, double x0_m, double spacing_m,
                                         IriMethod method, const IriOptions& options);

// IRI per segment of samples in memory (x_m [n] increasing, height_m [n]):
// evenly spaced ones (MakeTrack's test and limits) by ComputeIriEvenly,
// others by the exact method within the road's position limits (kAstm
// refuses them with the spacing error). Errors name `source` and the
// fields x_m and z_m.
std::vector<IriSegment> IriOfSamples(const Vec& x_m, const Vec& height_m, IriMethod method,
                                     const IriOptions& options, const std::string& source);

// Steady-state IRI (m/km) of the sinusoid y = a sin(2 pi x / wavelength), from
// the golden car's frequency response: (2/pi) |H(i omega)| (2 pi a / wavelength),
// where H maps road slope to Z1 - Z3 and omega = 2 pi v / wavelength; the
// moving average of base b multiplies it by |sinc(b / wavelength)|.
double SinusoidIri(double amplitude_m, double wavelength_m, const IriOptions& options);

}  // namespace roadprof::road
