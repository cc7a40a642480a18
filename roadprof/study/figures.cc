// The study's figures (figures.h, WriteFigures): per combination a zoomed
// time trace and the PSDs of the left-front profile against the ISO 8608
// bands (the paper's Figs. 26-35), training curves, the trainer comparison.
#include "roadprof/study/figures.h"

#include <cmath>
#include <cstdio>

#include "roadprof/plot/figure.h"
#include "roadprof/plot/iso_bands.h"
#include "roadprof/signal/welch.h"

namespace roadprof::study {
namespace {

void Save(const plot::Figure& fig, const std::string& out_dir, const std::string& stem,
          std::vector<std::string>* stems) {
  plot::SaveFigure(fig, out_dir + "/figures/" + stem + ".png");
  plot::SaveFigure(fig, out_dir + "/figures/" + stem + ".svg");
  stems->push_back(stem);
}

// Training curves of one summary into a panel (log y).
void AddCurves(plot::Axes& ax, const train::TrainSummary& s, const std::string& prefix,
               const std::string& color) {
  const int n = static_cast<int>(s.history.size());
  if (n == 0) return;
  Vec e(n), tr(n), va(n);
  bool has_val = false;
  for (int i = 0; i < n; ++i) {
    e[i] = s.history[i].epoch;
    tr[i] = std::max(s.history[i].train_error, 1e-300);
    va[i] = std::max(s.history[i].validation_error, 1e-300);
    has_val |= s.history[i].validation_error >= 0;
  }
  auto& a = ax.Add(e, tr, prefix + "train", "lines");
  a.color = color;
  if (has_val) {
    auto& b = ax.Add(e, va, prefix + "validation", "lines");
    b.color = color;
    b.dash = 2;
  }
}

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

// Time trace: a 40 m window from the middle of the scored record, mm; the
// paper's network beside the default one when `paper` is given.
plot::Figure TimeTraceFigure(const CombinationResult& c, const CombinationResult* paper) {
  const std::string id = std::to_string(c.combination.id);
  const Eigen::Index n = c.x_m.size();
  const Eigen::Index len = std::min<Eigen::Index>(n, static_cast<Eigen::Index>(40.0 / c.spacing_m));
  const Eigen::Index start = (n - len) / 2;
  plot::Figure fig;
  char r_fl[32];
  std::snprintf(r_fl, sizeof r_fl, "%.3f", c.wheels[0].time_correlation);
  fig.title = "Combination " + id + ": trained on " + c.train_classes + ", tested on " +
              c.test_class + " (closed loop, r_{fl} = " + r_fl + ")";
  fig.columns = 1;
  fig.height_px = 720;
  for (int w : {0, 1}) {
    plot::Axes& ax = fig.AddPanel();
    ax.title = w == 0 ? "Left front wheel track" : "Right front wheel track";
    ax.x_label = "Distance x (m)";
    ax.y_label = "Road height (mm)";
    const Vec x = c.x_m.segment(start, len);
    auto& t = ax.Add(x, 1e3 * c.truth_m.col(w).segment(start, len), "true profile");
    t.color = "#222222";
    t.line_width = 2.0;
    auto& e = ax.Add(x, 1e3 * c.estimate_m.col(w).segment(start, len),
                     "estimated (default NARX, closed loop)");
    e.color = "#d62728";
    e.dash = 2;
    e.line_width = 1.8;
    if (paper != nullptr && paper->estimate_m.rows() == c.estimate_m.rows()) {
      char r_p[32];
      std::snprintf(r_p, sizeof r_p, "%.3f", paper->wheels[w].time_correlation);
      auto& p = ax.Add(x, 1e3 * paper->estimate_m.col(w).segment(start, len),
                       std::string("paper's NARX, closed loop (r = ") + r_p + ")");
      p.color = "#1f77b4";
      p.dash = 3;
      p.line_width = 1.4;
    }
  }
  return fig;
}

// PSDs of the left-front profile with the ISO 8608 bands.
plot::Figure PsdFigure(const StudyResult& r, const CombinationResult& c,
                       const CombinationResult* paper) {
  const std::string id = std::to_string(c.combination.id);
  signal::WelchOptions wo =
      score::ScoreWelchOptions(static_cast<int>(c.x_m.size()), score::ScoreOptions{});
  const auto pt = signal::WelchPsd(c.truth_m.col(0), 1.0 / c.spacing_m, wo);
  const auto pe = signal::WelchPsd(c.estimate_m.col(0), 1.0 / c.spacing_m, wo);
  plot::Figure fig;
  fig.width_px = 900;
  fig.height_px = 680;
  plot::Axes& ax = plot::AddPsdPanel(fig, "Combination " + id +
                                              ": PSD of the left-front profile (test road, class " +
                                              c.test_class + ")");
  const auto& road = r.study.Road(c.combination.test_road);
  // Show the band of the road with a factor of 2 of margin each side.
  std::vector<int> keep;
  for (Eigen::Index i = 1; i < pt.size(); ++i)
    if (pt.frequency[i] >= road.synthesis.n_min_cpm / 2 &&
        pt.frequency[i] <= road.synthesis.n_max_cpm * 2)
      keep.push_back(static_cast<int>(i));
  Vec f(keep.size()), gt(keep.size()), ge(keep.size());
  for (size_t k = 0; k < keep.size(); ++k) {
    f[k] = pt.frequency[keep[k]];
    gt[k] = pt.density[keep[k]];
    ge[k] = std::max(pe.density[keep[k]], 1e-16);
  }
  auto& a = ax.Add(f, gt, "true profile");
  a.color = "#222222";
  a.line_width = 2.0;
  auto& b = ax.Add(f, ge, "estimated (default NARX, closed loop)");
  b.color = "#d62728";
  b.dash = 2;
  if (paper != nullptr && paper->estimate_m.rows() == c.estimate_m.rows()) {
    const auto pp = signal::WelchPsd(paper->estimate_m.col(0), 1.0 / c.spacing_m, wo);
    Vec gp(keep.size());
    for (size_t k = 0; k < keep.size(); ++k) gp[k] = std::max(pp.density[keep[k]], 1e-16);
    auto& p = ax.Add(f, gp, "paper's NARX (closed loop)");
    p.color = "#1f77b4";
    p.dash = 3;
  }
  ax.x_range = std::make_pair(road.synthesis.n_min_cpm / 2, road.synthesis.n_max_cpm * 2);
  ax.y_range = std::make_pair(1e-8, 1e-1);
  plot::AddIsoClassBands(ax);
  return fig;
}

// Training curves, one panel per combination.
plot::Figure TrainingCurvesFigure(const StudyResult& r) {
  plot::Figure fig;
  fig.title = "Training curves (" + std::string(train::TrainerName(r.study.network.algorithm)) +
              ", open-loop mean squared error in scaled units)";
  fig.columns = 2;
  fig.height_px = 300 * static_cast<int>((r.combinations.size() + 1) / 2);
  fig.width_px = 1100;
  for (const auto& c : r.combinations) {
    plot::Axes& ax = fig.AddPanel();
    ax.title =
        "Combination " + std::to_string(c.combination.id) + " (trained on " + c.train_classes + ")";
    ax.x_label = "Epoch";
    ax.y_label = "MSE (scaled)";
    ax.y_scale = plot::Scale::kLog;
    AddCurves(ax, c.training, "", kPalette[0]);
  }
  return fig;
}

plot::Figure TrainerComparisonFigure(const StudyResult& r) {
  plot::Figure fig;
  fig.title = "Trainers and the paper's network on combination " +
              std::to_string(r.comparison[0].combination);
  fig.width_px = 900;
  fig.height_px = 560;
  plot::Axes& ax = fig.AddPanel();
  ax.x_label = "Epoch";
  ax.y_label = "MSE (scaled)";
  ax.y_scale = plot::Scale::kLog;
  int k = 0;
  for (const auto& row : r.comparison)
    AddCurves(ax, row.training, plot::Literal(row.label) + " ", kPalette[k++ % 6]);
  return fig;
}

}  // namespace

std::vector<std::string> WriteFigures(const StudyResult& r, const std::string& out_dir) {
  std::vector<std::string> stems;
  for (size_t ci = 0; ci < r.combinations.size(); ++ci) {
    const CombinationResult& c = r.combinations[ci];
    // The paper's network on the same combination, when the study trains it.
    const CombinationResult* paper = ci < r.paper_network.size() ? &r.paper_network[ci] : nullptr;
    const std::string id = std::to_string(c.combination.id);
    Save(TimeTraceFigure(c, paper), out_dir, "combination_" + id + "_time", &stems);
    Save(PsdFigure(r, c, paper), out_dir, "combination_" + id + "_psd", &stems);
  }
  Save(TrainingCurvesFigure(r), out_dir, "training_curves", &stems);
  if (!r.comparison.empty())
    Save(TrainerComparisonFigure(r), out_dir, "trainer_comparison", &stems);
  return stems;
}

}  // namespace roadprof::study
