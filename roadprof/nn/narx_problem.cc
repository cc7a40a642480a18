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
  const int nu = model.num_inputs(), ny = model.num_outputs();
  const int nz = model.shape.num_inputs();
  const Mat us = model.input_scaling.ApplyColumns(u);
  const Mat ys = model.output_scaling.ApplyColumns(y);
  const long m0 = out->z.rows();
  const int add = range.size();
  if (out->z.cols() != nz) out->z.resize(0, nz);
  if (out->t.cols() != ny) out->t.resize(0, ny);
  out->z.conservativeResize(m0 + add, nz);
  out->t.conservativeResize(m0 + add, ny);
  const int ndin = static_cast<int>(model.input_delays.size());
  for (int i = 0; i < add; ++i) {
    const long t = model.history() + range.begin + i;
    const long row = m0 + i;
    for (int a = 0; a < ndin; ++a)
      out->z.row(row).segment(a * nu, nu) = us.row(t - model.input_delays[a]);
    for (size_t b = 0; b < model.feedback_delays.size(); ++b)
      out->z.row(row).segment(ndin * nu + static_cast<long>(b) * ny, ny) =
          ys.row(t - model.feedback_delays[b]);
    out->t.row(row) = ys.row(t);
  }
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
  Require(data_.z.cols() == shape_.num_inputs(), "regressors", "width does not match the network");
  Require(data_.t.cols() == ny_ && data_.t.rows() == m_, "targets", "size does not match");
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
      input_delays_(model.input_delays),
      feedback_delays_(model.feedback_delays),
      history_(model.history()) {
  const int nu = model.num_inputs();
  long m = 0;
  source_start_.push_back(0);
  for (const NarxBlock& b : sources_) {
    Require(
        b.us && b.ys && b.us->cols() == nu && b.ys->cols() == ny_ && b.us->rows() == b.ys->rows(),
        "blocks", "sequence sizes do not match the network");
    Require(b.range.begin >= 0 && b.range.size() >= 0 &&
                history_ + static_cast<long>(b.range.end) + model.lookahead() <= b.us->rows(),
            "blocks", "range outside the sequence's usable samples");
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
  const int C = chunk_;
  workspaces_.resize(threads_);
  for (Workspace& ws : workspaces_) {
    ws.abar.push_back(Mat::Ones(C, shape_.num_inputs() + 1));
    for (int l = 0; l < L_; ++l) {
      ws.abar.push_back(Mat::Ones(C, shape_.size(l) + 1));
      ws.deriv.push_back(Mat::Zero(C, shape_.size(l)));
      ws.s.push_back(Mat::Zero(C, shape_.size(l)));
      ws.delta.emplace_back(ny_, Mat::Zero(C, shape_.size(l)));
    }
    ws.e = Mat::Zero(C, ny_);
    ws.t = Mat::Zero(C, ny_);
  }
  partials_.resize(num_slabs_);
}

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
  // Column segments: a regressor column over consecutive samples of one
  // block is a contiguous segment of a sequence column.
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
    const long nu = blk.us->cols();
    const long nd = static_cast<long>(input_delays_.size());
    for (long a = 0; a < nd; ++a)
      for (long ch = 0; ch < nu; ++ch)
        z->col(a * nu + ch).segment(row, len) = blk.us->col(ch).segment(t0 - input_delays_[a], len);
    for (size_t k = 0; k < feedback_delays_.size(); ++k)
      for (int o = 0; o < ny_; ++o)
        z->col(nd * nu + static_cast<long>(k) * ny_ + o).segment(row, len) =
            blk.ys->col(o).segment(t0 - feedback_delays_[k], len);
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
  Gather(begin, c, &ws.abar[0], &ws.t);
  for (int l = 0; l < L_; ++l) {
    const auto wb = shape_.Layer(w, l);
    const int S = shape_.size(l);
    auto out = ws.abar[l + 1].topLeftCorner(c, S);
    out.noalias() = ws.abar[l].topRows(c) * wb.transpose();
    auto arr = out.array();
    Activate(shape_.layer(l).activation, arr);
    auto d = ws.deriv[l].topRows(c).array();
    ActivationDerivative(shape_.layer(l).activation, out.array(), d);
  }
}

double NarxProblem::ChunkError(Workspace& ws, long begin, int c, double* r) const {
  auto e = ws.e.topRows(c);
  e = ws.abar[L_].topLeftCorner(c, ny_) - ws.t.topRows(c);
  if (r) {
    for (int i = 0; i < c; ++i)
      for (int o = 0; o < ny_; ++o) r[(begin + i) * ny_ + o] = e(i, o);
  }
  return e.squaredNorm();
}

