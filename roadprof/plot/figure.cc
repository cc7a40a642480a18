#include "roadprof/plot/figure.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"

extern char** environ;

namespace roadprof::plot {
namespace {

// Colour-blind-friendly palette (Okabe and Ito, with black last).
const char* const kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                "#E69F00", "#56B4E9", "#F0E442", "#000000"};

// Single-quoted gnuplot string: only ' needs doubling.
std::string Quote(std::string_view s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "''";
    else if (c == '\n')
      q += ' ';
    else
      q += c;
  }
  return q + "'";
}

bool Usable(double v, Scale scale) {
  return std::isfinite(v) && (scale == Scale::kLinear || v > 0.0);
}

bool IsExecutable(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

Series& Axes::Add(const Vec& x, const Vec& y, std::string label, std::string style) {
  Series s;
  s.x = x;
  s.y = y;
  s.label = std::move(label);
  s.style = std::move(style);
  series.push_back(std::move(s));
  return series.back();
}

std::optional<std::pair<double, double>> Axes::DataRangeX() const {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : series)
    for (Eigen::Index i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (Usable(s.x[i], x_scale) && Usable(s.y[i], y_scale)) {
        lo = std::min(lo, s.x[i]);
        hi = std::max(hi, s.x[i]);
      }
  if (!(lo <= hi)) return std::nullopt;
  return std::make_pair(lo, hi);
}

std::optional<std::pair<double, double>> Axes::DataRangeY() const {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : series)
    for (Eigen::Index i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!Usable(s.x[i], x_scale) || !Usable(s.y[i], y_scale)) continue;
      if (x_range && (s.x[i] < x_range->first || s.x[i] > x_range->second)) continue;
      lo = std::min(lo, s.y[i]);
      hi = std::max(hi, s.y[i]);
    }
  if (!(lo <= hi)) return std::nullopt;
  return std::make_pair(lo, hi);
}

std::string Literal(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&' || c == '~' ||
        c == '\\')
      out += '\\';
    out += c;
  }
  return out;
}

std::string FindGnuplot() {
  if (const char* env = std::getenv("ROADPROF_GNUPLOT"); env && *env) {
    if (IsExecutable(env)) return env;
    throw InputError({"", 0, "gnuplot"},
                     std::string("ROADPROF_GNUPLOT=") + env + " is not an executable file");
  }
  if (const char* path = std::getenv("PATH")) {
    std::string_view p(path);
    while (!p.empty()) {
      const size_t colon = p.find(':');
      std::string dir(p.substr(0, colon));
      if (dir.empty()) dir = ".";
      const std::string candidate = dir + "/gnuplot";
      if (IsExecutable(candidate)) return candidate;
      if (colon == std::string_view::npos) break;
      p.remove_prefix(colon + 1);
    }
  }
  throw InputError({"", 0, "gnuplot"},
                   "gnuplot not found on PATH (install it, e.g. `apt-get install gnuplot-nox`, or "
                   "set ROADPROF_GNUPLOT to its path)");
}

namespace {

void AppendTerminal(const Figure& fig, const std::string& output_path, const std::string& format,
                    std::string& s) {
  s += "set encoding utf8\n";
  if (format == "svg")
    s += "set terminal svg size " + std::to_string(fig.width_px) + "," +
         std::to_string(fig.height_px) + " enhanced font " + Quote(fig.font) +
         " background '#ffffff'\n";
  else
    s += "set terminal pngcairo size " + std::to_string(fig.width_px) + "," +
         std::to_string(fig.height_px) + " enhanced font " + Quote(fig.font) + "\n";
  s += "set output " + Quote(output_path) + "\n";
  s += "set style textbox opaque noborder margins 2,1\n";
}

std::string DatablockName(size_t panel, size_t series) {
  return "$d" + std::to_string(panel) + "_" + std::to_string(series);
}

// The data of every series as datablocks named $d<panel>_<series>; a point
// a scale cannot show is a gap in the line.
void AppendDatablocks(const Figure& fig, std::string& s) {
  for (size_t p = 0; p < fig.panels.size(); ++p) {
    const Axes& ax = fig.panels[p];
    for (size_t i = 0; i < ax.series.size(); ++i) {
      const Series& sr = ax.series[i];
      ROADPROF_CHECK(sr.x.size() == sr.y.size(), "series '" + sr.label + "' has " +
                                                     std::to_string(sr.x.size()) + " x and " +
                                                     std::to_string(sr.y.size()) + " y values");
      s += DatablockName(p, i) + " << EOD\n";
      for (Eigen::Index k = 0; k < sr.x.size(); ++k) {
        if (!Usable(sr.x[k], ax.x_scale) || !Usable(sr.y[k], ax.y_scale)) {
          s += "\n";
          continue;
        }
        s += FormatNumber(sr.x[k], 10) + " " + FormatNumber(sr.y[k], 10) + "\n";
      }
      s += "EOD\n";
    }
  }
}

std::string RangeCommand(const char* axis, const std::optional<std::pair<double, double>>& r) {
  return r ? std::string("set ") + axis + "range [" + FormatNumber(r->first, 10) + ":" +
                 FormatNumber(r->second, 10) + "]\n"
           : std::string("set ") + axis + "range [*:*]\n";
}

// Title, labels, scales, ranges, grid, key and text labels of one panel.
void AppendAxesSettings(const Axes& ax, std::string& s) {
  s += "unset label\nunset logscale\nunset grid\nset border lw 1\n";
  s += "set title " + Quote(ax.title) + "\n";
  s += "set xlabel " + Quote(ax.x_label) + "\nset ylabel " + Quote(ax.y_label) + "\n";
  if (ax.x_scale == Scale::kLog)
    s += "set logscale x\nset format x '10^{%L}'\n";
  else
    s += "set format x '%g'\n";
  if (ax.y_scale == Scale::kLog)
    s += "set logscale y\nset format y '10^{%L}'\n";
  else
    s += "set format y '%g'\n";
  s += RangeCommand("x", ax.x_range);
  s += RangeCommand("y", ax.y_range);
  if (ax.grid)
    s += "set grid xtics ytics mxtics mytics lc rgb '#dddddd' lw 1, lc rgb '#eeeeee' lw 0.5\n";
  if (ax.legend == "off")
    s += "unset key\n";
  else
    s += "set key " + ax.legend + " opaque box lc rgb '#cccccc' spacing 1.1\n";
  for (const Label& l : ax.labels)
    s += "set label " + Quote(l.text) + " at first " + FormatNumber(l.x, 10) + "," +
         FormatNumber(l.y, 10) + " " + l.align + " front tc rgb " + Quote(l.color) +
         (l.boxed ? " boxed" : "") + (l.font.empty() ? "" : " font " + Quote(l.font)) + "\n";
}

// The plot command of panel p: one entry per series, colours from the
// palette unless a series names its own.
void AppendPlot(const Axes& ax, size_t p, std::string& s) {
  if (ax.series.empty()) {
    // An empty panel still shows its axes.
    s += "unset key\nplot [0:1] [0:1] NaN notitle\n";
    return;
  }
  s += "plot ";
  int colour = 0;
  for (size_t i = 0; i < ax.series.size(); ++i) {
    const Series& sr = ax.series[i];
    const std::string color = sr.color.empty() ? kPalette[colour++ % 8] : sr.color;
    if (i) s += ", \\\n     ";
    s += DatablockName(p, i) + " using 1:2 with " + sr.style + " lw " +
         FormatNumber(sr.line_width, 10) + " dt " + std::to_string(sr.dash) + " lc rgb " +
         Quote(color);
    if (sr.style.find("points") != std::string::npos)
      s += " pt " + std::to_string(sr.point_type) + " ps " + FormatNumber(sr.point_size, 10);
    s += sr.label.empty() ? " notitle" : " title " + Quote(sr.label);
  }
  s += "\n";
}

}  // namespace

