#pragma once
// The trace's two tables (agents, edges; columns in docs/outputs.md) in either file format: CSV
// (trace/agents.csv, trace/edges.csv) or HDF5 (trace/trace.h5, datasets /agents and /edges, one compound
// member per CSV column, same names, order and units). Readers open whichever the run folder holds.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "io/hdf5_table.hpp"
#include "io/table_rows.hpp"

namespace flockbox {

enum class TraceTable { kAgents, kEdges };

/// "agents" or "edges": the CSV file's stem and the HDF5 dataset's name.
const char* trace_table_name(TraceTable t);
/// trace/trace.h5 of a run folder.
std::filesystem::path trace_h5_path(const std::filesystem::path& run_dir);
/// trace/<table>.csv of a run folder.
std::filesystem::path trace_csv_path(const std::filesystem::path& run_dir, TraceTable t);
/// The HDF5 columns of a table: the CSV header's names, each with its type (integers as int64 or int32,
/// role as an 8-byte label, active as uint8, every other column a double).
std::vector<Hdf5Column> trace_hdf5_columns(TraceTable t);
/// Whether the run folder holds a complete trace: both CSV files, or trace.h5.
bool has_trace(const std::filesystem::path& run_dir);
/// Whether it is an HDF5 trace (trace.h5 and no agents.csv).
bool is_hdf5_trace(const std::filesystem::path& run_dir);
/// One table of the run folder's trace, row by row (either format). Throws std::runtime_error naming the file.
std::unique_ptr<TableRowReader> open_trace_table(const std::filesystem::path& run_dir, TraceTable t);

}  // namespace flockbox
