// The one JSON reader of scenario, family, clutter, map and sweep documents: its message format, its
// unknown-key check, the dialects that keep each document kind reading as it did, and the value forms
// several documents share (arrays of objects, [x, y], seed lists). Every loader message is tested
// through the loader (test_scenario_loader.cpp).
#include "scenario/json_reader.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace flockbox {
namespace {

using nlohmann::json;

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

TEST(JsonReader, MessagesNameFileKeyValueAndRule) {
  const json doc = {{"a", {{"b", "x"}}}};
  JsonReader r(doc, "", "f.json");
  auto a = r.object("a");
  ASSERT_TRUE(a);
  EXPECT_EQ(error_of([&] { a->number("b", 1.0); }), "f.json: key 'a.b' = \"x\": must be a number");
  EXPECT_EQ(error_of([&] { JsonReader(json(3), "c", "f.json"); }), "f.json: key 'c' = 3: must be an object");
}

TEST(JsonReader, FinishListsTheKeysReadInTheOneUnknownKeyFormat) {
  const json doc = {{"alpha", 1}, {"beta", 2}, {"gamma", 3}};
  JsonReader r(doc, "sec", "f.json");
  r.number("alpha", 0.0);
  r.raw("beta");
  r.integer("delta", 0, 0, 9);  // read but absent: allowed all the same
  EXPECT_EQ(error_of([&] { r.finish(); }), "f.json: unknown key 'sec.gamma' (allowed here: alpha, beta, delta)");
}

TEST(JsonReader, EachDialectReadsNullsAndWholeFloatsAsItsDocumentsAlwaysDid) {
  const json doc = {{"n", nullptr}, {"i", nullptr}, {"w", 3.0}};
  {  // scenario files: every null is refused (--set seed=null once ran seed 1), 3.0 is an integer
    JsonReader r(doc, "", "s.json");
    EXPECT_EQ(error_of([&] { r.number("n", 1.0); }),
              "s.json: key 'n' = null: must be a number, not null (leave the key out for the default)");
    EXPECT_EQ(error_of([&] { r.integer("i", 7, 0, 9); }),
              "s.json: key 'i' = null: must not be null (leave the key out for the default)");
    EXPECT_EQ(r.integer("w", 0, 0, 9), 3);
    EXPECT_EQ(error_of([&] { r.raw("n"); }), "s.json: key 'n' = null: must not be null (leave the key out for the default)");
  }
  {  // family and clutter documents: a null is the key left out; an integer is a JSON integer
    JsonReader r(doc, "", "g.json", kGeneratorDialect);
    EXPECT_EQ(r.number("n", 1.5), 1.5);
    EXPECT_EQ(r.integer("i", 7, 0, 9), 7);
    EXPECT_EQ(error_of([&] { r.integer("w", 0, 0, 9); }), "g.json: key 'w' = 3.0: must be an integer");
  }
  {  // map and sweep documents: a null is a value of the wrong type
    JsonReader r(doc, "", "m.json", kStrictDialect);
    EXPECT_EQ(error_of([&] { r.number("n", 1.0); }), "m.json: key 'n' = null: must be a number");
    EXPECT_EQ(error_of([&] { r.integer("i", 7, 0, 9); }), "m.json: key 'i' = null: must be an integer");
    ASSERT_TRUE(r.raw("n"));
    EXPECT_TRUE(r.raw("n")->is_null());
  }
  {  // sub-objects and array elements inherit the dialect
    const json nested = {{"o", {{"n", nullptr}}}, {"l", json::array({{{"n", nullptr}}})}};
    JsonReader r(nested, "", "g.json", kGeneratorDialect);
    EXPECT_EQ(r.object("o")->number("n", 2.0), 2.0);
    auto l = r.objects("l", "must be an array");
    ASSERT_TRUE(l);
    EXPECT_EQ(l->at(0).number("n", 4.0), 4.0);
  }
}

TEST(JsonReader, ArraysOfObjectsAreReadElementByElementWithTheirIndexInThePath) {
  const json doc = {{"walls", json::array({{{"from", {0, 0}}}, {{"form", {1, 1}}}})}, {"bad", 3}, {"odd", {1}}};
  JsonReader r(doc, "clutter", "c");
  EXPECT_FALSE(r.objects("none", "must be an array"));
  EXPECT_EQ(error_of([&] { r.objects("bad", "must be an array of walls"); }),
            "c: key 'clutter.bad' = 3: must be an array of walls");
  EXPECT_EQ(error_of([&] { r.objects("odd", "must be an array"); }), "c: key 'clutter.odd[0]' = 1: must be an object");
  auto walls = r.objects("walls", "must be an array of walls");
  ASSERT_TRUE(walls);
  ASSERT_EQ(walls->size(), 2u);
  EXPECT_EQ((*walls)[0].vec2("from", Vec2::Zero()), Vec2(0, 0));
  EXPECT_NO_THROW((*walls)[0].finish());
  (*walls)[1].vec2("from", Vec2::Zero());
  EXPECT_EQ(error_of([&] { (*walls)[1].finish(); }), "c: unknown key 'clutter.walls[1].form' (allowed here: from)");
}

TEST(JsonReader, Vec2IsTwoNumbersInMetresOptionallyInsideAnExtent) {
  const json doc = {{"p", {1.5, -2}}, {"q", {1, 2, 3}}, {"far", {0, 2000}}};
  JsonReader r(doc, "", "f");
  EXPECT_EQ(r.vec2("p", Vec2::Zero()), Vec2(1.5, -2));
  EXPECT_EQ(r.vec2("absent", Vec2(4, 5)), Vec2(4, 5));
  EXPECT_EQ(error_of([&] { r.vec2("q", Vec2::Zero()); }), "f: key 'q' = [1,2,3]: must be [x, y] in metres");
  EXPECT_EQ(r.vec2("far", Vec2::Zero()), Vec2(0, 2000));
  EXPECT_EQ(error_of([&] { r.vec2("far", Vec2::Zero(), 1000.0); }),
            "f: key 'far' = [0,2000]: must lie in the world extent |x|, |y| <= 1000 m");
}

TEST(JsonReader, SeedListsAreAnArrayOrACountAndAStart) {
  auto seeds = [](const json& v, long max_count = 100) {
    const json doc = {{"seeds", v}};
    JsonReader r(doc, "", "f", kStrictDialect);
    return r.seed_list("seeds", max_count);
  };
  EXPECT_EQ(*seeds({3, 1}), (std::vector<std::uint64_t>{3, 1}));
  EXPECT_EQ(*seeds({{"count", 3}, {"start", 7}}), (std::vector<std::uint64_t>{7, 8, 9}));
  EXPECT_EQ(*seeds({{"count", 2}}), (std::vector<std::uint64_t>{1, 2}));
  {
    const json doc = json::object();
    JsonReader r(doc, "", "f");
    EXPECT_FALSE(r.seed_list("seeds", 10));
  }
  EXPECT_EQ(error_of([&] { seeds({1, 1}); }), "f: key 'seeds' = [1,1]: seeds must be distinct");
  EXPECT_EQ(error_of([&] { seeds(json::array()); }), "f: key 'seeds' = []: needs at least one seed");
  EXPECT_EQ(error_of([&] { seeds({{"count", 101}}); }), "f: key 'seeds.count' = 101: must be an integer in [1, 100]");
  EXPECT_EQ(error_of([&] { seeds({{"start", 1}}); }), "f: key 'seeds.count' is required (how many seeds)");
  EXPECT_EQ(error_of([&] { seeds({{"count", 1}, {"first", 1}}); }),
            "f: unknown key 'seeds.first' (allowed here: count, start)");
  EXPECT_NE(error_of([&] { seeds({{"count", 3}, {"start", 18446744073709551614ull}}); })
                .find("key 'seeds.start' = 18446744073709551614: start + count - 1 must be <= 2^64 - 1"),
            std::string::npos);
  EXPECT_NE(error_of([&] { seeds({-1}); }).find("element -1: a seed must be an integer"), std::string::npos);
  EXPECT_EQ(error_of([&] { seeds("1-3"); }), "f: key 'seeds' = \"1-3\": must be [seeds...] or {\"count\": N, \"start\": S}");
}

TEST(JsonReader, ShortNumbersAndTheInvalidArgumentBoundary) {
  EXPECT_EQ(short_number(0.05), "0.05");
  EXPECT_EQ(short_number(1e6), "1e+06");
  EXPECT_EQ(short_number(1.0 / 3.0), "0.333333");
  try {
    rethrow_as_invalid_argument([] {
      const json doc = {{"x", true}};
      JsonReader r(doc, "map", "map");
      return r.number("x", 0.0);
    });
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "map: key 'map.x' = true: must be a number");
  }
  EXPECT_EQ(rethrow_as_invalid_argument([] { return 4; }), 4);
}

}  // namespace
}  // namespace flockbox
