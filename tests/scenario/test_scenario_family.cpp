#include "scenario/scenario_family.hpp"

#include <gtest/gtest.h>

#include <set>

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
    EXPECT_TRUE(has(e, "fam.json: unknown key 'families[0].colour' (allowed here: ")) << e;
    EXPECT_TRUE(has(e, "actuation, agents, band")) << e;  // the keys a family may hold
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
    EXPECT_TRUE(has(error_of(doc), "unknown key 'famillies' (allowed here: defaults, description, families, filters, name, seeds)"))
        << error_of(doc);
  }
  {  // a null is the key left out, as family files always read it
    ordered_json f = base;
    f["agents"] = {{"radius", nullptr}};
    EXPECT_EQ(parse_families(one_family(f), "fam.json").families.at(0).agent_radius, FamilyDef{}.agent_radius);
  }
  {
    ordered_json doc = one_family(base);
    doc["seeds"] = {{"count", 2}, {"first", 1}};
    EXPECT_TRUE(has(error_of(doc), "fam.json: unknown key 'seeds.first' (allowed here: count, start)")) << error_of(doc);
    doc["seeds"] = {{"count", 0}};
    EXPECT_TRUE(has(error_of(doc), "fam.json: key 'seeds.count' = 0: must be an integer in [1, 100000]")) << error_of(doc);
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

// ---------------------------------------------------------------- sensing and radio axes

namespace {

const ordered_json kRadioBase = {{"name", "rb"}, {"n", {4, 6}}, {"band", {{"d_r", {0.4, 0.8}}}}};

ordered_json with(ordered_json f, const char* key, const ordered_json& value) {
  f[key] = value;
  return f;
}

FamilyDef family_of(const ordered_json& f) { return parse_families(one_family(f), "fam.json").families.at(0); }

}  // namespace

// The drawn sensing and comm sections are written into the scenario; noise bounds are fractions of the
// drawn d_r; every draw loads.
TEST(ScenarioFamily, SensingAndCommAxesWriteTheDrawnSections) {
  ordered_json f = with(kRadioBase, "sensing",
                        {{"noise_bound", {0.02, 0.05}}, {"bias_bound", 0.01}, {"noise_std", {0.005, 0.01}}, {"hessian_noise", 0.05}});
  f["comm"] = {{"delay_steps", {1, 5}}, {"delay_jitter_steps", {0, 2}}, {"loss", {0.1, 0.3}}};
  const FamilyDef fam = family_of(f);
  std::set<double> d_rs;
  std::set<long> delays;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    json doc = family_scenario(fam, seed);
    const double d_r = doc.at("safety").at("d_r").get<double>();
    d_rs.insert(d_r);
    ASSERT_TRUE(doc.contains("sensing")) << doc.dump();
    const json& s = doc.at("sensing");
    EXPECT_GE(s.at("noise_bound").get<double>(), 0.02 * d_r * (1 - 1e-12));
    EXPECT_LE(s.at("noise_bound").get<double>(), 0.05 * d_r * (1 + 1e-12));
    EXPECT_DOUBLE_EQ(s.at("bias_bound").get<double>(), 0.01 * d_r) << "a constant fraction of the drawn d_r";
    EXPECT_GE(s.at("noise_std").get<double>(), 0.005 * d_r * (1 - 1e-12));
    EXPECT_LE(s.at("noise_std").get<double>(), 0.01 * d_r * (1 + 1e-12));
    EXPECT_DOUBLE_EQ(s.at("hessian_noise").get<double>(), 0.05) << "eta is not scaled";
    ASSERT_TRUE(doc.contains("comm")) << doc.dump();
    const json& c = doc.at("comm");
    const long delay = c.at("delay_steps").get<long>();
    delays.insert(delay);
    EXPECT_GE(delay, 1);
    EXPECT_LE(delay, 5);
    const long jitter = c.value("delay_jitter_steps", 0L);
    EXPECT_GE(jitter, 0);
    EXPECT_LE(jitter, 2);
    EXPECT_GE(c.at("loss").get<double>(), 0.1);
    EXPECT_LE(c.at("loss").get<double>(), 0.3);
    EXPECT_FALSE(c.contains("burst_loss")) << "no burst_length: iid loss";
    doc["safety"]["filter"] = "flockbox";
    const Scenario sc = load_scenario(doc, "generated");
    EXPECT_EQ(sc.sensing.noise_bound, s.at("noise_bound").get<double>());
    EXPECT_EQ(sc.radio.delay_steps, delay);
  }
  EXPECT_GT(d_rs.size(), 1u) << "d_r was not drawn: the scaling is not exercised";
  EXPECT_GT(delays.size(), 1u);
}

