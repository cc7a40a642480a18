#pragma once
// Open-loop (series-parallel) NARX training as a least-squares problem.
//
// With the true past outputs fed back, the NARX network is a static MLP on
// fixed regressor rows z_t = [u(t-d)...; y(t-k)...] (scaled), so training
// is a plain nonlinear regression over the usable samples of every
// sequence, each sequence with its own delay history (never chained):
//
//   r_{t,o}(w) = F_o(z_t; w) - y_o(t),   residual index t * ny + o,
//
// all in scaled [-1, 1] units (MATLAB's performParam.normalization =
// 'standard': every output counts equally whatever its physical range).
//
// Jacobian by backpropagation. For output o the sensitivity of F_o to the
// net input of layer l is delta_{l,o} = f_l'(n_l) .* (W_{l+1}^T delta_{l+1,o}),
// delta_{L-1,o} = f'_{L-1}(n_{L-1}) .* e_o, and the Jacobian row of layer l
// is the Kronecker product vec(delta_{l,o} abar_{l-1}^T), abar the layer
// input with a trailing 1 for the bias.
//
// Fast normal equations. Forming J (m ny x p) and J^T J costs m ny p^2 / 2
// multiply-adds (24 000 x 250^2 / 2 = 7.5e8 for the paper's network). With
// the Kronecker structure the block of J^T J coupling layers l and m is
//
//   [(i,j),(k,q)] = sum_t P^{lm}_t(i,k) abar_{l,t}(j) abar_{m,t}(q),
//   P^{lm}_t = sum_o delta_{l,o,t} delta_{m,o,t}^T,
//
// i.e. one matrix product (samples x pairs(i,k))^T (samples x pairs(j,q))
// per block: the sum over outputs collapses into P before the expensive
// product, and on diagonal blocks both P and abar abar^T are symmetric, so
// only unordered pairs are formed (21 x 465 instead of 180 x 180 for the
// first layer). That is about 1.5e8 multiply-adds for the paper's network.
//
// Kernels, memory and threads. The samples are processed in
// chunks (NarxProblemOptions::chunk rows); Q is formed a panel of
// kQPanelColumns columns at a time so that it stays in cache even for a
// network with hundreds of inputs (the look-ahead network's first block has
// 11 026 input pairs), and each G += P^T Q panel is one GEMM: OpenBLAS's
// dgemm when the build found it (ROADPROF_HAVE_OPENBLAS; its kernels are
// chosen at run time for the CPU, AVX-512 here, where Eigen is limited to the
// compile-time instruction set, SSE2 by default), Eigen's blocked GEMM
// otherwise. Nothing of size N x p is formed: memory is O(p^2 + chunk p) per
// thread plus the regressors.
//
// The chunks are grouped into kNarxSlabs contiguous slabs whatever the
// thread count; each slab's partial sums (E, J^T r or the gradient, the G
// blocks) start from zero, the threads take slabs in turn, and the partials
// are added in slab order. The result is therefore bit-identical for any
// number of threads (and differs from a single sequential sum only by
// round-off). Up to kNarxSlabs threads are useful.
#include <memory>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/nn/mlp.h"
#include "roadprof/nn/narx.h"
#include "roadprof/train/division.h"
#include "roadprof/train/problem.h"

