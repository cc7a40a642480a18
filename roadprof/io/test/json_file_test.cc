#include "roadprof/io/json_file.h"

#include <gtest/gtest.h>

#include "roadprof/common/error.h"
#include "roadprof/testing/cli.h"

namespace roadprof::io {
namespace {

std::string MessageOf(const std::string& text) {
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
  EXPECT_EQ(MessageOf("{\n  \"a\": 1e999\n}\n"),
            "m.json:2: column 8: invalid JSON: number overflow parsing '1e999'");
  const std::string syntax = MessageOf("{\n  \"a\": [1, 2,,]\n}\n");
  EXPECT_EQ(syntax.rfind("m.json:2: column 14: invalid JSON:", 0), 0u) << syntax;
  EXPECT_EQ(MessageOf("\xFF\xFE{\0}\0").rfind("m.json:1: UTF-16", 0), 0u);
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
