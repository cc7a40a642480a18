#include "roadprof/io/text.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace roadprof::io {
namespace {

TEST(TextTest, TrimDropsSpacesTabsAndCarriageReturnsAtBothEnds) {
  EXPECT_EQ(Trim(" \t a b\r"), "a b");
  EXPECT_EQ(Trim(" \t\r"), "");
  EXPECT_EQ(Trim(""), "");
  EXPECT_EQ(Trim("x"), "x");
}

TEST(TextTest, LinesAreNumberedFromOneAndALastLineWithoutNewlineCounts) {
  std::vector<std::string> seen;
  ForEachLine("a\r\n\nb", [&](int no, std::string_view line) {
    seen.push_back(std::to_string(no) + ":" + std::string(line));
    return true;
  });
  EXPECT_EQ(seen, (std::vector<std::string>{"1:a\r", "2:", "3:b"}));
  int calls = 0;
  ForEachLine("a\nb\nc\n", [&](int, std::string_view) { return ++calls < 2; });
  EXPECT_EQ(calls, 2);  // stops when told
}

TEST(TextTest, DataLinesSkipBlankAndCommentLines) {
  const std::string text = "# head\n\n  \t\r\n1 2\n  # indented comment\n 3 4\r\n";
  EXPECT_EQ(DataLines(text), (std::vector<int>{4, 6}));
  int no = -1;
  EXPECT_EQ(FirstDataLine(text, &no), "1 2");
  EXPECT_EQ(no, 4);
  EXPECT_EQ(FirstDataLine("# only\n\n", &no), "");
  EXPECT_EQ(no, 0);
}

}  // namespace
}  // namespace roadprof::io
