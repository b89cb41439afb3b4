// load_recorded_run: the trace read back is the simulated data, bit for bit (shortest round-trip
// numbers), and a folder that is not a complete run is refused with its name.
#include "viz/recorded_run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "viz_fixture.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

namespace {
std::vector<std::string> read_lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> ls;
  for (std::string l; std::getline(in, l);) ls.push_back(l);
  return ls;
}
void write_lines(const fs::path& p, const std::vector<std::string>& ls) {
  std::ofstream out(p, std::ios::trunc);
  for (const auto& l : ls) out << l << "\n";
}
// check_recorded_trace's message for the run folder, or "" when it accepts the trace.
std::string refusal_of(const fs::path& dir) {
  try {
    viz::check_recorded_trace(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RecordedRun, ReadsBackExactlyWhatWasSimulated) {
  const fbtest::RecordedFixture f = fbtest::recorded_default("recorded_run");
  const viz::RecordedRun run = viz::load_recorded_run(f.dir);
  EXPECT_EQ(run.scenario.name, "default");
  ASSERT_EQ(run.steps.size(), f.live.size());
  ASSERT_EQ(run.steps.size(), 7u);  // steps 0, 10, …, 50 and the last, 59
  EXPECT_EQ(run.steps.back().step, 59);
  for (size_t k = 0; k < run.steps.size(); ++k) {
    const viz::RecordedStep& r = run.steps[k];
    const SimData& d = f.live[k];
    EXPECT_EQ(r.step, d.step);
    EXPECT_EQ(r.t, d.t);
    ASSERT_EQ(r.p.size(), d.agents.size());
    for (size_t i = 0; i < d.agents.size(); ++i) {
      const AgentData& a = d.agents[i];
      EXPECT_EQ(r.p[i].x(), a.p.x());
      EXPECT_EQ(r.p[i].y(), a.p.y());
      EXPECT_EQ(r.theta[i], a.theta);
      EXPECT_EQ(r.v[i], a.v);
      EXPECT_EQ(r.a_cmd[i], a.a_cmd);
      EXPECT_EQ(r.omega_cmd[i], a.omega_cmd);
      EXPECT_EQ(r.min_h[i], a.min_h);
      EXPECT_EQ(r.grad_diff[i].x(), a.grad_diff.x());
    }
    ASSERT_EQ(r.edges.size(), d.directed.size());
    for (size_t e = 0; e < d.directed.size(); ++e) {
      EXPECT_EQ(r.edges[e].i, d.directed[e].i);
      EXPECT_EQ(r.edges[e].j, d.directed[e].j);
      EXPECT_EQ(r.edges[e].mu, d.directed[e].mu);
      EXPECT_EQ(r.edges[e].h, d.directed[e].h);
      EXPECT_EQ(r.edges[e].active, d.directed[e].active);
    }
  }
}

namespace {
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) { return same_bits(x, y); });
}
bool same_bits(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](const Vec2& x, const Vec2& y) {
           return same_bits(x.x(), y.x()) && same_bits(x.y(), y.y());
         });
}
}  // namespace

