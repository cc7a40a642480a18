#include "roadprof/io/json_file.h"

#include <gtest/gtest.h>

#include "roadprof/common/error.h"
#include "roadprof/testing/cli.h"

namespace roadprof::io {
namespace {

std::string JsonMessageOf(const std::string& text) {
  roadprof::testing::TempDir dir;
  try {
    ReadJsonFile(dir.Write("m.json", text));
  } catch (const InputError& e) {
    const std::string s = e.what();
    return s.substr(s.find("m.json"));
  }
  return "no error";
}

// Every JSON problem is an InputError (exit 2) with file, line and column.
TEST(JsonFileTest, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(JsonMessageOf("{\n  \"a\": 1e999\n}\n"),
            "m.json:2: column 8: invalid JSON: number overflow parsing '1e999'");
  const std::string syntax = JsonMessageOf("{\n  \"a\": [1, 2,,]\n}\n");
  EXPECT_EQ(syntax.rfind("m.json:2: column 14: invalid JSON:", 0), 0u) << syntax;
  EXPECT_EQ(JsonMessageOf("\xFF\xFE{\0}\0").rfind("m.json:1: UTF-16", 0), 0u);
}

std::string Nested(int depth, const std::string& open, const std::string& close) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += open;
  s += "1";
  for (int i = 0; i < depth; ++i) s += close;
  return s;
}

// Nesting is capped on read (where the parser gives the depth) and on write:
// 50 000 levels once overflowed the stack when a value was copied or dumped.
TEST(JsonFileTest, NestingDeeperThanTheCapIsRefusedOnReadAndWrite) {
  // At the cap: read, written back and read again.
  const std::string at_cap = "{\"a\": " + Nested(kMaxJsonDepth - 1, "[", "]") + "}\n";
  roadprof::testing::TempDir dir;
  const nlohmann::json j = ReadJsonFile(dir.Write("ok.json", at_cap));
  EXPECT_EQ(JsonDepth(j), kMaxJsonDepth);
  WriteJsonFile(dir.File("back.json"), j);
  EXPECT_EQ(ReadJsonFile(dir.File("back.json")), j);
  // One level more, in arrays or objects, a few lines down; and 50 000.
  const std::string over = "{\n\"a\":\n " + Nested(kMaxJsonDepth, "{\"b\": ", "}") + "}\n";
  const std::string m = JsonMessageOf(over);
  EXPECT_EQ(m.rfind("m.json:3: column ", 0), 0u) << m;
  EXPECT_NE(m.find("nested deeper than 64 levels"), std::string::npos) << m;
  EXPECT_NE(JsonMessageOf("[" + Nested(50000, "[", "]") + "]").find("nested deeper"),
            std::string::npos);
  // Brackets inside strings do not count.
  EXPECT_EQ(JsonMessageOf("{\"a\": \"" + std::string(100, '[') + "\\\"{\"}\n"), "no error");
  // A value built in memory deeper than the cap is not written.
  nlohmann::json deep = 1;
  for (int i = 0; i < kMaxJsonDepth; ++i) deep = nlohmann::json::array({deep});
  EXPECT_EQ(JsonDepth(deep), kMaxJsonDepth);
  EXPECT_NO_THROW(WriteJsonFile(dir.File("at.json"), deep));
  deep = nlohmann::json::array({deep});
  EXPECT_THROW(WriteJsonFile(dir.File("deep.json"), deep), InputError);
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("deep.json")));
}

TEST(JsonFileTest, VersionIsShownAsWritten) {
  const nlohmann::json j =
      nlohmann::json::parse(R"({"format": "roadprof.model", "format_version": 99999999999999})");
  try {
    RequireJsonFormat(j, "m.json", "roadprof.model", 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("version 99999999999999 is not supported"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace roadprof::io
