#include "roadprof/common/error.h"

#include <gtest/gtest.h>

namespace roadprof {

TEST(InputErrorTest, FormatsFileLineAndField) {
  InputError e({"road.csv", 17, "left_m"}, "not a number: \"abc\"");
  EXPECT_STREQ(e.what(), "road.csv:17: field 'left_m': not a number: \"abc\"");
  EXPECT_EQ(e.where().line, 17);
  EXPECT_EQ(e.bare_message(), "not a number: \"abc\"");
}

TEST(InputErrorTest, LeavesOutMissingParts) {
  EXPECT_STREQ(InputError({"", 0, "speed"}, "must be > 0").what(), "field 'speed': must be > 0");
  EXPECT_STREQ(InputError({"a.toml", 0, ""}, "empty").what(), "a.toml: empty");
}

TEST(InputErrorTest, RequireThrowsOnlyWhenFalse) {
  EXPECT_NO_THROW(Require(true, "x", "fine"));
  EXPECT_THROW(Require(false, "x", "bad"), InputError);
}

}  // namespace roadprof

namespace roadprof {

TEST(InputErrorTest, MessagesAreSanitised) {
  // Control bytes and invalid UTF-8 are escaped, long fields and cells cut.
  EXPECT_EQ(SanitizeForMessage("a\x1b[31mb\xFF"
                               "c\xC3\xA9"),
            "a\\x1B[31mb\\xFF"
            "c\xC3\xA9");
  EXPECT_EQ(SanitizeForMessage("x\ny"), "x\\x0Ay");
  EXPECT_EQ(SanitizeForMessage("x\ny", 0, true), "x\ny");
  EXPECT_EQ(QuoteForMessage(std::string(100, 'x')), "\"" + std::string(40, 'x') + "...\"");
  const InputError e({"f\n.csv", 3, std::string(1000, 'k') + "\x01"}, "bad \x07 thing");
  const std::string s = e.what();
  EXPECT_EQ(s.find('\x07'), std::string::npos);
  EXPECT_EQ(s.find('\n'), std::string::npos);
  EXPECT_LT(s.size(), 140u);
}

}  // namespace roadprof