// Issue 33: an HDF5 trace (trace/trace.h5) reads back as its CSV twin, every recorded field bit for bit, and
// its first passes (check_recorded_trace, read_recorded_extent) give the same camera box and last step.
TEST(RecordedRun, AnHdf5TraceReadsBackAsItsCsvTwin) {
  const fbtest::RecordedFixture c = fbtest::recorded_default("recorded_csv");
  const fbtest::RecordedFixture h = fbtest::recorded_default("recorded_h5", 60, 10, "hdf5");
  ASSERT_TRUE(fs::exists(h.dir / "trace" / "trace.h5"));
  ASSERT_FALSE(fs::exists(h.dir / "trace" / "agents.csv"));
  const viz::RecordedRun rc = viz::load_recorded_run(c.dir), rh = viz::load_recorded_run(h.dir);
  ASSERT_EQ(rh.steps.size(), rc.steps.size());
  ASSERT_EQ(rh.steps.size(), 7u);
  for (size_t k = 0; k < rc.steps.size(); ++k) {
    const viz::RecordedStep &a = rc.steps[k], &b = rh.steps[k];
    SCOPED_TRACE("step " + std::to_string(a.step));
    EXPECT_EQ(a.step, b.step);
    EXPECT_TRUE(same_bits(a.t, b.t));
    EXPECT_TRUE(same_bits(a.p, b.p));
    EXPECT_TRUE(same_bits(a.grad_diff, b.grad_diff));
    EXPECT_TRUE(same_bits(a.mu_tilde, b.mu_tilde));
    for (auto m : {&viz::RecordedStep::theta, &viz::RecordedStep::v, &viz::RecordedStep::a_cmd, &viz::RecordedStep::omega_cmd,
                   &viz::RecordedStep::flock_err, &viz::RecordedStep::min_h, &viz::RecordedStep::e_io,
                   &viz::RecordedStep::mu_io, &viz::RecordedStep::mu_i})
      EXPECT_TRUE(same_bits(a.*m, b.*m));
    ASSERT_EQ(a.edges.size(), b.edges.size());
    for (size_t e = 0; e < a.edges.size(); ++e) {
      EXPECT_EQ(a.edges[e].i, b.edges[e].i);
      EXPECT_EQ(a.edges[e].j, b.edges[e].j);
      EXPECT_TRUE(same_bits(a.edges[e].mu, b.edges[e].mu) && same_bits(a.edges[e].d, b.edges[e].d) &&
                  same_bits(a.edges[e].h, b.edges[e].h) && same_bits(a.edges[e].gamma, b.edges[e].gamma));
      EXPECT_EQ(a.edges[e].active, b.edges[e].active);
    }
  }
  for (const auto& ext : {viz::check_recorded_trace(h.dir), viz::read_recorded_extent(h.dir)}) {
    const viz::RecordedExtent want = viz::check_recorded_trace(c.dir);
    EXPECT_EQ(ext.last_step, want.last_step);
    ASSERT_TRUE(ext.box && want.box);
    EXPECT_TRUE(same_bits({ext.box->first, ext.box->second}, {want.box->first, want.box->second}));
  }
  // A cut file is refused naming it.
  const fs::path h5 = h.dir / "trace" / "trace.h5";
  fs::resize_file(h5, fs::file_size(h5) / 2);
  const std::string why = refusal_of(h.dir);
  EXPECT_NE(why.find("trace.h5"), std::string::npos) << why;
}

TEST(RecordedRun, RefusesIncompleteFolders) {
  const fs::path empty = fbtest::scratch_dir("recorded_run_empty");
  try {
    viz::load_recorded_run(empty);
    FAIL() << "did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is not a run folder"), std::string::npos) << e.what();
  }
  const fbtest::RecordedFixture f = fbtest::recorded_default("recorded_run_cut", 20, 10);
  fs::remove(f.dir / "trace" / "edges.csv");
  EXPECT_THROW(viz::load_recorded_run(f.dir), std::runtime_error);
  // A trace whose rows are not a whole number of steps.
  const fbtest::RecordedFixture g = fbtest::recorded_default("recorded_run_rows", 20, 10);
  { std::ofstream(g.dir / "trace" / "agents.csv", std::ios::app) << "99,0.99,0,leader,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n"; }
  try {
    viz::load_recorded_run(g.dir);
    FAIL() << "did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a multiple of n = 8"), std::string::npos) << e.what();
  }
}

TEST(RecordedRun, ExtentIsTheBoundingBoxOfEveryRecordedPosition) {
  const fbtest::RecordedFixture f = fbtest::recorded_default("recorded_run_extent", 40, 10);
  const viz::RecordedRun run = viz::load_recorded_run(f.dir);
  const viz::RecordedExtent ext = viz::check_recorded_trace(f.dir);
  ASSERT_TRUE(ext.box.has_value());
  const viz::RecordedExtent quick = viz::read_recorded_extent(f.dir);  // the cheap pass finds the same
  EXPECT_EQ(quick.box, ext.box);
  EXPECT_EQ(quick.last_step, ext.last_step);
  Vec2 lo = run.steps[0].p[0], hi = lo;
  for (const auto& st : run.steps)
    for (const auto& p : st.p) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  EXPECT_EQ(ext.box->first, lo);
  EXPECT_EQ(ext.box->second, hi);
  EXPECT_EQ(ext.last_step, run.steps.back().step);
  // An edge row of a step agents.csv does not have is refused while streaming too.
  { std::ofstream(f.dir / "trace" / "edges.csv", std::ios::app) << "999,9.99,0,1,1,1,1,1,0,0,0,0\n"; }
  viz::RecordedStepReader reader(f.dir);
  viz::RecordedStep st;
  try {
    while (reader.next(st)) {
    }
    FAIL() << "did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("step 999 is not in agents.csv"), std::string::npos) << e.what();
  }
}

