#include "roadprof/io/fields.h"

#include <gtest/gtest.h>

#include "roadprof/common/error.h"

namespace roadprof::io {
namespace {

enum class Colour { kRed, kBlue };
Colour ParseColour(std::string_view text, std::string_view field) {
  if (text == "red") return Colour::kRed;
  if (text == "blue") return Colour::kBlue;
  throw InputError({"", 0, std::string(field)}, "must be red or blue");
}
std::string ColourName(Colour c) { return c == Colour::kRed ? "red" : "blue"; }

struct Options {
  std::string name;
  int count = 2;
  double width_m = 0.5;
  std::uint64_t seed = 1;
  bool on = true;
  std::vector<int> sizes = {6, 6};
  Colour colour = Colour::kRed;
  std::string note;  // left out when empty
  int cli_only = 4;  // never in files
  template <class V>
  void VisitFields(V& v) {
    v(FieldInfo{.key = "name", .help = "a name", .required = true}, name);
    v(FieldInfo{.key = "count", .help = "a count", .min = 1}, count);
    v(FieldInfo{"width_m", "a width, m"}, width_m);
    v(FieldInfo{"seed", "a seed"}, seed);
    v(FieldInfo{"on", "a switch"}, on);
    v(FieldInfo{"sizes", "sizes", kEverywhere, 1, 100}, sizes);
    v.Text(FieldInfo{"colour", "red or blue"}, colour, ParseColour, ColourName);
    v(FieldInfo{.key = "note", .help = "a note", .omit_empty = true}, note);
    v(FieldInfo{.key = "cli_only", .help = "not in files", .scope = kOnCommandLine}, cli_only);
  }
};

Options Read(const std::string& text) {
  const toml::table t = ParseTomlText(text, "o.toml");
  TomlSection s(t, "o.toml");
  Options o;
  ReadTomlFields(s, &o);
  s.RejectUnknown();
  return o;
}

TEST(FieldsTest, WritesInListOrderAndReadsBack) {
  Options o;
  o.name = "a \"b\"";
  o.count = 7;
  o.width_m = 0.05;
  o.seed = 99;
  o.on = false;
  o.sizes = {3};
  o.colour = Colour::kBlue;
  const std::string text = WriteTomlFields(o);
  EXPECT_EQ(text,
            "name = \"a \\\"b\\\"\"\ncount = 7\nwidth_m = 0.05\nseed = 99\non = false\n"
            "sizes = [3]\ncolour = \"blue\"\n");
  EXPECT_EQ(WriteTomlFields(Read(text)), text);
  o.note = "n";
  EXPECT_NE(WriteTomlFields(o).find("note = \"n\"\n"), std::string::npos);
  EXPECT_EQ(WriteTomlFields(o, kInFile, {"note", "seed"}).find("seed"), std::string::npos);
}

TEST(FieldsTest, KeysLeftOutKeepTheirValues) {
  const Options o = Read("name = \"x\"\n");
  EXPECT_EQ(o.count, 2);
  EXPECT_EQ(o.colour, Colour::kRed);
  EXPECT_EQ(o.sizes, (std::vector<int>{6, 6}));
}

TEST(FieldsTest, BadValuesNameFileLineAndKey) {
  for (const auto& [text, key, line] :
       {std::tuple{"name = \"x\"\ncolour = \"green\"\n", "colour", 2},
        {"name = \"x\"\n\ncount = 0\n", "count", 3},
        {"name = \"x\"\nsizes = [1, 200]\n", "sizes", 2},
        {"name = \"x\"\nwidth_m = \"wide\"\n", "width_m", 2},
        {"name = \"x\"\ncli_only = 3\n", "cli_only", 2},  // not a file key: unknown
        {"count = 3\n", "", 0}}) {                        // name is required
    try {
      Read(text);
      FAIL() << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().file, "o.toml");
      EXPECT_EQ(e.where().field, key) << e.what();
      if (line > 0) {
        EXPECT_EQ(e.where().line, line) << e.what();
      }
    }
  }
}

// A struct with every shape a field list has: a nested table, a table laid
// out inline in TOML but nested in JSON, a list of tables, a list of text
// values, a list of numbers with a range.
struct Inner {
  double a_m = 1;
  std::vector<double> xs = {1, 2};
  template <class V>
  void VisitFields(V& v) {
    v(FieldInfo{.key = "a_m", .help = "a, m", .range = kFractionRange}, a_m);
    v(FieldInfo{.key = "xs", .help = "xs", .required = true}, xs);
  }
  bool operator==(const Inner&) const = default;
};

struct Outer {
  std::string name = "o";
  Inner inner;
  double flat_x = 0.5;  // inline in TOML, "flat": {"x"} in JSON
  std::vector<Inner> items;
  std::vector<Colour> colours = {Colour::kRed};
  std::vector<std::string> tags = {"t"};
  template <class V>
  void VisitFields(V& v) {
    v(FieldInfo{.key = "name", .help = "name"}, name);
    v.Table(FieldInfo{.key = "", .help = "flat", .json_key = "flat"}, FieldGroup{[this](auto& w) {
              w(FieldInfo{.key = "flat_x", .help = "x", .json_key = "x"}, flat_x);
            }});
    v.TextList(FieldInfo{.key = "colours", .help = "colours"}, colours, ParseColour, ColourName);
    v(FieldInfo{.key = "tags", .help = "tags"}, tags);
    v.Table(FieldInfo{.key = "inner", .help = "inner", .required = true}, inner);
    v.TableArray(FieldInfo{.key = "items", .help = "items"}, items);
  }
  bool operator==(const Outer&) const = default;
};

Outer Changed() {
  Outer o;
  o.name = "changed";
  o.inner = {0.25, {3, 4, 5}};
  o.flat_x = -2;
  o.items = {{0.5, {1}}, {0.75, {}}};
  o.colours = {Colour::kBlue, Colour::kRed};
  o.tags = {"a", "b \"c\""};
  return o;
}

Outer ReadOuterToml(const std::string& text) {
  const toml::table t = ParseTomlText(text, "o.toml");
  TomlSection s(t, "o.toml");
  Outer o;
  ReadTomlFields(s, &o);
  s.RejectUnknown();
  return o;
}

TEST(FieldsTest, NestedTablesWriteAndReadBackInTomlAndJson) {
  const Outer o = Changed();
  const std::string toml = WriteTomlFields(o);
  EXPECT_EQ(toml,
            "name = \"changed\"\nflat_x = -2\ncolours = [\"blue\", \"red\"]\n"
            "tags = [\"a\", \"b \\\"c\\\"\"]\n\n[inner]\na_m = 0.25\nxs = [3, 4, 5]\n"
            "\n[[items]]\na_m = 0.5\nxs = [1]\n\n[[items]]\na_m = 0.75\nxs = []\n");
  EXPECT_EQ(ReadOuterToml(toml), o);
  const nlohmann::json j = WriteJsonFields(o);
  EXPECT_EQ(j["flat"]["x"], -2.0);
  EXPECT_EQ(j["inner"]["xs"].size(), 3u);
  Outer back;
  ReadJsonFields(j, "o.json", &back);
  EXPECT_EQ(back, o);
}

// Written by hand, not by the writer: a field both directions forgot would
// pass a writer-reader round trip, not this.
TEST(FieldsTest, ReadsAnIndependentlyWrittenFile) {
  const Outer o = ReadOuterToml(
      "tags = [\"a\", \"b \\\"c\\\"\"]\nname = \"changed\"\ncolours = [\"blue\", \"red\"]\n"
      "flat_x = -2.0\n[[items]]\nxs = [1]\na_m = 0.5\n[[items]]\nxs = []\na_m = 0.75\n"
      "[inner]\nxs = [3, 4, 5]\na_m = 0.25\n");
  EXPECT_EQ(o, Changed());
  Outer j;
  ReadJsonFields(nlohmann::json::parse(R"({"name": "changed", "flat": {"x": -2},
      "colours": ["blue", "red"], "tags": ["a", "b \"c\""],
      "inner": {"a_m": 0.25, "xs": [3, 4, 5]},
      "items": [{"a_m": 0.5, "xs": [1]}, {"a_m": 0.75, "xs": []}]})"),
                 "o.json", &j);
  EXPECT_EQ(j, Changed());
}

