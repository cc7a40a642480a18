// The OpenCRG reader and writer (road/crg.h) and the measured-road reader
// (road/measured.h), as library calls.
#include "roadprof/road/crg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/road/measured.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/data.h"

namespace roadprof::road {
namespace {

using roadprof::testing::TempDir;

using roadprof::testing::kCrgFixture;
using roadprof::testing::kProfile1;

// The message of the InputError that f throws ("" if none).
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CrgTest, ReadsTheHandWrittenTextFixture) {
  const CrgGrid g = ReadCrg(kCrgFixture);
  EXPECT_EQ(g.format, CrgFormat::kLrfi);
  ASSERT_EQ(g.u_m.size(), 6);
  ASSERT_EQ(g.v_m.size(), 7);
  EXPECT_DOUBLE_EQ(g.u_m[0], 10.0);
  EXPECT_DOUBLE_EQ(g.u_m[5], 12.5);
  EXPECT_DOUBLE_EQ(g.v_m[0], -1.5);
  EXPECT_DOUBLE_EQ(g.v_m[6], 1.5);
  EXPECT_DOUBLE_EQ(g.z_m(2, 1), -0.01);
  EXPECT_DOUBLE_EQ(g.z_m(4, 3), 0.003);  // "3.000E-03"
  EXPECT_TRUE(std::isnan(g.z_m(3, 6)));  // "*missing*"
  EXPECT_EQ(g.line_of_row[0], 32);
  // v = 0.725 lies 0.45 of the way from v = 0.5 to v = 1.0 (bilinear, as OpenCRG).
  const Vec left = CrgTrack(g, 0.725, "left");
  EXPECT_NEAR(left[0], 0.003 + 0.45 * 0.001, 1e-15);
  EXPECT_NEAR(left[1], 0.013 + 0.45 * 0.001, 1e-15);
  const Vec right = CrgTrack(g, -0.725, "right");
  EXPECT_NEAR(right[2], -0.009 - 0.45 * 0.001, 1e-15);
  // Row 4's missing left-edge height is refused once a track uses it.
  const std::string e = ErrorOf([&] { CrgTrack(g, 1.2, "--offsets (left)"); });
  EXPECT_NE(e.find("handmade_straight.crg:35:"), std::string::npos) << e;
  EXPECT_NE(e.find("missing (NaN) height at u = 11.5 m"), std::string::npos) << e;
  // Offsets outside the width.
  EXPECT_NE(
      ErrorOf([&] { CrgTrack(g, 1.6, "--offsets"); }).find("outside the CRG's width [-1.5, 1.5]"),
      std::string::npos);
}

TEST(CrgTest, WriterRoundTripsInAllFourFormats) {
  SynthesisOptions s;
  s.road_class = 'D';
  s.length_m = 50;
  s.x0_m = 100;
  RoadProfile r = SynthesizeRoad(s);
  r.left_m.array() += 250.0;  // an altitude: heights go relative to REFERENCE_LINE_START_Z
  r.right_m.array() += 250.0;
  for (CrgFormat f : {CrgFormat::kLrfi, CrgFormat::kLdfi, CrgFormat::kKrbi, CrgFormat::kKdbi}) {
    CrgWriteOptions o;
    o.format = f;
    o.comments = {"$ a comment that starts with a dollar", std::string(200, 'c')};
    const std::string text = FormatCrg(r, o);
    const CrgGrid g = ParseCrg(text, "mem.crg");
    EXPECT_EQ(g.format, f);
    ASSERT_EQ(g.u_m.size(), r.size()) << CrgFormatName(f);
    EXPECT_DOUBLE_EQ(g.u_m[0], 100.0);
    EXPECT_NEAR(g.u_m[g.u_m.size() - 1], r.end_m(), 1e-9);
    const Vec left = CrgTrack(g, 0.725, "l"), right = CrgTrack(g, -0.725, "r");
    // float32 of heights within +-0.1 m of the reference: < 1e-8 m; the text
    // formats keep 9 and 19 characters per value.
    const double tol = f == CrgFormat::kKrbi ? 1e-8 : f == CrgFormat::kLrfi ? 1e-7 : 1e-15;
    EXPECT_LT((left - r.left_m).cwiseAbs().maxCoeff(), tol) << CrgFormatName(f);
    EXPECT_LT((right - r.right_m).cwiseAbs().maxCoeff(), tol) << CrgFormatName(f);
    if (f == CrgFormat::kKrbi || f == CrgFormat::kKdbi) {
      const size_t data = text.find(std::string(72, '$')) + 73;
      EXPECT_EQ((text.size() - data) % 80, 0u) << "padded to whole 80-byte records";
    }
  }
}

TEST(CrgTest, SameRoadFromTextAndFromCrg) {
  const RoadProfile text = ReadMeasuredRoad(kProfile1);
  TempDir dir;
  for (CrgFormat f : {CrgFormat::kKdbi, CrgFormat::kLdfi, CrgFormat::kKrbi}) {
    CrgWriteOptions o;
    o.format = f;
    const std::string path = dir.File("p.crg");
    WriteCrg(path, text, o);
    const RoadProfile crg = ReadMeasuredRoad(path);
    ASSERT_EQ(crg.size(), text.size());
    EXPECT_EQ(crg.x0_m, text.x0_m);
    EXPECT_EQ(crg.spacing_m, text.spacing_m);
    // KDBI and LDFI: the same doubles; KRBI: float32 of heights within
    // +-0.6 m of the reference height 582.572 m.
    const double tol = f == CrgFormat::kKrbi ? 1e-7 : 0.0;
    EXPECT_LE((crg.left_m - text.left_m).cwiseAbs().maxCoeff(), tol) << CrgFormatName(f);
    EXPECT_LE((crg.right_m - text.right_m).cwiseAbs().maxCoeff(), tol) << CrgFormatName(f);
  }
}

TEST(CrgTest, RefusesWhatItCannotRead) {
  const std::string head =
      "$ROAD_CRG\nREFERENCE_LINE_INCREMENT = 1\nLONG_SECTION_V_INCREMENT = 1\n";
  const std::string defs = "$KD_DEFINITION\n#:LRFI\nD:long section 1,m\nD:long section 2,m\n";
  const std::string data = "$$$$\n 0.0000000 0.0000000\n 0.0010000 0.0020000\n";
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {head + "$\n" + defs + "D:reference line phi,rad\n$\n" + data,
       "mem.crg:9: field 'D:reference line phi': a curved reference line"},
      {head + "REFERENCE_LINE_START_S = 0.01\n$\n" + defs + "$\n" + data,
       "mem.crg:4: field 'REFERENCE_LINE_START_S': a sloped reference line"},
      {head + "REFERENCE_LINE_END_B = 0.02\n$\n" + defs + "$\n" + data,
       "field 'REFERENCE_LINE_END_B': a banked reference line"},
      {head + "REFERENCE_LINE_START_PHI = 0\nREFERENCE_LINE_END_PHI = 0.1\n$\n" + defs + "$\n" +
           data,
       "field 'REFERENCE_LINE_END_PHI': differs from REFERENCE_LINE_START_PHI"},
      {head + "REFERENCE_LINE_START_Z = 1\nREFERENCE_LINE_END_Z = 2\n$\n" + defs + "$\n" + data,
       "field 'REFERENCE_LINE_END_Z'"},
      {head + "$ROAD_CRG_MODS\nSCALE_Z_GRID = 2\n$\n" + defs + "$\n" + data,
       "mem.crg:5: field 'SCALE_Z_GRID': CRG modifiers"},
      {head + "REFERENCE_LINE_INCREMNT = 1\n$\n" + defs + "$\n" + data,
       "field 'REFERENCE_LINE_INCREMNT': unknown $ROAD_CRG key"},
      {head + "$\n" + defs + "#:KRFI\n$\n" + data, "unknown CRG data format"},
      {head + "$\n" + defs + "$\n" + "$$$$\n 0.0000000 0.0000000\n 0.0010000\n",
       "mem.crg:12: field 'column 2 (long section 2)': line too short"},
      {head + "$\n" + defs + "$\n" + "$$$$\n 0.0000000 0.0000000\n 0.0010000 0.00x0000\n",
       "mem.crg:12: field 'column 2 (long section 2)': not a number"},
      {head + "REFERENCE_LINE_END_U = 5\n$\n" + defs + "$\n" + data,
       "field 'REFERENCE_LINE_END_U': says 6 rows, the data have 2"},
      {head + "$\n" + defs + "$\n", "no data separator line"},
      {"$ROAD_CRG\nLONG_SECTION_V_INCREMENT = 1\n$\n" + defs + "$\n" + data,
       "field 'REFERENCE_LINE_INCREMENT': missing"},
      {head +
           "REFERENCE_LINE_END_U = 9\n$\n$KD_DEFINITION\n#:KRBI\nD:long section 1,m\n"
           "D:long section 2,m\n$\n$$$$\n" +
           std::string(16, '\0'),
       "from byte offset 162) holds 16 bytes; 10 rows of 2 channels"},
  };
  for (const Case& c : cases) {
    const std::string e = ErrorOf([&] { ParseCrg(c.text, "mem.crg"); });
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e << "\nwant: " << c.expect;
  }
}