namespace roadprof::nn {

// Regressor rows (scaled) and targets (scaled) of open-loop training.
struct NarxRegressors {
  Mat z;  // [m x shape.num_inputs()]
  Mat t;  // [m x ny]
  int rows() const { return static_cast<int>(z.rows()); }
};

// A contiguous range of usable samples of one sequence, over the sequence's
// scaled data (shared, not copied): the regressor rows of open-loop training
// are gathered from it a chunk at a time, and closed-loop training runs it.
struct NarxBlock {
  std::shared_ptr<const Mat> us;  // [n x nu] scaled inputs of the whole sequence, shared
  std::shared_ptr<const Mat> ys;  // [n x ny] scaled targets of the whole sequence, shared
  train::Range range;             // usable-sample indices (t = history + i)
};

// Samples of a sequence of n samples that have a full true history and
// look-ahead: t in [history, n - lookahead); usable index i is t = history + i.
int NumUsableSamples(const NarxModel& model, long n);
// Appends the regressors of usable samples `range` of one sequence (raw u
// [n x nu], raw y [n x ny]) scaled with the model's scaling.
void AppendRegressors(const NarxModel& model, const Mat& u, const Mat& y, train::Range range,
                      NarxRegressors* out);

inline constexpr int kNarxSlabs = 16;
inline constexpr int kQPanelColumns = 256;
inline constexpr int kMaxTrainThreads = 256;

// Worker threads for `requested` (0: one per hardware thread), at least 1.
int ResolveThreads(int requested);

struct NarxProblemOptions {
  int chunk = 128;  // samples processed together (cache blocking), in [1, 1e6]
  // Worker threads of Residuals, Gradient and NormalEquations; 0: one per
  // hardware thread; in [0, kMaxTrainThreads]. More than kNarxSlabs are not used.
  int threads = 1;
  void Validate() const;
};

class NarxProblem : public train::LeastSquaresProblem {
 public:
  // `chunk`: samples processed together (cache blocking); one thread.
  NarxProblem(const MlpShape& shape, NarxRegressors data, int chunk = 128);
  NarxProblem(const MlpShape& shape, NarxRegressors data, const NarxProblemOptions& options);
  // Regressors gathered a chunk at a time from the blocks' scaled sequences
  // (delays and shape from `model`, its weights unused): memory O(n (nu +
  // ny)) for the data instead of O(n nz) (147 regressors a sample for the
  // look-ahead network, 11 values a sample in the sequences). The same rows
  // in the same order as AppendRegressors over the blocks, so the same sums.
  NarxProblem(const NarxModel& model, std::vector<NarxBlock> blocks,
              const NarxProblemOptions& options);
  ~NarxProblem() override;

  int num_parameters() const override { return shape_.num_parameters(); }
  int num_residuals() const override { return m_ * ny_; }
  int num_samples() const { return m_; }
  int threads() const { return threads_; }

  double Residuals(const Vec& w, Vec* r) override;
  void Jacobian(const Vec& w, Mat* J) override;
  double NormalEquations(const Vec& w, Mat* JtJ, Vec* Jtr) override;
  double Gradient(const Vec& w, Vec* g) override;
  // E(w) / num_residuals (0 for an empty problem).
  double MeanSquaredError(const Vec& w);
  // Every k-th regressor row, k = max(1, m / rows): at most about `rows` of them.
  NarxRegressors SampleRows(int rows) const;

 private:
  struct Block {
    int l, m;
    std::vector<std::pair<int, int>> p_pairs;  // (i, k) neuron pairs
    std::vector<std::pair<int, int>> q_pairs;  // (j, q) input pairs
  };
  // One thread's buffers (chunk rows).
  struct Workspace {
    Workspace(const MlpShape& shape, int chunk);
    MlpPass pass;  // batch form; its inputs are the regressor rows
    Mat e;         // chunk x ny
    Mat t;         // chunk x ny targets
    Mat P;         // chunk x max p_pairs
    Mat Q;         // chunk x min(max q_pairs, kQPanelColumns)
  };
  // One slab's partial sums.
  struct Partial {
    double err = 0.0;
    Vec v;               // [p] J^T r or gradient
    std::vector<Mat> G;  // [blocks] p_pairs x q_pairs
  };
  // Regressor rows [begin, begin + c) into z (rows 0..c-1, first nz
  // columns) and their targets into t.
  void Gather(long begin, int c, Mat* z, Mat* t) const;
  void Forward(Workspace& ws, const double* w, long begin, int c) const;
  void AddGramBlock(Workspace& ws, const Block& blk, int c, Mat* G) const;
  void ScatterGramBlocks(Mat* JtJ) const;
  double ChunkError(Workspace& ws, long begin, int c, double* r) const;
  void AccumulateNormalEquations(Workspace& ws, const double* w, long begin, int c,
                                 Partial& part) const;
  void Init(const NarxProblemOptions& options);
  // Calls f(slab, workspace) for every slab, on up to threads_ threads.
  template <typename F>
  void ForEachSlab(F&& f);
  long SlabBegin(int s) const;  // first sample of slab s (s = num_slabs_: m_)

  MlpShape shape_;
  int L_, ny_, m_, chunk_, threads_, num_slabs_;
  NarxRegressors data_;             // materialised rows, or empty when gathering from blocks
  std::vector<NarxBlock> sources_;  // gathered rows (the second constructor)
  std::vector<long> source_start_;  // [sources + 1] first row of each block
  DelayLayout layout_;              // of the gathered rows
  int history_ = 0;
  std::vector<Workspace> workspaces_;  // [threads_]
  std::vector<Partial> partials_;      // [num_slabs_]
  std::vector<Block> blocks_;
  Vec r_;
};

}  // namespace roadprof::nn
