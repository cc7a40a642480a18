#pragma once
// Multilayer perceptron with all weights in one flat parameter vector.
//
// Layer l (0-based, l = 0..L-1) has S_l neurons, fan-in R_l (R_0 = the
// network's inputs, R_l = S_{l-1}) and an elementwise activation f_l:
//
//   a_l = f_l(W_l a_{l-1} + b_l),   a_{-1} = x,   y = a_{L-1}.
//
// Parameter layout: layer by layer, each layer's augmented matrix
// [W_l b_l] (S_l x (R_l + 1)) stored column-major, so weight W_l(i, j) is
// w[offset(l) + j * S_l + i] and bias b_l(i) is w[offset(l) + R_l * S_l + i].
// A layer is therefore one Eigen::Map over the flat vector, and its
// gradient block is delta * [a_{l-1}; 1]^T, the outer product that the
// backpropagation and the fast normal equations (narx_problem.h) use.
// (MATLAB's getwb orders biases and weights differently; the model file
// names this layout, so nothing depends on MATLAB's.)
//
// Activations: tanh (MATLAB tansig, mathematically identical), logistic
// (logsig) and linear (purelin). Derivatives are taken from the outputs:
// tanh' = 1 - a^2, logistic' = a (1 - a), linear' = 1.
//
// Nguyen-Widrow initialisation (Nguyen & Widrow, IJCNN 1990; MATLAB initnw):
// for a layer with S neurons and R inputs whose inputs span [-1, 1],
// magnitude beta = 0.7 S^(1/R), rows of W uniform random then normalised to
// length beta, biases beta * linspace(-1, 1, S) * sign(W(:, 0)); then both
// are mapped from net inputs in [-1, 1] to the activation's active region
// ([-2, 2] for tanh, [-4, 4] for logistic) and from the layer's actual
// input range (scaled inputs [-1, 1], tanh outputs [-1, 1], logistic
// outputs [0, 1]) to [-1, 1]. Linear layers (no active region) get
// uniform weights and biases in [-1, 1], as MATLAB's rands.
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/rng.h"
#include "roadprof/common/types.h"

namespace roadprof::nn {

enum class Activation { kTanh, kLogistic, kLinear };

const char* ActivationName(Activation a);  // "tanh", "logistic", "linear"
// Parses "tanh" (or "tansig"), "logistic" ("logsig"), "linear" ("purelin");
// throws InputError naming `field` otherwise.
Activation ParseActivation(std::string_view name, std::string_view field);

struct LayerSpec {
  int size = 0;  // neurons, >= 1
  Activation activation = Activation::kTanh;
};

// Limits that keep every size product in int range (and memory sane).
inline constexpr int kMaxNetworkInputs = 1'000'000;
inline constexpr int kMaxLayerSize = 10'000;
inline constexpr int kMaxLayers = 100;
inline constexpr long long kMaxParameters = 10'000'000;

class MlpShape {
 public:
  MlpShape() = default;
  // Throws InputError if num_inputs is not in [1, kMaxNetworkInputs], there
  // is no layer (or more than kMaxLayers), a size is not in [1,
  // kMaxLayerSize] or the parameters would exceed kMaxParameters.
  MlpShape(int num_inputs, std::vector<LayerSpec> layers);

  int num_inputs() const { return num_inputs_; }
  int num_outputs() const { return layers_.empty() ? 0 : layers_.back().size; }
  int num_layers() const { return static_cast<int>(layers_.size()); }
  const std::vector<LayerSpec>& layers() const { return layers_; }
  const LayerSpec& layer(int l) const { return layers_[l]; }
  int size(int l) const { return layers_[l].size; }
  int fan_in(int l) const { return l == 0 ? num_inputs_ : layers_[l - 1].size; }
  int offset(int l) const { return offsets_[l]; }  // first parameter of layer l
  int num_parameters() const { return offsets_.empty() ? 0 : offsets_.back(); }
  int max_width() const;  // largest of num_inputs and all layer sizes

  // [W_l b_l], S_l x (R_l + 1), over the flat parameters w [num_parameters].
  Eigen::Map<const Mat> Layer(const double* w, int l) const {
    return Eigen::Map<const Mat>(w + offsets_[l], size(l), fan_in(l) + 1);
  }
  Eigen::Map<Mat> Layer(double* w, int l) const {
    return Eigen::Map<Mat>(w + offsets_[l], size(l), fan_in(l) + 1);
  }

  bool operator==(const MlpShape& o) const {
    return num_inputs_ == o.num_inputs_ && offsets_ == o.offsets_ && SameActivations(o);
  }