TEST(MeasuredRoadTest, UnevenSpacingIsResampledLinearly) {
  TempDir dir;
  const std::string p = dir.Write("u.csv", "# uneven\nx_m,z\n0,0\n0.1,1\n0.35,0\n0.4,2\n");
  MeasuredRoadInfo info;
  MeasuredRoadOptions o;
  o.spacing_m = 0.05;
  const RoadProfile r = ReadMeasuredRoad(p, o, &info);
  ASSERT_EQ(r.size(), 9);
  const double want[] = {0, 0.5, 1, 0.8, 0.6, 0.4, 0.2, 0, 2};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(r.left_m[i], want[i], 1e-12) << i;
  EXPECT_EQ(r.right_m, r.left_m);
  EXPECT_TRUE(info.resampled);
  EXPECT_NE(info.description.find("uneven spacing (0.05..0.25 m) resampled to 0.05 m"),
            std::string::npos)
      << info.description;
  EXPECT_NE(info.description.find("right = left"), std::string::npos);
}

TEST(MeasuredRoadTest, ShiftedRightTrackAndDetrend) {
  MeasuredRoadOptions o;
  o.right_shift_m = 137;
  const RoadProfile r = ReadMeasuredRoad(kProfile1, o);
  EXPECT_EQ(r.spacing_m, 0.25);
  EXPECT_EQ(r.size(), 2177 - 137 * 4);
  EXPECT_EQ(r.right_m[0], r.left_m[137 * 4]);
  // The right track ends where the file does, the left one 137 m earlier:
  // the heights of profile_1.txt's last line (1022.0000 583.0498) and of
  // its first line (478.0000 583.1370).
  EXPECT_EQ(r.right_m[r.size() - 1], 583.0498);
  EXPECT_EQ(r.left_m[0], 583.1370);
  EXPECT_EQ(r.x0_m, 478.0);
  o.right_shift_m = 0;
  o.detrend = signal::Detrend::kLinear;
  const RoadProfile d = ReadMeasuredRoad(kProfile1, o);
  EXPECT_NEAR(d.left_m.mean(), 0.0, 1e-9);
  const Vec x = d.x_m();
  EXPECT_NEAR((x.array() - x.mean()).matrix().dot(d.left_m), 0.0, 1e-6);  // no slope left
}

}  // namespace
}  // namespace roadprof::road
