// The road commands through the real binary: roadprof road, psd, classify, iri.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "roadprof/io/csv.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/data.h"

namespace roadprof::road {
namespace {

using roadprof::testing::Exists;
using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

using roadprof::testing::kProfile1;

TEST(RoadCliTest, RoadIsReproducibleAndWellFormed) {
  TempDir dir;
  const std::vector<std::string> args = {"road", "--class", "D", "--length", "200", "--seed", "5"};
  auto a = args, b = args;
  a.insert(a.end(), {"--out", dir.File("a.csv")});
  b.insert(b.end(), {"--out", dir.File("b.csv")});
  const auto ra = RunCli(a), rb = RunCli(b);
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  EXPECT_EQ(Slurp(dir.File("a.csv")), Slurp(dir.File("b.csv")));
  const io::CsvTable t = io::ReadCsv(dir.File("a.csv"));
  EXPECT_EQ(t.names, (std::vector<std::string>{"x_m", "left_m", "right_m"}));
  EXPECT_EQ(t.rows(), 4001);
  EXPECT_DOUBLE_EQ(t.data(4000, 0), 200.0);
}

TEST(RoadCliTest, HelpShowsDefaultsAndUnits) {
  for (const char* cmd : {"psd", "classify"}) {
    const auto r = RunCli({cmd, "--help"});
    EXPECT_EQ(r.exit_code, 0) << cmd;
    for (const char* s : {"--overlap FLOAT=0.5", "--window TEXT=hann", "samples"})
      EXPECT_NE(r.out.find(s), std::string::npos) << cmd << " " << s;
  }
  const auto r = RunCli({"road", "--help"});
  for (const char* s : {"--length FLOAT=1000", "road length, m", "--spacing FLOAT=0.05",
                        "--band TEXT=0.01,10", "cycle/m", "--tracks INT=2", "1e-6 m^3"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  const auto i = RunCli({"iri", "--help"});
  EXPECT_NE(i.out.find("--segment FLOAT=100"), std::string::npos);
}

TEST(RoadCliTest, PsdClassifyAndPlot) {
  TempDir dir;
  ASSERT_EQ(
      RunCli({"road", "--class", "F", "--length", "1000", "--out", dir.File("r.csv")}).exit_code,
      0);
  const auto p = RunCli({"psd", "--in", dir.File("r.csv"), "--column", "left_m,right_m", "--out",
                         dir.File("p.csv"), "--plot", dir.File("p.png")});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const io::CsvTable t = io::ReadCsv(dir.File("p.csv"));
  EXPECT_EQ(t.names, (std::vector<std::string>{"n_cpm", "psd_left_m", "psd_right_m"}));
  EXPECT_EQ(Slurp(dir.File("p.png")).substr(1, 3), "PNG");
  const auto c = RunCli({"classify", "--in", dir.File("r.csv"), "--json", dir.File("c.json")});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("w fixed: class F"), std::string::npos) << c.out;
  const auto j = nlohmann::json::parse(Slurp(dir.File("c.json")));
  EXPECT_EQ(j["format"], "roadprof.classify");
  EXPECT_EQ(j["fixed_waviness"]["class"], "F");
  EXPECT_EQ(j["free_waviness"]["class"], "F");
  EXPECT_NEAR(j["fixed_waviness"]["gd_n0_m3"].get<double>(), 16384e-6, 0.15 * 16384e-6);
}

TEST(RoadCliTest, IriOfProfile1) {
  TempDir dir;
  const auto r = RunCli({"iri", "--in", kProfile1, "--out", dir.File("iri.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvTable t = io::ReadCsv(dir.File("iri.csv"));
  EXPECT_EQ(t.names, (std::vector<std::string>{"start_m", "end_m", "iri_m_per_km"}));
  const double expected[] = {3.30, 2.44, 3.55, 4.09, 2.71};
  ASSERT_EQ(t.rows(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(t.data(i, 2), expected[i], 0.02 * expected[i]);
  // A column of a road CSV works too.
  ASSERT_EQ(
      RunCli({"road", "--class", "C", "--length", "300", "--out", dir.File("r.csv")}).exit_code, 0);
  const auto c =
      RunCli({"iri", "--in", dir.File("r.csv"), "--column", "right_m", "--segment", "50"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("250,300,"), std::string::npos) << c.out;
}

// Bad input: exit code != 0, a message naming file, line and field, no output.
struct BadCase {
  std::string name;
  std::string contents;             // input file contents ("" for option errors)
  std::vector<std::string> args;    // {IN} and {OUT} are replaced
  std::vector<std::string> expect;  // substrings of stderr
};

// Inputs the road commands must refuse, naming the file, line and field.
std::vector<BadCase> BadInputCases() {
  const std::string ok_head = "x_m,left_m,right_m\n";
  return {
      {"empty file", "", {"iri", "--in", "{IN}", "--out", "{OUT}"}, {"in.csv", "empty file"}},
      {"missing column",
       ok_head + "0,0,0\n0.25,0,0\n",
       {"iri", "--in", "{IN}", "--column", "road_fl", "--out", "{OUT}"},
       {"in.csv:1:", "field 'road_fl'", "missing column"}},
      {"non-numeric",
       ok_head + "0,0,0\n0.25,abc,0\n",
       {"psd", "--in", "{IN}", "--out", "{OUT}"},
       {"in.csv:3:", "field 'left_m'", "not a number"}},
      {"nan",
       ok_head + "0,0,0\n0.25,0,nan\n",
       {"classify", "--in", "{IN}", "--json", "{OUT}"},
       {"in.csv:3:", "field 'right_m'", "finite"}},
      {"inf",
       ok_head + "0,0,0\n0.25,inf,0\n",
       {"iri", "--in", "{IN}", "--out", "{OUT}"},
       {"in.csv:3:", "field 'left_m'", "finite"}},
      {"non-increasing x",
       ok_head + "0,0,0\n0.25,0,0\n0.25,0,0\n",
       {"iri", "--in", "{IN}", "--out", "{OUT}"},
       {"in.csv:4:", "field 'x_m'", "not increasing"}},
      {"uneven spacing",
       ok_head + "0,0,0\n0.25,0,0\n0.5,0,0\n0.8,0,0\n",
       // The step that breaks the spacing is 0.5 -> 0.8, on line 5.
       {"psd", "--in", "{IN}", "--out", "{OUT}"},
       {"in.csv:5:", "field 'x_m'", "uneven spacing"}},
      {"uneven text profile",
       "0 0\n0.25 0\n0.6 0\n0.75 0\n",
       // (iri reads uneven profiles; --method astm does not.)
       {"iri", "--in", "{IN}", "--method", "astm", "--out", "{OUT}"},
       {"in.csv:3:", "column 1", "uneven"}},
      {"bad text cell",
       "0 0\n0.25 x\n",
       {"iri", "--in", "{IN}", "--out", "{OUT}"},
       {"in.csv:2:", "field 'column 2'", "not a number"}},
      {"too short for a segment",
       ok_head + "0,0,0\n0.25,0,0\n0.5,0,0\n",
       {"iri", "--in", "{IN}", "--out", "{OUT}"},
       {"in.csv", "field '--segment'", "no whole"}},
      {"segment longer than data",
       ok_head + "0,0,0\n0.25,0,0\n0.5,0,0\n",
       {"psd", "--in", "{IN}", "--segment", "64", "--out", "{OUT}"},
       {"in.csv", "field '--segment'", "fewer than one segment"}},
      {"unknown window",
       ok_head + "0,0,0\n0.25,0,0\n0.5,0,0\n",
       {"psd", "--in", "{IN}", "--window", "kaiser", "--out", "{OUT}"},
       {"field '--window'"}},
  };
}

// Road options `road` must refuse, naming the option.
std::vector<BadCase> BadRoadOptionCases() {
  return {
      {"unknown class",
       "",
       {"road", "--class", "Q", "--out", "{OUT}"},
       {"field '--class'", "unknown ISO 8608 class"}},
      {"negative length",
       "",
       {"road", "--class", "C", "--length", "-5", "--out", "{OUT}"},
       {"field '--length'", "must be in (0, 1e+07] m, got -5"}},
      {"band above Nyquist",
       "",
       {"road", "--class", "C", "--band", "0.01,20", "--out", "{OUT}"},
       {"field '--band'", "Nyquist"}},
      {"bad band",
       "",
       {"road", "--class", "C", "--band", "1", "--out", "{OUT}"},
       {"field '--band'", "NMIN,NMAX"}},
  };
}

TEST(RoadCliTest, RefusesBadInput) {
  std::vector<BadCase> cases = BadInputCases();
  for (const BadCase& c : BadRoadOptionCases()) cases.push_back(c);
  for (const BadCase& c : cases) {
    TempDir dir;
    const std::string in = dir.Write("in.csv", c.contents);
    std::vector<std::string> args = c.args;
    for (auto& a : args) {
      if (a == "{IN}") a = in;
      if (a == "{OUT}") a = dir.File("out.file");
    }
    const auto r = RunCli(args);
    EXPECT_NE(r.exit_code, 0) << c.name;
    for (const auto& e : c.expect)
      EXPECT_NE(r.err.find(e), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(Exists(dir.File("out.file"))) << c.name;
    EXPECT_EQ(dir.List().size(), 1u) << c.name;  // only in.csv
  }
}

}  // namespace
}  // namespace roadprof::road
