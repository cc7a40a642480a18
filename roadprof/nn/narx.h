#pragma once
// NARX network: nonlinear autoregressive model with exogenous inputs,
//
//   y(t) = F( u(t - d) for d in input_delays,  y(t - k) for k in feedback_delays ),
//
// F a multilayer perceptron (mlp.h), u the measured inputs (for roadprof the
// seven accelerations, kAccChannels order), y the outputs (the four road
// profiles, kRoadChannels order). Both are min-max scaled to [-1, 1]
// (scaling.h) before the delay lines, as MATLAB's narxnet does with its
// mapminmax input and output processing; F works on scaled values and its
// outputs are unscaled at the end.
//
// Regressor layout (the MLP's input vector), delay-major as in MATLAB's
// tapped delay lines: [u(t-d_1); u(t-d_2); ...; y(t-k_1); y(t-k_2); ...],
// each u block nu long and each y block ny long: DelayLayout (delays.h),
// NarxModel::layout().
//
// Delays: feedback delays are >= 1 (an output cannot feed itself). Input
// delays may be negative: u(t + 2) is a look-ahead, usable only offline;
// the streaming estimator then answers `latency()` samples late.
//
// Two ways to run a trained network over a recording of n samples:
//  - closed loop (parallel, MATLAB's closeloop): the network's own past
//    estimates are fed back. This is estimation from accelerations alone.
//  - open loop (series-parallel): the true past outputs are fed back. This
//    is how the network is trained (narx_problem.h) and a diagnostic only.
// Start-up and end conventions for a run over a whole recording, so that
// every sample gets an estimate: inputs before the first sample equal the
// first sample and inputs after the last equal the last (edge hold);
// outputs before the first sample are the scaled zero (the mid-range of
// the training targets). The first max-delay estimates are a start-up
// transient; scores drop a transient anyway.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/mlp.h"
#include "roadprof/nn/scaling.h"

namespace roadprof::nn {

struct NarxModel {
  std::vector<std::string> input_channels;             // [nu] column names of u
  std::vector<std::string> output_channels;            // [ny] column names of y
  double sample_rate_hz = 0.0;                         // > 0, of the training data
  std::vector<int> input_delays;                       // ascending, non-empty, may be < 0
  std::vector<int> feedback_delays;                    // ascending, each >= 1; may be empty
  MlpShape shape;                                      // num_inputs = nu*|din| + ny*|dfb|
  MinMaxScaling input_scaling;                         // [nu]
  MinMaxScaling output_scaling;                        // [ny]
  Vec weights;                                         // [shape.num_parameters()]
  nlohmann::json training = nlohmann::json::object();  // summary of the training run

  int num_inputs() const { return static_cast<int>(input_channels.size()); }
  int num_outputs() const { return static_cast<int>(output_channels.size()); }
  // Samples of past input needed: max(0, max input delay).
  int max_input_delay() const;
  // Samples of look-ahead: max(0, -min input delay); the streaming latency.
  int lookahead() const;
  int max_feedback_delay() const;  // 0 without feedback
  // Samples before the first sample with a full true history: max of the two.
  int history() const { return std::max(max_input_delay(), max_feedback_delay()); }
  // Where each delay goes in the regressor (shape.num_inputs() = layout().width()).
  DelayLayout layout() const {
    return DelayLayout(num_inputs(), num_outputs(), input_delays, feedback_delays);
  }
  // Throws InputError naming the inconsistent field.
  void Validate() const;
};

// Largest weight magnitude a model may hold (NarxModel::Validate).
inline constexpr double kMaxWeight = 1e10;

// Throws InputError unless every channel name is a safe CSV column name
// ([A-Za-z0-9_], 1-64 characters, not t_s or x_m) and no name appears
// twice among inputs and outputs together.
void RequireChannelNames(const std::vector<std::string>& inputs,
                         const std::vector<std::string>& outputs);

// The MLP shape of a NARX network: hidden layers of `hidden` sizes with
// `hidden_activation`, and a linear output layer of ny neurons.
MlpShape NarxShape(int nu, int ny, const std::vector<int>& input_delays,
                   const std::vector<int>& feedback_delays, const std::vector<int>& hidden,
                   Activation hidden_activation = Activation::kTanh,
                   Activation output_activation = Activation::kLinear);

// Closed-loop run: u [n x nu] -> y [n x ny], unscaled, conventions above.
Mat EstimateClosedLoop(const NarxModel& model, const Mat& u);
// Open-loop run: the given y_true [n x ny] is fed back instead.
Mat RunOpenLoop(const NarxModel& model, const Mat& u, const Mat& y_true);

// Streaming closed-loop estimator: push one input sample, get one estimate
// (for the sample pushed latency() samples earlier). Equal sample by sample
// to EstimateClosedLoop over the same samples, Flush() included. No heap
// allocation per sample after construction.
class NarxEstimator {
 public:
  explicit NarxEstimator(NarxModel model);
  int latency() const { return lookahead_; }
  // u [nu] raw input. Returns true and writes y [ny] (raw) when an estimate
  // is ready, i.e. after the first latency() pushes.
  bool Push(const double* u, double* y);
  // After the last sample: writes the next pending estimate (inputs after
  // the end held at the last sample) and returns true; false when none is
  // left. Call until false.
  bool Flush(double* y);
  // Forgets the history (a new recording).
  void Reset();

 private:
  void Estimate(long t, long last, double* y);
  NarxModel model_;
  DelayLayout layout_;
  MlpPass pass_;  // one sample; its inputs are the regressor
  int nu_, ny_, lookahead_, capacity_u_, capacity_y_;
  Mat u_ring_;          // [nu x capacity_u_] scaled inputs, column = sample mod capacity
  Mat y_ring_;          // [ny x capacity_y_] scaled own outputs
  long pushed_ = 0;     // samples pushed
  long estimated_ = 0;  // estimates produced
};

}  // namespace roadprof::nn