// check_recorded_trace reads the whole trace as the drawing does (render calls it before writing
// anything, issue 34 item 2): a step whose rows are all there but repeated, and a block of one step's
// rows moved after a later step, are refused naming the trace file, like a row removed in the middle.
TEST(RecordedRun, CheckReadsEveryRowBeforeAnythingIsDrawn) {
  const fbtest::RecordedFixture f = fbtest::recorded_default("recorded_run_check", 40, 10);
  const fs::path agents = f.dir / "trace" / "agents.csv";
  const std::vector<std::string> lines = read_lines(agents);
  ASSERT_EQ(lines.size(), 1u + 8u * 5u);  // header + 8 agents x steps 0, 10, 20, 30, 39
  const auto write = [&](const std::vector<std::string>& ls) { write_lines(agents, ls); };
  const auto refusal = [&] { return refusal_of(f.dir); };
  EXPECT_EQ(refusal(), "");
  std::vector<std::string> removed = lines;
  removed.erase(removed.begin() + 20);  // one row of step 20
  write(removed);
  EXPECT_NE(refusal().find(agents.string() + ": agents out of order at step 20"), std::string::npos) << refusal();
  std::vector<std::string> repeated = lines;
  repeated.insert(repeated.begin() + 17, lines.begin() + 9, lines.begin() + 17);  // step 10 again after step 10
  write(repeated);
  EXPECT_NE(refusal().find(agents.string() + ": step 10 after step 10 (steps must increase)"), std::string::npos)
      << refusal();
  std::vector<std::string> swapped = lines;
  std::swap_ranges(swapped.begin() + 9, swapped.begin() + 17, swapped.begin() + 17);  // steps 20 then 10
  write(swapped);
  EXPECT_NE(refusal().find((f.dir / "trace").string()), std::string::npos) << refusal();  // edges.csv's step 10 first
}

// Issue 34 item 7: values a run cannot have written (nan, 1e308 positions), an edge row removed or naming an
// agent that does not exist, and a cell that is not a number are refused, each naming the file and the line.
TEST(RecordedRun, CorruptValuesAndMissingEdgeRowsAreRefusedNamingFileAndLine) {
  const fbtest::RecordedFixture f = fbtest::recorded_default("recorded_run_corrupt", 40, 10);
  const fs::path agents = f.dir / "trace" / "agents.csv", edges = f.dir / "trace" / "edges.csv";
  const auto write = write_lines;
  const auto refusal = [&] { return refusal_of(f.dir); };
  const std::vector<std::string> a = read_lines(agents), e = read_lines(edges);
  ASSERT_EQ(refusal(), "");
  // Column 4 is x (step,t,agent,role,x,...).
  const auto with_x = [&](const std::string& x) {
    std::vector<std::string> ls = a;
    std::string& l = ls[5];  // line 6 of the file
    std::size_t at = 0;
    for (int c = 0; c < 4; ++c) at = l.find(',', at) + 1;
    l = l.substr(0, at) + x + l.substr(l.find(',', at));
    return ls;
  };
  for (const std::string bad : {"nan", "1e308", "inf"}) {
    write(agents, with_x(bad));
    EXPECT_NE(refusal().find(agents.string() + " line 6 column 'x' = " + bad + ": not a finite value"), std::string::npos)
        << refusal();
  }
  write(agents, with_x("abc"));
  EXPECT_NE(refusal().find(agents.string() + " line 6 column 'x': not a number: 'abc'"), std::string::npos) << refusal();
  write(agents, a);
  std::vector<std::string> removed = e;
  removed.erase(removed.begin() + 2);  // one edge row of step 0
  write(edges, removed);
  EXPECT_NE(refusal().find("fewer edge rows at step 0 than its n_neighbors"), std::string::npos) << refusal();
  std::vector<std::string> stranger = e;
  std::string& l = stranger[2];
  const std::size_t c3 = l.find(',', l.find(',', l.find(',') + 1) + 1) + 1;  // after step,t,i,
  l = l.substr(0, c3) + "12345" + l.substr(l.find(',', c3));
  write(edges, stranger);
  EXPECT_NE(refusal().find(edges.string() + " line 3: edge ("), std::string::npos) << refusal();
  EXPECT_NE(refusal().find("12345) needs two different agents in [0, 7]"), std::string::npos) << refusal();
}
