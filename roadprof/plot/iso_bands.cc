#include "roadprof/plot/iso_bands.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/road/iso8608.h"

namespace roadprof::plot {

void AddIsoClassBands(Axes& ax, const IsoBandOptions& o) {
  if (ax.x_scale != Scale::kLog || ax.y_scale != Scale::kLog)
    ROADPROF_CHECK(false, "ISO 8608 bands need log-log axes");
  if (!ax.x_range) ax.x_range = ax.DataRangeX();
  if (!ax.y_range && ax.x_range) {
    auto r = ax.DataRangeY();
    if (r) {
      // Down to the data, but not below a quarter of class A's mean at the
      // right edge: a band-limited PSD's leakage floor (1e-18 m^3) would
      // otherwise squeeze the classes into a sliver.
      const double floor =
          road::IsoPsd(ax.x_range->second, road::IsoClasses()[0].geometric_mean / 4.0, o.waviness);
      double lo = std::max(r->first / 3.0, floor);
      const double hi = r->second * 3.0;
      if (!(lo < hi)) lo = r->first / 3.0;
      ax.y_range = std::make_pair(lo, hi);
    }
  }
  if (!ax.x_range || !ax.y_range)
    throw InputError({"", 0, "plot"}, "ISO 8608 bands need data or axis ranges");
  const double x0 = ax.x_range->first, x1 = ax.x_range->second;
  const double y0 = ax.y_range->first, y1 = ax.y_range->second;
  const double n0 = road::kIsoN0_cpm, w = o.waviness;
  auto line_y = [&](double gd, double n) { return gd * std::pow(n / n0, -w); };
  const Vec n = Vec::LinSpaced(2, std::log10(x0), std::log10(x1)).unaryExpr([](double e) {
    return std::pow(10.0, e);
  });
  const auto& classes = road::IsoClasses();
  for (int i = 0; i + 1 < 8; ++i) {
    Vec y(2);
    y << line_y(classes[i].upper, n[0]), line_y(classes[i].upper, n[1]);
    Series& s = ax.Add(n, y, "", "lines");
    s.color = o.color;
    s.line_width = 1.0;
    s.dash = 1;
  }
  for (const road::IsoClass& c : classes) {
    // Visible stretch of the class's mean line, in log n.
    const double a =
        std::max(std::log10(x0), std::log10(n0) + std::log10(c.geometric_mean / y1) / w);
    const double b =
        std::min(std::log10(x1), std::log10(n0) + std::log10(c.geometric_mean / y0) / w);
    if (!(a < b)) continue;
    const double lx = std::log10(x0) + o.label_position * (std::log10(x1) - std::log10(x0));
    // Keep the letter a little inside the visible stretch.
    const double margin = 0.04 * (std::log10(x1) - std::log10(x0));
    if (b - a < 2 * margin) continue;
    const double px = std::pow(10.0, std::clamp(lx, a + margin, b - margin));
    ax.labels.push_back({px, line_y(c.geometric_mean, px), std::string(1, c.letter), "center",
                         o.label_color, true, ",12"});
  }
}

Axes& AddPsdPanel(Figure& fig, const std::string& title) {
  Axes& ax = fig.AddPanel();
  ax.title = title;
  ax.x_label = "Spatial frequency n (cycle/m)";
  ax.y_label = "Displacement PSD G_d(n) (m^3)";
  ax.x_scale = ax.y_scale = Scale::kLog;
  ax.legend = "bottom left";
  return ax;
}

}  // namespace roadprof::plot
