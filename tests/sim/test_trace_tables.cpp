// trace_tables: the HDF5 columns are the CSV header's (names, order) with their documented types, and a
// run folder's trace is opened in whichever format it holds.
#include "sim/trace_tables.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/trace_recorder.hpp"
#include "test_paths.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

TEST(TraceTables, Hdf5ColumnsAreTheCsvHeaderWithTheirTypes) {
  for (const TraceTable t : {TraceTable::kAgents, TraceTable::kEdges}) {
    std::string names;
    for (const Hdf5Column& c : trace_hdf5_columns(t)) names += (names.empty() ? "" : ",") + c.name;
    EXPECT_EQ(names, t == TraceTable::kAgents ? kAgentsCsvHeader : kEdgesCsvHeader);
  }
  const auto type_of = [](TraceTable t, const std::string& name) {
    for (const Hdf5Column& c : trace_hdf5_columns(t))
      if (c.name == name) return c.type;
    ADD_FAILURE() << name;
    return Hdf5ColumnType::kDouble;
  };
  EXPECT_EQ(type_of(TraceTable::kAgents, "step"), Hdf5ColumnType::kInt64);
  EXPECT_EQ(type_of(TraceTable::kAgents, "agent"), Hdf5ColumnType::kInt64);
  EXPECT_EQ(type_of(TraceTable::kAgents, "role"), Hdf5ColumnType::kLabel);
  EXPECT_EQ(type_of(TraceTable::kAgents, "qp_iters"), Hdf5ColumnType::kInt32);
  EXPECT_EQ(type_of(TraceTable::kAgents, "t"), Hdf5ColumnType::kDouble);
  EXPECT_EQ(type_of(TraceTable::kAgents, "v_residual"), Hdf5ColumnType::kDouble);
  EXPECT_EQ(type_of(TraceTable::kEdges, "j"), Hdf5ColumnType::kInt64);
  EXPECT_EQ(type_of(TraceTable::kEdges, "active"), Hdf5ColumnType::kUInt8);
  EXPECT_EQ(type_of(TraceTable::kEdges, "lg_w_ij"), Hdf5ColumnType::kDouble);
}

TEST(TraceTables, TheFolderSaysWhichFormatIsRead) {
  const fs::path dir = fbtest::scratch_dir("trace_tables");
  EXPECT_FALSE(has_trace(dir));
  EXPECT_THROW(open_trace_table(dir, TraceTable::kAgents), std::runtime_error);
  {
    TraceRecorder rec(dir / "h5", 0, Scenario::TraceFormat::kHdf5);
    rec.finish();
  }
  EXPECT_TRUE(has_trace(dir / "h5"));
  EXPECT_TRUE(is_hdf5_trace(dir / "h5"));
  const auto h = open_trace_table(dir / "h5", TraceTable::kEdges);
  EXPECT_NE(h->source().find("trace.h5:/edges"), std::string::npos) << h->source();
  std::vector<std::string> cells;
  EXPECT_FALSE(h->next(cells));
  {
    TraceRecorder rec(dir / "csv", 0);
    rec.finish();
  }
  EXPECT_TRUE(has_trace(dir / "csv"));
  EXPECT_FALSE(is_hdf5_trace(dir / "csv"));
  EXPECT_EQ(open_trace_table(dir / "csv", TraceTable::kAgents)->source(), trace_csv_path(dir / "csv", TraceTable::kAgents).string());
  fs::remove(trace_csv_path(dir / "csv", TraceTable::kEdges));
  EXPECT_FALSE(has_trace(dir / "csv")) << "agents.csv without edges.csv is no complete trace";
  fs::remove_all(dir);
}
