#include "io/hdf5_table.hpp"

#include <hdf5.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/csv.hpp"

namespace flockbox {
namespace {

// libhdf5 (Debian's serial build) is called under this lock only.
std::mutex& hdf5_lock() {
  static std::mutex m;
  return m;
}

// Silences libhdf5's own error printing once: failures become exceptions with the library's message.
void quiet_hdf5() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

// The innermost message of libhdf5's error stack (what went wrong at the bottom), or "".
std::string hdf5_reason() {
  std::string out;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD,
           [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
             auto* s = static_cast<std::string*>(data);
             if (n == 0 && e->desc) *s = e->desc;
             return 0;
           },
           &out);
  H5Eclear2(H5E_DEFAULT);
  return out;
}

template <class T>
T checked(T r, const std::string& what, const std::string& where) {
  if (r < 0) {
    const std::string reason = hdf5_reason();
    throw std::runtime_error(where + ": " + what + " failed" + (reason.empty() ? "" : " (" + reason + ")"));
  }
  return r;
}

// A handle closed at scope exit.
struct Hid {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  Hid() = default;
  Hid(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  Hid(Hid&& o) noexcept : id(o.id), close(o.close) { o.id = -1; }
  Hid& operator=(Hid&& o) noexcept {
    std::swap(id, o.id);
    std::swap(close, o.close);
    return *this;
  }
  ~Hid() { reset(); }
  void reset() {
    if (id >= 0 && close) close(id);
    id = -1;
  }
};

constexpr std::size_t kLabelBytes = 8;

hid_t label_type() {
  const hid_t s = H5Tcopy(H5T_C_S1);
  H5Tset_size(s, kLabelBytes);
  H5Tset_strpad(s, H5T_STR_NULLPAD);
  return s;
}

std::size_t column_bytes(Hdf5ColumnType t) {
  switch (t) {
    case Hdf5ColumnType::kInt64: return 8;
    case Hdf5ColumnType::kInt32: return 4;
    case Hdf5ColumnType::kUInt8: return 1;
    case Hdf5ColumnType::kDouble: return 8;
    case Hdf5ColumnType::kLabel: return kLabelBytes;
  }
  return 0;
}

}  // namespace

struct Hdf5TableWriter::Table {
  std::string name;
  std::vector<Hdf5Column> columns;
  std::vector<std::size_t> offsets;
  std::size_t row_bytes = 0, chunk_rows = 0, buffered = 0;
  hsize_t written = 0;
  std::size_t next_col = 0;
  std::vector<unsigned char> buf;
  Hid type, dset;
};

Hdf5TableWriter::Hdf5TableWriter(std::filesystem::path path, int deflate_level) : path_(std::move(path)), level_(deflate_level) {
  std::lock_guard<std::mutex> lock(hdf5_lock());
  quiet_hdf5();
  tmp_ = create_temp_file(path_);
  file_ = H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) {
    const std::string reason = hdf5_reason();
    std::remove(tmp_.c_str());
    throw std::runtime_error("cannot create HDF5 file '" + tmp_.string() + "'" + (reason.empty() ? "" : ": " + reason));
  }
}

Hdf5TableWriter::~Hdf5TableWriter() {
  if (committed_) return;
  std::lock_guard<std::mutex> lock(hdf5_lock());
  tables_.clear();
  if (file_ >= 0) H5Fclose(static_cast<hid_t>(file_));
  std::remove(tmp_.c_str());
}

