#include "sim/comm_channel.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>
#include <sstream>
#include <stdexcept>

#include "core/random.hpp"
#include "scenario/memory_estimate.hpp"

namespace flockbox {

static_assert(sizeof(Broadcast) <= kMemoryPerRadioMessageBytes, "the memory estimate counts a broadcast as 96 B");

CommChannel::CommChannel(const CommDef& def, int agents) : def_(def), n_(agents) {
  static_assert(sizeof(Link) <= kMemoryPerRadioLinkBytes, "the memory estimate counts a link's state as 256 B");
  std::ostringstream os;
  os.precision(17);
  if (def.delay_steps < 0) os << "delay_steps=" << def.delay_steps << " < 0; ";
  if (def.delay_jitter_steps < 0) os << "delay_jitter_steps=" << def.delay_jitter_steps << " < 0; ";
  if (!(def.loss >= 0.0 && def.loss < 1.0)) os << "loss=" << def.loss << " not in [0, 1); ";
  if (!(def.p_gb >= 0.0 && def.p_gb <= 1.0)) os << "p_gb=" << def.p_gb << " not in [0, 1]; ";
  if (!(def.p_bg >= 0.0 && def.p_bg <= 1.0)) os << "p_bg=" << def.p_bg << " not in [0, 1]; ";
  if (def.p_gb > 0.0 && !(def.p_bg > 0.0)) os << "p_bg=" << def.p_bg << " must be > 0 when p_gb > 0 (the link would stay bad); ";
  if (agents < 0) os << "agents=" << agents << " < 0; ";
  if (!os.str().empty()) throw std::invalid_argument("CommChannel: " + os.str());
  ideal_ = def.delay_steps == 0 && def.delay_jitter_steps == 0 && def.loss == 0.0 && def.p_gb == 0.0;
  window_ = def.delay_steps + def.delay_jitter_steps + 1;
  history_.assign(static_cast<std::size_t>(agents), std::vector<Broadcast>(static_cast<std::size_t>(window_)));
  initial_.assign(static_cast<std::size_t>(agents), Broadcast{});
  links_.resize(static_cast<std::size_t>(agents));
}

double CommChannel::mean_loss() const {
  const double pi_bad = def_.p_gb > 0.0 ? def_.p_gb / (def_.p_gb + def_.p_bg) : 0.0;
  return 1.0 - (1.0 - def_.loss) * (1.0 - pi_bad);
}

void CommChannel::broadcast(long step, const std::vector<Broadcast>& sent) {
  if (static_cast<int>(sent.size()) != n_ || step != last_step_ + 1)
    throw std::invalid_argument("CommChannel::broadcast: need " + std::to_string(n_) + " broadcasts for step " +
                                std::to_string(last_step_ + 1) + ", got " + std::to_string(sent.size()) + " for step " +
                                std::to_string(step));
  last_step_ = step;
  const std::size_t slot = static_cast<std::size_t>(step % window_);
  for (int j = 0; j < n_; ++j) history_[static_cast<std::size_t>(j)][slot] = sent[static_cast<std::size_t>(j)];
  if (step == 0) initial_ = sent;
}

double CommChannel::u01(int i, int j, long stamp, std::uint64_t salt) const {
  const std::uint64_t link = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) | static_cast<std::uint32_t>(j);
  const std::uint64_t h = splitmix64(def_.seed ^ splitmix64(link) ^ splitmix64(static_cast<std::uint64_t>(stamp) * 4u + salt));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

CommChannel::Link& CommChannel::link(int i, int j) {
  auto& v = links_[static_cast<std::size_t>(i)];
  auto it = std::lower_bound(v.begin(), v.end(), j, [](const Link& l, int k) { return l.from < k; });
  if (it == v.end() || it->from != j) {
    Link l;
    l.from = j;
    it = v.insert(it, l);
  }
  return *it;
}

bool CommChannel::lost(int i, Link& l, long stamp) {
  const int j = l.from;
  bool out = def_.loss > 0.0 && u01(i, j, stamp, 1) < def_.loss;
  if (!(def_.p_gb > 0.0)) return out;
  // The link's Gilbert–Elliott chain, one transition per stamp, its outcomes kept for the J + 65 newest
  // stamps (receive() asks for stamps at most J behind the newest). A long unused gap restarts the chain
  // from its stationary law 64 stamps back (it has mixed by then for any useful p_gb, p_bg).
  const long ring = static_cast<long>(def_.delay_jitter_steps) + 65;
  if (l.lost_ring.empty()) l.lost_ring.assign(static_cast<std::size_t>(ring), 0);
  auto slot = [&](long s) -> std::uint8_t& { return l.lost_ring[static_cast<std::size_t>(s % ring)]; };
  if (stamp > l.chain_stamp) {
    if (stamp - l.chain_stamp > 64) {
      l.chain_stamp = stamp - 64;
      l.bad = u01(i, j, l.chain_stamp, 3) < def_.p_gb / (def_.p_gb + def_.p_bg);
      slot(l.chain_stamp) = l.bad ? 1 : 0;
    }
    while (l.chain_stamp < stamp) {
      ++l.chain_stamp;
      const double u = u01(i, j, l.chain_stamp, 2);
      l.bad = l.bad ? !(u < def_.p_bg) : u < def_.p_gb;
      slot(l.chain_stamp) = l.bad ? 1 : 0;
    }
  }
  const long back = l.chain_stamp - stamp;
  return out || back >= ring || slot(stamp) != 0;
}

long CommChannel::arrival(int i, int j, long stamp) const {
  const long J = def_.delay_jitter_steps;
  const long jitter = J > 0 ? std::min<long>(J, static_cast<long>(u01(i, j, stamp, 0) * static_cast<double>(J + 1))) : 0;
  return stamp + def_.delay_steps + jitter;
}

const Broadcast* CommChannel::receive(long step, int i, int j, int& age) {
  if (ideal_) {
    age = 0;
    return &history_[static_cast<std::size_t>(j)][0];
  }
  Link& l = link(i, j);
  if (step == 0 && l.stamp < 0) {  // the set-up exchange
    l.stamp = 0;
    l.msg = initial_[static_cast<std::size_t>(j)];
  }
  const long d = def_.delay_steps, J = def_.delay_jitter_steps, ring = J + 1;
  // The stamps a receiver still looks at: broadcast at most d + J steps ago (older ones have all arrived,
  // and what they carried is in l.msg if it was newer), at least d ago (none newer can have arrived).
  const long lo = std::max(0L, step - d - J), hi = step - d;
  // (stamp, arrival step) of the stamps arrived by `step` and not looked at yet; per thread (receivers may run
  // on several), reused from call to call.
  thread_local std::vector<std::pair<long, long>> ready;
  ready.clear();
  // 1. Stamps drawn earlier whose arrival step has come (each bucket is emptied once); those fallen out of
  //    the window while the link was not queried are dropped, as they were never looked at.
  if (!l.due_head.empty() && l.queried >= 0)
    for (long a = l.queried + 1; a <= std::min(step, l.queried + J); ++a)
      for (int k = std::exchange(l.due_head[static_cast<std::size_t>(a % ring)], -1); k >= 0;
           k = l.due_next[static_cast<std::size_t>(k)]) {
        const long s = l.checked - (l.checked - k) % ring;
        if (s >= lo) ready.emplace_back(s, a);
      }
  // 2. Stamps new to the window: draw each one's arrival once; it is ready now or waits in its bucket.
  for (long s = std::max(l.checked + 1, lo); s <= hi; ++s) {
    ++l.draws;
    const long a = arrival(i, j, s);
    if (a <= step) {
      ready.emplace_back(s, a);
      continue;
    }
    if (l.due_head.empty()) l.due_head.assign(static_cast<std::size_t>(ring), -1), l.due_next.assign(static_cast<std::size_t>(ring), -1);
    const auto slot = static_cast<int>(s % ring);
    l.due_next[static_cast<std::size_t>(slot)] = std::exchange(l.due_head[static_cast<std::size_t>(a % ring)], slot);
  }
  l.checked = std::max(l.checked, hi);
  l.queried = step;
  // 3. Newest first, as the burst chain is advanced by the newest stamp it is asked about (older stamps are
  //    looked up in its ring): the same outcomes as looking at every stamp of the window every step.
  std::sort(ready.begin(), ready.end(), std::greater<>());
  for (const auto& [s, a] : ready) {
    const bool gone = lost(i, l, s);
    if (a == step) {
      ++l.offered;
      if (!gone) ++l.arrived;
    }
    if (!gone && s > l.stamp) {
      l.stamp = s;
      l.msg = history_[static_cast<std::size_t>(j)][static_cast<std::size_t>(s % window_)];
    }
  }
  if (l.stamp < 0) return nullptr;
  age = static_cast<int>(step - l.stamp);
  return &l.msg;
}

long CommChannel::sent() const {
  long k = 0;
  for (const auto& v : links_)
    for (const Link& l : v) k += l.offered;
  return k;
}

long CommChannel::arrival_draws() const {
  long k = 0;
  for (const auto& v : links_)
    for (const Link& l : v) k += l.draws;
  return k;
}

long CommChannel::delivered() const {
  long k = 0;
  for (const auto& v : links_)
    for (const Link& l : v) k += l.arrived;
  return k;
}

}  // namespace flockbox