// Per-output sensitivities delta[l][o] (chunk x S_l) for the first c rows.
void NarxProblem::Backward(Workspace& ws, const double* w, int c) const {
  for (int o = 0; o < ny_; ++o) {
    auto top = ws.delta[L_ - 1][o].topRows(c);
    top.setZero();
    top.col(o) = ws.deriv[L_ - 1].col(o).head(c);
    for (int l = L_ - 2; l >= 0; --l) {
      const auto wn = shape_.Layer(w, l + 1).leftCols(shape_.size(l));
      auto d = ws.delta[l][o].topRows(c);
      d.noalias() = ws.delta[l + 1][o].topRows(c) * wn;
      d.array() *= ws.deriv[l].topRows(c).array();
    }
  }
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
    Backward(ws, w.data(), c);
    for (int o = 0; o < ny_; ++o)
      for (int l = 0; l < L_; ++l) {
        const int S = shape_.size(l), F = shape_.fan_in(l) + 1, off = shape_.offset(l);
        for (int i = 0; i < c; ++i) {
          const long row = (b + i) * ny_ + o;
          for (int j = 0; j < F; ++j)
            for (int k = 0; k < S; ++k)
              (*J)(row, off + j * S + k) = ws.delta[l][o](i, k) * ws.abar[l](i, j);
        }
      }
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
      // Error-weighted backpropagation: s_l = sum_o e_o delta_{l,o}.
      ws.s[L_ - 1].topRows(c) =
          (ws.deriv[L_ - 1].topRows(c).array() * ws.e.topRows(c).array()).matrix();
      for (int l = L_ - 2; l >= 0; --l) {
        const auto wn = shape_.Layer(w.data(), l + 1).leftCols(shape_.size(l));
        auto sl = ws.s[l].topRows(c);
        sl.noalias() = ws.s[l + 1].topRows(c) * wn;
        sl.array() *= ws.deriv[l].topRows(c).array();
      }
      for (int l = 0; l < L_; ++l) {
        Eigen::Map<Mat> gl(part.v.data() + shape_.offset(l), shape_.size(l), shape_.fan_in(l) + 1);
        gl.noalias() += 2.0 * ws.s[l].topRows(c).transpose() * ws.abar[l].topRows(c);
      }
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
  Backward(ws, w, c);
  // J^T r, layer by layer.
  for (int l = 0; l < L_; ++l) {
    auto s = ws.s[l].topRows(c);
    s = (ws.delta[l][0].topRows(c).array().colwise() * ws.e.col(0).head(c).array()).matrix();
    for (int o = 1; o < ny_; ++o)
      s.array() += ws.delta[l][o].topRows(c).array().colwise() * ws.e.col(o).head(c).array();
    Eigen::Map<Mat> gl(part.v.data() + shape_.offset(l), shape_.size(l), shape_.fan_in(l) + 1);
    gl.noalias() += s.transpose() * ws.abar[l].topRows(c);
  }
  // J^T J blocks: G += P^T Q, Q a panel of columns at a time.
  for (size_t bi = 0; bi < blocks_.size(); ++bi) {
    const Block& blk = blocks_[bi];
    Mat& G = part.G[bi];
    for (size_t a = 0; a < blk.p_pairs.size(); ++a) {
      const auto [i, k] = blk.p_pairs[a];
      auto col = ws.P.col(static_cast<long>(a)).head(c);
      col = ws.delta[blk.l][0].col(i).head(c).cwiseProduct(ws.delta[blk.m][0].col(k).head(c));
      for (int o = 1; o < ny_; ++o)
        col += ws.delta[blk.l][o].col(i).head(c).cwiseProduct(ws.delta[blk.m][o].col(k).head(c));
    }
    const long nq = static_cast<long>(blk.q_pairs.size());
    for (long q0 = 0; q0 < nq; q0 += ws.Q.cols()) {
      const long width = std::min<long>(ws.Q.cols(), nq - q0);
      for (long a = 0; a < width; ++a) {
        const auto [j, q] = blk.q_pairs[q0 + a];
        ws.Q.col(a).head(c) =
            ws.abar[blk.l].col(j).head(c).cwiseProduct(ws.abar[blk.m].col(q).head(c));
      }
      AddTransposedProduct(ws.P.data(), ws.P.rows(), ws.Q.data(), ws.Q.rows(), c, G.rows(), width,
                           G.data() + q0 * G.rows(), G.rows());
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
  // Scatter the blocks into J^T J.
  JtJ->setZero(p, p);
  if (num_slabs_ == 0) return err;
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
  return err;
}

}  // namespace roadprof::nn