int Hdf5TableWriter::add_table(const std::string& name, std::vector<Hdf5Column> columns, std::size_t chunk_rows) {
  std::lock_guard<std::mutex> lock(hdf5_lock());
  const std::string where = tmp_.string() + ":/" + name;
  auto tb = std::make_unique<Table>();
  tb->name = name;
  tb->chunk_rows = chunk_rows > 0 ? chunk_rows : 1;
  for (const Hdf5Column& c : columns) {
    tb->offsets.push_back(tb->row_bytes);
    tb->row_bytes += column_bytes(c.type);
  }
  tb->columns = std::move(columns);
  tb->type = Hid(checked(H5Tcreate(H5T_COMPOUND, tb->row_bytes), "H5Tcreate", where), H5Tclose);
  for (std::size_t k = 0; k < tb->columns.size(); ++k) {
    const Hdf5Column& c = tb->columns[k];
    Hid label;
    hid_t member = H5T_NATIVE_DOUBLE;
    switch (c.type) {
      case Hdf5ColumnType::kInt64: member = H5T_STD_I64LE; break;
      case Hdf5ColumnType::kInt32: member = H5T_STD_I32LE; break;
      case Hdf5ColumnType::kUInt8: member = H5T_STD_U8LE; break;
      case Hdf5ColumnType::kDouble: member = H5T_IEEE_F64LE; break;
      case Hdf5ColumnType::kLabel: label = Hid(label_type(), H5Tclose); member = label.id; break;
    }
    checked(H5Tinsert(tb->type.id, c.name.c_str(), tb->offsets[k], member), "H5Tinsert '" + c.name + "'", where);
  }
  const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = tb->chunk_rows;
  Hid space(checked(H5Screate_simple(1, &zero, &unlimited), "H5Screate_simple", where), H5Sclose);
  Hid dcpl(checked(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate", where), H5Pclose);
  checked(H5Pset_chunk(dcpl.id, 1, &chunk), "H5Pset_chunk", where);
  checked(H5Pset_shuffle(dcpl.id), "H5Pset_shuffle", where);
  checked(H5Pset_deflate(dcpl.id, static_cast<unsigned>(level_)), "H5Pset_deflate", where);
  tb->dset = Hid(checked(H5Dcreate2(static_cast<hid_t>(file_), name.c_str(), tb->type.id, space.id, H5P_DEFAULT, dcpl.id,
                                    H5P_DEFAULT),
                         "H5Dcreate2", where),
                 H5Dclose);
  tb->buf.resize(tb->row_bytes * tb->chunk_rows);
  tables_.push_back(std::move(tb));
  return static_cast<int>(tables_.size()) - 1;
}

unsigned char* Hdf5TableWriter::cell(int t, Hdf5ColumnType want) {
  Table& tb = *tables_.at(static_cast<std::size_t>(t));
  const Hdf5ColumnType have = tb.columns[tb.next_col].type;
  const bool is_int = have == Hdf5ColumnType::kInt64 || have == Hdf5ColumnType::kInt32 || have == Hdf5ColumnType::kUInt8;
  if (want == Hdf5ColumnType::kInt64 ? !is_int : have != want)
    throw std::logic_error("Hdf5TableWriter: column '" + tb.columns[tb.next_col].name + "' of '" + tb.name +
                           "' set with a value of another type");
  return tb.buf.data() + tb.buffered * tb.row_bytes + tb.offsets[tb.next_col];
}

namespace {
// After a cell is set: the next column, or the next row (the buffer written when full).
bool advance(std::size_t& next_col, std::size_t columns, std::size_t& buffered, std::size_t chunk_rows) {
  if (++next_col < columns) return false;
  next_col = 0;
  return ++buffered == chunk_rows;
}
}  // namespace

// The put_* calls fill the row buffer without the lock (no libhdf5 call); a full buffer is written under it.
void Hdf5TableWriter::put_int(int t, long long x) {
  unsigned char* p = cell(t, Hdf5ColumnType::kInt64);
  Table& tb = *tables_[static_cast<std::size_t>(t)];
  switch (tb.columns[tb.next_col].type) {
    case Hdf5ColumnType::kInt64: {
      const std::int64_t v = x;
      std::memcpy(p, &v, sizeof v);
      break;
    }
    case Hdf5ColumnType::kInt32: {
      if (x < std::numeric_limits<std::int32_t>::min() || x > std::numeric_limits<std::int32_t>::max())
        throw std::logic_error("Hdf5TableWriter: " + std::to_string(x) + " does not fit column '" +
                               tb.columns[tb.next_col].name + "' (int32)");
      const std::int32_t v = static_cast<std::int32_t>(x);
      std::memcpy(p, &v, sizeof v);
      break;
    }
    default: {
      if (x < 0 || x > 255)
        throw std::logic_error("Hdf5TableWriter: " + std::to_string(x) + " does not fit column '" +
                               tb.columns[tb.next_col].name + "' (uint8)");
      *p = static_cast<unsigned char>(x);
    }
  }
  if (advance(tb.next_col, tb.columns.size(), tb.buffered, tb.chunk_rows)) {
    std::lock_guard<std::mutex> lock(hdf5_lock());
    write_rows(tb);
  }
}

void Hdf5TableWriter::put_real(int t, double x) {
  std::memcpy(cell(t, Hdf5ColumnType::kDouble), &x, sizeof x);
  Table& tb = *tables_[static_cast<std::size_t>(t)];
  if (advance(tb.next_col, tb.columns.size(), tb.buffered, tb.chunk_rows)) {
    std::lock_guard<std::mutex> lock(hdf5_lock());
    write_rows(tb);
  }
}

void Hdf5TableWriter::put_label(int t, std::string_view s) {
  if (s.size() > kLabelBytes) throw std::logic_error("Hdf5TableWriter: label '" + std::string(s) + "' is longer than 8 bytes");
  unsigned char* p = cell(t, Hdf5ColumnType::kLabel);
  std::memset(p, 0, kLabelBytes);
  std::memcpy(p, s.data(), s.size());
  Table& tb = *tables_[static_cast<std::size_t>(t)];
  if (advance(tb.next_col, tb.columns.size(), tb.buffered, tb.chunk_rows)) {
    std::lock_guard<std::mutex> lock(hdf5_lock());
    write_rows(tb);
  }
}

void Hdf5TableWriter::write_rows(Table& tb) {
  if (tb.buffered == 0) return;
  const std::string where = tmp_.string() + ":/" + tb.name;
  const hsize_t start = tb.written, count = tb.buffered, size = tb.written + tb.buffered;
  checked(H5Dset_extent(tb.dset.id, &size), "H5Dset_extent", where);
  Hid fspace(checked(H5Dget_space(tb.dset.id), "H5Dget_space", where), H5Sclose);
  checked(H5Sselect_hyperslab(fspace.id, H5S_SELECT_SET, &start, nullptr, &count, nullptr), "H5Sselect_hyperslab", where);
  Hid mspace(checked(H5Screate_simple(1, &count, nullptr), "H5Screate_simple", where), H5Sclose);
  checked(H5Dwrite(tb.dset.id, tb.type.id, mspace.id, fspace.id, H5P_DEFAULT, tb.buf.data()), "H5Dwrite", where);
  tb.written = size;
  tb.buffered = 0;
}

void Hdf5TableWriter::commit() {
  if (committed_) return;
  {
    std::lock_guard<std::mutex> lock(hdf5_lock());
    for (auto& tb : tables_) {
      if (tb->next_col != 0)
        throw std::logic_error("Hdf5TableWriter: a row of '" + tb->name + "' is incomplete at commit");
      write_rows(*tb);
    }
    tables_.clear();
    const hid_t f = static_cast<hid_t>(file_);
    file_ = -1;
    committed_ = true;  // from here the temporary is commit_temp_file's (it removes it on failure)
    if (H5Fclose(f) < 0) {
      const std::string reason = hdf5_reason();
      std::remove(tmp_.c_str());
      throw std::runtime_error("write failed for '" + tmp_.string() + "'" + (reason.empty() ? "" : ": " + reason));
    }
  }
  commit_temp_file(tmp_, path_);
}

// ---------------------------------------------------------------------------------------------- reading

namespace {

enum class CellKind { kInt, kReal, kLabel };

struct OpenTable {
  Hid file, dset;
  std::vector<std::string> names;
  std::vector<CellKind> kinds;
  std::vector<std::size_t> label_bytes;  // for kLabel
  hsize_t rows = 0;
};

OpenTable open_table(const std::filesystem::path& path, const std::string& dataset) {
  quiet_hdf5();
  const std::string where = path.string() + ":/" + dataset;
  OpenTable t;
#if H5_VERSION_GE(1, 12, 0)
  const htri_t is_hdf5 = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());  // Debian 12 ships libhdf5 1.10
#endif
  if (is_hdf5 <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw std::runtime_error(path.string() + ": not a readable HDF5 file");
  }
  t.file = Hid(checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "H5Fopen", path.string()), H5Fclose);
  if (H5Lexists(t.file.id, dataset.c_str(), H5P_DEFAULT) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw std::runtime_error(path.string() + ": no dataset '/" + dataset + "'");
  }
  t.dset = Hid(checked(H5Dopen2(t.file.id, dataset.c_str(), H5P_DEFAULT), "H5Dopen2", where), H5Dclose);
  Hid ftype(checked(H5Dget_type(t.dset.id), "H5Dget_type", where), H5Tclose);
  if (H5Tget_class(ftype.id) != H5T_COMPOUND) throw std::runtime_error(where + ": not a table (a compound dataset)");
  Hid space(checked(H5Dget_space(t.dset.id), "H5Dget_space", where), H5Sclose);
  if (H5Sget_simple_extent_ndims(space.id) != 1) throw std::runtime_error(where + ": not a 1-D dataset");
  checked(H5Sget_simple_extent_dims(space.id, &t.rows, nullptr), "H5Sget_simple_extent_dims", where);
  const int members = checked(H5Tget_nmembers(ftype.id), "H5Tget_nmembers", where);
  for (int k = 0; k < members; ++k) {
    char* name = H5Tget_member_name(ftype.id, static_cast<unsigned>(k));
    if (!name) throw std::runtime_error(where + ": unreadable member name");
    t.names.emplace_back(name);
    H5free_memory(name);
    const H5T_class_t cls = H5Tget_member_class(ftype.id, static_cast<unsigned>(k));
    std::size_t bytes = 0;
    if (cls == H5T_STRING) {
      Hid mt(checked(H5Tget_member_type(ftype.id, static_cast<unsigned>(k)), "H5Tget_member_type", where), H5Tclose);
      if (H5Tis_variable_str(mt.id) != 0) throw std::runtime_error(where + ": column '" + t.names.back() + "' is a variable-length string");
      bytes = H5Tget_size(mt.id);
    } else if (cls != H5T_INTEGER && cls != H5T_FLOAT) {
      throw std::runtime_error(where + ": column '" + t.names.back() + "' is neither a number nor a string");
    }
    t.kinds.push_back(cls == H5T_STRING ? CellKind::kLabel : cls == H5T_INTEGER ? CellKind::kInt : CellKind::kReal);
    t.label_bytes.push_back(bytes);
  }
  return t;
}

}  // namespace

