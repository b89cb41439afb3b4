#include "scenario/scenario_family.hpp"

#include <gtest/gtest.h>

#include "field/signal_field.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/json_input.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"
#include "test_paths.hpp"

using namespace flockbox;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

FamilySet quick() { return load_families((fbtest::source_dir() / "assets/families/mission_quick.json").string()); }

std::string error_of(const ordered_json& doc) {
  try {
    (void)parse_families(doc, "fam.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

ordered_json one_family(const ordered_json& family) {
  return ordered_json{{"name", "t"}, {"seeds", {1}}, {"families", ordered_json::array({family})}};
}

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// The shipped quick family file as a document, to vary its top-level keys.
ordered_json quick_doc_for_seeds() {
  return parse_ordered_json_bounded(
      read_json_file_text((fbtest::source_dir() / "assets/families/mission_quick.json").string(), "family file"),
      "fam.json");
}

}  // namespace

// Same family and seed, same document; the hash pins the generator (change it only on purpose).
TEST(ScenarioFamily, SameFamilyAndSeedGiveTheSameScenario) {
  const FamilySet set = quick();
  ASSERT_EQ(set.families.size(), 2u);
  const json a = family_scenario(set.families[0], 1), b = family_scenario(set.families[0], 1);
  EXPECT_EQ(a, b);
  EXPECT_NE(scenario_hash(a), scenario_hash(family_scenario(set.families[0], 2)));
  EXPECT_NE(scenario_hash(a), scenario_hash(family_scenario(set.families[1], 1)));
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(scenario_hash(a)));
  EXPECT_EQ(std::string(hex), "33fac228b4904ffd") << a.dump();
}

// Every filter gets the same start and the same obstacles from the same document.
TEST(ScenarioFamily, EveryFilterStartsFromTheSameState) {
  const FamilySet set = quick();
  for (const auto& f : set.families) {
    json doc = family_scenario(f, 3);
    std::vector<Scenario> loaded;
    for (const char* filt : {"off", "paper", "flockbox"}) {
      doc["safety"]["filter"] = filt;
      loaded.push_back(load_scenario(doc, f.name));
    }
    for (std::size_t k = 1; k < loaded.size(); ++k) {
      ASSERT_EQ(loaded[k].initial.size(), loaded[0].initial.size());
      for (std::size_t i = 0; i < loaded[0].initial.size(); ++i) {
        EXPECT_EQ(loaded[k].initial[i].p, loaded[0].initial[i].p);
        EXPECT_EQ(loaded[k].initial[i].theta, loaded[0].initial[i].theta);
      }
      ASSERT_EQ(loaded[k].obstacles.size(), loaded[0].obstacles.size());
      for (std::size_t o = 0; o < loaded[0].obstacles.size(); ++o)
        EXPECT_EQ(loaded[k].obstacles[o].center, loaded[0].obstacles[o].center);
    }
  }
}

// Property: over many seeds every draw loads, keeps n, the law and actuation in the stated sets and
// satisfies r > d* > d_r >= 2·radius·A (the radius rule) with A the loaded field's curvature bound.
TEST(ScenarioFamily, EveryDrawSatisfiesTheRadiusRuleAndTheRanges) {
  const FamilySet set = load_families((fbtest::source_dir() / "assets/families/mission.json").string());
  ASSERT_GE(set.families.size(), 8u);
  bool saw_clutter = false, saw_large = false;
  for (const auto& f : set.families)
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      SCOPED_TRACE(f.name + " seed " + std::to_string(seed));
      json doc = family_scenario(f, seed);
      doc["safety"]["filter"] = "flockbox";
      const Scenario s = load_scenario(doc, f.name);
      EXPECT_GE(s.n, f.n_lo);
      EXPECT_LE(s.n, f.n_hi);
      saw_large = saw_large || s.n >= 30;
      saw_clutter = saw_clutter || !s.obstacles.empty();
      const double A = make_field(s.field)->curvature_upper();
      EXPECT_GE(s.safety.d_r, 2.0 * s.radius * A * (1 - 1e-12));
      EXPECT_LE(s.safety.d_r, f.d_r.hi);
      EXPECT_GT(s.d_star, s.safety.d_r);
      EXPECT_GT(s.r, s.d_star);
      for (const auto& w : scenario_warnings(s)) EXPECT_FALSE(has(w, "radius rule")) << w;
    }
  EXPECT_TRUE(saw_clutter);
  EXPECT_TRUE(saw_large);
}

