#include "roadprof/io/toml_file.h"

#include <gtest/gtest.h>

namespace roadprof::io {
namespace {

TEST(TomlFileTest, ReadsTypedFieldsWithDefaults) {
  const auto t =
      ParseTomlText("speed_m_per_s = 30\nname = \"jeep\"\n[axle]\nmass_kg = 120.5\n", "v.toml");
  TomlSection s(t, "v.toml");
  EXPECT_DOUBLE_EQ(s.Number("speed_m_per_s"), 30.0);
  EXPECT_EQ(s.String("name"), "jeep");
  EXPECT_DOUBLE_EQ(s.Number("absent", 4.0), 4.0);
  auto axle = s.Table("axle");
  ASSERT_TRUE(axle);
  EXPECT_DOUBLE_EQ(axle->Number("mass_kg"), 120.5);
  EXPECT_NO_THROW(s.RejectUnknown());
  EXPECT_NO_THROW(axle->RejectUnknown());
}

TEST(TomlFileTest, UnknownKeyNamesLineAndDottedField) {
  const auto t = ParseTomlText("[axle]\nmass_kg = 1\nmas_kg = 2\n", "v.toml");
  TomlSection s(t, "v.toml");
  auto axle = s.Table("axle");
  axle->Number("mass_kg");
  try {
    axle->RejectUnknown();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "v.toml:3: field 'axle.mas_kg': unknown key");
  }
}

TEST(TomlFileTest, WrongTypeAndSyntaxErrors) {
  const auto t = ParseTomlText("a = \"x\"\n", "v.toml");
  TomlSection s(t, "v.toml");
  EXPECT_THROW(s.Number("a"), InputError);
  try {
    ParseTomlText("a = 1\nb = = 2\n", "bad.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 2);
    EXPECT_EQ(e.where().file, "bad.toml");
  }
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseTomlText(text, "n.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string Repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

// toml++ caps inline nesting at 256 (TOML_MAX_NESTED_VALUES) but not tables
// made by dotted keys, which it builds and destroys recursively: 50 000 parts
// once overflowed the stack. roadprof caps both before toml++ parses.
TEST(TomlFileTest, DeepNestingIsRefusedBeforeParsing) {
  constexpr int kMaxTomlKeyParts = 16, kMaxTomlBrackets = 16;            // toml_file.cc
  const std::string parts16 = Repeat("a.", kMaxTomlKeyParts - 1) + "a";  // 16 parts
  EXPECT_EQ(ErrorOf("[" + parts16 + "]\nx = 1\n" + parts16 + " = 2\n"), "no error");
  EXPECT_EQ(ErrorOf("x = " + Repeat("[", kMaxTomlBrackets) + Repeat("]", kMaxTomlBrackets) + "\n"),
            "no error");
  // Dots in strings, comments and numbers do not count.
  EXPECT_EQ(ErrorOf("\"" + Repeat("a.", 40) + "\" = 1.5 # " + Repeat(".", 40) + "\ns = \"\"\"\n" +
                    Repeat("b.", 40) + "\"\"\"\"\"\nt = '" + Repeat("[", 40) + "'\n"),
            "no error");
  for (const int n : {kMaxTomlKeyParts + 1, 50000}) {
    const std::string key = Repeat("a.", n - 1) + "a";
    EXPECT_EQ(ErrorOf("x = 1\n[" + key + "]\n"),
              "n.toml:2: invalid TOML: a key of more than 16 dotted parts (roadprof's limit)");
    EXPECT_EQ(ErrorOf("x = 1\ny = 2\n" + key + " = 1\n"),
              "n.toml:3: invalid TOML: a key of more than 16 dotted parts (roadprof's limit)");
  }
  // An unterminated one-line string ends at its line, as toml++ reads it;
  // stray closing brackets do not buy depth.
  EXPECT_EQ(ErrorOf("x = \"abc\n" + Repeat("a.", 20) + "a = 1\n")
                .rfind("n.toml:2: invalid TOML: a key", 0),
            0u);
  EXPECT_EQ(
      ErrorOf("x = ]]]]\ny = " + Repeat("[", 17) + "\n").rfind("n.toml:2: invalid TOML: arrays", 0),
      0u);
  EXPECT_EQ(ErrorOf("x = " + Repeat("{a = ", 17) + "1" + Repeat("}", 17) + "\n"),
            "n.toml:1: invalid TOML: arrays and tables nested deeper than 16 (roadprof's limit)");
  // Brackets over several lines count too.
  EXPECT_EQ(ErrorOf("x = [\n" + Repeat("[\n", 300) + Repeat("]", 301) + "\n")
                .rfind("n.toml:17: invalid TOML: arrays and tables nested deeper than 16", 0),
            0u);
  // What toml++ 3.3 does by itself: inline nesting past 256 is its own parse
  // error (TOML_MAX_NESTED_VALUES), dotted keys have no limit (50 000 parts
  // overflowed the stack), hence roadprof's scan.
  EXPECT_THROW(toml::parse("x = " + Repeat("[", 300) + Repeat("]", 300) + "\n"), toml::parse_error);
  EXPECT_NO_THROW(toml::parse(Repeat("a.", 200) + "a = 1\n"));
}

TEST(TomlFileTest, NonFiniteNumbersAndOutOfRangeIntegersAreRefused) {
  const auto t = ParseTomlText(
      "a = inf\nb = nan\nc = [1, -inf]\nepochs = 4294967297\nseed = -1\nok = 7\n", "v.toml");
  TomlSection s(t, "v.toml");
  auto message = [](auto f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { s.Number("a"); }), "v.toml:1: field 'a': not a finite number");
  EXPECT_EQ(message([&] { s.Number("b", 0.0); }), "v.toml:2: field 'b': not a finite number");
  EXPECT_NE(message([&] { s.NumberArray("c", {}); }).find("v.toml:3: field 'c'"),
            std::string::npos);
  EXPECT_NE(message([&] { s.Int("epochs", 1, 1); })
                .find("v.toml:4: field 'epochs': must be an "
                      "integer in [1, 2147483647]"),
            std::string::npos);
  EXPECT_NE(message([&] { s.Seed("seed", 1); }).find("v.toml:5: field 'seed'"), std::string::npos);
  EXPECT_EQ(s.Int("ok", 0, 0, 10), 7);
  EXPECT_EQ(s.Seed("absent", 42u), 42u);
}

}  // namespace
}  // namespace roadprof::io
