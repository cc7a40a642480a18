#include "roadprof/nn/narx_problem.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <mutex>
#include <system_error>
#include <thread>

#include "roadprof/common/error.h"

#ifdef ROADPROF_HAVE_OPENBLAS
#include <cblas.h>
#endif

namespace roadprof::nn {
namespace {

// G [M x N] += P(0:c, 0:M)^T Q(0:c, 0:N); P, Q column-major with leading
// dimensions ldp, ldq (their allocated rows), G with ldg.
void AddTransposedProduct(const double* P, long ldp, const double* Q, long ldq, int c, long M,
                          long N, double* G, long ldg) {
#ifdef ROADPROF_HAVE_OPENBLAS
  // The threads are ours (slabs): OpenBLAS's own would oversubscribe.
  static std::once_flag once;
  std::call_once(once, [] { openblas_set_num_threads(1); });
  cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, static_cast<int>(M), static_cast<int>(N), c,
              1.0, P, static_cast<int>(ldp), Q, static_cast<int>(ldq), 1.0, G,
              static_cast<int>(ldg));
#else
  using Stride = Eigen::OuterStride<>;
  Eigen::Map<const Mat, 0, Stride> p(P, c, M, Stride(ldp));
  Eigen::Map<const Mat, 0, Stride> q(Q, c, N, Stride(ldq));
  Eigen::Map<Mat, 0, Stride> g(G, M, N, Stride(ldg));
  g.noalias() += p.transpose() * q;
#endif
}

}  // namespace

