#pragma once
// Streams trace/agents.csv and trace/edges.csv (columns in docs/outputs.md), or the same tables as the
// datasets /agents and /edges of trace/trace.h5 (trace_format = "hdf5", sim/trace_tables.hpp). Files are
// written to temporaries and land under their names only in finish(): a killed run leaves no trace that
// looks complete.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "scenario/scenario.hpp"
#include "sim/sim_data.hpp"

namespace flockbox {

class AtomicOutputFile;
class Hdf5TableWriter;

/// FNV-1a 64-bit offset basis (the published constant).
inline constexpr std::uint64_t kFnvOffsetBasis = 14695981039346656037ull;

inline constexpr const char* kAgentsCsvHeader =
    "step,t,agent,role,x,y,theta,v,omega,v_nom,omega_nom,a_nom,a_cmd,omega_cmd,flock_err,n_neighbors,"
    "qp_status,qp_active,qp_iters,min_h,e_io,mu_io,mu_i,mutilde_x,mutilde_y,etilde_x,etilde_y,graddiff_x,graddiff_y,"
    "v_residual";
inline constexpr const char* kEdgesCsvHeader = "step,t,i,j,mu_ij,d_ij,h_ij,gamma_ij,lf_ij,lg_a_ij,lg_w_ij,active";

class TraceRecorder {
 public:
  TraceRecorder(const std::filesystem::path& run_dir, int leader,
                Scenario::TraceFormat format = Scenario::TraceFormat::kCsv);
  ~TraceRecorder();
  void record(const SimData& data);
  /// Renames the temporaries into place. Returns the 64-bit FNV-1a hash of both CSV files' bytes in write
  /// order (headers, then per step its agents rows and its edges rows: docs/outputs.md, trace_hash). An HDF5
  /// trace hashes the CSV text it would have written, so both formats of a run have the same trace_hash.
  std::uint64_t finish();

 private:
  int leader_;
  std::unique_ptr<AtomicOutputFile> agents_, edges_;  // CSV
  std::unique_ptr<Hdf5TableWriter> h5_;                // HDF5 (tables 0: agents, 1: edges)
  std::string buf_;
  std::uint64_t hash_ = kFnvOffsetBasis;
  void flush(AtomicOutputFile* f);
};

std::uint64_t fnv1a(std::uint64_t h, const std::string& bytes);

}  // namespace flockbox