// burst_length >= 1: a Gilbert–Elliott burst_loss whose stationary loss p_gb/(p_gb + p_bg) is the asked
// loss, with mean burst length 1/p_bg = burst_length; burst_length 0 is iid loss; (0, 1) is refused.
TEST(ScenarioFamily, BurstLengthGivesBurstLossWithTheAskedMeanLoss) {
  auto check = [](double loss, const ordered_json& burst) {
    const FamilyDef fam = family_of(with(kRadioBase, "comm", {{"loss", loss}, {"burst_length", burst}}));
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE("loss " + std::to_string(loss) + " burst " + burst.dump() + " seed " + std::to_string(seed));
      const json doc = family_scenario(fam, seed);
      ASSERT_TRUE(doc.contains("comm") && doc["comm"].contains("burst_loss")) << doc.dump();
      EXPECT_FALSE(doc["comm"].contains("loss")) << "the loss is all in the bursts";
      const double p_gb = doc["comm"]["burst_loss"]["p_gb"].get<double>(), p_bg = doc["comm"]["burst_loss"]["p_bg"].get<double>();
      const double lo = burst.is_array() ? burst[0].get<double>() : burst.get<double>();
      const double hi = burst.is_array() ? burst[1].get<double>() : burst.get<double>();
      EXPECT_GE(1.0 / p_bg, lo * (1 - 1e-12));
      EXPECT_LE(1.0 / p_bg, hi * (1 + 1e-12));
      EXPECT_NEAR(p_gb / (p_gb + p_bg), loss, 1e-12) << "p_gb " << p_gb << " p_bg " << p_bg;
      (void)load_scenario(doc, "generated");
    }
  };
  check(0.3, {3, 10});
  check(0.1, 1);
  check(0.5, 1);

  const json iid = family_scenario(family_of(with(kRadioBase, "comm", {{"loss", 0.2}, {"burst_length", 0}})), 1);
  EXPECT_EQ(iid.at("comm").at("loss"), 0.2);
  EXPECT_FALSE(iid.at("comm").contains("burst_loss"));
  const std::string e = error_of(one_family(with(kRadioBase, "comm", {{"loss", 0.2}, {"burst_length", 0.5}})));
  EXPECT_TRUE(has(e, "families[0].comm.burst_length") && has(e, "0.5") && has(e, "must be 0 (iid loss) or >= 1 step")) << e;
}

// A loss no chain of that mean burst length can give (loss / (1 − loss) > burst_length: bursts of mean
// length 1 lose at most half the messages) must be refused at parse, not silently drawn at another loss.
// FAILS on 7fa601f: p_gb = loss·p_bg/(1 − loss) is clamped to 1, so loss 0.6, burst_length 1 draws loss 0.5.
TEST(ScenarioFamily, AnUnreachableBurstLossIsRefusedNotDrawnAtAnotherLoss) {
  const ordered_json f = with(kRadioBase, "comm", {{"loss", 0.6}, {"burst_length", 1}});
  const std::string e = error_of(one_family(f));
  if (!e.empty()) {
    EXPECT_TRUE(has(e, "families[0].comm")) << e;
    return;
  }
  const json doc = family_scenario(family_of(f), 1);
  const double p_gb = doc["comm"]["burst_loss"]["p_gb"].get<double>(), p_bg = doc["comm"]["burst_loss"]["p_bg"].get<double>();
  EXPECT_NEAR(p_gb / (p_gb + p_bg), 0.6, 1e-12) << "asked loss 0.6, drawn " << doc["comm"].dump();
}

