#pragma once
// A table read row by row as text cells, whatever the file holding it: a CSV file (CsvReader) or a
// dataset of an HDF5 file (Hdf5TableReader). The trace readers (viz/recorded_run.hpp) take either.
#include <string>
#include <string_view>
#include <vector>

namespace flockbox {

class TableRowReader {
 public:
  virtual ~TableRowReader() = default;
  /// Column names, in the table's order.
  virtual const std::vector<std::string>& header() const = 0;
  /// Index of a column; throws std::runtime_error naming the column and the source.
  virtual int column(std::string_view name) const = 0;
  /// The next row into `cells` (one per column); false at the end. Throws std::runtime_error naming the row.
  virtual bool next(std::vector<std::string>& cells) = 0;
  /// The file (and dataset) read, for messages.
  virtual const std::string& source() const = 0;
  /// Where the row `next` returned last is, for messages: its 1-based line (CSV, 1: the header) or row (HDF5).
  virtual long line() const = 0;
};

}  // namespace flockbox
