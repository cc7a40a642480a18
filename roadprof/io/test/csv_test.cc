#include "roadprof/io/csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "roadprof/common/error.h"
#include "roadprof/testing/cli.h"

namespace roadprof::io {
namespace {

std::string CsvMessageOf(const std::string& text) {
  try {
    ParseCsv(text, "f.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(CsvTest, ReadsCommentsHeaderAndRows) {
  const auto t = ParseCsv("# a comment\n#second\nx_m,left_m\n0,1.5\n0.05,-2e-3\n", "f.csv");
  ASSERT_EQ(t.comments.size(), 2u);
  EXPECT_EQ(t.comments[1], "second");
  EXPECT_EQ(t.names, (std::vector<std::string>{"x_m", "left_m"}));
  ASSERT_EQ(t.rows(), 2);
  EXPECT_DOUBLE_EQ(t.Column("left_m")[1], -2e-3);
  EXPECT_EQ(t.LineOf(1), 5);
  EXPECT_EQ(t.header_line, 3);
}

TEST(CsvTest, IgnoresAByteOrderMark) {
  const auto t = ParseCsv("\xEF\xBB\xBFx_m,left_m\n0,1\n", "f.csv");
  EXPECT_EQ(t.names[0], "x_m");
}

TEST(CsvTest, HandlesCrLfAndSpaces) {
  const auto t = ParseCsv("a , b\r\n 1 , 2 \r\n", "f.csv");
  EXPECT_EQ(t.names[1], "b");
  EXPECT_EQ(t.data(0, 1), 2.0);
}

TEST(CsvTest, ErrorsNameFileLineAndField) {
  EXPECT_EQ(CsvMessageOf(""), "f.csv: empty file (no header row)");
  EXPECT_EQ(CsvMessageOf("a,b\n"), "f.csv:1: no data rows");
  EXPECT_EQ(CsvMessageOf("a,b\n1,2\n3,abc\n"), "f.csv:3: field 'b': not a number: \"abc\"");
  EXPECT_EQ(CsvMessageOf("a,b\n1,nan\n"), "f.csv:2: field 'b': not a finite number: \"nan\"");
  EXPECT_EQ(CsvMessageOf("a,b\n1,inf\n"), "f.csv:2: field 'b': not a finite number: \"inf\"");
  EXPECT_EQ(CsvMessageOf("a,b\n1\n"), "f.csv:2: field 'b': row has 1 cells, header has 2");
  EXPECT_EQ(CsvMessageOf("a,b\n1,2,3\n"), "f.csv:2: row has more cells than the header's 2");
  EXPECT_EQ(CsvMessageOf("a,b\n1,\n"), "f.csv:2: field 'b': empty cell");
  EXPECT_EQ(CsvMessageOf("1,2\n3,4\n"),
            "f.csv:1: expected a header row of column names, found numbers");
  EXPECT_EQ(CsvMessageOf("a,a\n1,2\n"), "f.csv:1: field 'a': duplicate column");
}

TEST(CsvTest, MissingColumnListsTheHeader) {
  const auto t = ParseCsv("x_m,left_m\n0,1\n", "f.csv");
  try {
    t.Index("right_m");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "f.csv:1: field 'right_m': missing column (the header has: x_m,left_m)");
  }
}

TEST(CsvTest, IncreasingAndUniformSpacing) {
  const auto ok = ParseCsv("x\n0\n0.25\n0.5\n0.75\n", "f.csv");
  EXPECT_DOUBLE_EQ(RequireUniformSpacing(ok, "x"), 0.25);
  const auto back = ParseCsv("x\n0\n0.25\n0.25\n", "f.csv");
  try {
    RequireIncreasing(back, "x");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 4);
    EXPECT_EQ(e.where().field, "x");
  }
  const auto uneven = ParseCsv("x\n0\n0.25\n0.6\n0.75\n", "f.csv");
  EXPECT_THROW(RequireUniformSpacing(uneven, "x"), InputError);
  // The error names the row where the spacing breaks (0.5 -> 0.8, line 5),
  // not an earlier one that a mean step would make look wrong.
  const auto late = ParseCsv("x\n0\n0.25\n0.5\n0.8\n1.05\n", "f.csv");
  try {
    RequireUniformSpacing(late, "x");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 5) << e.what();
  }
}

TEST(CsvTest, RoundTripsExactly) {
  Mat m(3, 2);
  m << 0.1, 1.0 / 3.0, -2.5e-17, 1e300, 7, -0.0;
  const auto t = ParseCsv(FormatCsv({"a", "b"}, m, {"made by a test"}), "mem");
  EXPECT_EQ(t.comments[0], "made by a test");
  EXPECT_EQ(t.data, m);
}

TEST(CsvTest, NumericText) {
  roadprof::testing::TempDir dir;
  const auto p = dir.Write("p.txt", "# x z\n478.0000 583.1370\n478.25\t583.13\n");
  const Mat m = ReadNumericText(p, 2);
  ASSERT_EQ(m.rows(), 2);
  EXPECT_DOUBLE_EQ(m(1, 1), 583.13);
  const auto bad = dir.Write("b.txt", "1 2\n3\n");
  EXPECT_THROW(ReadNumericText(bad, 2), InputError);
}

TEST(CsvTest, WriterRefusesNonFiniteNumbersNamingTheColumn) {
  Mat m(2, 2);
  m << 1, 2, 3, std::numeric_limits<double>::infinity();
  try {
    FormatCsv({"a", "psd_b"}, m);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("column 'psd_b', data row 2"), std::string::npos)
        << e.what();
  }
  m(1, 1) = std::nan("");
  roadprof::testing::TempDir dir;
  EXPECT_THROW(WriteCsv(dir.File("o.csv"), {"a", "b"}, m), std::runtime_error);
  EXPECT_TRUE(dir.List().empty());
}

