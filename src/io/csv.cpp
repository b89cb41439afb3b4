#include "io/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace flockbox {

void append_number(std::string& out, double x) {
  if (std::isnan(x)) {
    out += "nan";
    return;
  }
  if (std::isinf(x)) {
    out += x > 0 ? "inf" : "-inf";
    return;
  }
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, res.ptr);
}

void append_number(std::string& out, long long x) {
  char buf[24];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, res.ptr);
}

int CsvTable::column(std::string_view name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  throw std::runtime_error("column '" + std::string(name) + "' missing in '" + source + "'");
}

namespace {

void split_line(const std::string& line, std::vector<std::string>& cells) {
  size_t k = 0;
  auto cell = [&]() -> std::string& {
    if (k == cells.size()) cells.emplace_back();
    cells[k].clear();
    return cells[k];
  };
  std::string* c = &cell();
  for (char ch : line) {
    if (ch == ',') {
      ++k;
      c = &cell();
    } else if (ch != '\r') {
      *c += ch;
    }
  }
  cells.resize(k + 1);
}

}  // namespace

CsvReader::CsvReader(const std::string& path) : in_(path), source_(path) {
  if (!in_) throw std::runtime_error("cannot read '" + path + "'");
  if (!std::getline(in_, line_)) throw std::runtime_error("empty CSV '" + path + "'");
  split_line(line_, header_);
}

int CsvReader::column(std::string_view name) const {
  for (size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return static_cast<int>(i);
  throw std::runtime_error("column '" + std::string(name) + "' missing in '" + source_ + "'");
}

bool CsvReader::next(std::vector<std::string>& cells) {
  while (std::getline(in_, line_)) {
    ++row_;
    if (line_.empty()) continue;
    split_line(line_, cells);
    if (cells.size() != header_.size())
      throw std::runtime_error("CSV '" + source_ + "': row " + std::to_string(row_) + " has " + std::to_string(cells.size()) +
                               " cells, header has " + std::to_string(header_.size()));
    return true;
  }
  return false;
}

CsvTable read_csv(const std::string& path) {
  CsvReader r(path);
  CsvTable t;
  t.source = path;
  t.header = r.header();
  std::vector<std::string> cells;
  while (r.next(cells)) t.rows.push_back(cells);
  return t;
}

double to_double(const std::string& cell) {
  if (cell == "nan") return std::nan("");
  if (cell == "inf") return INFINITY;
  if (cell == "-inf") return -INFINITY;
  double x = 0;
  auto res = std::from_chars(cell.data(), cell.data() + cell.size(), x);
  if (res.ec != std::errc() || res.ptr != cell.data() + cell.size())
    throw std::runtime_error("not a number: '" + cell + "'");
  return x;
}

std::string csv_number(double x) {
  if (std::isnan(x)) return "";
  std::string s;
  append_number(s, x);
  return s;
}

std::string csv_number(long x) {
  std::string s;
  append_number(s, static_cast<long long>(x));
  return s;
}

}  // namespace flockbox