TEST(ScenarioFamily, BadInputNamesKeyValueAndRule) {
  const ordered_json base = {{"name", "f"}, {"n", {4, 6}}};
  {
    ordered_json f = base;
    f["colour"] = "red";
    const std::string e = error_of(one_family(f));
    EXPECT_TRUE(has(e, "key 'families[0].colour' = \"red\": unknown key")) << e;
  }
  {
    ordered_json f = base;
    f["band"] = {{"d_r", {0.05, 0.1}}};  // radius 0.1, A >= 1: needs d_r >= 0.2
    const std::string e = error_of(one_family(f));
    EXPECT_TRUE(has(e, "key 'families[0].band.d_r' = [0.05,0.1]: breaks the radius rule")) << e;
    EXPECT_TRUE(has(e, "for every draw")) << e;
  }
  {
    ordered_json f = base;
    f["band"] = {{"c1", {0.8, 1.5}}};
    const std::string e = error_of(one_family(f));
    EXPECT_TRUE(has(e, "key 'families[0].band.c1' = [0.8,1.5]: must lie in (1,")) << e;
  }
  {
    ordered_json f = base;
    f["n"] = {6, 4};
    EXPECT_TRUE(has(error_of(one_family(f)), "lo <= hi"));
  }
  {
    ordered_json f = base;
    f["law"] = {"orientation_free", "swarm"};
    EXPECT_TRUE(has(error_of(one_family(f)), "key 'families[0].law'"));
  }
  {
    ordered_json f = base;
    f["field"] = {{"type", "quadratic"}, {"ridges", 2}};
    EXPECT_TRUE(has(error_of(one_family(f)), "applies to field type \"log_cosh\" only"));
  }
  {
    ordered_json doc = one_family(base);
    doc["famillies"] = json::array();
    EXPECT_TRUE(has(error_of(doc), "key 'famillies' = []: unknown key"));
  }
  {  // an override the loader refuses is found at load, not in the middle of an evaluation
    ordered_json f = base;
    f["overrides"] = {{"safety.epsilon", -1}};
    const std::string e = error_of(one_family(f));
    EXPECT_TRUE(has(e, "safety.epsilon")) << e;
  }
}

TEST(ScenarioFamily, SeedLists) {
  EXPECT_EQ(parse_seed_list("1-3,7", "--seeds"), (std::vector<std::uint64_t>{1, 2, 3, 7}));
  EXPECT_EQ(parse_seed_list("5", "--seeds"), (std::vector<std::uint64_t>{5}));
  for (const char* bad : {"", "3-1", "a", "1,,2", "1-2,2", "-4"}) EXPECT_THROW(parse_seed_list(bad, "--seeds"), ScenarioError) << bad;
}

TEST(ScenarioFamily, SeedsAndNamesAreCheckedWithoutWrapping) {
  ordered_json doc = quick_doc_for_seeds();
  doc["seeds"] = {9223372036854775808ull};  // read as a negative long long before
  EXPECT_EQ(parse_families(doc, "fam.json").seeds.front(), 9223372036854775808ull);
  doc["seeds"] = {{"count", 3}, {"start", 18446744073709551614ull}};
  EXPECT_TRUE(has(error_of(doc), "2^64 - 1")) << error_of(doc);
  doc["seeds"] = {1};
  doc["name"] = "x';touch INJECTED;'";
  EXPECT_TRUE(has(error_of(doc), "[A-Za-z0-9_.-]")) << error_of(doc);
}