TEST(FieldsTest, RangesRequiredTablesAndUnknownKeysInBothForms) {
  auto toml_error = [](const std::string& text) {
    try {
      ReadOuterToml(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(toml_error("[inner]\nxs = []\na_m = 2\n"),
            "o.toml:3: field 'inner.a_m': must be in [0, 1], got 2");
  EXPECT_NE(toml_error("name = \"x\"\n").find("missing required table [inner]"), std::string::npos);
  EXPECT_NE(toml_error("[inner]\na_m = 0.5\n").find("field 'inner': missing required key 'xs'"),
            std::string::npos);
  EXPECT_NE(toml_error("colours = [\"green\"]\n[inner]\nxs = []\n").find("must be red or blue"),
            std::string::npos);
  auto json_error = [](const std::string& text) {
    Outer o;
    try {
      ReadJsonFields(nlohmann::json::parse(text), "o.json", &o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(json_error(R"({"inner": {"xs": [], "a_m": 2}})").find("field 'inner.a_m'"),
            std::string::npos);
  EXPECT_NE(json_error(R"({"inner": {"xs": []}, "flat_x": 1})").find("field 'flat_x': unknown key"),
            std::string::npos);
  EXPECT_NE(json_error(R"({"inner": {"xs": ["a"]}})").find("expected a number"), std::string::npos);
  EXPECT_NE(json_error(R"({"name": 3, "inner": {"xs": []}})").find("expected a string"),
            std::string::npos);
}

TEST(FieldsTest, NumbersAsTextHaveOneReader) {
  EXPECT_EQ(ParseNumberText(" 5", "f"), 5.0);
  EXPECT_EQ(ParseNumberText("5 ", "f"), 5.0);
  EXPECT_EQ(ParseNumberText("+2.5e-3", "f"), 2.5e-3);
  for (const char* bad : {"0x10", "", " ", "5 5", "inf", "nan", "1e400", "--5", "+-5", "5m"}) {
    try {
      ParseNumberText(bad, "--f");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().field, "--f") << bad;
    }
  }
  EXPECT_EQ(ParseIntegerText(" 7 ", 1, 10, "f"), 7);
  EXPECT_THROW(ParseIntegerText("11", 1, 10, "f"), InputError);
  EXPECT_THROW(ParseIntegerText("0x7", 1, 10, "f"), InputError);
  EXPECT_THROW(ParseIntegerText("7.0", 1, 10, "f"), InputError);
  EXPECT_EQ(ParseSeedText("18446744073709551615 ", "f"), 18446744073709551615ull);
  EXPECT_THROW(ParseSeedText("18446744073709551616", "f"), InputError);
  EXPECT_THROW(ParseSeedText("-1", "f"), InputError);
}

}  // namespace
}  // namespace roadprof::io
