#include "sim/trace_tables.hpp"

#include <stdexcept>

#include "io/csv.hpp"
#include "sim/trace_recorder.hpp"

namespace flockbox {

namespace fs = std::filesystem;

const char* trace_table_name(TraceTable t) { return t == TraceTable::kAgents ? "agents" : "edges"; }

fs::path trace_h5_path(const fs::path& run_dir) { return run_dir / "trace" / "trace.h5"; }

fs::path trace_csv_path(const fs::path& run_dir, TraceTable t) {
  return run_dir / "trace" / (std::string(trace_table_name(t)) + ".csv");
}

std::vector<Hdf5Column> trace_hdf5_columns(TraceTable t) {
  using T = Hdf5ColumnType;
  const std::string header = t == TraceTable::kAgents ? kAgentsCsvHeader : kEdgesCsvHeader;
  std::vector<Hdf5Column> cols;
  size_t start = 0;
  while (start <= header.size()) {
    const size_t comma = std::min(header.find(',', start), header.size());
    const std::string name = header.substr(start, comma - start);
    T type = T::kDouble;
    if (name == "step" || name == "agent" || name == "i" || name == "j") type = T::kInt64;
    if (name == "n_neighbors" || name == "qp_status" || name == "qp_active" || name == "qp_iters") type = T::kInt32;
    if (name == "role") type = T::kLabel;
    if (name == "active") type = T::kUInt8;
    cols.push_back({name, type});
    start = comma + 1;
  }
  return cols;
}

bool is_hdf5_trace(const fs::path& run_dir) {
  return fs::exists(trace_h5_path(run_dir)) && !fs::exists(trace_csv_path(run_dir, TraceTable::kAgents));
}

bool has_trace(const fs::path& run_dir) {
  return is_hdf5_trace(run_dir) ||
         (fs::exists(trace_csv_path(run_dir, TraceTable::kAgents)) && fs::exists(trace_csv_path(run_dir, TraceTable::kEdges)));
}

std::unique_ptr<TableRowReader> open_trace_table(const fs::path& run_dir, TraceTable t) {
  if (is_hdf5_trace(run_dir)) return std::make_unique<Hdf5TableReader>(trace_h5_path(run_dir), trace_table_name(t));
  return std::make_unique<CsvReader>(trace_csv_path(run_dir, t).string());
}

}  // namespace flockbox
