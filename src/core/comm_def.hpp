#pragma once
// The radio's parameters (sim/comm_channel.hpp is the radio). Plain data below every layer, so the
// scenario holds it as it is and the filter's robust rows can tell an ideal radio from another.
#include <cstdint>

namespace flockbox {

struct CommDef {
  int delay_steps = 0;         ///< d ≥ 0: every message is at least d steps old
  int delay_jitter_steps = 0;  ///< J ≥ 0: an extra delay uniform in {0..J} per message
  double loss = 0.0;           ///< iid probability that a message is lost, [0, 1)
  double p_gb = 0.0;           ///< Gilbert–Elliott: P(good → bad) per step and directed link; 0 = no bursts
  double p_bg = 1.0;           ///< Gilbert–Elliott: P(bad → good); the bad state loses every message
  std::uint64_t seed = 7;
};

/// The ideal radio: every message arrives in the step it was sent.
inline CommDef DefaultCommDef() { return CommDef{}; }

}  // namespace flockbox
