// TraceRecorder: the documented columns, one row per agent and per directed edge, numbers that
// round-trip exactly, files under their names only after finish(), and a hash that follows the bytes.
#include "sim/trace_recorder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "test_paths.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

namespace {

SimData sample(long step, double scale) {
  SimData d;
  d.step = step;
  d.t = 0.01 * static_cast<double>(step);
  for (int i = 0; i < 3; ++i) {
    AgentData a;
    a.p = Vec2(0.1 * i * scale, -1.0 / 3.0);
    a.theta = 0.7 - i;
    a.v = 1.0 / 7.0 * scale;
    a.omega = -0.25 * i;
    a.omega_cmd = a.omega;
    a.a_cmd = 1e-17 * i;
    a.v_nom = 2.5;
    a.n_neighbors = 2;
    a.qp_status = i;
    a.min_h = 0.125;
    a.grad_diff = Vec2(3.0, -4.0);
    a.v_residual = 1e-15 * i;
    d.agents.push_back(a);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) {
        EdgeData e;
        e.i = i;
        e.j = j;
        e.mu = 0.5 + 0.1 * i + 0.01 * j;
        e.h = -1e-3 * scale;
        e.active = (i + j) % 2 == 0;
        d.directed.push_back(e);
      }
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(TraceRecorder, WritesTheDocumentedColumnsExactly) {
  const fs::path dir = fbtest::scratch_dir("trace_recorder");
  TraceRecorder rec(dir, 0);
  rec.record(sample(0, 1.0));
  rec.record(sample(5, 2.0));
  EXPECT_FALSE(fs::exists(dir / "trace" / "agents.csv"));  // only temporaries until finish()
  rec.finish();
  const CsvTable a = read_csv((dir / "trace" / "agents.csv").string());
  std::string header;
  for (size_t k = 0; k < a.header.size(); ++k) header += (k ? "," : "") + a.header[k];
  EXPECT_EQ(header, kAgentsCsvHeader);
  ASSERT_EQ(a.rows.size(), 6u);
  const SimData d = sample(5, 2.0);
  const auto& row = a.rows[4];  // step 5, agent 1
  EXPECT_EQ(row[static_cast<size_t>(a.column("step"))], "5");
  EXPECT_EQ(row[static_cast<size_t>(a.column("role"))], "follower");
  EXPECT_EQ(a.rows[3][static_cast<size_t>(a.column("role"))], "leader");
  EXPECT_EQ(to_double(row[static_cast<size_t>(a.column("t"))]), d.t);
  EXPECT_EQ(to_double(row[static_cast<size_t>(a.column("y"))]), d.agents[1].p.y());
  EXPECT_EQ(to_double(row[static_cast<size_t>(a.column("v"))]), d.agents[1].v);
  EXPECT_EQ(to_double(row[static_cast<size_t>(a.column("omega"))]), d.agents[1].omega);
  EXPECT_EQ(to_double(row[static_cast<size_t>(a.column("a_cmd"))]), d.agents[1].a_cmd);
  EXPECT_EQ(to_double(row[static_cast<size_t>(a.column("qp_status"))]), 1.0);
  EXPECT_EQ(to_double(row[static_cast<size_t>(a.column("graddiff_y"))]), -4.0);
  EXPECT_EQ(to_double(row[static_cast<size_t>(a.column("v_residual"))]), d.agents[1].v_residual);

  const CsvTable e = read_csv((dir / "trace" / "edges.csv").string());
  std::string eh;
  for (size_t k = 0; k < e.header.size(); ++k) eh += (k ? "," : "") + e.header[k];
  EXPECT_EQ(eh, kEdgesCsvHeader);
  ASSERT_EQ(e.rows.size(), 12u);
  EXPECT_EQ(to_double(e.rows[7][static_cast<size_t>(e.column("mu_ij"))]), d.directed[1].mu);
  EXPECT_EQ(to_double(e.rows[7][static_cast<size_t>(e.column("h_ij"))]), d.directed[1].h);
  EXPECT_EQ(e.rows[7][static_cast<size_t>(e.column("active"))], d.directed[1].active ? "1" : "0");
}

TEST(TraceRecorder, HashFollowsTheBytes) {
  auto run = [](const std::string& name, double scale) {
    const fs::path dir = fbtest::scratch_dir(name);
    TraceRecorder rec(dir, 0);
    rec.record(sample(0, 1.0));
    rec.record(sample(1, scale));
    const std::uint64_t h = rec.finish();
    return std::make_pair(h, slurp(dir / "trace" / "agents.csv") + slurp(dir / "trace" / "edges.csv"));
  };
  const auto a = run("trace_hash_a", 1.0), b = run("trace_hash_b", 1.0), c = run("trace_hash_c", 1.5);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.first, c.first);
  // FNV-1a itself: the published 64-bit test vectors ("" and "a"). The recorder used to start from a
  // mistyped offset basis (1469598103934665603, a digit short), so its "FNV-1a" was not FNV-1a.
  EXPECT_EQ(kFnvOffsetBasis, 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a(kFnvOffsetBasis, "a"), 0xaf63dc4c8601ec8cull);
}

namespace {

// trace_hash recomputed from the two files alone, as docs/outputs.md defines it: FNV-1a 64 over
// agents.csv's header line, edges.csv's header line, then for each recorded step in order that step's
// agents.csv rows followed by its edges.csv rows (each line with its '\n'; rows grouped by `step`).
std::uint64_t trace_hash_from_files(const fs::path& run_dir) {
  auto lines = [](const fs::path& p) {
    std::vector<std::string> out;
    std::ifstream in(p, std::ios::binary);
    for (std::string l; std::getline(in, l);) out.push_back(l + "\n");
    return out;
  };
  auto step_of = [](const std::string& line) { return line.substr(0, line.find(',')); };
  const auto a = lines(run_dir / "trace" / "agents.csv"), e = lines(run_dir / "trace" / "edges.csv");
  std::uint64_t h = fnv1a(fnv1a(kFnvOffsetBasis, a.at(0)), e.at(0));
  std::size_t j = 1;
  for (std::size_t i = 1; i < a.size();) {
    const std::string step = step_of(a[i]);
    for (; i < a.size() && step_of(a[i]) == step; ++i) h = fnv1a(h, a[i]);
    for (; j < e.size() && step_of(e[j]) == step; ++j) h = fnv1a(h, e[j]);
  }
  EXPECT_EQ(j, e.size()) << "every edges.csv row belongs to a step of agents.csv";
  return h;
}

}  // namespace

// Issue 24 item 11: trace_hash can be recomputed from the two trace files (it is not the hash of their
// concatenation: the recorder hashes its write stream, which interleaves the files step by step).
TEST(TraceRecorder, HashIsRecomputedFromTheTwoFiles) {
  const fs::path dir = fbtest::scratch_dir("trace_hash_files");
  TraceRecorder rec(dir, 1);
  rec.record(sample(0, 1.0));
  SimData lonely = sample(3, 2.0);
  lonely.directed.clear();  // a step without edges: no edges.csv rows
  rec.record(lonely);
  rec.record(sample(7, 0.5));
  const std::uint64_t h = rec.finish();
  EXPECT_EQ(trace_hash_from_files(dir), h);
  const std::string both = slurp(dir / "trace" / "agents.csv") + slurp(dir / "trace" / "edges.csv");
  EXPECT_NE(fnv1a(kFnvOffsetBasis, both), h) << "the definition is not the concatenation; docs must say so";
  fs::remove_all(dir);
}
