#include "scenario/json_input.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "scenario/scenario_error.hpp"
#include "test_paths.hpp"

using namespace flockbox;

namespace {

// The one-line message for `text`, or "" when it parses.
std::string error_of(const std::string& text, const JsonInputLimits& limits = DefaultJsonInputLimits()) {
  try {
    (void)parse_json_bounded(text, "in.json", limits);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void expect_named(const std::string& msg, std::initializer_list<const char*> parts) {
  ASSERT_FALSE(msg.empty()) << "expected a ScenarioError";
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  EXPECT_EQ(msg.find("json.exception"), std::string::npos) << "no raw library text: " << msg;
  EXPECT_EQ(msg.rfind("in.json: ", 0), 0u) << msg;
  for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "missing '" << p << "' in: " << msg;
}

std::string nested(int depth, const std::string& key) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += "{\"" + key + "\": ";
  s += "1";
  for (int i = 0; i < depth; ++i) s += "}";
  return s;
}

}  // namespace

TEST(JsonInput, ParsesOrdinaryDocumentsAndKeepsOrderWhenAsked) {
  const auto j = parse_json_bounded(R"({"b": [1, 2.5, "x", null, true], "a": {"c": {}}})", "in.json");
  EXPECT_EQ(j["b"][1], 2.5);
  EXPECT_TRUE(j["a"]["c"].is_object());
  const auto o = parse_ordered_json_bounded(R"({"z": 1, "a": 2})", "in.json");
  EXPECT_EQ(o.begin().key(), "z");
}

TEST(JsonInput, DuplicateKeysAreRefusedNamingTheKey) {
  expect_named(error_of(R"({"agents": {"count": 3, "count": 5}})"), {"agents.count", "twice"});
  // The same key in two different objects is fine.
  EXPECT_EQ(error_of(R"({"a": {"k": 1}, "b": {"k": 2}})"), "");
  expect_named(error_of(R"({"w": [{"x": 1}, {"x": 1, "x": 2}]})"), {"w[1].x", "twice"});
}

TEST(JsonInput, DeepNestingIsRefusedWithoutRecursion) {
  // 200 000 levels overflowed the stack of nlohmann's DOM parser (signal 11).
  expect_named(error_of(nested(200000, "description")), {"description", "nested deeper than 16"});
  // 20 000 levels under `render` did not exit (validated by viz after the run before): the same bound.
  expect_named(error_of(nested(20000, "render")), {"render.render", "nested deeper than 16"});
  expect_named(error_of(std::string(200000, '[') + std::string(200000, ']')), {"[0][0]", "nested deeper"});
  EXPECT_EQ(error_of(nested(15, "a")), "");
}

// Found by the fuzzer in CI: a key with an escaped newline ("a\nb" decodes to a real newline) went into the
// message as it was, so the message spanned two lines. Control characters are written as \uXXXX.
TEST(JsonInput, KeysWithControlCharactersStayOnOneLine) {
  expect_named(error_of("{\"agents\\nx\": {\"density\": 1e400}}"), {"agents\\u000ax.density", "out of range"});
  expect_named(error_of("{\"a\\tb\": 1, \"a\\tb\": 2}"), {"a\\u0009b", "twice"});
  EXPECT_EQ(std::string(ScenarioError("line 1\nline 2").what()), "line 1\\u000aline 2");
}

TEST(JsonInput, NumbersOutsideDoubleRangeNameTheKey) {
  expect_named(error_of(R"({"agents": {"density": 1e400}})"), {"agents.density", "1e400", "out of range"});
  expect_named(error_of(R"({"safety": {"a_max": 1.8e308}})"), {"safety.a_max", "1.8e308", "out of range"});
  expect_named(error_of(R"({"initial": [[1, 2, -1e999]]})"), {"initial[0][2]", "out of range"});
}

TEST(JsonInput, ArrayLengthAndStringSizeAreBounded) {
  JsonInputLimits lim = DefaultJsonInputLimits();
  lim.max_array_length = 3;
  lim.max_string_bytes = 8;
  expect_named(error_of(R"({"agents": {"initial": [1, 2, 3, 4]}})", lim), {"agents.initial", "longer than 3"});
  EXPECT_EQ(error_of(R"({"a": [1, 2, 3]})", lim), "");
  expect_named(error_of(R"({"name": "much too long"})", lim), {"name", "longer than 8 bytes"});
}

TEST(JsonInput, SyntaxErrorsKeepThePositionWithoutTheLibraryPrefix) {
  expect_named(error_of("{\"name\": \"x\",, }"), {"syntax error", "line 1"});
  expect_named(error_of(""), {"syntax error"});
  expect_named(error_of("{} trailing"), {"syntax error"});
}

TEST(JsonInput, FilesMustBeRegularAndSmall) {
  const auto dir = fbtest::scratch_dir("json_input");
  auto error_reading = [](const std::string& path, const JsonInputLimits& lim) {
    try {
      (void)read_json_file_text(path, "scenario file", lim);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const JsonInputLimits def = DefaultJsonInputLimits();
  EXPECT_NE(error_reading(dir.string(), def).find("is a directory"), std::string::npos);
  EXPECT_NE(error_reading((dir / "none.json").string(), def).find("no such file"), std::string::npos);
  std::ofstream(dir / "big.json") << std::string(100, ' ') << "{}";
  JsonInputLimits small = def;
  small.max_file_bytes = 64;
  const std::string msg = error_reading((dir / "big.json").string(), small);
  EXPECT_NE(msg.find("102 bytes"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at most 64"), std::string::npos) << msg;
  EXPECT_EQ(read_json_file_text((dir / "big.json").string(), "scenario file", def).size(), 102u);
}