 private:
  bool SameActivations(const MlpShape& o) const;
  int num_inputs_ = 0;
  std::vector<LayerSpec> layers_;
  std::vector<int> offsets_;  // [num_layers + 1]; offsets_[L] = num_parameters
};

// Applies the activation in place to an array expression.
//
// tanh as 1 - 2 / (exp(2x) + 1): Eigen vectorises exp for double but not
// tanh (std::tanh, one call per value, was 16 % of an LM epoch). Its error
// is a few ulp of 1 in absolute terms (relative accuracy is lost only for
// |x| << 1, where the value is itself negligible next to the O(1) network
// signals); exp(2x) = inf gives 1, exp(2x) = 0 gives -1, NaN stays NaN.
template <typename Derived>
void Activate(Activation a, Eigen::ArrayBase<Derived>& x) {
  switch (a) {
    case Activation::kTanh:
      x = 1.0 - 2.0 / ((2.0 * x).exp() + 1.0);
      break;
    case Activation::kLogistic:
      x = 1.0 / (1.0 + (-x).exp());
      break;
    case Activation::kLinear:
      break;
  }
}
// Writes f'(n) computed from the activation outputs a = f(n).
template <typename DerivedA, typename DerivedD>
void ActivationDerivative(Activation act, const Eigen::ArrayBase<DerivedA>& a,
                          Eigen::ArrayBase<DerivedD>& d) {
  switch (act) {
    case Activation::kTanh:
      d = 1.0 - a.square();
      break;
    case Activation::kLogistic:
      d = a * (1.0 - a);
      break;
    case Activation::kLinear:
      d.setOnes();
      break;
  }
}

// The forward and backward passes of an MLP, written once for every NARX
// path, in buffers preallocated for up to capacity() samples (one sample a
// row): no allocation per call. One pass per thread. w is always the flat
// parameter vector.
//
// Quantities, per sample row and layer l (0-based, L layers):
//   abar(l)        [a_{l-1} 1], the layer's input with a trailing 1 (the
//                  bias); abar(0) holds the network inputs, abar(L) the
//                  outputs (first num_outputs columns);
//   derivative(l)  f_l'(n_l) from the outputs (ActivationDerivative);
//   delta(l, o)    d F_o / d n_l, the sensitivity of output o to layer l's
//                  net input: delta_{L-1,o} = f'_{L-1} e_o and
//                  delta_{l,o} = f_l' .* (W_{l+1}^T delta_{l+1,o});
//   weighted(l)    s_l = sum_o e_o delta_{l,o} for an error e [rows x ny],
//                  whose s_l^T abar(l) is the gradient of sum e . F.
// The Jacobian of F_o by layer l's block is delta_{l,o} abar(l)^T.
//
// Two forms, each with the summation order its callers have always had
// (the model files depend on the last bits):
//  - a batch of c rows (open-loop training, a chunk of regressor rows at a
//    time): each layer one matrix-matrix product abar(l) [W_l b_l]^T, the
//    bias summed as the last column of the product;
//  - one sample (closed-loop runs and training, the streaming estimator: a
//    sample's output feeds the next regressor), in a pass of capacity 1:
//    matrix-vector products W_l a_{l-1}, then + b_l.
class MlpPass {
 public:
  MlpPass(const MlpShape& shape, int capacity);
  const MlpShape& shape() const { return shape_; }
  int capacity() const { return capacity_; }

  // [capacity x num_inputs + 1]: the caller writes the inputs of rows
  // [0, c) into the first num_inputs columns; the last column stays 1.
  Mat& inputs() { return abar_[0]; }
  const Mat& abar(int l) const { return abar_[l]; }
  const Mat& derivative(int l) const { return deriv_[l]; }
  const Mat& delta(int l, int o) const { return delta_[l][o]; }
  const Mat& weighted(int l) const { return s_[l]; }
  // Row 0 of the outputs [num_outputs], after a forward pass.
  const double* output() const { return abar_[shape_.num_layers()].data(); }

  // Batch form, rows [0, c).
  // Activations and their derivatives of every layer.
  void Forward(const double* w, int c);
  // delta(l, o) for every output o (after Forward).
  void Backward(const double* w, int c);
  // weighted(l) by one error-weighted backpropagation, e [>= c x ny].
  void BackwardWeighted(const double* w, const Mat& e, int c);
  // weighted(l) from the delta(l, o) of Backward, e [>= c x ny].
  void CombineDeltas(const Mat& e, int c);
  // g [num_parameters] += scale * weighted(l)^T abar(l), layer by layer.
  void AddWeightedGradient(double scale, int c, double* g) const;

  // One-sample form, row 0 of a pass of capacity 1.
  // Activations (and derivatives when asked) of every layer.
  void ForwardSample(const double* w, bool derivatives);
  // delta(l, o) for output o (after ForwardSample with derivatives).
  void BackwardSample(const double* w, int o);
  // dF_o / dz = W_0^T delta_{0,o} [num_inputs] (after BackwardSample(w, o)).
  void InputGradientSample(const double* w, int o, Vec* g) const;

  // Either form: writes dF_o / dw of sample `row` into row `out_row` of J
  // (num_parameters columns from column 0), after Backward(Sample).
  void JacobianRow(int row, int o, Mat* J, long out_row) const;

 private:
  MlpShape shape_;
  int capacity_;
  std::vector<Mat> abar_;                // [L+1] capacity x (width + 1), last column = 1
  std::vector<Mat> deriv_;               // [L] capacity x S_l
  std::vector<std::vector<Mat>> delta_;  // [L][ny] capacity x S_l
  std::vector<Mat> s_;                   // [L] capacity x S_l
};

// Single-sample forward pass (MlpPass's one-sample form) with preallocated
// buffers: no allocation per call. One workspace per thread.
class MlpForward {
 public:
  explicit MlpForward(const MlpShape& shape);
  // x [num_inputs] -> y [num_outputs]; w is the flat parameter vector.
  void Run(const double* w, const double* x, double* y);

 private:
  MlpPass pass_;
};

// Fills w [num_parameters] by Nguyen-Widrow (see the header essay). The
// network inputs are assumed scaled to [-1, 1].
void InitNguyenWidrow(const MlpShape& shape, Rng& rng, Vec* w);

}  // namespace roadprof::nn
