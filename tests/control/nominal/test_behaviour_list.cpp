// The nominal behaviour list (control/nominal/behaviour_list.cpp): every option is one entry with a stated
// way of combining, the order is the documented one, and switching a behaviour off removes exactly its effect.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

std::vector<std::string> names() {
  std::vector<std::string> out;
  for (const Behaviour* b : nominal_behaviours()) out.push_back(b->name);
  return out;
}

TEST(BehaviourList, TheOrderIsTheDocumentedOne) {
  const std::vector<std::string> want = {"leader_newton",  "boundary_following", "leader_backtrack", "hop_relay",     "flock_spacing",
                                         "band_restoring", "right_of_way",       "trail_following", "leader_pacing",
                                         "obstacle_detour", "deadlock_escape"};
  EXPECT_EQ(names(), want);
}

TEST(BehaviourList, ReplacingBehavioursComeBeforeAddedTermsCapsAndPerturbations) {
  int last_replace = -1, first_other = 1 << 20, k = 0;
  for (const Behaviour* b : nominal_behaviours()) {
    if (b->combine == Combine::kReplace) last_replace = k;
    if (b->combine == Combine::kAdd || b->combine == Combine::kCap || b->combine == Combine::kPerturb)
      first_other = std::min(first_other, k);
    ++k;
  }
  EXPECT_LT(last_replace, first_other);
  EXPECT_EQ(nominal_behaviours().back()->combine, Combine::kPerturb);  // the escape sees the final command
}

TEST(BehaviourList, EachSwitchEnablesOnlyItsBehaviour) {
  // Every option off but one: exactly that behaviour (plus the always-on hop relay) is enabled.
  const std::vector<std::pair<std::string, bool LivenessOptions::*>> switches = {
      {"leader_newton", &LivenessOptions::leader_newton},   {"boundary_following", &LivenessOptions::boundary_following},
      {"flock_spacing", &LivenessOptions::flock_spacing},   {"band_restoring", &LivenessOptions::band_restoring},
      {"right_of_way", &LivenessOptions::right_of_way},     {"trail_following", &LivenessOptions::trail_following},
      {"leader_pacing", &LivenessOptions::leader_pacing},   {"obstacle_detour", &LivenessOptions::obstacle_detour},
      {"deadlock_escape", &LivenessOptions::deadlock_escape}, {"leader_backtrack", &LivenessOptions::leader_backtrack}};
  for (const auto& [name, member] : switches) {
    LivenessOptions o;
    for (const auto& s : switches) o.*(s.second) = false;
    o.*member = true;
    std::vector<std::string> on;
    for (const Behaviour* b : nominal_behaviours())
      if (b->enabled(o)) on.push_back(b->name);
    // The leader's replacing behaviours come before the hop relay.
    const bool before = name == "leader_newton" || name == "boundary_following" || name == "leader_backtrack";
    EXPECT_EQ(on, (std::vector<std::string>{before ? name : "hop_relay", before ? "hop_relay" : name}))
        << name;
  }
}

TEST(BehaviourList, CombineNamesAreDistinct) {
  const std::vector<Combine> all = {Combine::kReplace, Combine::kAdd, Combine::kCap, Combine::kRotate, Combine::kPerturb,
                                    Combine::kMessage};
  std::vector<std::string> n;
  for (Combine c : all) n.push_back(combine_name(c));
  std::sort(n.begin(), n.end());
  EXPECT_EQ(std::unique(n.begin(), n.end()), n.end());
}

}  // namespace
}  // namespace flockbox
