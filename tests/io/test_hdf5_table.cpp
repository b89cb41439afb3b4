// Hdf5TableWriter / Hdf5TableReader: values come back bit for bit (NaN, infinities, -0, subnormals, across
// chunk boundaries), the file lands under its name only at commit() and an uncommitted writer leaves
// nothing, and bad input is refused naming the file.
#include "io/hdf5_table.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "test_paths.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

namespace {

std::uint64_t bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

const std::vector<double> kAwkward = {0.0, -0.0, 1.0 / 3.0, -2.5e-310, std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                      1e308, 0.1 + 0.2, -7.0};

std::vector<Hdf5Column> columns() {
  return {{"step", Hdf5ColumnType::kInt64}, {"x", Hdf5ColumnType::kDouble}, {"role", Hdf5ColumnType::kLabel},
          {"k", Hdf5ColumnType::kInt32},    {"flag", Hdf5ColumnType::kUInt8}};
}

// Rows of the test table: step r, x awkward, role leader/follower, k = -r, flag r % 2.
void write_rows(Hdf5TableWriter& w, int t, int rows) {
  for (int r = 0; r < rows; ++r) {
    w.put_int(t, 1000000000000LL + r);
    w.put_real(t, kAwkward[static_cast<size_t>(r) % kAwkward.size()]);
    w.put_label(t, r == 0 ? "leader" : "follower");
    w.put_int(t, -r);
    w.put_int(t, r % 2);
  }
}

}  // namespace

TEST(Hdf5Table, ValuesComeBackBitForBitAcrossChunks) {
  const fs::path dir = fbtest::scratch_dir("hdf5_table");
  const fs::path path = dir / "sub" / "t.h5";
  {
    Hdf5TableWriter w(path);
    const int a = w.add_table("a", columns(), 3);  // 3-row chunks: 23 rows end in a partial chunk
    const int b = w.add_table("empty", columns(), 3);
    EXPECT_EQ(b, 1);
    write_rows(w, a, 23);
    EXPECT_FALSE(fs::exists(path)) << "only a temporary until commit()";
    w.commit();
  }
  ASSERT_TRUE(fs::exists(path));
  for (const auto& e : fs::directory_iterator(dir / "sub")) EXPECT_EQ(e.path().filename(), "t.h5") << "no temporary left";

  Hdf5TableReader r(path, "a", 4);  // 4-row read blocks: not aligned with the chunks
  EXPECT_EQ(r.rows(), 23u);
  EXPECT_EQ(r.header(), (std::vector<std::string>{"step", "x", "role", "k", "flag"}));
  EXPECT_EQ(r.column("role"), 2);
  EXPECT_THROW(r.column("nope"), std::runtime_error);
  std::vector<std::string> cells;
  for (int k = 0; k < 23; ++k) {
    ASSERT_TRUE(r.next(cells));
    EXPECT_EQ(r.line(), k + 1);
    EXPECT_EQ(cells[0], std::to_string(1000000000000LL + k));
    std::string want;
    append_number(want, kAwkward[static_cast<size_t>(k) % kAwkward.size()]);
    EXPECT_EQ(cells[1], want);
    EXPECT_EQ(cells[2], k == 0 ? "leader" : "follower");
    EXPECT_EQ(cells[3], std::to_string(-k));
    EXPECT_EQ(cells[4], k % 2 ? "1" : "0");
  }
  EXPECT_FALSE(r.next(cells));

  const auto cols = read_hdf5_numeric_columns(path, "a");
  ASSERT_EQ(cols.size(), 4u);  // the label column is left out
  EXPECT_EQ(cols[0].first, "step");
  EXPECT_EQ(cols[1].first, "x");
  EXPECT_EQ(cols[2].first, "k");
  EXPECT_EQ(cols[3].first, "flag");
  for (size_t k = 0; k < 23; ++k) {
    EXPECT_EQ(cols[0].second[k], 1e12 + static_cast<double>(k));
    EXPECT_EQ(bits(cols[1].second[k]), bits(kAwkward[k % kAwkward.size()])) << "row " << k;
    EXPECT_EQ(cols[2].second[k], -static_cast<double>(k));
    EXPECT_EQ(cols[3].second[k], static_cast<double>(k % 2));
  }
  Hdf5TableReader empty(path, "empty");
  EXPECT_EQ(empty.rows(), 0u);
  EXPECT_FALSE(empty.next(cells));
  EXPECT_EQ(read_hdf5_numeric_columns(path, "empty").at(1).second.size(), 0u);
  fs::remove_all(dir);
}

TEST(Hdf5Table, AnUncommittedWriterLeavesNothing) {
  const fs::path dir = fbtest::scratch_dir("hdf5_uncommitted");
  {
    Hdf5TableWriter w(dir / "t.h5");
    write_rows(w, w.add_table("a", columns(), 2), 5);
  }
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(Hdf5Table, MisuseAndBadFilesAreRefused) {
  const fs::path dir = fbtest::scratch_dir("hdf5_bad");
  {
    Hdf5TableWriter w(dir / "t.h5");
    const int t = w.add_table("a", columns());
    EXPECT_THROW(w.put_real(t, 1.0), std::logic_error);  // step is an integer column
    w.put_int(t, 1);
    EXPECT_THROW(w.put_int(t, 2), std::logic_error);     // x is a double column
    w.put_real(t, 2.0);
    EXPECT_THROW(w.put_label(t, "too long a label"), std::logic_error);
    w.put_label(t, "leader");
    EXPECT_THROW(w.put_int(t, 1LL << 40), std::logic_error);  // int32
    w.put_int(t, 3);
    EXPECT_THROW(w.put_int(t, 256), std::logic_error);  // uint8
    EXPECT_THROW(w.commit(), std::logic_error);  // a row left incomplete
  }
  EXPECT_TRUE(fs::is_empty(dir));
  std::ofstream(dir / "not.h5") << "step,x\n1,2\n";
  try {
    Hdf5TableReader r(dir / "not.h5", "a");
    ADD_FAILURE() << "a CSV file read as HDF5";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not.h5"), std::string::npos) << e.what();
  }
  {
    Hdf5TableWriter w(dir / "t.h5");
    w.add_table("a", columns());
    w.commit();
  }
  try {
    Hdf5TableReader r(dir / "t.h5", "edges");
    ADD_FAILURE() << "a missing dataset read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no dataset '/edges'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_hdf5_numeric_columns(dir / "missing.h5", "a"), std::runtime_error);
  fs::remove_all(dir);
}
