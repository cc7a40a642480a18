#pragma once
// Tapped-delay lists as the CLI and the model file spell them:
//   "0:2"   -> 0, 1, 2      (MATLAB's 0:2)
//   "1:2"   -> 1, 2
//   "1,3,5" -> 1, 3, 5
//   "-2:0"  -> -2, -1, 0    (negative = look-ahead, offline estimation only)
//   "0:2:6" -> 0, 2, 4, 6   (first:step:last)
//   "none"  -> no delays     (a network without feedback)
// Parts separated by commas may mix both forms ("0,2:4"). The result is
// sorted ascending with no duplicates (duplicates are refused).
//
// Every delay is within +-kMaxDelay samples (50 s at 200 Hz; the history
// buffers are that long), which also keeps every sum and difference of
// delays far from int overflow.
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/types.h"

namespace roadprof::nn {

inline constexpr int kMaxDelay = 10000;
// Throws InputError naming `field` unless every delay is in [-kMaxDelay, kMaxDelay].
void RequireDelaysInRange(const std::vector<int>& delays, std::string_view field);

// Throws InputError naming `field` on a malformed list.
std::vector<int> ParseDelays(std::string_view text, std::string_view field);
// Formats a list the shortest way ParseDelays reads back ("0:2", "1,3,5").
std::string FormatDelays(const std::vector<int>& delays);
// The text form of a delay list in study files and on the command line:
// "none" for no delays, "first:last" or "first:step:last" for an even run,
// else nn::FormatDelays's ("1,3,5"). ParseDelays reads each back.
std::string DelaysText(const std::vector<int>& delays);

// Where each delayed sample goes in a NARX regressor (narx.h), delay-major as
// MATLAB's tapped delay lines:
//
//   z(t) = [u(t - d_1); u(t - d_2); ...; y(t - k_1); y(t - k_2); ...],
//
// each u block nu long at input_position(a) = a nu, each y block ny long at
// feedback_position(b) = nu |d| + b ny. The one owner of that layout: every
// path (open-loop rows, closed-loop runs, the streaming estimator, the
// closed-loop training problem) fills its regressors through it. Filling
// only copies values, so it has no say in any sum.
class DelayLayout {
 public:
  DelayLayout() = default;
  // Delays as NarxModel holds them (ascending; feedback delays >= 1).
  DelayLayout(int nu, int ny, std::vector<int> input_delays, std::vector<int> feedback_delays);

  int num_inputs() const { return nu_; }   // nu, channels of u
  int num_outputs() const { return ny_; }  // ny, channels of y
  const std::vector<int>& input_delays() const { return input_delays_; }
  const std::vector<int>& feedback_delays() const { return feedback_delays_; }
  int input_position(size_t a) const { return static_cast<int>(a) * nu_; }
  int feedback_position(size_t b) const { return input_width() + static_cast<int>(b) * ny_; }
  int input_width() const { return nu_ * static_cast<int>(input_delays_.size()); }
  int width() const { return input_width() + ny_ * static_cast<int>(feedback_delays_.size()); }

  // One regressor z [width()] for sample t from histories the caller keeps:
  // input(tau, seg) writes u(tau) (nu values) into seg and feedback(tau,
  // seg) writes y(tau) (ny values); seg is an Eigen::Map<Vec> into z.
  // The caller decides what a sample outside its history holds.
  template <typename Input, typename Feedback>
  void Fill(long t, Input&& input, Feedback&& feedback, double* z) const {
    for (const int d : input_delays_) {
      input(t - d, Eigen::Map<Vec>(z, nu_));
      z += nu_;
    }
    for (const int k : feedback_delays_) {
      feedback(t - k, Eigen::Map<Vec>(z, ny_));
      z += ny_;
    }
  }

  // Open-loop regressors of samples t0 .. t0 + len - 1 into rows [row, row +
  // len) and columns [0, width()) of z, from whole sequences u [n x nu] and
  // true outputs y [n x ny] (sample = row). Every t - d must lie in [0, n).
  void FillRows(const Mat& u, const Mat& y, long t0, long len, Mat* z, long row) const;

 private:
  int nu_ = 0, ny_ = 0;
  std::vector<int> input_delays_, feedback_delays_;
};

}  // namespace roadprof::nn
