#include "scenario/memory_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>
#include <vector>

#include "scenario/field_factory.hpp"

namespace flockbox {
namespace {

constexpr double kMb = 1024.0 * 1024.0;

std::string mb(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f MB", x);
  return buf;
}

// Pairs with |g_i - g_j| < r on a uniform grid of cell r (only the count leaves this function, so
// the hash map's order never reaches an output). Stops once `cap` is passed.
long long count_edges(const std::vector<Vec2>& g, double r, long long cap, bool& at_least) {
  at_least = false;
  if (!(r > 0)) return 0;
  // Clamped: a tiny r must not turn p / r into a value no int64 holds (cells that far apart never meet).
  const auto cell = [r](double x) { return static_cast<std::int64_t>(std::clamp(std::floor(x / r), -1e15, 1e15)); };
  const auto key = [&cell](const Vec2& p) { return std::pair{cell(p.x()), cell(p.y())}; };
  const auto pack = [](std::int64_t x, std::int64_t y) { return (static_cast<std::uint64_t>(x) << 32) ^ static_cast<std::uint32_t>(y); };
  std::unordered_map<std::uint64_t, std::vector<int>> cells;
  for (int i = 0; i < static_cast<int>(g.size()); ++i) {
    const auto [cx, cy] = key(g[i]);
    cells[pack(cx, cy)].push_back(i);
  }
  long long edges = 0;
  for (int i = 0; i < static_cast<int>(g.size()); ++i) {
    const auto [cx, cy] = key(g[i]);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells.find(pack(cx + dx, cy + dy));
        if (it == cells.end()) continue;
        for (const int j : it->second)
          if (j > i && (g[j] - g[i]).squaredNorm() < r * r) ++edges;
      }
    if (edges > cap) {
      at_least = true;
      return edges;
    }
  }
  return edges;
}

}  // namespace

MemoryEstimate estimate_memory(const Scenario& s, double limit_mb) {
  MemoryEstimate e;
  const auto n = static_cast<long long>(s.n);
  e.agents_mb = static_cast<double>(n) * kMemoryPerAgentBytes / kMb;
  e.trace_mb = static_cast<double>(n) * kMemoryPerTraceRowBytes / kMb;
  if (s.graph == GraphMode::kComplete) {
    e.edges = n * (n - 1) / 2;
  } else {
    const auto field = make_field(s.field);
    std::vector<Vec2> g;
    g.reserve(s.initial.size());
    for (const InitialAgentState& a : s.initial) g.push_back(field->gradient(a.p));
    const double cap = std::max(0.0, limit_mb) * kMb / kMemoryPerEdgeBytes;
    e.edges = count_edges(g, s.r, static_cast<long long>(std::min(cap, 9e18)), e.edges_at_least);
  }
  e.edges_mb = static_cast<double>(e.edges) * kMemoryPerEdgeBytes / kMb;
  const double d = s.radio.delay_steps, J = s.radio.delay_jitter_steps;
  const bool ideal = d == 0 && J == 0 && s.radio.loss == 0.0 && s.radio.p_gb == 0.0;
  const double per_link = ideal ? 0.0
                                : kMemoryPerRadioLinkBytes + (J > 0 ? 8.0 * (J + 1) : 0.0) +
                                      (s.radio.p_gb > 0.0 ? J + 65.0 : 0.0);
  e.radio_mb = (static_cast<double>(n) * (d + J + 1) * kMemoryPerRadioMessageBytes +
                2.0 * static_cast<double>(e.edges) * per_link) / kMb;
  return e;
}

std::string memory_refusal(const MemoryEstimate& e, long limit_mb) {
  if (e.total_mb() <= static_cast<double>(limit_mb)) return "";
  const double lead = std::max({e.edges_mb, e.agents_mb, e.radio_mb});
  const char* lower = lead == e.radio_mb   ? "comm.delay_steps, comm.delay_jitter_steps or agents.count"
                      : lead == e.edges_mb ? "graph.r or the agents' density"
                                           : "agents.count";
  return std::string(e.edges_at_least ? "needs more than " : "needs about ") + mb(e.total_mb()) +
         " of memory (agents " + mb(e.agents_mb) + ", " + (e.edges_at_least ? "at least " : "") +
         std::to_string(e.edges) + " initial edges " + mb(e.edges_mb) + ", trace rows " + mb(e.trace_mb) +
         ", radio " + mb(e.radio_mb) + "), above memory_limit_mb = " + std::to_string(limit_mb) + ": lower " +
         lower + ", or raise memory_limit_mb if the machine has the memory";
}

}  // namespace flockbox
