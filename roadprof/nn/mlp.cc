#include "roadprof/nn/mlp.h"

#include <algorithm>
#include <cmath>

#include "roadprof/common/error.h"

namespace roadprof::nn {

const char* ActivationName(Activation a) {
  switch (a) {
    case Activation::kTanh:
      return "tanh";
    case Activation::kLogistic:
      return "logistic";
    case Activation::kLinear:
      return "linear";
  }
  return "?";
}

Activation ParseActivation(std::string_view name, std::string_view field) {
  if (name == "tanh" || name == "tansig") return Activation::kTanh;
  if (name == "logistic" || name == "logsig") return Activation::kLogistic;
  if (name == "linear" || name == "purelin") return Activation::kLinear;
  throw InputError({"", 0, std::string(field)}, "unknown activation \"" + std::string(name) +
                                                    "\" (expected tanh, logistic or linear)");
}

MlpShape::MlpShape(int num_inputs, std::vector<LayerSpec> layers)
    : num_inputs_(num_inputs), layers_(std::move(layers)) {
  Require(num_inputs_ >= 1, "num_inputs", "must be >= 1");
  Require(!layers_.empty(), "layers", "a network needs at least one layer");
  Require(num_inputs_ <= kMaxNetworkInputs, "num_inputs",
          "must be <= " + std::to_string(kMaxNetworkInputs));
  Require(num_layers() <= kMaxLayers, "layers",
          "a network has at most " + std::to_string(kMaxLayers) + " layers");
  offsets_.assign(1, 0);
  // Sizes in 64 bits and the total capped, so that a crafted model file can
  // neither wrap the parameter count nor ask for terabytes.
  long long total = 0;
  for (int l = 0; l < num_layers(); ++l) {
    Require(layers_[l].size >= 1 && layers_[l].size <= kMaxLayerSize, "layers",
            "every layer needs 1 to " + std::to_string(kMaxLayerSize) + " neurons");
    total += static_cast<long long>(size(l)) * (static_cast<long long>(fan_in(l)) + 1);
    Require(total <= kMaxParameters, "layers",
            "the network would have more than " + std::to_string(kMaxParameters) + " weights");
    offsets_.push_back(static_cast<int>(total));
  }
}

int MlpShape::max_width() const {
  int m = num_inputs_;
  for (const auto& l : layers_) m = std::max(m, l.size);
  return m;
}

bool MlpShape::SameActivations(const MlpShape& o) const {
  if (layers_.size() != o.layers_.size()) return false;
  for (size_t i = 0; i < layers_.size(); ++i)
    if (layers_[i].size != o.layers_[i].size || layers_[i].activation != o.layers_[i].activation)
      return false;
  return true;
}

MlpForward::MlpForward(const MlpShape& shape) : shape_(shape) {
  for (int l = 0; l < shape_.num_layers(); ++l) a_.emplace_back(Vec::Zero(shape_.size(l)));
}

void MlpForward::Run(const double* w, const double* x, double* y) {
  const int L = shape_.num_layers();
  for (int l = 0; l < L; ++l) {
    const auto wb = shape_.Layer(w, l);
    const int r = shape_.fan_in(l);
    Vec& out = a_[l];
    if (l == 0) {
      out.noalias() = wb.leftCols(r) * Eigen::Map<const Vec>(x, r);
    } else {
      out.noalias() = wb.leftCols(r) * a_[l - 1];
    }
    out += wb.col(r);
    auto arr = out.array();
    Activate(shape_.layer(l).activation, arr);
  }
  Eigen::Map<Vec>(y, shape_.num_outputs()) = a_[L - 1];
}

void InitNguyenWidrow(const MlpShape& shape, Rng& rng, Vec* w) {
  w->setZero(shape.num_parameters());
  for (int l = 0; l < shape.num_layers(); ++l) {
    auto wb = shape.Layer(w->data(), l);
    const int s = shape.size(l);
    const int r = shape.fan_in(l);
    const Activation act = shape.layer(l).activation;
    if (act == Activation::kLinear) {
      for (int j = 0; j <= r; ++j)
        for (int i = 0; i < s; ++i) wb(i, j) = rng.Uniform(-1.0, 1.0);
      continue;
    }
    // Input range of this layer.
    double lo = -1.0, hi = 1.0;
    if (l > 0 && shape.layer(l - 1).activation == Activation::kLogistic) lo = 0.0;
    const double active = act == Activation::kTanh ? 2.0 : 4.0;  // net inputs in [-active, active]
    const double magw = 0.7 * std::pow(static_cast<double>(s), 1.0 / r);
    Mat W(s, r);
    for (int i = 0; i < s; ++i) {
      for (int j = 0; j < r; ++j) W(i, j) = rng.Uniform(-1.0, 1.0);
      const double n = W.row(i).norm();
      W.row(i) *= (n > 0 ? magw / n : 0.0);
    }
    Vec b(s);
    for (int i = 0; i < s; ++i) {
      const double lin = s == 1 ? 0.0 : -1.0 + 2.0 * i / (s - 1);
      b(i) = s == 1 ? 0.0 : magw * lin * (W(i, 0) >= 0 ? 1.0 : -1.0);
    }
    W *= active;
    b *= active;
    // Map inputs from [lo, hi] to [-1, 1]: x' = gx x + ox.
    const double gx = 2.0 / (hi - lo);
    const double ox = 1.0 - hi * gx;
    b += W.rowwise().sum() * ox;
    W *= gx;
    wb.leftCols(r) = W;
    wb.col(r) = b;
  }
}

}  // namespace roadprof::nn
