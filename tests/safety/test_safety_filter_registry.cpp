// The registry of safety filters: names in registration order, construction by name, and the one-line
// error for an unknown name that lists every registered filter.
#include "safety/safety_filter_registry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace flockbox {
namespace {

TEST(SafetyFilterRegistry, ListsTheShippedFiltersOffFirst) {
  const auto& names = safety_filter_names();
  ASSERT_GE(names.size(), 3u);
  EXPECT_EQ(names.front(), "off");
  for (const char* n : {"off", "paper", "flockbox"}) {
    EXPECT_TRUE(is_safety_filter(n)) << n;
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  EXPECT_FALSE(is_safety_filter("Paper"));
  EXPECT_FALSE(is_safety_filter(""));
}

TEST(SafetyFilterRegistry, BuildsEveryRegisteredFilter) {
  SafetyFilterDef def = DefaultSafetyFilterDef();
  def.agents = 3;
  for (const std::string& n : safety_filter_names()) {
    const auto f = make_safety_filter(n, def);
    ASSERT_NE(f, nullptr) << n;
    // Only "off" passes the nominal speed through; every filter with v as a state bounds its inputs.
    EXPECT_EQ(f->kinematic(), n == "off") << n;
    EXPECT_EQ(f->bounded_inputs(), !f->kinematic()) << n;
  }
}

TEST(SafetyFilterRegistry, UnknownNameNamesTheValueAndTheList) {
  try {
    make_safety_filter("flockbx", DefaultSafetyFilterDef());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("\"flockbx\""), std::string::npos) << m;
    for (const std::string& n : safety_filter_names()) EXPECT_NE(m.find("\"" + n + "\""), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace flockbox
