#include "roadprof/nn/narx.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/nn/delays.h"

namespace roadprof::nn {

int NarxModel::max_input_delay() const {
  return input_delays.empty() ? 0 : std::max(0, input_delays.back());
}
int NarxModel::lookahead() const {
  return input_delays.empty() ? 0 : std::max(0, -input_delays.front());
}
int NarxModel::max_feedback_delay() const {
  return feedback_delays.empty() ? 0 : feedback_delays.back();
}

void NarxModel::Validate() const {
  Require(!input_channels.empty(), "input_channels", "needs at least one input channel");
  Require(!output_channels.empty(), "output_channels", "needs at least one output channel");
  Require(std::isfinite(sample_rate_hz) && sample_rate_hz > 0, "sample_rate_hz",
          "must be a positive number");
  Require(!input_delays.empty(), "input_delays", "needs at least one input delay");
  Require(std::is_sorted(input_delays.begin(), input_delays.end()) &&
              std::adjacent_find(input_delays.begin(), input_delays.end()) == input_delays.end(),
          "input_delays", "must be ascending without repeats");
  Require(std::is_sorted(feedback_delays.begin(), feedback_delays.end()) &&
              std::adjacent_find(feedback_delays.begin(), feedback_delays.end()) ==
                  feedback_delays.end(),
          "feedback_delays", "must be ascending without repeats");
  Require(feedback_delays.empty() || feedback_delays.front() >= 1, "feedback_delays",
          "must be >= 1 (an output cannot feed back into itself)");
  RequireDelaysInRange(input_delays, "input_delays");
  RequireDelaysInRange(feedback_delays, "feedback_delays");
  RequireChannelNames(input_channels, output_channels);
  const long long nz = static_cast<long long>(num_inputs()) * input_delays.size() +
                       static_cast<long long>(num_outputs()) * feedback_delays.size();
  Require(shape.num_inputs() == nz, "layers",
          "network inputs " + std::to_string(shape.num_inputs()) + " do not match the " +
              std::to_string(nz) + " delayed inputs and outputs");
  Require(shape.num_outputs() == num_outputs(), "layers",
          "output layer size does not match the output channels");
  Require(input_scaling.channels() == num_inputs() && input_scaling.max.size() == num_inputs(),
          "input_scaling", "needs one min and max per input channel");
  Require(output_scaling.channels() == num_outputs() && output_scaling.max.size() == num_outputs(),
          "output_scaling", "needs one min and max per output channel");
  Require(input_scaling.min.allFinite() && input_scaling.max.allFinite() &&
              (input_scaling.max.array() >= input_scaling.min.array()).all(),
          "input_scaling", "min and max must be finite with max >= min");
  Require(output_scaling.min.allFinite() && output_scaling.max.allFinite() &&
              (output_scaling.max.array() >= output_scaling.min.array()).all(),
          "output_scaling", "min and max must be finite with max >= min");
  Require(weights.size() == shape.num_parameters(), "weights",
          "has " + std::to_string(weights.size()) + " values, the layers need " +
              std::to_string(shape.num_parameters()));
  Require(weights.allFinite(), "weights", "must be finite");
  // Scaled inputs and tanh outputs are O(1): a weight this large is no
  // trained network, and it would overflow the outputs to inf.
  Require(weights.size() == 0 || weights.cwiseAbs().maxCoeff() <= kMaxWeight, "weights",
          "a weight exceeds " + FormatNumber(kMaxWeight, 3) + " in magnitude");
  for (const MinMaxScaling* s : {&input_scaling, &output_scaling})
    Require(((s->max - s->min).array().abs() <= std::numeric_limits<double>::max()).all(),
            s == &input_scaling ? "input_scaling" : "output_scaling",
            "max - min overflows: the range is too large to scale");
}

void RequireChannelNames(const std::vector<std::string>& inputs,
                         const std::vector<std::string>& outputs) {
  std::vector<std::string> all;
  for (const auto* names : {&inputs, &outputs})
    for (const auto& n : *names) {
      const bool safe = !n.empty() && n.size() <= 64 &&
                        std::all_of(n.begin(), n.end(),
                                    [](unsigned char c) { return std::isalnum(c) || c == '_'; });
      const char* field = names == &inputs ? "input_channels" : "output_channels";
      Require(safe, field,
              "channel names must be 1 to 64 letters, digits or '_' (they become CSV columns)");
      Require(n != kTimeColumn && n != kDistanceColumn, field,
              "\"" + n + "\" is the name of a time or distance column");
      all.push_back(n);
    }
  std::sort(all.begin(), all.end());
  const auto dup = std::adjacent_find(all.begin(), all.end());
  Require(dup == all.end(), "output_channels",
          dup == all.end() ? "" : "channel \"" + *dup + "\" appears twice");
}

MlpShape NarxShape(int nu, int ny, const std::vector<int>& input_delays,
                   const std::vector<int>& feedback_delays, const std::vector<int>& hidden,
                   Activation hidden_activation, Activation output_activation) {
  std::vector<LayerSpec> layers;
  for (int h : hidden) layers.push_back({h, hidden_activation});
  layers.push_back({ny, output_activation});
  return MlpShape(
      nu * static_cast<int>(input_delays.size()) + ny * static_cast<int>(feedback_delays.size()),
      std::move(layers));
}

namespace {

// One run over a recording; y_true == nullptr for closed loop.
Mat Run(const NarxModel& model, const Mat& u, const Mat* y_true) {
  model.Validate();
  const int nu = model.num_inputs(), ny = model.num_outputs();
  if (u.cols() != nu)
    throw InputError("NARX run: input has " + std::to_string(u.cols()) + " columns, model has " +
                     std::to_string(nu));
  const long n = u.rows();
  // Channel-major copies (column = sample) so that a sample is contiguous.
  const Mat us = model.input_scaling.ApplyColumns(u).transpose();  // nu x n
  Mat fb(ny, n);                                                   // scaled fed-back outputs
  if (y_true) {
    if (y_true->cols() != ny || y_true->rows() != n)
      throw InputError("NARX open-loop run: outputs must be n x " + std::to_string(ny));
    fb = model.output_scaling.ApplyColumns(*y_true).transpose();
  }
  Mat ys(ny, n);
  const Mat& fed_back = y_true ? fb : ys;
  const DelayLayout layout = model.layout();
  MlpPass pass(model.shape, 1);
  for (long t = 0; t < n; ++t) {
    layout.Fill(
        t, [&](long tau, auto seg) { seg = us.col(std::clamp<long>(tau, 0, n - 1)); },
        [&](long tau, auto seg) {
          if (tau < 0)
            seg.setZero();
          else
            seg = fed_back.col(tau);
        },
        pass.inputs().data());
    pass.ForwardSample(model.weights.data(), false);
    std::copy_n(pass.output(), ny, ys.col(t).data());
  }
  Mat y = model.output_scaling.InvertColumns(ys.transpose());
  // Never hand on a non-finite estimate: say where it starts instead.
  if (!y.allFinite()) {
    long t = 0;
    while (y.row(t).allFinite()) ++t;
    throw InputError("the network's output is not finite from sample " + std::to_string(t) +
                     " (0-based) on: the inputs there lie far outside the range the model was "
                     "trained on, or the model's weights or scaling are out of range");
  }
  return y;
}

}  // namespace

Mat EstimateClosedLoop(const NarxModel& model, const Mat& u) { return Run(model, u, nullptr); }

Mat RunOpenLoop(const NarxModel& model, const Mat& u, const Mat& y_true) {
  return Run(model, u, &y_true);
}

NarxEstimator::NarxEstimator(NarxModel model)
    : model_((model.Validate(), std::move(model))),
      layout_(model_.layout()),
      pass_(model_.shape, 1),
      nu_(model_.num_inputs()),
      ny_(model_.num_outputs()),
      lookahead_(model_.lookahead()),
      capacity_u_(model_.max_input_delay() + model_.lookahead() + 1),
      capacity_y_(std::max(1, model_.max_feedback_delay())),
      u_ring_(Mat::Zero(nu_, capacity_u_)),
      y_ring_(Mat::Zero(ny_, capacity_y_)) {}

void NarxEstimator::Reset() {
  pushed_ = 0;
  estimated_ = 0;
}

void NarxEstimator::Estimate(long t, long last, double* y) {
  layout_.Fill(
      t,
      [&](long tau, auto seg) { seg = u_ring_.col(std::clamp<long>(tau, 0, last) % capacity_u_); },
      [&](long tau, auto seg) {
        if (tau < 0)
          seg.setZero();
        else
          seg = y_ring_.col(tau % capacity_y_);
      },
      pass_.inputs().data());
  pass_.ForwardSample(model_.weights.data(), false);
  const double* ys = pass_.output();
  std::copy_n(ys, ny_, y_ring_.col(t % capacity_y_).data());
  for (int c = 0; c < ny_; ++c) y[c] = model_.output_scaling.Invert(c, ys[c]);
  estimated_ = t + 1;
}

bool NarxEstimator::Push(const double* u, double* y) {
  const long s = pushed_;
  auto col = u_ring_.col(s % capacity_u_);
  for (int c = 0; c < nu_; ++c) col(c) = model_.input_scaling.Apply(c, u[c]);
  ++pushed_;
  const long t = s - lookahead_;
  if (t < 0) return false;
  Estimate(t, s, y);
  return true;
}

bool NarxEstimator::Flush(double* y) {
  if (pushed_ == 0 || estimated_ >= pushed_) return false;
  Estimate(estimated_, pushed_ - 1, y);
  return true;
}

}  // namespace roadprof::nn