std::string GnuplotScript(const Figure& fig, const std::string& output_path,
                          const std::string& format) {
  ROADPROF_CHECK(!fig.panels.empty(), "a figure needs a panel");
  std::string s;
  s.reserve(1 << 16);
  AppendTerminal(fig, output_path, format, s);
  AppendDatablocks(fig, s);
  const int cols = std::max(1, fig.columns);
  const int rows = static_cast<int>((fig.panels.size() + cols - 1) / cols);
  s += "set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " rowsfirst";
  if (!fig.title.empty()) s += " title " + Quote(fig.title) + " font ',13'";
  s += "\n";
  for (size_t p = 0; p < fig.panels.size(); ++p) {
    AppendAxesSettings(fig.panels[p], s);
    AppendPlot(fig.panels[p], p, s);
  }
  s += "unset multiplot\nset output\n";
  return s;
}

namespace {

// Runs gnuplot on the script (stdin and stdout /dev/null, stderr into
// err_path); returns its wait status.
int RunGnuplot(const std::string& gnuplot, const std::string& script_path,
               const std::string& err_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  std::vector<char*> argv = {const_cast<char*>(gnuplot.c_str()),
                             const_cast<char*>(script_path.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, gnuplot.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw InputError({"", 0, "gnuplot"}, "cannot run " + gnuplot);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace

void SaveFigure(const Figure& fig, const std::string& path) {
  const std::string ext = Extension(path);
  if (ext != ".png" && ext != ".svg")
    throw InputError({path, 0, "plot"}, "the figure file must end in .png or .svg");
  const std::string format = ext.substr(1);
  const std::string gnuplot = FindGnuplot();

  // Work folder for the script and gnuplot's messages.
  std::string tmpl = (std::filesystem::temp_directory_path() / "roadprof_plot_XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr)
    throw InputError({path, 0, "plot"}, "cannot create a temporary folder");
  const std::filesystem::path work(tmpl);
  struct Cleanup {
    std::filesystem::path dir;
    std::string tmp_out;
    bool keep_out = false;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
      if (!keep_out && !tmp_out.empty()) std::filesystem::remove(tmp_out, ec);
    }
  } cleanup{work, {}};

  // gnuplot writes beside the target (a link's final target), then we rename
  // (same file system); a figure for stdout is made in the work folder.
  const io::OutputTarget target = io::ResolveOutput(path);
  const std::string tmp_out = target.to_stdout ? (work / ("figure" + ext)).string()
                                               : io::MakeTempFileBeside(target.path, path);
  cleanup.tmp_out = tmp_out;
  const io::TempFileGuard guard(tmp_out);
  const std::string script_path = (work / "figure.gp").string();
  const std::string err_path = (work / "gnuplot.err").string();
  io::WriteFileAtomic(script_path, GnuplotScript(fig, tmp_out, format));

  const int status = RunGnuplot(gnuplot, script_path, err_path);
  std::string err;
  try {
    err = io::ReadFile(err_path);
  } catch (...) {
  }
  std::error_code ec;
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 &&
                  std::filesystem::exists(tmp_out, ec) &&
                  std::filesystem::file_size(tmp_out, ec) > 0;
  if (!ok) {
    if (err.size() > 600) err = err.substr(0, 600) + "...";
    throw InputError({path, 0, "plot"}, "gnuplot failed: " + err);
  }
  io::CommitTempFile(tmp_out, target, path);
  cleanup.keep_out = true;
}

}  // namespace roadprof::plot