int ResolveThreads(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void NarxProblemOptions::Validate() const {
  Require(chunk >= 1 && chunk <= 1'000'000, "chunk", "must be in [1, 1000000] samples");
  Require(threads >= 0 && threads <= kMaxTrainThreads, "threads",
          "must be in [0, " + std::to_string(kMaxTrainThreads) + "] (0: one per hardware thread)");
}

int NumUsableSamples(const NarxModel& model, long n) {
  return static_cast<int>(std::max<long>(0, n - model.history() - model.lookahead()));
}

void AppendRegressors(const NarxModel& model, const Mat& u, const Mat& y, train::Range range,
                      NarxRegressors* out) {
  const int nz = model.shape.num_inputs(), ny = model.num_outputs();
  const Mat us = model.input_scaling.ApplyColumns(u);
  const Mat ys = model.output_scaling.ApplyColumns(y);
  const long m0 = out->z.rows();
  const int add = range.size();
  if (out->z.cols() != nz) out->z.resize(0, nz);
  if (out->t.cols() != ny) out->t.resize(0, ny);
  out->z.conservativeResize(m0 + add, nz);
  out->t.conservativeResize(m0 + add, ny);
  const long t0 = model.history() + range.begin;
  model.layout().FillRows(us, ys, t0, add, &out->z, m0);
  out->t.middleRows(m0, add) = ys.middleRows(t0, add);
}

NarxProblem::NarxProblem(const MlpShape& shape, NarxRegressors data, int chunk)
    : NarxProblem(shape, std::move(data), NarxProblemOptions{.chunk = std::max(1, chunk)}) {}

NarxProblem::NarxProblem(const MlpShape& shape, NarxRegressors data,
                         const NarxProblemOptions& options)
    : shape_(shape),
      L_(shape.num_layers()),
      ny_(shape.num_outputs()),
      m_(data.rows()),
      chunk_(options.chunk),
      data_(std::move(data)) {
  ROADPROF_CHECK(data_.z.cols() == shape_.num_inputs(), "regressor width must match the network");
  ROADPROF_CHECK(data_.t.cols() == ny_ && data_.t.rows() == m_, "one target row per regressor row");
  Init(options);
}

NarxProblem::NarxProblem(const NarxModel& model, std::vector<NarxBlock> blocks,
                         const NarxProblemOptions& options)
    : shape_(model.shape),
      L_(model.shape.num_layers()),
      ny_(model.shape.num_outputs()),
      m_(0),
      chunk_(options.chunk),
      sources_(std::move(blocks)),
      layout_(model.layout()),
      history_(model.history()) {
  const int nu = model.num_inputs();
  long m = 0;
  source_start_.push_back(0);
  for (const NarxBlock& b : sources_) {
    ROADPROF_CHECK(
        b.us && b.ys && b.us->cols() == nu && b.ys->cols() == ny_ && b.us->rows() == b.ys->rows(),
        "block sequence sizes must match the network");
    ROADPROF_CHECK(
        b.range.begin >= 0 && b.range.size() >= 0 &&
            history_ + static_cast<long>(b.range.end) + model.lookahead() <= b.us->rows(),
        "block range must lie inside the sequence's usable samples");
    m += b.range.size();
    source_start_.push_back(m);
  }
  Require(m <= std::numeric_limits<int>::max() / std::max(1, ny_), "blocks", "too many samples");
  m_ = static_cast<int>(m);
  Init(options);
}

void NarxProblem::Init(const NarxProblemOptions& options) {
  options.Validate();
  const long chunks = (static_cast<long>(m_) + chunk_ - 1) / chunk_;
  num_slabs_ = static_cast<int>(std::min<long>(kNarxSlabs, chunks));
  threads_ = std::max(1, std::min(ResolveThreads(options.threads), num_slabs_));
  for (int l = 0; l < L_; ++l) {
    for (int m = l; m < L_; ++m) {
      Block b;
      b.l = l;
      b.m = m;
      const int Sl = shape_.size(l), Sm = shape_.size(m);
      const int Fl = shape_.fan_in(l) + 1, Fm = shape_.fan_in(m) + 1;
      for (int i = 0; i < Sl; ++i)
        for (int k = (l == m ? i : 0); k < Sm; ++k) b.p_pairs.emplace_back(i, k);
      for (int j = 0; j < Fl; ++j)
        for (int q = (l == m ? j : 0); q < Fm; ++q) b.q_pairs.emplace_back(j, q);
      blocks_.push_back(std::move(b));
    }
  }
  workspaces_.reserve(threads_);
  for (int t = 0; t < threads_; ++t) workspaces_.emplace_back(shape_, chunk_);
  partials_.resize(num_slabs_);
}

NarxProblem::Workspace::Workspace(const MlpShape& shape, int chunk)
    : pass(shape, chunk),
      e(Mat::Zero(chunk, shape.num_outputs())),
      t(Mat::Zero(chunk, shape.num_outputs())) {}

NarxProblem::~NarxProblem() = default;

long NarxProblem::SlabBegin(int s) const {
  const long chunks = (static_cast<long>(m_) + chunk_ - 1) / chunk_;
  return std::min<long>(m_, (chunks * s / std::max(1, num_slabs_)) * chunk_);
}

template <typename F>
void NarxProblem::ForEachSlab(F&& f) {
  if (threads_ <= 1) {
    for (int s = 0; s < num_slabs_; ++s) f(s, workspaces_[0]);
    return;
  }
  std::atomic<int> next{0};
  const auto run = [&](int t) {
    for (int s; (s = next.fetch_add(1)) < num_slabs_;) f(s, workspaces_[t]);
  };
  std::vector<std::thread> pool;
  pool.reserve(threads_ - 1);
  for (int t = 1; t < threads_; ++t) {
    try {
      pool.emplace_back(run, t);
    } catch (const std::system_error&) {
      break;  // fewer threads: the slabs still all run, the sums are the same
    }
  }
  run(0);
  for (auto& th : pool) th.join();
}

void NarxProblem::Gather(long begin, int c, Mat* z, Mat* t) const {
  const int nz = shape_.num_inputs();
  if (sources_.empty()) {
    z->topLeftCorner(c, nz) = data_.z.middleRows(begin, c);
    t->topRows(c) = data_.t.middleRows(begin, c);
    return;
  }
  size_t b =
      static_cast<size_t>(std::upper_bound(source_start_.begin(), source_start_.end(), begin) -
                          source_start_.begin() - 1);
  long row = 0;
  while (row < c) {
    const NarxBlock& blk = sources_[b];
    const long i0 = begin + row - source_start_[b];
    const long len = std::min<long>(c - row, source_start_[b + 1] - source_start_[b] - i0);
    if (len <= 0) {  // an empty block
      ++b;
      continue;
    }
    const long t0 = history_ + blk.range.begin + i0;
    layout_.FillRows(*blk.us, *blk.ys, t0, len, z, row);
    t->topRows(c).middleRows(row, len) = blk.ys->middleRows(t0, len);
    row += len;
    ++b;
  }
}

NarxRegressors NarxProblem::SampleRows(int rows) const {
  const int k = std::max(1, m_ / std::max(1, rows));
  const int n = (m_ + k - 1) / k;
  NarxRegressors s;
  s.z.resize(n, shape_.num_inputs());
  s.t.resize(n, ny_);
  Mat z(1, shape_.num_inputs()), t(1, ny_);
  for (int i = 0; i < n; ++i) {
    Gather(static_cast<long>(i) * k, 1, &z, &t);
    s.z.row(i) = z.row(0);
    s.t.row(i) = t.row(0);
  }
  return s;
}

void NarxProblem::Forward(Workspace& ws, const double* w, long begin, int c) const {
  Gather(begin, c, &ws.pass.inputs(), &ws.t);
  ws.pass.Forward(w, c);
}

double NarxProblem::ChunkError(Workspace& ws, long begin, int c, double* r) const {
  auto e = ws.e.topRows(c);
  e = ws.pass.abar(L_).topLeftCorner(c, ny_) - ws.t.topRows(c);
  if (r) {
    for (int i = 0; i < c; ++i)
      for (int o = 0; o < ny_; ++o) r[(begin + i) * ny_ + o] = e(i, o);
  }
  return e.squaredNorm();
}

double NarxProblem::Residuals(const Vec& w, Vec* r) {
  r->resize(num_residuals());
  ForEachSlab([&](int s, Workspace& ws) {
    double e = 0.0;
    for (long b = SlabBegin(s); b < SlabBegin(s + 1); b += chunk_) {
      const int c = static_cast<int>(std::min<long>(chunk_, m_ - b));
      Forward(ws, w.data(), b, c);
      e += ChunkError(ws, b, c, r->data());
    }
    partials_[s].err = e;
  });
  double e = 0.0;
  for (int s = 0; s < num_slabs_; ++s) e += partials_[s].err;
  return e;
}

double NarxProblem::MeanSquaredError(const Vec& w) {
  if (m_ == 0) return 0.0;
  return Residuals(w, &r_) / num_residuals();
}

void NarxProblem::Jacobian(const Vec& w, Mat* J) {
  J->setZero(num_residuals(), num_parameters());
  Workspace& ws = workspaces_[0];
  for (long b = 0; b < m_; b += chunk_) {
    const int c = static_cast<int>(std::min<long>(chunk_, m_ - b));
    Forward(ws, w.data(), b, c);
    ws.pass.Backward(w.data(), c);
    for (int o = 0; o < ny_; ++o)
      for (int i = 0; i < c; ++i) ws.pass.JacobianRow(i, o, J, (b + i) * ny_ + o);
  }
}

double NarxProblem::Gradient(const Vec& w, Vec* g) {
  const int p = num_parameters();
  ForEachSlab([&](int s, Workspace& ws) {
    Partial& part = partials_[s];
    part.v.setZero(p);
    part.err = 0.0;
    for (long b = SlabBegin(s); b < SlabBegin(s + 1); b += chunk_) {
      const int c = static_cast<int>(std::min<long>(chunk_, m_ - b));
      Forward(ws, w.data(), b, c);
      part.err += ChunkError(ws, b, c, nullptr);
      ws.pass.BackwardWeighted(w.data(), ws.e, c);
      ws.pass.AddWeightedGradient(2.0, c, part.v.data());
    }
  });
  g->setZero(p);
  double err = 0.0;
  for (int s = 0; s < num_slabs_; ++s) {
    err += partials_[s].err;
    *g += partials_[s].v;
  }
  return err;
}

void NarxProblem::AccumulateNormalEquations(Workspace& ws, const double* w, long begin, int c,
                                            Partial& part) const {
  Forward(ws, w, begin, c);
  part.err += ChunkError(ws, begin, c, nullptr);
  ws.pass.Backward(w, c);
  // J^T r = sum_o e_o J_o^T, layer by layer.
  ws.pass.CombineDeltas(ws.e, c);
  ws.pass.AddWeightedGradient(1.0, c, part.v.data());
  for (size_t bi = 0; bi < blocks_.size(); ++bi) AddGramBlock(ws, blocks_[bi], c, &part.G[bi]);
}

// J^T J block: G += P^T Q, Q a panel of columns at a time.
void NarxProblem::AddGramBlock(Workspace& ws, const Block& blk, int c, Mat* G) const {
  const MlpPass& pass = ws.pass;
  for (size_t a = 0; a < blk.p_pairs.size(); ++a) {
    const auto [i, k] = blk.p_pairs[a];
    auto col = ws.P.col(static_cast<long>(a)).head(c);
    col = pass.delta(blk.l, 0).col(i).head(c).cwiseProduct(pass.delta(blk.m, 0).col(k).head(c));
    for (int o = 1; o < ny_; ++o)
      col += pass.delta(blk.l, o).col(i).head(c).cwiseProduct(pass.delta(blk.m, o).col(k).head(c));
  }
  const long nq = static_cast<long>(blk.q_pairs.size());
  for (long q0 = 0; q0 < nq; q0 += ws.Q.cols()) {
    const long width = std::min<long>(ws.Q.cols(), nq - q0);
    for (long a = 0; a < width; ++a) {
      const auto [j, q] = blk.q_pairs[q0 + a];
      ws.Q.col(a).head(c) =
          pass.abar(blk.l).col(j).head(c).cwiseProduct(pass.abar(blk.m).col(q).head(c));
    }
    AddTransposedProduct(ws.P.data(), ws.P.rows(), ws.Q.data(), ws.Q.rows(), c, G->rows(), width,
                         G->data() + q0 * G->rows(), G->rows());
  }
}

// The summed G blocks (partials_[0]) into J^T J, both triangles.
void NarxProblem::ScatterGramBlocks(Mat* JtJ) const {
  for (size_t bi = 0; bi < blocks_.size(); ++bi) {
    const Block& blk = blocks_[bi];
    const Mat& G = partials_[0].G[bi];
    const int Sl = shape_.size(blk.l), Sm = shape_.size(blk.m);
    const int ol = shape_.offset(blk.l), om = shape_.offset(blk.m);
    for (size_t a = 0; a < blk.p_pairs.size(); ++a) {
      const auto [i, k] = blk.p_pairs[a];
      for (size_t bb = 0; bb < blk.q_pairs.size(); ++bb) {
        const auto [j, q] = blk.q_pairs[bb];
        const double v = G(static_cast<long>(a), static_cast<long>(bb));
        const int r1 = ol + j * Sl + i, c1 = om + q * Sm + k;
        (*JtJ)(r1, c1) = v;
        (*JtJ)(c1, r1) = v;
        if (blk.l == blk.m) {
          const int r2 = ol + q * Sl + i, c2 = ol + j * Sl + k;
          (*JtJ)(r2, c2) = v;
          (*JtJ)(c2, r2) = v;
        }
      }
    }
  }
}

double NarxProblem::NormalEquations(const Vec& w, Mat* JtJ, Vec* Jtr) {
  const int p = num_parameters();
  // Buffers of the normal equations only (a validation problem never needs them).
  long max_p = 1, max_q = 1;
  for (const auto& blk : blocks_) {
    max_p = std::max<long>(max_p, static_cast<long>(blk.p_pairs.size()));
    max_q = std::max<long>(max_q, static_cast<long>(blk.q_pairs.size()));
  }
  for (Workspace& ws : workspaces_) {
    if (ws.P.cols() != max_p) ws.P.setZero(chunk_, max_p);
    if (ws.Q.cols() == 0) ws.Q.setZero(chunk_, std::min<long>(max_q, kQPanelColumns));
  }
  ForEachSlab([&](int s, Workspace& ws) {
    Partial& part = partials_[s];
    part.err = 0.0;
    part.v.setZero(p);
    part.G.resize(blocks_.size());
    for (size_t bi = 0; bi < blocks_.size(); ++bi)
      part.G[bi].setZero(static_cast<long>(blocks_[bi].p_pairs.size()),
                         static_cast<long>(blocks_[bi].q_pairs.size()));
    for (long b = SlabBegin(s); b < SlabBegin(s + 1); b += chunk_) {
      const int c = static_cast<int>(std::min<long>(chunk_, m_ - b));
      AccumulateNormalEquations(ws, w.data(), b, c, part);
    }
  });
  // Partials added in slab order: the same sums for any thread count.
  double err = 0.0;
  Jtr->setZero(p);
  for (int s = 0; s < num_slabs_; ++s) {
    err += partials_[s].err;
    *Jtr += partials_[s].v;
    if (s > 0)
      for (size_t bi = 0; bi < blocks_.size(); ++bi) partials_[0].G[bi] += partials_[s].G[bi];
  }
  JtJ->setZero(p, p);
  if (num_slabs_ > 0) ScatterGramBlocks(JtJ);
  return err;
}

}  // namespace roadprof::nn
