#include "sim/trace_recorder.hpp"

#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "io/hdf5_table.hpp"
#include "sim/trace_tables.hpp"

namespace flockbox {

std::uint64_t fnv1a(std::uint64_t h, const std::string& bytes) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

TraceRecorder::TraceRecorder(const std::filesystem::path& run_dir, int leader, Scenario::TraceFormat format)
    : leader_(leader) {
  if (format == Scenario::TraceFormat::kHdf5) {
    h5_ = std::make_unique<Hdf5TableWriter>(trace_h5_path(run_dir));
    h5_->add_table("agents", trace_hdf5_columns(TraceTable::kAgents));
    h5_->add_table("edges", trace_hdf5_columns(TraceTable::kEdges));
  } else {
    agents_ = std::make_unique<AtomicOutputFile>(trace_csv_path(run_dir, TraceTable::kAgents));
    edges_ = std::make_unique<AtomicOutputFile>(trace_csv_path(run_dir, TraceTable::kEdges));
  }
  buf_ = std::string(kAgentsCsvHeader) + "\n";
  flush(agents_.get());
  buf_ = std::string(kEdgesCsvHeader) + "\n";
  flush(edges_.get());
}

TraceRecorder::~TraceRecorder() = default;

void TraceRecorder::flush(AtomicOutputFile* f) {
  hash_ = fnv1a(hash_, buf_);
  if (f) f->write(buf_);
  buf_.clear();
}

void TraceRecorder::record(const SimData& d) {
  // Each cell goes to the CSV text (written, or only hashed) and, for an HDF5 trace, to its table.
  Hdf5TableWriter* h5 = h5_.get();
  int table = 0;  // 0: agents, 1: edges
  const auto real = [&](double x, char end = ',') {
    append_number(buf_, x);
    buf_ += end;
    if (h5) h5->put_real(table, x);
  };
  const auto integer = [&](long long x, char end = ',') {
    append_number(buf_, x);
    buf_ += end;
    if (h5) h5->put_int(table, x);
  };
  for (size_t i = 0; i < d.agents.size(); ++i) {
    const AgentData& a = d.agents[i];
    integer(static_cast<long long>(d.step));
    real(d.t);
    integer(static_cast<long long>(i));
    const char* role = static_cast<int>(i) == leader_ ? "leader" : "follower";
    buf_ += role;
    buf_ += ',';
    if (h5) h5->put_label(table, role);
    for (double x : {a.p.x(), a.p.y(), a.theta, a.v, a.omega, a.v_nom, a.omega_nom, a.a_nom, a.a_cmd, a.omega_cmd,
                     a.flock_err})
      real(x);
    for (int x : {a.n_neighbors, a.qp_status, a.qp_active, a.qp_iters}) integer(static_cast<long long>(x));
    const double tail[] = {a.min_h, a.e_io, a.mu_io, a.mu_i, a.mu_tilde.x(), a.mu_tilde.y(), a.e_tilde.x(),
                           a.e_tilde.y(), a.grad_diff.x(), a.grad_diff.y(), a.v_residual};
    for (size_t k = 0; k < std::size(tail); ++k) real(tail[k], k + 1 < std::size(tail) ? ',' : '\n');
  }
  flush(agents_.get());
  table = 1;
  for (const EdgeData& e : d.directed) {
    integer(static_cast<long long>(d.step));
    real(d.t);
    integer(static_cast<long long>(e.i));
    integer(static_cast<long long>(e.j));
    for (double x : {e.mu, e.d, e.h, e.gamma, e.lf, e.lg_a, e.lg_w}) real(x);
    integer(e.active ? 1 : 0, '\n');
  }
  flush(edges_.get());
}

std::uint64_t TraceRecorder::finish() {
  if (h5_) h5_->commit();
  if (agents_) agents_->commit();
  if (edges_) edges_->commit();
  return hash_;
}

}  // namespace flockbox
