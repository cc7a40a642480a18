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

}  // namespace
}  // namespace roadprof::io
