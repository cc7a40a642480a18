#include "roadprof/nn/narx_trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "roadprof/common/error.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/test/test_util.h"
#include "roadprof/testing/cli.h"

namespace roadprof::nn {
namespace {

// Equation-error data from a teacher NARX: y(t) = F(u(t-d), y(t-k)) + noise,
// the noisy outputs fed back, so that open-loop regression on this data is
// exactly realisable by a network of the teacher's shape and its best train
// MSE is the noise variance.
Mat TeacherData(const NarxModel& teacher, const Mat& u, double sigma, std::uint64_t seed) {
  const long n = u.rows();
  const int nu = teacher.num_inputs(), ny = teacher.num_outputs();
  Rng rng(seed);
  Mat y(n, ny);
  MlpForward f(teacher.shape);
  Vec z(teacher.shape.num_inputs()), ys(ny);
  const int ndin = static_cast<int>(teacher.input_delays.size());
  for (long t = 0; t < n; ++t) {
    if (t < teacher.history()) {
      for (int o = 0; o < ny; ++o)
        y(t, o) = teacher.output_scaling.Invert(o, 0.0) + sigma * rng.Normal();
      continue;
    }
    for (int a = 0; a < ndin; ++a)
      for (int c = 0; c < nu; ++c)
        z(a * nu + c) = teacher.input_scaling.Apply(c, u(t - teacher.input_delays[a], c));
    for (size_t b = 0; b < teacher.feedback_delays.size(); ++b)
      for (int o = 0; o < ny; ++o)
        z(ndin * nu + b * ny + o) =
            teacher.output_scaling.Apply(o, y(t - teacher.feedback_delays[b], o));
    f.Run(teacher.weights.data(), z.data(), ys.data());
    for (int o = 0; o < ny; ++o)
      y(t, o) = teacher.output_scaling.Invert(o, ys(o)) + sigma * rng.Normal();
  }
  return y;
}

NarxModel Teacher() {
  NarxModel m = testutil::RandomModel(3, 2, {0, 1}, {1, 2}, {4}, 77);
  // Damp the feedback weights so that the teacher's closed loop is contracting.
  auto l0 = m.shape.Layer(m.weights.data(), 0);
  l0.middleCols(6, 4) *= 0.3;
  return m;
}

TEST(TrainNarxTest, LevenbergMarquardtRecoversATeacherToTheNoiseFloor) {
  const NarxModel teacher = Teacher();
  const double sigma = 0.005;
  std::vector<NarxSequence> seqs;
  for (int s = 0; s < 2; ++s) {
    NarxSequence q;
    q.name = "seq" + std::to_string(s);
    q.u = testutil::RandomInput(1500, 3, 200 + s + 10 * testutil::SeedOffset());
    q.y = TeacherData(teacher, q.u, sigma, 300 + s + 10 * testutil::SeedOffset());
    seqs.push_back(q);
  }
  NarxOptions o;
  o.hidden = {4};
  o.input_delays = {0, 1};
  o.feedback_delays = {1, 2};
  o.epochs = 300;
  o.restarts = 3;
  o.seed = 5 + testutil::SeedOffset();
  o.max_fail = 20;
  const NarxTrainResult r =
      TrainNarx(seqs, 100.0, teacher.input_channels, teacher.output_channels, o);
  // Noise variance in scaled units, averaged over the outputs.
  double noise = 0.0;
  for (int c = 0; c < 2; ++c) noise += std::pow(sigma * r.model.output_scaling.Gain(c), 2) / 2;
  EXPECT_EQ(r.train_samples, 2 * std::lround(0.7 * 1498));
  std::printf("teacher: train/noise %.4f val/noise %.4f test/noise %.4f\n",
              r.summary.final_train_error / noise, r.summary.best_validation_error / noise,
              r.test_error / noise);
  // Measured over seed offsets 0..9: train/noise 0.946..1.023, validation/noise
  // 0.98..1.12, test/noise 0.98..1.10, closed-loop relative error 0.009..0.021.
  EXPECT_GT(r.summary.final_train_error, 0.85 * noise) << r.summary.BriefReport();
  EXPECT_LT(r.summary.final_train_error, 1.15 * noise) << r.summary.BriefReport();
  EXPECT_LT(r.summary.best_validation_error, 1.3 * noise);
  EXPECT_LT(r.test_error, 1.3 * noise);
  // Closed loop on a new input agrees with the noise-free teacher.
  const Mat u = testutil::RandomInput(1000, 3, 999);
  const Mat yt = EstimateClosedLoop(teacher, u);
  const Mat ys = EstimateClosedLoop(r.model, u);
  for (int c = 0; c < 2; ++c) {
    const Vec d = (ys.col(c) - yt.col(c)).tail(900);
    const Vec yc = yt.col(c).tail(900).array() - yt.col(c).tail(900).mean();
    std::printf("teacher closed loop: relative error %.4f\n", d.norm() / yc.norm());
    EXPECT_LT(d.norm() / yc.norm(), 0.05) << "output " << c;
  }
  EXPECT_EQ(r.model.training["algorithm"], "lm");
}

TEST(TrainNarxTest, RestartsAreSeededAndTheBestOnValidationIsKept) {
  const NarxModel teacher = Teacher();
  NarxSequence q{"s", testutil::RandomInput(600, 3, 1), {}};
  q.y = TeacherData(teacher, q.u, 0.01, 2);
  NarxOptions o;
  o.hidden = {3};
  o.input_delays = {0, 1};
  o.feedback_delays = {1, 2};
  o.epochs = 20;
  o.restarts = 3;
  const NarxTrainResult a =
      TrainNarx({q}, 100.0, teacher.input_channels, teacher.output_channels, o);
  const NarxTrainResult b =
      TrainNarx({q}, 100.0, teacher.input_channels, teacher.output_channels, o);
  EXPECT_EQ(a.model.weights, b.model.weights);
  ASSERT_EQ(a.restarts.size(), 3u);
  for (const auto& s : a.restarts)
    EXPECT_GE(s.best_validation_error, a.summary.best_validation_error);
  o.seed = 2;
  const NarxTrainResult c =
      TrainNarx({q}, 100.0, teacher.input_channels, teacher.output_channels, o);
  EXPECT_NE(a.model.weights, c.model.weights);
}

TEST(TrainNarxTest, BfgsAndScgTrainThroughTheSameProblem) {
  const NarxModel teacher = Teacher();
  NarxSequence q{"s", testutil::RandomInput(800, 3, 3 + 10 * testutil::SeedOffset()), {}};
  q.y = TeacherData(teacher, q.u, 0.005, 4 + 10 * testutil::SeedOffset());
  for (const train::Trainer algorithm : {train::Trainer::kBfgs, train::Trainer::kScg}) {
    NarxOptions o;
    o.hidden = {4};
    o.input_delays = {0, 1};
    o.feedback_delays = {1, 2};
    o.algorithm = algorithm;
    o.seed = 1 + testutil::SeedOffset();
    o.epochs = 150;
    o.max_fail = 150;
    int calls = 0;
    const NarxTrainResult r =
        TrainNarx({q}, 100.0, teacher.input_channels, teacher.output_channels, o,
                  [&](int, const train::EpochReport&) { return ++calls > 0; });
    std::printf("%s final/initial %.4g\n", r.summary.BriefReport().c_str(),
                r.summary.final_train_error / r.summary.initial_train_error);
    EXPECT_EQ(r.summary.algorithm, train::TrainerName(algorithm));
    EXPECT_GT(calls, 10);
    // Measured over seed offsets 0..9: final/initial 0.013..0.024 (both).
    EXPECT_LT(r.summary.final_train_error, 0.05 * r.summary.initial_train_error)
        << r.summary.BriefReport();
  }
}

TEST(TrainNarxTest, RefusesDelaysLongerThanTheData) {
  NarxSequence q{"short.csv", Mat::Random(12, 3), Mat::Random(12, 2)};
  NarxOptions o;
  o.input_delays = {0, 10};
  try {
    TrainNarx({q}, 100.0, {"a", "b", "c"}, {"x", "y"}, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "short.csv");
    EXPECT_NE(std::string(e.what()).find("too few"), std::string::npos) << e.what();
  }
}

// A linear quarter car (sprung mass on a spring-damper, unsprung mass on a
// tyre spring) driven by a random band-limited road at the tyre. Returns
// u = [body acceleration, wheel acceleration] and y = road height, sampled
// at fs, integrated by RK4 at 10 fs.
void QuarterCar(std::uint64_t seed, double duration_s, double fs, Mat* u, Mat* y) {
  const double ms = 300, mu = 40, ks = 20000, cs = 1500, kt = 200000;
  Rng rng(seed);
  const int nc = 80;
  Vec f(nc), a(nc), ph(nc);
  for (int i = 0; i < nc; ++i) {
    f(i) = 1.0 + 44.0 * (i + rng.Uniform()) / nc;  // Hz, up to 0.9 Nyquist
    a(i) = 0.01 / f(i);                            // displacement ~ 1/f
    ph(i) = rng.Uniform(0, 2 * M_PI);
  }
  auto road = [&](double t) {
    return (a.array() * (2 * M_PI * f.array() * t + ph.array()).cos()).sum();
  };
  auto deriv = [&](double t, const Eigen::Vector4d& x) {
    const double zs = x(0), vs = x(1), zu = x(2), vu = x(3);
    const double fs_ = ks * (zu - zs) + cs * (vu - vs);
    const double ft = kt * (road(t) - zu);
    return Eigen::Vector4d(vs, fs_ / ms, vu, (ft - fs_) / mu);
  };
  const long n = std::lround(duration_s * fs);
  const int sub = 10;
  const double h = 1.0 / (fs * sub);
  u->resize(n, 2);
  y->resize(n, 1);
  Eigen::Vector4d x(road(0), 0, road(0), 0);
  double t = 0;
  for (long k = 0; k < n; ++k) {
    const Eigen::Vector4d d = deriv(t, x);
    (*u)(k, 0) = d(1);
    (*u)(k, 1) = d(3);
    (*y)(k, 0) = road(t);
    for (int s = 0; s < sub; ++s) {
      const Eigen::Vector4d k1 = deriv(t, x), k2 = deriv(t + h / 2, x + h / 2 * k1),
                            k3 = deriv(t + h / 2, x + h / 2 * k2), k4 = deriv(t + h, x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += h;
    }
  }
}

// Two quarter-car runs on different roads (seeds from the test's seed
// offset): 40 s to train on, 20 s to estimate; the trainer options the
// quarter-car tests share.
struct QuarterCarRoads {
  double fs = 100.0;
  std::uint64_t k = testutil::SeedOffset();
  NarxSequence train{"train", {}, {}};
  Mat u, y;  // the other road's accelerations and heights
  QuarterCarRoads() {
    QuarterCar(1 + 2 * k, 40.0, fs, &train.u, &train.y);
    QuarterCar(2 + 2 * k, 20.0, fs, &u, &y);
  }
  NarxOptions Options() const {
    NarxOptions o;
    o.seed = 1 + k;
    o.hidden = {6};
    o.epochs = 200;
    o.skip_s = 1.0;
    return o;
  }
};

double Correlation(const Vec& x, const Vec& y, long skip) {
  const Vec a = x.tail(x.size() - skip).array() - x.tail(x.size() - skip).mean();
  const Vec b = y.tail(y.size() - skip).array() - y.tail(y.size() - skip).mean();
  return a.dot(b) / (a.norm() * b.norm());
}

// Physics-flavoured end-to-end check: train on one random road, estimate
// another in closed loop from the two accelerations alone. Open-loop
// training of a network with feedback delays 1:2 learns the near-perfect
// one-step predictor y(t) ~ 2 y(t-1) - y(t-2) + ..., whose closed loop has a
// double pole near 1 and drifts (docs/nn.md, "Open-loop training and
// closed-loop drift"); with look-ahead and no feedback (roadprof train's
// default) there is nothing to drift and the network inverts the quarter
// car. (With one feedback delay, closed-loop r ranged -0.40..0.74 over ten
// seeds: no property to test.)
TEST(TrainNarxTest, InvertsAQuarterCarInClosedLoopOnAnotherRoad) {
  const QuarterCarRoads q;
  const double fs = q.fs;
  const NarxSequence& train_seq = q.train;
  const Mat &u = q.u, &y = q.y;
  NarxOptions o = q.Options();
  o.input_delays = ParseDelays("-30:3:30", "input_delays");  // +-0.3 s: the 1 Hz content
  o.feedback_delays = {};
  const NarxTrainResult r = TrainNarx({train_seq}, fs, {"acc_body", "acc_wheel"}, {"road"}, o);
  const double closed = Correlation(EstimateClosedLoop(r.model, u).col(0), y.col(0), 100);
  std::printf("quarter car, delays -30:3:30 / none: %s; correlation closed loop %.4f\n",
              r.summary.BriefReport().c_str(), closed);
  // Measured over seed offsets 0..9: closed-loop r 0.936..0.992.
  EXPECT_GT(closed, 0.85);
}

TEST(TrainNarxTest, ClosedLoopFineTuningStopsThePaperConfigurationFromDrifting) {
  const QuarterCarRoads q;
  const double fs = q.fs;
  const NarxSequence& train_seq = q.train;
  const Mat &u = q.u, &y = q.y;
  NarxOptions o = q.Options();
  o.input_delays = {0, 1, 2};  // the paper's configuration
  o.feedback_delays = {1, 2};
  o.restarts = 3;  // fine-tuning each, the best on closed-loop validation kept
  o.closed_loop_epochs = 0;
  const NarxTrainResult r0 = TrainNarx({train_seq}, fs, {"acc_body", "acc_wheel"}, {"road"}, o);
  o.closed_loop_epochs = 50;
  const NarxTrainResult r1 = TrainNarx({train_seq}, fs, {"acc_body", "acc_wheel"}, {"road"}, o);
  const double c0 = Correlation(EstimateClosedLoop(r0.model, u).col(0), y.col(0), 100);
  const double c1 = Correlation(EstimateClosedLoop(r1.model, u).col(0), y.col(0), 100);
  std::printf(
      "quarter car, delays 0:2 / 1:2: closed-loop correlation %.4f open-loop trained, "
      "%.4f after fine-tuning (%s)\n",
      c0, c1, r1.closed_loop_summary.BriefReport().c_str());
  // Measured over seed offsets 0..9 (3 restarts): c0 0.03..0.32, c1
  // 0.555..0.937, c1 - c0 0.27..0.83. (With one restart c1 fell to -0.11:
  // one closed-loop fine-tuning can fail, hence the restarts.)
  EXPECT_GT(c1, c0 + 0.15);
  EXPECT_GT(c1, 0.45);
}

}  // namespace
}  // namespace roadprof::nn

namespace roadprof::nn {
namespace {

// Scaled regressors over [-1, 1] and the targets a model gives on them.
NarxRegressors Rows(const NarxModel& m, int n, std::uint64_t seed) {
  Rng rng(seed);
  NarxRegressors d;
  d.z.resize(n, m.shape.num_inputs());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d.z.cols(); ++j) d.z(i, j) = rng.Uniform(-1.0, 1.0);
  d.t.resize(n, m.num_outputs());
  MlpForward f(m.shape);
  Vec y(m.num_outputs());
  for (int i = 0; i < n; ++i) {
    const Vec zi = d.z.row(i).transpose();
    f.Run(m.weights.data(), zi.data(), y.data());
    d.t.row(i) = y.transpose();
  }
  return d;
}

TEST(NetworkHealthTest, FlagsSaturatedAndConstantNetworks) {
  NarxModel m = testutil::RandomModel(3, 2, {0, 1}, {1, 2}, {6, 6}, 4);
  const NarxRegressors d = Rows(m, 500, 5);
  const NetworkHealth ok = AssessHealth(m.shape, m.weights, d.z, d.t);
  EXPECT_FALSE(ok.dead);
  EXPECT_LT(ok.saturated_share, 0.5);
  EXPECT_NEAR(ok.output_variance_ratio, 1.0, 1e-12);  // the targets are its own outputs
  // Every hidden neuron pinned at +-1: what LM's collapse leaves.
  Vec w = m.weights;
  m.shape.Layer(w.data(), 0) *= 1000.0;
  m.shape.Layer(w.data(), 1) *= 1000.0;
  const NetworkHealth pinned = AssessHealth(m.shape, w, d.z, d.t);
  EXPECT_TRUE(pinned.dead);
  EXPECT_GE(pinned.saturated_share, kMaxSaturatedShare);
  // A constant output (output weights 0, bias = the mean) is dead too.
  w = m.weights;
  auto out = m.shape.Layer(w.data(), 2);
  out.leftCols(6).setZero();
  out.col(6) = d.t.colwise().mean().transpose();
  const NetworkHealth flat = AssessHealth(m.shape, w, d.z, d.t);
  EXPECT_TRUE(flat.dead);
  EXPECT_LT(flat.output_variance_ratio, 1e-20);
}

// The mechanism : with a random linear output layer (MATLAB's
// rands) the initial error is many times the target variance, and LM's
// first, nearly undamped Gauss-Newton steps chase it with steps that can pin
// every tanh. Fitting the output layer first starts below the variance.
TEST(TrainNarxTest, FittingTheOutputLayerStartsTrainingBelowTheTargetVariance) {
  const double fs = 100.0;
  NarxSequence seq{"train", {}, {}};
  QuarterCar(1 + testutil::SeedOffset(), 40.0, fs, &seq.u, &seq.y);
  NarxOptions o;  // the paper's network: delays 0:2 / 1:2, hidden 6, 6
  o.input_delays = {0, 1, 2};
  o.feedback_delays = {1, 2};
  o.epochs = 1;
  const auto init = [&](bool fit, std::uint64_t seed) {
    o.fit_output_layer = fit;
    o.seed = seed;
    const NarxTrainResult r = TrainNarx({seq}, fs, {"acc_body", "acc_wheel"}, {"road"}, o);
    const Vec ys = r.model.output_scaling.ApplyColumns(seq.y).col(0);
    const double var = (ys.array() - ys.mean()).square().mean();
    return r.restarts[0].initial_train_error / var;
  };
  double worst_fit = 0, mean_random = 0;
  for (std::uint64_t s = 1; s <= 5; ++s) {
    worst_fit = std::max(worst_fit, init(true, s + 10 * testutil::SeedOffset()));
    mean_random += init(false, s + 10 * testutil::SeedOffset()) / 5;
  }
  std::printf("initial mse / target variance: fitted output layer max %.3f, random mean %.2f\n",
              worst_fit, mean_random);
  // Measured over seed offsets 0..9: fitted max 0.42..0.995, random mean 3.7..33.
  EXPECT_LT(worst_fit, 1.01);  // least squares with an intercept: <= 1 but for the tiny ridge
  EXPECT_GT(mean_random, 2.0);
}

// Targets that are noise, independent of the inputs: the best network is
// the constant mean, which the health check calls dead. Every restart and
// replacement collapses, and the result says so instead of "converged".
TEST(TrainNarxTest, ANetworkThatOutputsAConstantIsNeverReportedHealthy) {
  Rng rng(11 + testutil::SeedOffset());
  NarxSequence q{"noise", testutil::RandomInput(4000, 2, 12 + testutil::SeedOffset()),
                 Mat(4000, 1)};
  for (long t = 0; t < q.y.rows(); ++t) q.y(t, 0) = rng.Normal();
  NarxOptions o;
  o.hidden = {2};
  o.input_delays = {0};
  o.feedback_delays = {};
  o.epochs = 50;
  const NarxTrainResult r = TrainNarx({q}, 100.0, {"a", "b"}, {"y"}, o);
  std::printf("noise targets: output variance ratio %.4g, %d dead restarts\n",
              r.health.output_variance_ratio, r.dead_restarts);
  // Measured over seed offsets 0..9: ratio 3e-5..0.0036 (dead below 0.01).
  EXPECT_FALSE(r.healthy);
  EXPECT_TRUE(r.health.dead);
  EXPECT_EQ(r.dead_restarts, 1 + kMaxDeadReplacements);
  EXPECT_EQ(r.restarts.size(), 1u + kMaxDeadReplacements);
}

// Every field of NarxOptions set away from its default.
NarxOptions EveryFieldChanged() {
  NarxOptions o;
  o.hidden = {5, 3};
  o.hidden_activation = Activation::kLogistic;
  o.input_delays = {0, 1, 2};
  o.feedback_delays = {1, 3, 5};
  o.algorithm = train::Trainer::kScg;
  o.epochs = 77;
  o.max_fail = 9;
  o.restarts = 4;
  o.seed = 123456789012345ull;
  o.skip_s = 1.25;
  o.closed_loop_epochs = 12;
  o.closed_loop_window_s = 2.5;
  o.division = {0.6, 0.3, 0.1};
  o.threads = 3;
  return o;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(NarxOptionsTest, EveryFieldRoundTripsThroughToml) {
  const NarxOptions o = EveryFieldChanged();
  const std::string text = io::WriteTomlFields(o, io::kEverywhere);
  // Each field of the list is written, and each differs from its default:
  // a field added to VisitFields but not to EveryFieldChanged fails here.
  const std::vector<std::string> changed = Lines(text),
                                 defaults =
                                     Lines(io::WriteTomlFields(NarxOptions{}, io::kEverywhere));
  ASSERT_EQ(changed.size(), defaults.size());
  EXPECT_EQ(changed.size(), 16u) << text;
  for (size_t i = 0; i < changed.size(); ++i) EXPECT_NE(changed[i], defaults[i]);
  roadprof::testing::TempDir dir;
  const std::string path = dir.Write("n.toml", text);
  const toml::table table = io::ParseTomlFile(path);
  io::TomlSection section(table, path);
  NarxOptions back;
  io::ReadTomlFields(section, &back, io::kEverywhere);
  EXPECT_NO_THROW(section.RejectUnknown());
  EXPECT_EQ(io::WriteTomlFields(back, io::kEverywhere), text);
  EXPECT_EQ(back.hidden, o.hidden);
  EXPECT_EQ(back.hidden_activation, o.hidden_activation);
  EXPECT_EQ(back.input_delays, o.input_delays);
  EXPECT_EQ(back.feedback_delays, o.feedback_delays);
  EXPECT_EQ(back.algorithm, o.algorithm);
  EXPECT_EQ(back.epochs, o.epochs);
  EXPECT_EQ(back.seed, o.seed);
  EXPECT_EQ(back.skip_s, o.skip_s);
  EXPECT_EQ(back.division.test_ratio, o.division.test_ratio);
  EXPECT_EQ(back.threads, o.threads);
}

TEST(NarxOptionsTest, DelayListsAreWrittenTheWayStudiesSpellThem) {
  EXPECT_EQ(DelaysText(ParseDelays("-20:2:20", "d")), "-20:2:20");
  EXPECT_EQ(DelaysText(ParseDelays("0:2", "d")), "0:2");
  EXPECT_EQ(DelaysText(ParseDelays("1:2", "d")), "1:2");
  EXPECT_EQ(DelaysText(ParseDelays("0,2", "d")), "0,2");
  EXPECT_EQ(DelaysText(ParseDelays("1,3,4", "d")), "1,3,4");
  EXPECT_EQ(DelaysText({}), "none");
  // The default is roadprof's (look-ahead, no feedback), not the paper's.
  EXPECT_EQ(DelaysText(NarxOptions{}.input_delays), "-20:2:20");
  EXPECT_TRUE(NarxOptions{}.feedback_delays.empty());
}

TEST(NarxOptionsTest, ABadValueNamesFileLineAndKey) {
  roadprof::testing::TempDir dir;
  for (const auto& [text, key, line] :
       {std::tuple{"epochs = 3\ninput_delays = \"0:x\"\n", "input_delays", 2},
        {"algorithm = \"adam\"\n", "algorithm", 1},
        {"seed = 1\n\nepochs = 0\n", "epochs", 3},
        {"hidden = [6, 2.5]\n", "hidden", 1},
        {"restarts = 2\nfeedback_delays = \"0:1\"\n", "feedback_delays", 2},
        {"epochs = 3\nepoch = 4\n", "epoch", 2}}) {
    const std::string path = dir.Write("bad.toml", text);
    const toml::table table = io::ParseTomlFile(path);
    io::TomlSection section(table, path);
    NarxOptions o;
    try {
      io::ReadTomlFields(section, &o);
      section.RejectUnknown();
      o.Validate();  // feedback delay 0 is refused by Validate, not by the reader
      FAIL() << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().field, key) << e.what();
      if (e.where().file.empty()) continue;  // Validate's: the study adds file and line
      EXPECT_EQ(e.where().file, path) << e.what();
      EXPECT_EQ(e.where().line, line) << e.what();
    }
  }
}

// epochs and max_fail have one owner: a trainer's own is refused, not ignored.
TEST(NarxOptionsTest, ATrainersOwnEpochLimitIsRefusedNotIgnored) {
  NarxOptions o;
  EXPECT_NO_THROW(o.Validate());
  o.bfgs.max_epochs = 5;
  try {
    o.Validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "bfgs.max_epochs");
  }
  o.bfgs.max_epochs = train::CommonOptions{}.max_epochs;
  o.lm.max_fail = 2;
  EXPECT_THROW(o.Validate(), InputError);
}

// The flags' defaults in `roadprof train --help` are NarxOptions's, but for
// --threads, which the command line sets to every core.
struct FlagDefaults {
  std::vector<std::pair<std::string, std::string>> flags;  // "--max-fail", "6"
  void Add(std::string_view key, std::string value) {
    std::string flag = "--" + std::string(key);
    std::replace(flag.begin(), flag.end(), '_', '-');
    flags.emplace_back(flag, value);
  }
  template <class T>
  void operator()(const io::FieldInfo& f, T& v) {
    if ((f.scope & io::kOnCommandLine) == 0) return;
    if constexpr (std::is_same_v<T, std::vector<int>>) {
      std::string s;
      for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
      Add(f.key, s);
    } else if constexpr (std::is_same_v<T, double>) {
      Add(f.key, io::ShortestNumber(v));
    } else {
      Add(f.key, std::to_string(v));
    }
  }
  template <class T, class P, class F>
  void Text(const io::FieldInfo& f, T& v, P, F format) {
    if ((f.scope & io::kOnCommandLine) != 0) Add(f.key, format(v));
  }
};

TEST(NarxOptionsTest, TrainHelpShowsTheDefaultsOfNarxOptions) {
  const auto r = roadprof::testing::RunCli({"train", "--help"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  NarxOptions o;
  o.threads = 0;
  FlagDefaults d;
  o.VisitFields(d);
  EXPECT_EQ(d.flags.size(), 16u);
  for (const auto& [flag, value] : d.flags) {
    const size_t at = r.out.find("  " + flag + " ");
    ASSERT_NE(at, std::string::npos) << flag << "\n" << r.out;
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_NE(line.find("=" + value + " "), std::string::npos) << line;
  }
}

}  // namespace
}  // namespace roadprof::nn
