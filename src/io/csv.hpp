#pragma once
// Minimal CSV for traces: numbers are written with max_digits10 (round-trip exact), so a
// re-rendered trace reproduces the simulated values bit for bit.
#include <string>
#include <string_view>
#include <vector>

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

CsvTable read_csv(const std::string& path);
double to_double(const std::string& cell);

}  // namespace flockbox