struct Hdf5TableReader::Impl {
  OpenTable t;
  Hid memtype;
  std::vector<std::size_t> offsets;
  std::size_t row_bytes = 0, block_rows = 0;
  hsize_t block_start = 0, block_count = 0;
  std::vector<unsigned char> buf;
};

Hdf5TableReader::Hdf5TableReader(const std::filesystem::path& path, const std::string& dataset, std::size_t block_rows)
    : source_(path.string() + ":/" + dataset) {
  std::lock_guard<std::mutex> lock(hdf5_lock());
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.t = open_table(path, dataset);
  m.block_rows = block_rows > 0 ? block_rows : 1;
  header_ = m.t.names;
  rows_ = static_cast<std::size_t>(m.t.rows);
  for (std::size_t k = 0; k < m.t.kinds.size(); ++k) {
    m.offsets.push_back(m.row_bytes);
    m.row_bytes += m.t.kinds[k] == CellKind::kLabel ? m.t.label_bytes[k] : 8;
  }
  m.memtype = Hid(checked(H5Tcreate(H5T_COMPOUND, m.row_bytes), "H5Tcreate", source_), H5Tclose);
  for (std::size_t k = 0; k < m.t.kinds.size(); ++k) {
    Hid label;
    hid_t member = m.t.kinds[k] == CellKind::kInt ? H5T_NATIVE_LLONG : H5T_NATIVE_DOUBLE;
    if (m.t.kinds[k] == CellKind::kLabel) {
      label = Hid(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(label.id, m.t.label_bytes[k]);
      H5Tset_strpad(label.id, H5T_STR_NULLPAD);
      member = label.id;
    }
    checked(H5Tinsert(m.memtype.id, header_[k].c_str(), m.offsets[k], member), "H5Tinsert", source_);
  }
}

Hdf5TableReader::~Hdf5TableReader() {
  std::lock_guard<std::mutex> lock(hdf5_lock());
  impl_.reset();
}

int Hdf5TableReader::column(std::string_view name) const {
  for (size_t k = 0; k < header_.size(); ++k)
    if (header_[k] == name) return static_cast<int>(k);
  throw std::runtime_error(source_ + ": no column '" + std::string(name) + "'");
}

bool Hdf5TableReader::next(std::vector<std::string>& cells) {
  if (row_ >= rows_) return false;
  Impl& m = *impl_;
  const hsize_t r = row_;
  if (r >= m.block_start + m.block_count) {
    std::lock_guard<std::mutex> lock(hdf5_lock());
    m.block_start = r;
    m.block_count = std::min<hsize_t>(m.block_rows, m.t.rows - r);
    m.buf.resize(m.row_bytes * m.block_count);
    Hid fspace(checked(H5Dget_space(m.t.dset.id), "H5Dget_space", source_), H5Sclose);
    checked(H5Sselect_hyperslab(fspace.id, H5S_SELECT_SET, &m.block_start, nullptr, &m.block_count, nullptr),
            "H5Sselect_hyperslab", source_);
    Hid mspace(checked(H5Screate_simple(1, &m.block_count, nullptr), "H5Screate_simple", source_), H5Sclose);
    checked(H5Dread(m.t.dset.id, m.memtype.id, mspace.id, fspace.id, H5P_DEFAULT, m.buf.data()),
            "H5Dread (rows " + std::to_string(m.block_start + 1) + "..)", source_);
  }
  const unsigned char* row = m.buf.data() + (r - m.block_start) * m.row_bytes;
  cells.resize(header_.size());
  for (std::size_t k = 0; k < header_.size(); ++k) {
    std::string& c = cells[k];
    c.clear();
    const unsigned char* p = row + m.offsets[k];
    switch (m.t.kinds[k]) {
      case CellKind::kInt: {
        long long v;
        std::memcpy(&v, p, sizeof v);
        append_number(c, v);
        break;
      }
      case CellKind::kReal: {
        double v;
        std::memcpy(&v, p, sizeof v);
        append_number(c, v);
        break;
      }
      case CellKind::kLabel: {
        const char* s = reinterpret_cast<const char*>(p);
        c.assign(s, strnlen(s, m.t.label_bytes[k]));
      }
    }
  }
  ++row_;
  return true;
}

std::vector<std::pair<std::string, std::vector<double>>> read_hdf5_numeric_columns(const std::filesystem::path& path,
                                                                                   const std::string& dataset) {
  std::lock_guard<std::mutex> lock(hdf5_lock());
  const OpenTable t = open_table(path, dataset);
  const std::string where = path.string() + ":/" + dataset;
  std::vector<std::pair<std::string, std::vector<double>>> out;
  for (std::size_t k = 0; k < t.names.size(); ++k) {
    if (t.kinds[k] == CellKind::kLabel) continue;
    Hid mt(checked(H5Tcreate(H5T_COMPOUND, sizeof(double)), "H5Tcreate", where), H5Tclose);
    checked(H5Tinsert(mt.id, t.names[k].c_str(), 0, H5T_NATIVE_DOUBLE), "H5Tinsert", where);
    std::vector<double> col(static_cast<std::size_t>(t.rows));
    if (t.rows > 0)
      checked(H5Dread(t.dset.id, mt.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, col.data()), "H5Dread '" + t.names[k] + "'", where);
    out.emplace_back(t.names[k], std::move(col));
  }
  return out;
}

}  // namespace flockbox
