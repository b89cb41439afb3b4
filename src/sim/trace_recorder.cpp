#include "sim/trace_recorder.hpp"

#include "io/atomic_file.hpp"
#include "io/csv.hpp"

namespace flockbox {

std::uint64_t fnv1a(std::uint64_t h, const std::string& bytes) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

TraceRecorder::TraceRecorder(const std::filesystem::path& run_dir, int leader)
    : leader_(leader),
      agents_(std::make_unique<AtomicOutputFile>(run_dir / "trace" / "agents.csv")),
      edges_(std::make_unique<AtomicOutputFile>(run_dir / "trace" / "edges.csv")) {
  buf_ = std::string(kAgentsCsvHeader) + "\n";
  flush(*agents_);
  buf_ = std::string(kEdgesCsvHeader) + "\n";
  flush(*edges_);
}

TraceRecorder::~TraceRecorder() = default;

void TraceRecorder::flush(AtomicOutputFile& f) {
  hash_ = fnv1a(hash_, buf_);
  f.write(buf_);
  buf_.clear();
}

void TraceRecorder::record(const SimData& d) {
  const auto sep = [this] { buf_ += ','; };
  for (size_t i = 0; i < d.agents.size(); ++i) {
    const AgentData& a = d.agents[i];
    append_number(buf_, static_cast<long long>(d.step)); sep();
    append_number(buf_, d.t); sep();
    append_number(buf_, static_cast<long long>(i)); sep();
    buf_ += static_cast<int>(i) == leader_ ? "leader" : "follower"; sep();
    for (double x : {a.p.x(), a.p.y(), a.theta, a.v, a.omega, a.v_nom, a.omega_nom, a.a_nom, a.a_cmd, a.omega_cmd,
                     a.flock_err}) {
      append_number(buf_, x);
      sep();
    }
    for (int x : {a.n_neighbors, a.qp_status, a.qp_active, a.qp_iters}) {
      append_number(buf_, static_cast<long long>(x));
      sep();
    }
    const double tail[] = {a.min_h, a.e_io, a.mu_io, a.mu_i, a.mu_tilde.x(), a.mu_tilde.y(), a.e_tilde.x(),
                           a.e_tilde.y(), a.grad_diff.x(), a.grad_diff.y(), a.v_residual};
    for (size_t k = 0; k < std::size(tail); ++k) {
      append_number(buf_, tail[k]);
      buf_ += k + 1 < std::size(tail) ? ',' : '\n';
    }
  }
  flush(*agents_);
  for (const EdgeData& e : d.directed) {
    append_number(buf_, static_cast<long long>(d.step)); sep();
    append_number(buf_, d.t); sep();
    append_number(buf_, static_cast<long long>(e.i)); sep();
    append_number(buf_, static_cast<long long>(e.j)); sep();
    for (double x : {e.mu, e.d, e.h, e.gamma, e.lf, e.lg_a, e.lg_w}) {
      append_number(buf_, x);
      sep();
    }
    buf_ += e.active ? "1\n" : "0\n";
  }
  flush(*edges_);
}

std::uint64_t TraceRecorder::finish() {
  agents_->commit();
  edges_->commit();
  return hash_;
}

}  // namespace flockbox
