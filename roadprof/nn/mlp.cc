#include "roadprof/nn/mlp.h"

#include <algorithm>
#include <cmath>

#include "roadprof/common/error.h"

namespace roadprof::nn {
namespace {

// Row 0 of a pass of capacity 1 as a vector. A Matrix's data is aligned
// (Eigen's allocator), so the maps are as fast as a Vec.
using RowMap = Eigen::Map<Vec, Eigen::AlignedMax>;
using ConstRowMap = Eigen::Map<const Vec, Eigen::AlignedMax>;

}  // namespace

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

MlpPass::MlpPass(const MlpShape& shape, int capacity) : shape_(shape), capacity_(capacity) {
  ROADPROF_CHECK(capacity_ >= 1, "a pass holds at least one sample");
  const int L = shape_.num_layers();
  abar_.push_back(Mat::Ones(capacity_, shape_.num_inputs() + 1));
  for (int l = 0; l < L; ++l) {
    abar_.push_back(Mat::Ones(capacity_, shape_.size(l) + 1));
    deriv_.push_back(Mat::Zero(capacity_, shape_.size(l)));
    s_.push_back(Mat::Zero(capacity_, shape_.size(l)));
    delta_.emplace_back(shape_.num_outputs(), Mat::Zero(capacity_, shape_.size(l)));
  }
}

void MlpPass::Forward(const double* w, int c) {
  for (int l = 0; l < shape_.num_layers(); ++l) {
    const auto wb = shape_.Layer(w, l);
    auto out = abar_[l + 1].topLeftCorner(c, shape_.size(l));
    out.noalias() = abar_[l].topRows(c) * wb.transpose();
    auto arr = out.array();
    Activate(shape_.layer(l).activation, arr);
    auto d = deriv_[l].topRows(c).array();
    ActivationDerivative(shape_.layer(l).activation, out.array(), d);
  }
}

void MlpPass::Backward(const double* w, int c) {
  const int L = shape_.num_layers();
  for (int o = 0; o < shape_.num_outputs(); ++o) {
    auto top = delta_[L - 1][o].topRows(c);
    top.setZero();
    top.col(o) = deriv_[L - 1].col(o).head(c);
    for (int l = L - 2; l >= 0; --l) {
      const auto wn = shape_.Layer(w, l + 1).leftCols(shape_.size(l));
      auto d = delta_[l][o].topRows(c);
      d.noalias() = delta_[l + 1][o].topRows(c) * wn;
      d.array() *= deriv_[l].topRows(c).array();
    }
  }
}

void MlpPass::BackwardWeighted(const double* w, const Mat& e, int c) {
  const int L = shape_.num_layers();
  s_[L - 1].topRows(c) = (deriv_[L - 1].topRows(c).array() * e.topRows(c).array()).matrix();
  for (int l = L - 2; l >= 0; --l) {
    const auto wn = shape_.Layer(w, l + 1).leftCols(shape_.size(l));
    auto sl = s_[l].topRows(c);
    sl.noalias() = s_[l + 1].topRows(c) * wn;
    sl.array() *= deriv_[l].topRows(c).array();
  }
}

void MlpPass::CombineDeltas(const Mat& e, int c) {
  for (int l = 0; l < shape_.num_layers(); ++l) {
    auto s = s_[l].topRows(c);
    s = (delta_[l][0].topRows(c).array().colwise() * e.col(0).head(c).array()).matrix();
    for (int o = 1; o < shape_.num_outputs(); ++o)
      s.array() += delta_[l][o].topRows(c).array().colwise() * e.col(o).head(c).array();
  }
}

void MlpPass::AddWeightedGradient(double scale, int c, double* g) const {
  for (int l = 0; l < shape_.num_layers(); ++l) {
    Eigen::Map<Mat> gl(g + shape_.offset(l), shape_.size(l), shape_.fan_in(l) + 1);
    gl.noalias() += scale * s_[l].topRows(c).transpose() * abar_[l].topRows(c);
  }
}

void MlpPass::ForwardSample(const double* w, bool derivatives) {
  ROADPROF_CHECK(capacity_ == 1, "the one-sample form needs a pass of capacity 1");
  for (int l = 0; l < shape_.num_layers(); ++l) {
    const auto wb = shape_.Layer(w, l);
    const int r = shape_.fan_in(l), s = shape_.size(l);
    RowMap out(abar_[l + 1].data(), s);
    out.noalias() = wb.leftCols(r) * ConstRowMap(abar_[l].data(), r);
    out += wb.col(r);
    auto arr = out.array();
    Activate(shape_.layer(l).activation, arr);
    if (!derivatives) continue;
    auto d = RowMap(deriv_[l].data(), s).array();
    ActivationDerivative(shape_.layer(l).activation, out.array(), d);
  }
}

void MlpPass::BackwardSample(const double* w, int o) {
  const int L = shape_.num_layers();
  RowMap top(delta_[L - 1][o].data(), shape_.size(L - 1));
  top.setZero();
  top(o) = deriv_[L - 1](0, o);
  for (int l = L - 2; l >= 0; --l) {
    const int s = shape_.size(l);
    const auto wn = shape_.Layer(w, l + 1).leftCols(s);
    RowMap d(delta_[l][o].data(), s);
    d.noalias() = wn.transpose() * ConstRowMap(delta_[l + 1][o].data(), shape_.size(l + 1));
    d.array() *= ConstRowMap(deriv_[l].data(), s).array();
  }
}

void MlpPass::InputGradientSample(const double* w, int o, Vec* g) const {
  const int nz = shape_.num_inputs();
  g->noalias() = shape_.Layer(w, 0).leftCols(nz).transpose() *
                 ConstRowMap(delta_[0][o].data(), shape_.size(0));
}

void MlpPass::JacobianRow(int row, int o, Mat* J, long out_row) const {
  for (int l = 0; l < shape_.num_layers(); ++l) {
    const int S = shape_.size(l), F = shape_.fan_in(l) + 1, off = shape_.offset(l);
    for (int j = 0; j < F; ++j)
      for (int k = 0; k < S; ++k)
        (*J)(out_row, off + j * S + k) = delta_[l][o](row, k) * abar_[l](row, j);
  }
}

MlpForward::MlpForward(const MlpShape& shape) : pass_(shape, 1) {}

void MlpForward::Run(const double* w, const double* x, double* y) {
  const MlpShape& shape = pass_.shape();
  std::copy(x, x + shape.num_inputs(), pass_.inputs().data());
  pass_.ForwardSample(w, false);
  std::copy(pass_.output(), pass_.output() + shape.num_outputs(), y);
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
