#include "roadprof/nn/narx_trainer.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "roadprof/common/error.h"
#include "roadprof/common/rng.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/mlp.h"
#include "roadprof/nn/narx_closed_problem.h"
#include "roadprof/nn/narx_problem.h"
#include "roadprof/train/summary_json.h"

namespace roadprof::nn {

void NarxOptions::Validate() const {
  Require(!hidden.empty(), "hidden", "needs at least one hidden layer");
  for (int h : hidden)
    Require(h >= 1 && h <= kMaxHiddenLayerSize, "hidden",
            "layer sizes must be in [1, " + std::to_string(kMaxHiddenLayerSize) + "]");
  Require(!input_delays.empty(), "input_delays", "needs at least one input delay");
  RequireDelaysInRange(input_delays, "input_delays");
  for (int k : feedback_delays)
    Require(k >= 1 && k <= kMaxDelay, "feedback_delays",
            "each delay must be >= 1 (an output cannot feed itself) and <= " +
                std::to_string(kMaxDelay) + " samples");
  auto unique = [](std::vector<int> v) {
    std::sort(v.begin(), v.end());
    return std::adjacent_find(v.begin(), v.end()) == v.end();
  };
  Require(unique(input_delays), "input_delays", "repeats a delay");
  Require(unique(feedback_delays), "feedback_delays", "repeats a delay");
  Require(epochs >= 1, "epochs", "must be >= 1");
  Require(max_fail >= 1, "max_fail", "must be >= 1");
  // epochs and max_fail are this struct's: a trainer's own would be ignored.
  const train::CommonOptions stop;
  for (const auto& [t, name] : {std::pair<const train::CommonOptions*, const char*>{&lm, "lm"},
                                {&bfgs, "bfgs"},
                                {&scg, "scg"}})
    Require(t->max_epochs == stop.max_epochs && t->max_fail == stop.max_fail,
            std::string(name) + ".max_epochs",
            "is set by epochs (and max_fail by max_fail), not by the trainer's options");
  Require(restarts >= 1 && restarts <= 1000, "restarts", "must be in [1, 1000]");
  Require(closed_loop_epochs >= 0, "closed_loop_epochs", "must be >= 0");
  Require(threads >= 0 && threads <= kMaxTrainThreads, "threads",
          "must be in [0, " + std::to_string(kMaxTrainThreads) + "] (0: one per hardware thread)");
  // Both become sample counts by lround: bounded so that the conversion cannot overflow.
  Require(std::isfinite(closed_loop_window_s) && closed_loop_window_s <= 1e6,
          "closed_loop_window_s", "must be a number <= 1e6 s");
  Require(std::isfinite(skip_s) && skip_s >= 0 && skip_s <= 1e6, "skip_s", "must be in [0, 1e6] s");
  division.Validate();
}

namespace {

std::vector<int> Sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// The model file's record of a training: the summary without its
// wall-clock time, so that a model file is the same bytes on every run.
nlohmann::json SummaryJson(const train::TrainSummary& s) {
  nlohmann::json j = train::SummaryToJson(s);
  j.erase("time_s");
  return j;
}

}  // namespace

void FitOutputLayer(const MlpShape& shape, const NarxRegressors& rows, Vec* w) {
  const int L = shape.num_layers();
  if (rows.rows() == 0 || L < 2 || shape.layer(L - 1).activation != Activation::kLinear) return;
  // Hidden features of the last hidden layer, with a column of ones.
  Mat a = rows.z;
  for (int l = 0; l < L - 1; ++l) {
    const auto wb = shape.Layer(w->data(), l);
    const int r = shape.fan_in(l);
    Mat n = a * wb.leftCols(r).transpose();
    n.rowwise() += wb.col(r).transpose();
    auto arr = n.array();
    Activate(shape.layer(l).activation, arr);
    a = std::move(n);
  }
  const int h = static_cast<int>(a.cols());
  Mat x(a.rows(), h + 1);
  x << a, Vec::Ones(a.rows());
  // Ridge: hidden features of Nguyen-Widrow neurons are often nearly
  // collinear (neighbouring delays of smooth signals); 1e-3 of the mean
  // feature energy keeps the output weights O(1).
  Mat xtx = x.transpose() * x;
  xtx.diagonal().array() += 1e-3 * xtx.diagonal().mean();
  const Mat coef = xtx.ldlt().solve(x.transpose() * rows.t);  // (h+1) x ny
  if (!coef.allFinite()) return;
  shape.Layer(w->data(), L - 1) = coef.transpose();
}

namespace {

nlohmann::json HealthJson(const NetworkHealth& h) {
  return {{"saturated_hidden_share", h.saturated_share},
          {"output_variance_ratio", h.output_variance_ratio},
          {"dead", h.dead}};
}

}  // namespace

NetworkHealth AssessHealth(const MlpShape& shape, const Vec& w, const Mat& z, const Mat& t) {
  NetworkHealth h;
  const long m = z.rows();
  const int L = shape.num_layers(), ny = shape.num_outputs();
  if (m == 0 || L < 2) return h;
  // Forward pass over all rows at once, counting saturated rows per neuron.
  Mat a = z;  // m x width, the current layer's input
  int hidden = 0, saturated = 0;
  for (int l = 0; l < L; ++l) {
    const auto wb = shape.Layer(w.data(), l);
    const int r = shape.fan_in(l);
    Mat n = a * wb.leftCols(r).transpose();
    n.rowwise() += wb.col(r).transpose();
    auto arr = n.array();
    Activate(shape.layer(l).activation, arr);
    if (l < L - 1) {
      const Activation act = shape.layer(l).activation;
      for (int i = 0; i < shape.size(l); ++i) {
        long flat = 0;
        for (long k = 0; k < m; ++k) {
          const double v = n(k, i);
          flat += act == Activation::kTanh       ? std::abs(v) > 0.99
                  : act == Activation::kLogistic ? (v < 0.005 || v > 0.995)
                                                 : 0;
        }
        ++hidden;
        saturated += flat >= 0.99 * m;
      }
    }
    a = std::move(n);
  }
  h.saturated_share = hidden ? static_cast<double>(saturated) / hidden : 0.0;
  for (int o = 0; o < ny; ++o) {
    const auto var = [m](const auto& c) { return (c.array() - c.mean()).square().sum() / m; };
    const double vt = var(t.col(o));
    const double ratio = vt > 0 ? var(a.col(o)) / vt : 1.0;
    h.output_variance_ratio = std::min(h.output_variance_ratio, ratio);
  }
  h.dead = h.saturated_share >= kMaxSaturatedShare ||
           h.output_variance_ratio < kMinOutputVarianceRatio || !a.allFinite();
  return h;
}

namespace {

// The model before training: channels, sorted delays, shape; zero weights.
NarxModel MakeModel(double sample_rate_hz, const std::vector<std::string>& input_channels,
                    const std::vector<std::string>& output_channels, const NarxOptions& options) {
  NarxModel model;
  model.input_channels = input_channels;
  model.output_channels = output_channels;
  model.sample_rate_hz = sample_rate_hz;
  model.input_delays = Sorted(options.input_delays);
  model.feedback_delays = Sorted(options.feedback_delays);
  model.shape = NarxShape(static_cast<int>(input_channels.size()),
                          static_cast<int>(output_channels.size()), model.input_delays,
                          model.feedback_delays, options.hidden, options.hidden_activation);
  RequireChannelNames(input_channels, output_channels);
  return model;
}

// Fine-tuning: the network to start from must be the one asked for.
void RequireSameNetwork(const NarxModel& init, const NarxModel& model, const NarxOptions& options) {
  init.Validate();
  Require(
      init.input_channels == model.input_channels && init.output_channels == model.output_channels,
      "init", "the initial network's channels are not the training data's");
  Require(init.input_delays == model.input_delays && init.feedback_delays == model.feedback_delays,
          "init", "the initial network's delays are not the ones asked for");
  Require(init.shape.num_parameters() == model.shape.num_parameters() &&
              init.shape.num_layers() == model.shape.num_layers(),
          "init", "the initial network's layers are not the ones asked for");
  for (int l = 0; l < model.shape.num_layers(); ++l)
    Require(init.shape.size(l) == model.shape.size(l) &&
                init.shape.layer(l).activation == model.shape.layer(l).activation,
            "init", "the initial network's layers are not the ones asked for");
  Require(std::abs(init.sample_rate_hz - model.sample_rate_hz) <= 1e-9 * model.sample_rate_hz,
          "init", "the initial network was trained at another sample rate");
  Require(options.restarts == 1, "restarts",
          "must be 1 when fine-tuning (every restart would start from the same weights)");
}

// Step 1: each sequence without its first `skip` samples, its sizes checked.
void DropTransients(const std::vector<NarxSequence>& sequences, const NarxModel& model, long skip,
                    std::vector<Mat>* us, std::vector<Mat>* ys) {
  const int nu = static_cast<int>(model.input_channels.size());
  const int ny = static_cast<int>(model.output_channels.size());
  for (const auto& s : sequences) {
    if (s.u.cols() != nu || s.y.cols() != ny || s.u.rows() != s.y.rows())
      throw InputError({s.name, 0, ""}, "inputs must be n x " + std::to_string(nu) +
                                            " and outputs n x " + std::to_string(ny));
    if (!s.u.allFinite() || !s.y.allFinite())
      throw InputError({s.name, 0, ""}, "non-finite value in the data");
    const long n = s.u.rows() - skip;
    const long need = model.history() + model.lookahead() + 3;
    if (n < need)
      throw InputError({s.name, 0, "delays"},
                       std::to_string(s.u.rows()) + " samples" +
                           (skip ? " (" + std::to_string(skip) + " skipped)" : std::string()) +
                           " are too few for the delays (history " +
                           std::to_string(model.history()) + ", look-ahead " +
                           std::to_string(model.lookahead()) + "): need at least " +
                           std::to_string(need + skip));
    us->push_back(s.u.bottomRows(n));
    ys->push_back(s.y.bottomRows(n));
  }
}

// Step 2: the [-1, 1] scaling from all the training data.
void FitScaling(const std::vector<Mat>& us, const std::vector<Mat>& ys, NarxModel* model) {
  std::vector<const Mat*> pu, py;
  for (size_t i = 0; i < us.size(); ++i) {
    pu.push_back(&us[i]);
    py.push_back(&ys[i]);
  }
  model->input_scaling = MinMaxScaling::Fit(pu);
  model->output_scaling = MinMaxScaling::Fit(py);
}

struct Blocks {
  std::vector<NarxBlock> train, validation, test;  // open loop
  std::vector<NarxBlock> cl_train, cl_validation;  // closed-loop windows (closed_loop_epochs > 0)
};

// Step 3: the division of each scaled sequence into blocks. The open-loop
// problems gather their regressor rows from the scaled sequences a chunk at
// a time (narx_problem.h): no samples x regressors matrix, whose 147 columns
// for the look-ahead network would be 13 times the data. Frees us and ys.
Blocks DivideSequences(const NarxModel& model, const NarxOptions& options, double sample_rate_hz,
                       std::vector<Mat>* us, std::vector<Mat>* ys) {
  Blocks b;
  const long win = options.closed_loop_window_s > 0
                       ? std::max(1L, std::lround(options.closed_loop_window_s * sample_rate_hz))
                       : std::numeric_limits<int>::max();
  for (size_t i = 0; i < us->size(); ++i) {
    const int n = NumUsableSamples(model, (*us)[i].rows());
    const train::SequenceDivision d = train::DivideBlocks(n, options.division);
    const auto su = std::make_shared<const Mat>(model.input_scaling.ApplyColumns((*us)[i]));
    const auto sy = std::make_shared<const Mat>(model.output_scaling.ApplyColumns((*ys)[i]));
    (*us)[i] = Mat();  // the scaled copies are all that is used from here on
    (*ys)[i] = Mat();
    b.train.push_back({su, sy, d.train});
    b.validation.push_back({su, sy, d.validation});
    b.test.push_back({su, sy, d.test});
    if (options.closed_loop_epochs == 0) continue;
    for (auto [range, out] :
         {std::pair{d.train, &b.cl_train}, std::pair{d.validation, &b.cl_validation}})
      for (long k = range.begin; k < range.end; k += win)
        out->push_back(
            {su, sy, {static_cast<int>(k), static_cast<int>(std::min<long>(range.end, k + win))}});
  }
  return b;
}

// The least-squares problems of one training and their validation functions.
struct Problems {
  Problems(const NarxModel& model, Blocks b, const NarxOptions& options)
      : train(model, std::move(b.train), {.threads = options.threads}),
        validation(model, std::move(b.validation), {.threads = options.threads}),
        test(model, std::move(b.test), {.threads = options.threads}) {
    if (validation.num_samples() > 0)
      validate = [this](const Vec& w) { return validation.MeanSquaredError(w); };
    if (options.closed_loop_epochs == 0) return;
    cl_train.emplace(model, std::move(b.cl_train));
    cl_validation.emplace(model, std::move(b.cl_validation));
    if (cl_validation->num_residuals() > 0)
      cl_validate = [this](const Vec& w) { return cl_validation->MeanSquaredError(w); };
  }
  // The score that picks the best restart: closed-loop validation when
  // fine-tuned (open-loop validation cannot tell a network that drifts in
  // closed loop from one that does not), else open-loop validation, else
  // the train error.
  double Score(const Vec& w) {
    if (cl_train) return cl_validate ? cl_validate(w) : cl_train->MeanSquaredError(w);
    return validate ? validate(w) : train.MeanSquaredError(w);
  }
  NarxProblem train, validation, test;
  std::optional<NarxClosedLoopProblem> cl_train, cl_validation;
  train::ValidationFunction validate, cl_validate;
};

// The training samples the division will give (DivideBlocks alone: nothing
// is allocated), so that a network too large for the data is refused before
// its problems are built (their workspaces grow with the weights).
long CountTrainSamples(const NarxModel& model, const NarxOptions& options,
                       const std::vector<Mat>& us) {
  long samples = 0;
  for (const Mat& u : us)
    samples +=
        train::DivideBlocks(NumUsableSamples(model, u.rows()), options.division).train.size();
  return samples;
}

void RequireEnoughValues(long train_samples, const NarxModel& model,
                         const std::vector<NarxSequence>& sequences, long skip) {
  Require(train_samples > 0, "data", "no training samples after division");
  const long ny = static_cast<long>(model.output_channels.size());
  const long values = train_samples * ny;
  if (values >= static_cast<long>(kMinValuesPerWeight) * model.shape.num_parameters()) return;
  throw InputError(
      {sequences.size() == 1 ? sequences[0].name : std::string(), 0, "data"},
      std::to_string(train_samples) + " training samples" +
          (skip ? " (after skipping " + std::to_string(skip) + " per file)" : std::string()) +
          " x " + std::to_string(ny) + " outputs = " + std::to_string(values) +
          " values are too few for a network of " + std::to_string(model.shape.num_parameters()) +
          " weights (need at least " + std::to_string(kMinValuesPerWeight) +
          " per weight): use longer runs, a smaller --skip-s, or fewer delays or neurons");
}

// Runs the chosen trainer for at most `epochs` with the stopping rules of
// `options` (NarxOptions owns epochs and max_fail).
train::TrainSummary RunTrainer(const NarxOptions& options, train::LeastSquaresProblem& problem,
                               Vec* w, const train::ValidationFunction& validation,
                               const train::EpochCallback& cb, int epochs) {
  const auto run = [&](auto o, auto trainer) {
    o.max_epochs = epochs;
    o.max_fail = options.max_fail;
    return trainer(problem, w, o, validation, cb);
  };
  switch (options.algorithm) {
    case train::Trainer::kLm:
      return run(options.lm, train::TrainLevenbergMarquardt);
    case train::Trainer::kBfgs:
      return run(options.bfgs, train::TrainBfgs);
    case train::Trainer::kScg:
      return run(options.scg, train::TrainScg);
  }
  FailCheck("options.algorithm", "not a trainer", __FILE__, __LINE__);
}

struct Restart {
  Vec w;
  train::TrainSummary summary, closed_loop_summary;
  double score = 0;
  NetworkHealth health;
};

// Step 4 (and 5) for restart r: Nguyen-Widrow from seed Derive(seed, r),
// open-loop training, then the closed-loop fine-tuning if asked for.
// With `init` (fine-tuning), the training starts from its weights instead.
Restart TrainRestart(int r, const NarxModel& model, const NarxOptions& options, Problems& problems,
                     const NarxRegressors& health_rows, const NarxEpochCallback& callback,
                     const NarxModel* init) {
  Restart out;
  if (init) {
    out.w = init->weights;
  } else {
    Rng rng(Rng::Derive(options.seed, static_cast<std::uint64_t>(r)));
    InitNguyenWidrow(model.shape, rng, &out.w);
    if (options.fit_output_layer) FitOutputLayer(model.shape, health_rows, &out.w);
  }
  train::EpochCallback cb;
  if (callback) cb = [&, r](const train::EpochReport& e) { return callback(r, e); };
  out.summary = RunTrainer(options, problems.train, &out.w, problems.validate, cb, options.epochs);
  if (problems.cl_train) {
    train::EpochCallback ccb;
    if (callback) ccb = [&](const train::EpochReport& e) { return callback(-1, e); };
    out.closed_loop_summary = RunTrainer(options, *problems.cl_train, &out.w, problems.cl_validate,
                                         ccb, options.closed_loop_epochs);
  }
  out.score = problems.Score(out.w);
  out.health = AssessHealth(model.shape, out.w, health_rows.z, health_rows.t);
  return out;
}

// Steps 4-5: restarts until `restarts` healthy ones (a collapsed network is
// replaced by one more restart, at most kMaxDeadReplacements times); the
// best healthy one by Problems::Score is kept, else the first collapsed one
// (flagged). Fills the restarts, summaries and health of *result.
Vec TrainRestarts(const NarxModel& model, const NarxOptions& options, Problems& problems,
                  const NarxRegressors& health_rows, const NarxEpochCallback& callback,
                  const NarxModel* init, NarxTrainResult* result,
                  std::vector<NetworkHealth>* healths) {
  double best = std::numeric_limits<double>::infinity();
  Vec best_w, fallback_w;
  int healthy_runs = 0;
  // A fine-tuning that collapsed is not replaced (a fresh restart is no fine-tuning).
  const int replacements = init ? 0 : kMaxDeadReplacements;
  for (int r = 0; healthy_runs < options.restarts &&
                  r < options.restarts + std::min(replacements, result->dead_restarts);
       ++r) {
    Restart run = TrainRestart(r, model, options, problems, health_rows, callback, init);
    result->restarts.push_back(run.summary);
    healths->push_back(run.health);
    if (run.health.dead) {
      ++result->dead_restarts;
      if (fallback_w.size() == 0) fallback_w = run.w;
      continue;
    }
    ++healthy_runs;
    if (std::isfinite(run.score) && (run.score < best || best_w.size() == 0)) {
      best = run.score;
      best_w = std::move(run.w);
      result->best_restart = r;
      result->summary = run.summary;
      result->closed_loop_summary = run.closed_loop_summary;
    }
  }
  if (best_w.size() == 0) {  // every restart dead or non-finite: keep one, flag it
    result->healthy = false;
    best_w = fallback_w.size() ? fallback_w : Vec::Zero(model.shape.num_parameters());
    result->summary = result->restarts.front();
    result->best_restart = 0;
  }
  result->health = AssessHealth(model.shape, best_w, health_rows.z, health_rows.t);
  result->healthy = result->healthy && !result->health.dead;
  return best_w;
}

// The model file's record of the training.
nlohmann::json TrainingJson(const NarxTrainResult& result,
                            const std::vector<NetworkHealth>& healths, const NarxOptions& options,
                            const std::vector<NarxSequence>& sequences, const NarxModel* init) {
  nlohmann::json restarts = nlohmann::json::array();
  for (size_t i = 0; i < result.restarts.size(); ++i) {
    const auto& s = result.restarts[i];
    nlohmann::json r = train::SummaryToJson(
        s, {"termination", "epochs", "final_train_error", "best_validation_error"});
    r["health"] = HealthJson(healths[i]);
    restarts.push_back(r);
  }
  nlohmann::json t = SummaryJson(result.summary);
  t["error_units"] = "mean squared error of outputs scaled to [-1, 1]";
  t["mode"] = "open loop (series-parallel)";
  t["best_restart"] = result.best_restart;
  t["restarts"] = restarts;
  t["seed"] = options.seed;
  t["health"] = HealthJson(result.health);
  t["dead_restarts"] = result.dead_restarts;
  if (init) t["initial_weights"] = "a trained model's (fine-tuning): its weights and scaling";
  t["skip_s"] = options.skip_s;
  t["division"] = {{"train", options.division.train_ratio},
                   {"validation", options.division.validation_ratio},
                   {"test", options.division.test_ratio}};
  t["samples"] = {{"train", result.train_samples},
                  {"validation", result.validation_samples},
                  {"test", result.test_samples}};
  t["test_error"] = result.test_error;
  if (options.closed_loop_epochs > 0) {
    t["closed_loop"] = SummaryJson(result.closed_loop_summary);
    t["closed_loop"]["window_s"] = options.closed_loop_window_s;
    t["closed_loop"]["mode"] = "closed loop (parallel) fine-tuning";
  }
  nlohmann::json names = nlohmann::json::array();
  for (const auto& s : sequences) names.push_back(s.name);
  t["sequences"] = names;
  return t;
}

}  // namespace

NarxTrainResult TrainNarx(const std::vector<NarxSequence>& sequences, double sample_rate_hz,
                          const std::vector<std::string>& input_channels,
                          const std::vector<std::string>& output_channels,
                          const NarxOptions& options, const NarxEpochCallback& callback,
                          const NarxModel* init) {
  options.Validate();
  Require(!sequences.empty(), "data", "no training sequence");
  Require(std::isfinite(sample_rate_hz) && sample_rate_hz > 0, "sample_rate_hz",
          "must be positive");
  NarxModel model = MakeModel(sample_rate_hz, input_channels, output_channels, options);
  if (init) RequireSameNetwork(*init, model, options);
  const long skip = std::lround(options.skip_s * sample_rate_hz);
  std::vector<Mat> us, ys;
  DropTransients(sequences, model, skip, &us, &ys);
  const long train_samples = CountTrainSamples(model, options, us);
  RequireEnoughValues(train_samples, model, sequences, skip);
  train::RequireDenseParameters(options.algorithm, model.shape.num_parameters());
  if (init) {
    model.input_scaling = init->input_scaling;
    model.output_scaling = init->output_scaling;
  } else {
    FitScaling(us, ys, &model);
  }
  model.weights = Vec::Zero(model.shape.num_parameters());
  Problems problems(model, DivideSequences(model, options, sample_rate_hz, &us, &ys), options);
  ROADPROF_CHECK(problems.train.num_samples() == train_samples,
                 "the division counted before the problems were built");
  const NarxRegressors health_rows = problems.train.SampleRows(2000);
  NarxTrainResult result;
  result.train_samples = problems.train.num_samples();
  result.validation_samples = problems.validation.num_samples();
  result.test_samples = problems.test.num_samples();
  std::vector<NetworkHealth> healths;
  model.weights =
      TrainRestarts(model, options, problems, health_rows, callback, init, &result, &healths);
  result.test_error =
      result.test_samples > 0 ? problems.test.MeanSquaredError(model.weights) : -1.0;
  model.training = TrainingJson(result, healths, options, sequences, init);
  result.model = std::move(model);
  return result;
}

}  // namespace roadprof::nn
