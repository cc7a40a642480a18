// roadprof road --from (measured roads in) and --out *.crg, through the binary.
#include <gtest/gtest.h>

#include "roadprof/io/csv.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/data.h"

namespace roadprof::road {
namespace {

using roadprof::testing::Exists;
using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

using roadprof::testing::kCrgFixture;
using roadprof::testing::kProfile1;

// The data rows of a CSV (comment lines dropped).
std::string DataOf(const std::string& path) {
  const std::string s = Slurp(path);
  std::string out;
  size_t pos = 0;
  while (pos < s.size()) {
    size_t end = s.find('\n', pos);
    if (end == std::string::npos) end = s.size();
    if (s[pos] != '#') out += s.substr(pos, end - pos + 1);
    pos = end + 1;
  }
  return out;
}

TEST(MeasuredCliTest, TextAndCrgGiveTheSameRoadCsv) {
  TempDir dir;
  const auto t = RunCli({"road", "--from", kProfile1, "--out", dir.File("text.csv")});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(Slurp(dir.File("text.csv"))
                .find("even spacing 0.25 m kept; one track (column 2): "
                      "right = left"),
            std::string::npos);
  for (const char* fmt : {"KDBI", "LDFI"}) {
    const auto w =
        RunCli({"road", "--from", kProfile1, "--crg-format", fmt, "--out", dir.File("p.crg")});
    ASSERT_EQ(w.exit_code, 0) << w.err;
    const auto r = RunCli({"road", "--from", dir.File("p.crg"), "--out", dir.File("crg.csv")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(DataOf(dir.File("crg.csv")), DataOf(dir.File("text.csv"))) << fmt;
    EXPECT_NE(Slurp(dir.File("crg.csv")).find(std::string("OpenCRG ") + fmt), std::string::npos);
  }
}

TEST(MeasuredCliTest, SynthesisedRoadRoundTripsThroughCrg) {
  TempDir dir;
  ASSERT_EQ(
      RunCli({"road", "--class", "E", "--length", "100", "--seed", "3", "--out", dir.File("r.csv")})
          .exit_code,
      0);
  for (const char* fmt : {"KDBI", "KRBI", "LDFI", "LRFI"}) {
    const std::string crg = dir.File(std::string("r_") + fmt + ".crg");
    const auto w = RunCli({"road", "--from", dir.File("r.csv"), "--crg-format", fmt, "--out", crg});
    ASSERT_EQ(w.exit_code, 0) << w.err;
    const auto r = RunCli({"road", "--from", crg, "--out", dir.File("back.csv")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::CsvTable a = io::ReadCsv(dir.File("r.csv")), b = io::ReadCsv(dir.File("back.csv"));
    ASSERT_EQ(a.rows(), b.rows()) << fmt;
    const double tol = std::string(fmt) == "KDBI" ? 0.0 : std::string(fmt) == "LDFI" ? 1e-15 : 1e-7;
    EXPECT_LE((a.data - b.data).cwiseAbs().maxCoeff(), tol) << fmt;
  }
  // A synthesised road goes straight to .crg too.
  const auto s = RunCli({"road", "--class", "C", "--length", "20", "--out", dir.File("s.crg")});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_EQ(Slurp(dir.File("s.crg")).substr(0, 4), "$CT\n");
}

TEST(MeasuredCliTest, HandWrittenCrgAtOffsets) {
  TempDir dir;
  const auto r =
      RunCli({"road", "--from", kCrgFixture, "--offsets", "0.5,-0.25", "--out", dir.File("f.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvTable t = io::ReadCsv(dir.File("f.csv"));
  ASSERT_EQ(t.rows(), 6);
  EXPECT_DOUBLE_EQ(t.data(0, 0), 10.0);
  EXPECT_DOUBLE_EQ(t.data(1, 1), 0.013);                    // v = 0.5: long section 4
  EXPECT_NEAR(t.data(1, 2), 0.5 * (0.011 + 0.012), 1e-15);  // v = -0.25: halfway
  EXPECT_NE(t.comments[0].find("bilinear"), std::string::npos);
}

TEST(MeasuredCliTest, HelpNamesTheNewOptions) {
  const auto r = RunCli({"road", "--help"});
  for (const char* s : {"--from", "--offsets TEXT=0.725,-0.725", "--detrend TEXT=none",
                        "--right-shift", "--crg-format TEXT=KDBI", "OpenCRG"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  // Synthesis options with --from, and conversion options without it, are refused.
  EXPECT_EQ(RunCli({"road", "--from", kProfile1, "--length", "5", "--out", "-"}).exit_code, 2);
  EXPECT_EQ(RunCli({"road", "--class", "C", "--detrend", "linear", "--out", "-"}).exit_code, 2);
}

struct BadMeasuredCase {
  std::string name, file, contents;
  std::vector<std::string> extra, expect;
};

// Measured roads `road --from` must refuse, naming the file, line and field.
std::vector<BadMeasuredCase> BadMeasuredCases() {
  const std::string crg_head =
      "$ROAD_CRG\nREFERENCE_LINE_INCREMENT = 1\nLONG_SECTION_V_INCREMENT = 1\n$\n"
      "$KD_DEFINITION\n#:LRFI\nD:long section 1,m\nD:long section 2,m\n";
  return {
      {"decreasing x",
       "in.txt",
       "0 1\n0.5 1\n0.4 1\n",
       {},
       {"in.txt:3:", "column 1 (x)", "not increasing"}},
      {"duplicate x", "in.txt", "# c\n0 1\n0.5 1\n0.5 1\n", {}, {"in.txt:4:", "not increasing"}},
      {"nan", "in.csv", "x_m,z\n0,1\n1,nan\n", {}, {"in.csv:3:", "field 'z'", "finite"}},
      {"one sample", "in.txt", "0 1\n", {}, {"in.txt:1:", "at least two samples"}},
      {"implausible height", "in.txt", "0 1\n1 1e5\n", {}, {"in.txt:2:", "outside +-10000 m"}},
      {"two columns unnamed",
       "in.csv",
       "x_m,a,b,c\n0,1,1,1\n1,1,1,1\n",
       {},
       {"field '--column'", "give the profile column"}},
      {"shift of a two-track road",
       "in.csv",
       "x_m,left_m,right_m\n0,1,1\n1,1,1\n2,1,1\n",
       {"--right-shift", "1"},
       {"field '--right-shift'", "two tracks"}},
      {"shift longer than the road",
       "in.txt",
       "0 1\n1 1\n2 1\n",
       {"--right-shift", "5"},
       {"field '--right-shift'", "shorter than one sample spacing"}},
      {"offset outside the width",
       "in.crg",
       crg_head + "$\n$$$$\n 0.0000000 0.0000000\n 0.0010000 0.0020000\n",
       {},
       {"in.crg", "--offsets (left)", "outside the CRG's width [-0.5, 0.5]"}},
      {"curved crg",
       "in.crg",
       crg_head + "D:reference line phi,rad\n$\n$$$$\n",
       {},
       {"in.crg:9:", "D:reference line phi", "curved"}},
      {"bad offsets", "in.txt", "0 1\n1 1\n", {"--offsets", "0.7"}, {"field '--offsets'", "VL,VR"}},
      {"bad detrend", "in.txt", "0 1\n1 1\n", {"--detrend", "cubic"}, {"field '--detrend'"}},
      {"bad crg format", "in.txt", "0 1\n1 1\n", {"--crg-format", "XYZ"}, {"--crg-format"}},
  };
}

TEST(MeasuredCliTest, RefusesBadInput) {
  for (const BadMeasuredCase& c : BadMeasuredCases()) {
    TempDir dir;
    const std::string in = dir.Write(c.file, c.contents);
    const std::string out = c.name == "bad crg format" ? dir.File("out.crg") : dir.File("out.csv");
    std::vector<std::string> args = {"road", "--from", in, "--out", out};
    if (c.name == "offset outside the width") args.insert(args.end(), {"--offsets", "0.725,-0.4"});
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    for (const auto& e : c.expect)
      EXPECT_NE(r.err.find(e), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(Exists(out)) << c.name;
    EXPECT_EQ(dir.List().size(), 1u) << c.name;
  }
}

}  // namespace
}  // namespace roadprof::road
