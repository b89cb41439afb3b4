#pragma once
// The radio between agents (beyond the paper, whose messages are exact and instantaneous). Every agent
// broadcasts its state each step; the message from j to i broadcast at step s arrives at s + d + J_s
// (J_s uniform in {0..J}) unless it is lost (iid with probability `loss`, or while the directed link's
// Gilbert–Elliott chain is in its bad state). The receiver keeps the newest message it got and knows
// its age. Links in range at step 0 hold the step-0 message (the set-up exchange before the run).
// Randomness is counter-based (seed, link, stamp): the outcome does not depend on threads or query order.
// Cost: every stamp's arrival is drawn once per link and kept in a bucket by arrival step until then, so a
// step costs O(1) per queried link (amortized) whatever the jitter and the run's length. Memory: the
// broadcast history n·(d + J + 1)·96 B, and per directed link 8·(J + 1) B of buckets (J > 0) and J + 65 B
// of burst chain (bursts on); scenario/memory_estimate.hpp counts both.
#include <cstdint>
#include <vector>

#include "core/comm_def.hpp"
#include "core/math_types.hpp"

namespace flockbox {


/// What one agent broadcasts (the NeighborMessage fields that come from the sender).
struct Broadcast {
  Vec2 grad = Vec2::Zero();
  Mat2 hess = Mat2::Zero();
  double v = 0.0;
  double theta = 0.0;
  Vec2 flow = Vec2::Zero();  ///< flockbox liveness relays (NeighborMessage::flow, hops)
  int hops = 1 << 20;        ///< NeighborMessage::kNoHops
};

class CommChannel {
 public:
  /// Throws std::invalid_argument for d, J < 0, loss ∉ [0, 1), p_gb, p_bg ∉ [0, 1] or p_bg = 0 with p_gb > 0.
  CommChannel(const CommDef& def, int agents);

  /// True when every message arrives in the step it was sent (no delay, jitter or loss).
  bool ideal() const { return ideal_; }
  /// Long-run fraction of messages lost: 1 − (1 − loss)(1 − π_bad), π_bad = p_gb/(p_gb + p_bg).
  double mean_loss() const;

  /// Step `step`'s broadcasts, one per agent (call once per step, steps 0, 1, 2, ...).
  void broadcast(long step, const std::vector<Broadcast>& sent);
  /// What receiver i holds from sender j at step `step` (after broadcast(step)): the newest message that
  /// has arrived, or null if none has. `age` receives step − stamp. Receivers own their link state: calls
  /// for different i may run on different threads.
  const Broadcast* receive(long step, int i, int j, int& age);

  long sent() const;       ///< messages offered to links (receive() calls that looked at a new stamp)
  long delivered() const;  ///< of them, delivered (not lost)
  /// Arrival draws made so far, all links (the channel's work: one per stamp and link queried in time).
  long arrival_draws() const;

 private:
  struct Link {
    int from = -1;
    long stamp = -1;        // newest stamp received (−1: none)
    Broadcast msg;
    long chain_stamp = -1;  // Gilbert–Elliott: stamps evaluated so far
    bool bad = false;
    std::vector<std::uint8_t> lost_ring;  // (J + 65) the chain's loss of stamp s at s % size (bursts only)
    long offered = 0, arrived = 0;
    long checked = -1;      // newest stamp whose arrival step was drawn
    long queried = -1;      // the step of the last receive()
    long draws = 0;         // arrival draws
    // Stamps drawn but not arrived yet (their arrival is in (queried, queried + J]), bucketed by arrival:
    // due_head[a % (J + 1)] is the slot s % (J + 1) of one stamp s arriving at step a, due_next[that slot]
    // the next one arriving then; −1 ends a bucket. Slots identify stamps: pending stamps lie in
    // [checked − J, checked]. Empty until the first stamp has to wait (never with J = 0).
    std::vector<int> due_head, due_next;
  };
  Link& link(int i, int j);
  bool lost(int i, Link& l, long stamp);
  long arrival(int i, int j, long stamp) const;
  double u01(int i, int j, long stamp, std::uint64_t salt) const;

  CommDef def_;
  bool ideal_ = true;
  int n_ = 0;
  int window_ = 1;                         // d + J + 1 broadcasts kept per agent
  std::vector<std::vector<Broadcast>> history_;  // (agents x window) ring by stamp
  std::vector<Broadcast> initial_;         // (agents) step-0 broadcasts (the set-up exchange)
  long last_step_ = -1;
  std::vector<std::vector<Link>> links_;   // (agents) receiver i's links, sorted by sender
};

}  // namespace flockbox