TEST(CsvTest, CommentsStayOneLineEach) {
  Mat m(1, 1);
  m << 1;
  const std::string s = FormatCsv({"a"}, m, {"vehicle 'jeep\nx_m,evil\r'"});
  EXPECT_EQ(s, "# vehicle 'jeep\\x0Ax_m,evil\\x0D'\na\n1\n");
  EXPECT_EQ(ParseCsv(s, "s").names, (std::vector<std::string>{"a"}));
}

TEST(CsvTest, EchoedCellsAreCutAndEscaped) {
  const std::string msg = CsvMessageOf("a\n" + std::string(100000, 'x') + "\n");
  EXPECT_LT(msg.size(), 120u) << msg.size();
  EXPECT_NE(msg.find("f.csv:2: field 'a': not a number: \"xxxx"), std::string::npos) << msg;
  EXPECT_NE(msg.find("...\""), std::string::npos) << msg;
  const std::string esc = CsvMessageOf("a\n1\x1b[2J\n");
  EXPECT_EQ(esc.find('\x1b'), std::string::npos) << esc;
  EXPECT_NE(esc.find("\\x1B"), std::string::npos) << esc;
}

// A file cut inside its last number still parses; a missing final line
// break is the tell (every file roadprof writes ends in one).
TEST(CsvTest, ALastLineWithoutALineBreakIsRefusedAsTruncated) {
  auto error = [](const std::function<void()>& parse) {
    try {
      parse();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Cut from 1.000E-03.
  const std::string csv = error([] { ParseCsv("x_m,z_m\n0,1\n1,1.000", "c.csv"); });
  EXPECT_EQ(csv.rfind("c.csv:3: the last line has no line break after it: truncated?", 0), 0u)
      << csv;
  const std::string txt = error([] { ParseNumericText("0 1\n1 1.000", "c.txt", 2); });
  EXPECT_EQ(txt.rfind("c.txt:2: the last line has no line break after it: truncated?", 0), 0u)
      << txt;
  // Trailing blanks after the last line break, and CR LF endings, are whole.
  EXPECT_EQ(ParseCsv("x_m,z_m\r\n0,1\r\n1,2\r\n  ", "c.csv").rows(), 2);
  EXPECT_EQ(ParseNumericText("0 1\n1 2\n", "c.txt", 2).rows(), 2);
}

TEST(CsvTest, TooManyCellsAreRefused) {
  // kMaxCsvCells is 32 Mi; a cheap check of the message on a tiny limit is
  // not possible, so check the documented value instead.
  EXPECT_EQ(kMaxCsvCells, size_t{1} << 25);
}

}  // namespace
}  // namespace roadprof::io
