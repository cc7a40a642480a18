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

TEST(InternalErrorTest, CheckThrowsOnlyWhenFalseAndSaysWhere) {
  EXPECT_NO_THROW(ROADPROF_CHECK(1 + 1 == 2, "arithmetic"));
  try {
    ROADPROF_CHECK(1 + 1 == 3, "sizes must match");
    ADD_FAILURE() << "expected an internal error";
  } catch (const InternalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("sizes must match"), std::string::npos) << m;
    EXPECT_NE(m.find("roadprof/common/test/error_test.cc:"), std::string::npos) << m;
    EXPECT_NE(m.find("check 1 + 1 == 3 failed"), std::string::npos) << m;
    EXPECT_GT(e.line(), 0);
  }
  // Not an InputError: the CLI must not call a bug the user's bad input.
  bool input_error = false;
  try {
    ROADPROF_CHECK(false, "x");
  } catch (const InputError&) {
    input_error = true;
  } catch (const InternalError&) {
  }
  EXPECT_FALSE(input_error);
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
