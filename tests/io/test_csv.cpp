#include "io/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/random.hpp"
#include "io/atomic_file.hpp"
#include "test_paths.hpp"

using namespace flockbox;

TEST(Csv, NumbersRoundTripExactly) {
  Rng rng(3);
  for (int k = 0; k < 10000; ++k) {
    const double x = (rng.uniform() - 0.5) * std::pow(10.0, rng.uniform(-300, 300));
    std::string s;
    append_number(s, x);
    EXPECT_EQ(to_double(s), x) << s;
  }
  std::string s;
  append_number(s, std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isnan(to_double(s)));
  EXPECT_THROW(to_double("1.5x"), std::runtime_error);
}

TEST(Csv, ReadsHeaderAndRejectsRaggedRows) {
  const auto dir = fbtest::scratch_dir("csv");
  write_file_atomic(dir / "ok.csv", "a,b\n1,2\n3,4\n");
  const auto t = read_csv((dir / "ok.csv").string());
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.column("b"), 1);
  EXPECT_EQ(t.rows[1][0], "3");
  EXPECT_THROW(t.column("c"), std::runtime_error);
  write_file_atomic(dir / "bad.csv", "a,b\n1,2,3\n");
  EXPECT_THROW(read_csv((dir / "bad.csv").string()), std::runtime_error);
}
