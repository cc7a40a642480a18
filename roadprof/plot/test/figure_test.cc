#include "roadprof/plot/figure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "roadprof/common/error.h"
#include "roadprof/plot/iso_bands.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/testing/cli.h"

namespace roadprof::plot {
namespace {

using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

Figure PsdFigure() {
  Figure fig;
  fig.title = "test";
  Axes& ax = AddPsdPanel(fig, "PSD");
  const Vec n = Vec::LinSpaced(200, 0.01, 10.0);
  const Vec g = n.unaryExpr([](double v) { return road::IsoPsd(v, 256e-6); });
  ax.Add(n, g, Literal("road_fl"));
  AddIsoClassBands(ax);
  Axes& t = fig.AddPanel();
  t.x_label = "Time t (s)";
  t.y_label = "Height (m)";
  t.Add(Vec::LinSpaced(50, 0, 1), Vec::LinSpaced(50, 0, 1).array().sin(), "sine", "linespoints");
  fig.columns = 2;
  return fig;
}

TEST(FigureTest, WritesPngAndSvg) {
  TempDir dir;
  const Figure fig = PsdFigure();
  SaveFigure(fig, dir.File("f.png"));
  const std::string png = Slurp(dir.File("f.png"));
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  SaveFigure(fig, dir.File("f.svg"));
  EXPECT_NE(Slurp(dir.File("f.svg")).find("<svg"), std::string::npos);
  EXPECT_EQ(dir.List().size(), 2u);  // no temporaries left
}

TEST(FigureTest, ScriptHasLogAxesBandsAndEscapedLabels) {
  const std::string s = GnuplotScript(PsdFigure(), "out.png", "png");
  EXPECT_NE(s.find("set logscale x"), std::string::npos);
  EXPECT_NE(s.find("set multiplot layout 1,2"), std::string::npos);
  EXPECT_NE(s.find("road\\_fl"), std::string::npos);
  EXPECT_NE(s.find("(cycle/m)"), std::string::npos);
  EXPECT_NE(s.find("(m^3)"), std::string::npos);
  // C..E are visible for a class C spectrum from 0.01 to 10 cycle/m.
  for (const char* letter : {"'C' at", "'D' at", "'E' at"})
    EXPECT_NE(s.find(letter), std::string::npos) << letter;
  EXPECT_EQ(Literal("a_b^c"), "a\\_b\\^c");
}

TEST(FigureTest, FailuresLeaveNothing) {
  TempDir dir;
  Figure fig = PsdFigure();
  EXPECT_THROW(SaveFigure(fig, dir.File("f.pdf")), InputError);
  // A figure without panels or with a series of unequal x and y is roadprof's
  // own bug, not the user's input: an internal error.
  EXPECT_THROW(SaveFigure(Figure{}, dir.File("f.png")), InternalError);
  fig.panels[1].series[0].style = "no-such-style";
  try {
    SaveFigure(fig, dir.File("g.png"));
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot failed"), std::string::npos) << e.what();
  }
  Figure bad = PsdFigure();
  bad.panels[1].series[0].y = Vec::Zero(3);
  EXPECT_THROW(SaveFigure(bad, dir.File("h.png")), InternalError);
  EXPECT_TRUE(dir.List().empty());
}

TEST(FigureTest, MissingGnuplotIsAClearError) {
  TempDir dir;
  const char* old = std::getenv("ROADPROF_GNUPLOT");
  const std::string saved = old ? old : "";
  ::setenv("ROADPROF_GNUPLOT", "/nonexistent/gnuplot", 1);
  try {
    SaveFigure(PsdFigure(), dir.File("f.png"));
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot"), std::string::npos);
  }
  if (old)
    ::setenv("ROADPROF_GNUPLOT", saved.c_str(), 1);
  else
    ::unsetenv("ROADPROF_GNUPLOT");
  EXPECT_TRUE(dir.List().empty());
}

TEST(FigureTest, BandsNeedLogAxes) {
  Axes ax;
  ax.Add(Vec::LinSpaced(3, 1, 3), Vec::LinSpaced(3, 1, 3));
  EXPECT_THROW(AddIsoClassBands(ax), InternalError);  // roadprof composes its figures
}

}  // namespace
}  // namespace roadprof::plot
