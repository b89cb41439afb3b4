#include "scenario/key_table.hpp"

#include <gtest/gtest.h>

#include "scenario/scenario_error.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {

enum class Mode { kA, kB };

// A component's own Def: its initializers are the keys' only defaults.
struct ToyDef {
  double gain = 2.5;
  long count = 3;
  bool on = true;
  Mode mode = Mode::kA;
  std::optional<double> cap;
  double only_b = 1.0;
  Vec2 at = Vec2(1.0, -1.0);
};

const KeyTable<ToyDef>& toy_keys() {
  static const KeyTable<ToyDef> t{"toy", {
      number_key<ToyDef>("gain", &ToyDef::gain, NumberRule::positive(), "1/s", "a gain"),
      integer_key<ToyDef>("count", &ToyDef::count, 1, 10, "", "a count"),
      bool_key<ToyDef>("on", &ToyDef::on, "a switch"),
      choice_key<ToyDef, Mode>("mode", &ToyDef::mode, {{"a", Mode::kA}, {"b", Mode::kB}}, "a mode"),
      auto_number_key<ToyDef>("cap", &ToyDef::cap, NumberRule::in(0.0, 5.0, "m"), "m", "auto when absent"),
      only_when(number_key<ToyDef>("only_b", &ToyDef::only_b, NumberRule::any(), "", "read in mode b"), "toy.mode = \"b\"",
                [](const ToyDef& d) { return d.mode == Mode::kB; }),
      point_key<ToyDef>("at", &ToyDef::at, "a point"),
  }};
  return t;
}

// Reads {"toy": section} and returns the Def and the resolved section.
std::pair<ToyDef, json> read(const json& section) {
  const json doc = {{"toy", section}};
  JsonReader root(doc, "", "toy.json");
  ToyDef d;
  read_section(root, "toy", toy_keys(), d);
  root.finish();
  return {d, root.resolved()["toy"]};
}

std::string error_of(const json& section) {
  try {
    (void)read(section);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(KeyTable, AbsentKeysKeepTheDefsDefaultsAndResolveThem) {
  const auto [d, resolved] = read(json::object());
  EXPECT_EQ(d.gain, 2.5);
  EXPECT_EQ(d.count, 3);
  EXPECT_TRUE(d.on);
  EXPECT_EQ(d.mode, Mode::kA);
  EXPECT_FALSE(d.cap.has_value());
  EXPECT_EQ(resolved["gain"], 2.5);
  EXPECT_EQ(resolved["mode"], "a");
  EXPECT_EQ(resolved["at"], json({1.0, -1.0}));
  EXPECT_FALSE(resolved.contains("cap")) << "auto stays out, so a reload resolves it the same way";
  EXPECT_FALSE(resolved.contains("only_b")) << "a key that does not apply is not resolved";
}

TEST(KeyTable, GivenKeysAreReadIntoTheirMembers) {
  const auto [d, resolved] = read({{"gain", 4}, {"count", 7}, {"on", false}, {"mode", "b"}, {"cap", 1.5}, {"only_b", -3}});
  EXPECT_EQ(d.gain, 4.0);
  EXPECT_EQ(d.count, 7);
  EXPECT_FALSE(d.on);
  EXPECT_EQ(d.mode, Mode::kB);
  ASSERT_TRUE(d.cap.has_value());
  EXPECT_EQ(*d.cap, 1.5);
  EXPECT_EQ(d.only_b, -3.0);
  EXPECT_EQ(resolved["cap"], 1.5);
}

TEST(KeyTable, MessagesNameTheFileKeyValueAndRule) {
  EXPECT_EQ(error_of({{"gain", 0}}), "toy.json: key 'toy.gain' = 0: must be > 0");
  EXPECT_EQ(error_of({{"gain", 2e6}}), "toy.json: key 'toy.gain' = 2000000.0: must be <= 1e+06 (stated input limit)");
  EXPECT_EQ(error_of({{"count", 11}}), "toy.json: key 'toy.count' = 11: must be an integer in [1, 10]");
  EXPECT_EQ(error_of({{"mode", "c"}}), "toy.json: key 'toy.mode' = \"c\": must be one of \"a\", \"b\"");
  EXPECT_EQ(error_of({{"cap", 6}}), "toy.json: key 'toy.cap' = 6: must be in [0, 5] m");
  EXPECT_EQ(error_of({{"only_b", 1}}), "toy.json: key 'toy.only_b' = 1: applies only when toy.mode = \"b\"");
  EXPECT_EQ(error_of({{"at", {1, 2, 3}}}), "toy.json: key 'toy.at' = [1,2,3]: must be [x, y] numbers");
  EXPECT_NE(error_of({{"gian", 1}}).find("unknown key 'toy.gian'"), std::string::npos) << error_of({{"gian", 1}});
}

TEST(KeyTable, DescribeGivesFullKeysDefaultsAndRules) {
  const std::vector<KeyDoc> docs = describe(toy_keys());
  ASSERT_EQ(docs.size(), toy_keys().rows.size());
  EXPECT_EQ(docs[0].key, "toy.gain");
  EXPECT_EQ(docs[0].def, "2.5");
  EXPECT_EQ(docs[0].rule, "> 0, <= 1e+06");
  EXPECT_EQ(docs[0].unit, "1/s");
  EXPECT_EQ(docs[3].def, "\"a\"");
  EXPECT_EQ(docs[3].rule, "one of \"a\", \"b\"");
  EXPECT_EQ(docs[4].def, "auto");
  EXPECT_EQ(docs[5].applies, "toy.mode = \"b\"");
  // The default follows the Def it is described from: one home for each default.
  ToyDef other;
  other.gain = 9.0;
  EXPECT_EQ(describe(toy_keys(), other)[0].def, "9.0");
}

TEST(KeyTable, PresentSectionsAreOnlyReadWhenGiven) {
  const json doc = {{"a", {{"gain", 3}}}};
  JsonReader root(doc, "", "toy.json");
  ToyDef on, off;
  EXPECT_TRUE(read_present_section(root, "a", toy_keys(), on));
  EXPECT_FALSE(read_present_section(root, "b", toy_keys(), off));
  EXPECT_EQ(on.gain, 3.0);
  EXPECT_EQ(off.gain, 2.5);
  EXPECT_FALSE(root.resolved().contains("b"));
}

TEST(KeyTable, NumberRulesStateTheirRange) {
  EXPECT_EQ(NumberRule::in(1e-6, 0.1, "s").text(), "in [1e-06, 0.1] s");
  EXPECT_EQ(NumberRule::above_up_to(0.0, 1.0).text(), "in (0, 1]");
  EXPECT_EQ(NumberRule::length().text(), "in [0.001, 1000] m");
  EXPECT_EQ(NumberRule::any().text(), "");
}