// A family without the new axes draws what it drew before: the same document as with axes that are all
// zero, and, with comm axes only, the same document less its comm section (the radio draws come last and
// move nothing else). Sensing axes change only the sensing section and the start (its clearance below r
// grows with the noise).
TEST(ScenarioFamily, FilesWithoutTheNewAxesDrawTheSameScenarios) {
  const FamilyDef plain = family_of(kRadioBase);
  ordered_json zero = with(kRadioBase, "sensing", {{"noise_bound", 0}, {"bias_bound", 0}, {"noise_std", 0}, {"hessian_noise", 0}});
  zero["comm"] = {{"delay_steps", 0}, {"delay_jitter_steps", 0}, {"loss", 0}, {"burst_length", 0}};
  const FamilyDef zeros = family_of(zero);
  const FamilyDef radio = family_of(with(kRadioBase, "comm", {{"delay_steps", {1, 5}}, {"loss", {0.1, 0.3}}, {"burst_length", {0, 4}}}));
  const FamilyDef noisy = family_of(with(kRadioBase, "sensing", {{"noise_bound", {0.02, 0.05}}, {"bias_bound", 0.01}}));
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const json a = family_scenario(plain, seed);
    EXPECT_FALSE(a.contains("sensing"));
    EXPECT_FALSE(a.contains("comm"));
    EXPECT_EQ(family_scenario(zeros, seed), a);
    json b = family_scenario(radio, seed);
    ASSERT_TRUE(b.contains("comm"));
    b.erase("comm");
    EXPECT_EQ(b, a);
    json c = family_scenario(noisy, seed);
    ASSERT_TRUE(c.contains("sensing"));
    c.erase("sensing");
    json a2 = a;
    a2["agents"].erase("initial");
    c["agents"].erase("initial");
    EXPECT_EQ(c, a2);
  }
  // The shipped file's pin (SameFamilyAndSeedGiveTheSameScenario) holds the generator to its old draws.
}

// double_doorway: two walls `spacing` m apart across the way, their gaps offset to opposite sides of the line
// (an S-shaped route); every draw loads, and `spacing` is refused for the other wall types.
TEST(ScenarioFamily, DoubleDoorwayDrawsTwoWallsWithGapsOnOppositeSides) {
  const ordered_json f = with(kRadioBase, "clutter",
                              {{"type", "double_doorway"}, {"at", {0.4, 0.5}}, {"width", {1.2, 2.0}}, {"length", 14},
                               {"offset", {1.0, 1.5}}, {"spacing", {1.5, 3.0}}});
  const FamilyDef fam = family_of(f);
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    json doc = family_scenario(fam, seed);
    const json& walls = doc.at("world").at("clutter").at("walls");
    ASSERT_EQ(walls.size(), 2u) << doc.at("world").dump();
    const double g1 = walls[0].at("gaps")[0].at("at").get<double>(), g2 = walls[1].at("gaps")[0].at("at").get<double>();
    EXPECT_NEAR(g1 + g2, 1.0, 1e-12) << "mirrored about the line";
    EXPECT_GT(std::abs(g1 - 0.5), 0.05) << "off the line";
    // The walls are parallel and spacing apart.
    const Vec2 a0(walls[0]["from"][0], walls[0]["from"][1]), b0(walls[0]["to"][0], walls[0]["to"][1]);
    const Vec2 a1(walls[1]["from"][0], walls[1]["from"][1]);
    const Vec2 n = Vec2(-(b0 - a0).y(), (b0 - a0).x()).normalized();
    const double gap = std::abs((a1 - a0).dot(n));
    EXPECT_GE(gap, 1.5 - 1e-9);
    EXPECT_LE(gap, 3.0 + 1e-9);
    doc["safety"]["filter"] = "flockbox";
    (void)load_scenario(doc, "generated");
  }
  ordered_json bad = with(kRadioBase, "clutter", {{"type", "doorway"}, {"spacing", 2.0}});
  EXPECT_TRUE(has(error_of(one_family(bad)), "spacing")) << error_of(one_family(bad));
}
