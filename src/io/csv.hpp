#pragma once
// Minimal CSV for traces: numbers are written with max_digits10 (round-trip exact), so a
// re-rendered trace reproduces the simulated values bit for bit.
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "io/table_rows.hpp"

namespace flockbox {

/// Appends `x` to `out` in shortest round-trip form ("nan"/"inf" spelled out).
void append_number(std::string& out, double x);
void append_number(std::string& out, long long x);
/// One CSV cell: the round-trip form of `x`, or an empty cell for NaN (a missing value).
std::string csv_number(double x);
std::string csv_number(long x);

/// A parsed CSV table: header names and rows of string cells.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Index of a column; throws std::runtime_error naming the column and the file.
  int column(std::string_view name) const;
  std::string source;
};

/// Reads a CSV file row by row (memory: one row), for traces too large to hold as a table.
class CsvReader : public TableRowReader {
 public:
  /// Opens `path` and reads the header. Throws std::runtime_error naming the file.
  explicit CsvReader(const std::string& path);
  const std::vector<std::string>& header() const override { return header_; }
  /// Index of a column; throws std::runtime_error naming the column and the file.
  int column(std::string_view name) const override;
  /// The next non-empty row into `cells` (as many as the header; else throws naming the row). False at the end.
  bool next(std::vector<std::string>& cells) override;
  const std::string& source() const override { return source_; }
  /// 1-based line number of the row `next` returned last (1: the header).
  long line() const override { return row_; }

 private:
  std::ifstream in_;
  std::string source_, line_;
  std::vector<std::string> header_;
  long row_ = 1;  // 1-based line number of the last line read
};

CsvTable read_csv(const std::string& path);
double to_double(const std::string& cell);

}  // namespace flockbox
