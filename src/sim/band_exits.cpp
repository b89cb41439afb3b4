#include "sim/band_exits.hpp"

#include <algorithm>

#include "sim/run_stats.hpp"

namespace flockbox {
namespace {
double mu_of(const Edge& e, std::span<const Vec2> grads) { return (grads[e.j] - grads[e.i]).norm(); }
}  // namespace

void BandExitCounter::lower_exits(std::span<const Edge> edges, std::span<const Vec2> grads, double d_r, RunStats& st) {
  below_next_.clear();
  for (const Edge& e : edges)
    if (mu_of(e, grads) <= d_r) below_next_.push_back(e);
  for (const Edge& e : below_next_) {
    if (std::binary_search(below_.begin(), below_.end(), e)) continue;  // still below: one exit, not one per step
    ++step_.lower;
    ++st.band_exits_lower;
    const auto it = std::lower_bound(initial_.begin(), initial_.end(), e);
    if (it != initial_.end() && *it == e) {
      ++st.initial_band_exits_lower;
      initial_lower_[static_cast<std::size_t>(it - initial_.begin())] = 1;
    }
  }
  std::swap(below_, below_next_);
  st.initial_edges_exited_lower = std::count(initial_lower_.begin(), initial_lower_.end(), 1);
}

void BandExitCounter::start(std::span<const Edge> edges, std::span<const Vec2> grads, double d_r, RunStats& st) {
  initial_.assign(edges.begin(), edges.end());
  initial_lower_.assign(initial_.size(), 0);
  initial_upper_.assign(initial_.size(), 0);
  below_.clear();
  step_ = BandExitStep{};
  st.initial_edges = static_cast<long>(initial_.size());
  lower_exits(edges, grads, d_r, st);
}

const BandExitStep& BandExitCounter::update(std::span<const Edge> edges, std::span<const Edge> broken,
                                            std::span<const Vec2> grads, double r, double d_r, RunStats& st) {
  step_.lower = step_.upper = step_.other_breaks = 0;
  step_.upper_edges.clear();
  for (const Edge& e : broken) {
    if (mu_of(e, grads) >= r) {
      ++step_.upper;
      ++st.band_exits_upper;
      step_.upper_edges.push_back(e);
      const auto it = std::lower_bound(initial_.begin(), initial_.end(), e);
      if (it != initial_.end() && *it == e) {
        ++st.initial_band_exits_upper;
        initial_upper_[static_cast<std::size_t>(it - initial_.begin())] = 1;
      }
    } else {
      ++step_.other_breaks;
      ++st.edges_lost_other;
    }
  }
  st.initial_edges_exited_upper = std::count(initial_upper_.begin(), initial_upper_.end(), 1);
  lower_exits(edges, grads, d_r, st);
  return step_;
}

}  // namespace flockbox
