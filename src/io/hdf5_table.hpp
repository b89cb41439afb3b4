#pragma once
// Tables in an HDF5 file (libhdf5's C API): each table one 1-D dataset of a compound type, one member
// per column, in the column order given, extendible, chunked and compressed (shuffle + deflate). The file
// is written as the AtomicOutputFile rule says (io/atomic_file.hpp): to a fresh "<path>.tmp-<random>"
// (never an existing file), fsync'd and renamed over <path> only at commit(); destroyed uncommitted, the
// temporary is removed. Every libhdf5 call is made under one process-wide lock (threads may each write
// or read their own file).
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/table_rows.hpp"

namespace flockbox {

enum class Hdf5ColumnType {
  kInt64,   ///< 64-bit signed integer (little-endian)
  kInt32,   ///< 32-bit signed integer
  kUInt8,   ///< 8-bit unsigned integer (flags)
  kDouble,  ///< IEEE 754 binary64: the double, bit for bit
  kLabel,   ///< a fixed 8-byte ASCII string, NUL-padded
};

struct Hdf5Column {
  std::string name;
  Hdf5ColumnType type;
};

class Hdf5TableWriter {
 public:
  /// Creates the temporary file. Throws std::runtime_error naming the path.
  explicit Hdf5TableWriter(std::filesystem::path path, int deflate_level = 4);
  ~Hdf5TableWriter();
  Hdf5TableWriter(const Hdf5TableWriter&) = delete;
  Hdf5TableWriter& operator=(const Hdf5TableWriter&) = delete;

  /// Adds a table: the dataset `name` with these columns and `chunk_rows` rows per chunk. Returns its index.
  int add_table(const std::string& name, std::vector<Hdf5Column> columns, std::size_t chunk_rows = 4096);
  /// The cells of a row of table `t`, in column order: an integer column takes put_int, a double column
  /// put_real, a label column put_label (a column of another type, or a label longer than 8 bytes, throws
  /// std::logic_error). The row is complete when its last column is set.
  void put_int(int t, long long x);
  void put_real(int t, double x);
  void put_label(int t, std::string_view s);
  /// Writes what is buffered, closes the file, fsyncs it and renames it over the final path.
  void commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Table;
  unsigned char* cell(int t, Hdf5ColumnType want);
  void write_rows(Table& tb);
  std::filesystem::path path_, tmp_;
  long long file_ = -1;  // hid_t
  int level_;
  std::vector<std::unique_ptr<Table>> tables_;
  bool committed_ = false;
};

/// One table of an HDF5 file read row by row, each cell as text: integers in decimal, doubles in their
/// shortest round-trip form (io/csv.hpp's append_number, so a cell parses back to the very double stored),
/// labels as stored. `line()` is the 1-based row number.
class Hdf5TableReader : public TableRowReader {
 public:
  /// Opens `dataset` of the file at `path`. Throws std::runtime_error naming the file and the dataset.
  Hdf5TableReader(const std::filesystem::path& path, const std::string& dataset, std::size_t block_rows = 4096);
  ~Hdf5TableReader() override;
  const std::vector<std::string>& header() const override { return header_; }
  int column(std::string_view name) const override;
  bool next(std::vector<std::string>& cells) override;
  const std::string& source() const override { return source_; }
  long line() const override { return static_cast<long>(row_); }
  std::size_t rows() const { return rows_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string source_;
  std::vector<std::string> header_;
  std::size_t rows_ = 0, row_ = 0;
};

/// Every numeric (integer or floating) column of `dataset` as doubles (an integer converts exactly below
/// 2^53), in the table's column order; label columns are left out. Throws std::runtime_error naming the file.
std::vector<std::pair<std::string, std::vector<double>>> read_hdf5_numeric_columns(const std::filesystem::path& path,
                                                                                   const std::string& dataset);

}  // namespace flockbox
