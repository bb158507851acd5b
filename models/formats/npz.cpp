#include "models/formats/npz.hpp"

#include <zip.h>

#include <cmath>
#include <filesystem>
#include <cstring>
#include <memory>

namespace vkm::formats {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) { throw FormatError(where + ": " + what); }

struct DTypeInfo {
  DType type;
  std::size_t bytes;
};

DTypeInfo parse_descr(const std::string& descr, const std::string& where, std::size_t& item_bytes) {
  if (descr == "|O" || descr == "O") return {DType::object, 8};
  if (descr.size() < 3) fail(where, "unsupported dtype '" + descr + "'");
  char order = descr[0], kind = descr[1];
  // The item size: decimal digits only, and small (a string dtype of a few KiB at most).
  std::size_t bytes = 0;
  for (std::size_t i = 2; i < descr.size(); ++i) {
    if (descr[i] < '0' || descr[i] > '9' || bytes > 65536) fail(where, "bad dtype '" + descr.substr(0, 32) + "'");
    bytes = bytes * 10 + std::size_t(descr[i] - '0');
  }
  if (order == '>') fail(where, "big-endian arrays are not supported (dtype '" + descr + "')");
  if (order != '<' && order != '|' && order != '=') fail(where, "bad dtype '" + descr + "'");
  item_bytes = bytes;
  if (kind == 'S') return {DType::str, bytes};
  static const std::map<std::string, DType> types = {
      {"f4", DType::f4}, {"f8", DType::f8}, {"i1", DType::i1}, {"i2", DType::i2}, {"i4", DType::i4},
      {"i8", DType::i8}, {"u1", DType::u1}, {"u2", DType::u2}, {"u4", DType::u4}, {"u8", DType::u8},
      {"b1", DType::b1}};
  auto it = types.find(descr.substr(1));
  if (it == types.end()) fail(where, "unsupported dtype '" + descr + "'");
  return {it->second, bytes};
}

template <class T>
double load_as_double(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<double>(v);
}

double element(DType t, const char* p) {
  switch (t) {
    case DType::f4: return load_as_double<float>(p);
    case DType::f8: return load_as_double<double>(p);
    case DType::i1: return load_as_double<int8_t>(p);
    case DType::i2: return load_as_double<int16_t>(p);
    case DType::i4: return load_as_double<int32_t>(p);
    case DType::i8: return load_as_double<int64_t>(p);
    case DType::u1: case DType::b1: return load_as_double<uint8_t>(p);
    case DType::u2: return load_as_double<uint16_t>(p);
    case DType::u4: return load_as_double<uint32_t>(p);
    case DType::u8: return load_as_double<uint64_t>(p);
    default: return 0;
  }
}

// The header is a Python dict literal: {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }.
// Finds `'key'` followed by optional spaces and a colon; returns the position after the colon.
std::size_t value_of(const std::string& header, const char* key, const std::string& where) {
  const std::string quoted = std::string("'") + key + "'";
  std::size_t p = header.find(quoted);
  if (p == std::string::npos) fail(where, std::string("header has no '") + key + "'");
  p += quoted.size();
  while (p < header.size() && header[p] == ' ') ++p;
  if (p >= header.size() || header[p] != ':') fail(where, std::string("header: no value for '") + key + "'");
  ++p;
  while (p < header.size() && header[p] == ' ') ++p;
  return p;
}

std::string descr_of(const std::string& header, const std::string& where) {
  std::size_t p = value_of(header, "descr", where);
  if (p >= header.size() || header[p] != '\'') fail(where, "header: 'descr' is not a string");
  const std::size_t end = header.find('\'', p + 1);
  if (end == std::string::npos || end - p - 1 > 64) fail(where, "header: bad 'descr'");
  return header.substr(p + 1, end - p - 1);
}

bool fortran_order_of(const std::string& header, const std::string& where) {
  const std::size_t p = value_of(header, "fortran_order", where);
  if (header.compare(p, 4, "True") == 0) return true;
  if (header.compare(p, 5, "False") == 0) return false;
  fail(where, "header: 'fortran_order' is neither True nor False");
}

// The shape tuple; each dimension and their product are checked so that no count wraps.
std::vector<std::size_t> shape_of(const std::string& header, const std::string& where) {
  std::size_t p = value_of(header, "shape", where);
  if (p >= header.size() || header[p] != '(') fail(where, "header: 'shape' is not a tuple");
  const std::size_t end = header.find(')', p);
  if (end == std::string::npos) fail(where, "header: unterminated 'shape'");
  constexpr std::size_t kMaxElements = std::size_t(1) << 40;
  std::vector<std::size_t> shape;
  std::size_t product = 1;
  for (++p; p < end;) {
    while (p < end && header[p] == ' ') ++p;
    if (p == end) break;
    std::size_t d = 0;
    const std::size_t first = p;
    for (; p < end && header[p] >= '0' && header[p] <= '9'; ++p) {
      d = d * 10 + std::size_t(header[p] - '0');
      if (d > kMaxElements) fail(where, "header: a dimension of 'shape' is implausibly large");
    }
    if (p == first) fail(where, "header: 'shape' holds something other than whole numbers");
    if (d != 0 && product > kMaxElements / d) fail(where, "header: 'shape' has implausibly many elements");
    product *= d;
    shape.push_back(d);
    if (shape.size() > 32) fail(where, "header: 'shape' has more than 32 dimensions");
    while (p < end && header[p] == ' ') ++p;
    if (p < end && header[p] != ',') fail(where, "header: 'shape' holds something other than whole numbers");
    ++p;
  }
  return shape;
}

}  // namespace

std::size_t NpyArray::size() const {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

NpyArray parse_npy(const std::string& bytes, const std::string& where) {
  static const char magic[] = "\x93NUMPY";
  if (bytes.size() < 10 || std::memcmp(bytes.data(), magic, 6) != 0) fail(where, "not a .npy array (bad magic)");
  unsigned major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail(where, "truncated .npy header");
    uint32_t len;
    std::memcpy(&len, bytes.data() + 8, 4);
    header_len = len;
    header_start = 12;
  } else {
    fail(where, "unsupported .npy version " + std::to_string(major));
  }
  if (header_start + header_len > bytes.size()) fail(where, "truncated .npy header");
  std::string header = bytes.substr(header_start, header_len);

  const std::string descr = descr_of(header, where);
  const bool fortran = fortran_order_of(header, where);
  NpyArray array;
  array.shape = shape_of(header, where);
  std::size_t item_bytes = 8;
  DTypeInfo info = parse_descr(descr, where, item_bytes);
  array.dtype = info.type;
  if (array.dtype == DType::object) return array;  // never unpickled

  std::size_t count = array.size();
  if (count > (std::size_t(1) << 34) / std::max<std::size_t>(item_bytes, 1)) fail(where, "array is implausibly large");
  std::size_t data_start = header_start + header_len;
  if (bytes.size() - data_start < count * item_bytes)
    fail(where, "truncated data: " + std::to_string(count * item_bytes) + " bytes expected, " +
                    std::to_string(bytes.size() - data_start) + " present");
  const char* data = bytes.data() + data_start;
  if (array.dtype == DType::str) {
    array.text.assign(data, count * item_bytes);
    return array;
  }
  array.values.resize(count);
  if (count == 0) return array;
  if (info.type == DType::f8 && (!fortran || array.shape.size() < 2)) {
    std::memcpy(array.values.data(), data, count * 8);
  } else if (!fortran || array.shape.size() < 2) {
    for (std::size_t i = 0; i < count; ++i) array.values[i] = element(info.type, data + i * item_bytes);
  } else {
    // Fortran order: the first index varies fastest. Convert to C order.
    std::size_t rank = array.shape.size();
    std::vector<std::size_t> index(rank, 0);
    for (std::size_t f = 0; f < count; ++f) {
      std::size_t c = 0;
      for (std::size_t d = 0; d < rank; ++d) c = c * array.shape[d] + index[d];
      array.values[c] = element(info.type, data + f * item_bytes);
      for (std::size_t d = 0; d < rank && ++index[d] == array.shape[d]; ++d) index[d] = 0;
    }
  }
  return array;
}

NpzFile read_npz(const std::string& path) {
  int error = 0;
  std::unique_ptr<zip_t, decltype(&zip_close)> archive(zip_open(path.c_str(), ZIP_RDONLY, &error), &zip_close);
  if (!archive) {
    zip_error_t ze;
    zip_error_init_with_code(&ze, error);
    std::string msg = zip_error_strerror(&ze);
    zip_error_fini(&ze);
    fail(path, "cannot open as .npz (zip): " + msg);
  }
  std::error_code size_error;
  const uint64_t archive_bytes = std::filesystem::file_size(path, size_error);
  if (size_error) fail(path, "cannot read the file's size");
  NpzFile arrays;
  zip_int64_t entries = zip_get_num_entries(archive.get(), 0);
  for (zip_int64_t i = 0; i < entries; ++i) {
    zip_stat_t st;
    if (zip_stat_index(archive.get(), i, 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE) || !(st.valid & ZIP_STAT_NAME))
      fail(path, "cannot read zip entry " + std::to_string(i));
    std::string name = st.name;
    if (name.size() > 4 && name.substr(name.size() - 4) == ".npy") name.resize(name.size() - 4);
    if (st.size > (uint64_t(1) << 34)) fail(path + ":" + name, "entry is implausibly large");
    // Deflate expands at most 1032:1, so a size the archive cannot hold is a
    // lie (the fuzzer's 4 GB allocation from a small file).
    if (st.size > 1032 * archive_bytes + 4096)
      fail(path + ":" + name, "entry claims " + std::to_string(st.size) + " bytes, more than the " +
                                  std::to_string(archive_bytes) + "-byte archive can hold");
    std::unique_ptr<zip_file_t, decltype(&zip_fclose)> file(zip_fopen_index(archive.get(), i, 0), &zip_fclose);
    if (!file) fail(path + ":" + name, "cannot open zip entry: " + std::string(zip_strerror(archive.get())));
    std::string bytes(st.size, '\0');
    zip_int64_t got = zip_fread(file.get(), bytes.data(), st.size);
    if (got < 0 || uint64_t(got) != st.size) fail(path + ":" + name, "truncated or corrupt zip entry");
    arrays[name] = parse_npy(bytes, path + ":" + name);
  }
  return arrays;
}

void write_npz(const std::string& path, const std::map<std::string, NpzEntry>& arrays) {
  int error = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  if (!archive) fail(path, "cannot create file");
  std::vector<std::unique_ptr<std::string>> buffers;  // must live until zip_close
  for (const auto& [name, entry] : arrays) {
    std::string shape = "(";
    for (std::size_t d : entry.shape) shape += std::to_string(d) + ",";
    if (entry.shape.size() > 1) shape.pop_back();
    shape += ")";
    const char* descr = entry.as_float32 ? "<f4" : entry.as_int64 ? "<i8" : "<f8";
    std::string header = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
    std::size_t total = 10 + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header += '\n';
    auto bytes = std::make_unique<std::string>("\x93NUMPY\x01\x00", 8);
    bytes->push_back(char(header.size() & 0xff));
    bytes->push_back(char(header.size() >> 8));
    *bytes += header;
    if (entry.as_float32) {
      std::vector<float> f(entry.values.begin(), entry.values.end());
      bytes->append(reinterpret_cast<const char*>(f.data()), f.size() * 4);
    } else if (entry.as_int64) {
      std::vector<int64_t> x(entry.values.size());
      for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<int64_t>(std::llround(entry.values[i]));
      bytes->append(reinterpret_cast<const char*>(x.data()), x.size() * 8);
    } else {
      bytes->append(reinterpret_cast<const char*>(entry.values.data()), entry.values.size() * 8);
    }
    zip_source_t* src = zip_source_buffer(archive, bytes->data(), bytes->size(), 0);
    zip_int64_t index = src ? zip_file_add(archive, (name + ".npy").c_str(), src, ZIP_FL_OVERWRITE) : -1;
    // A fixed modification time (1 Jan 1980, noon: the zip format's first
    // day) instead of the clock's: the same arrays give the same file, byte
    // for byte (batch runs and re-runs compare their outputs).
    constexpr time_t kFixedTime = 315576000;
    if (index < 0 || zip_set_file_compression(archive, zip_uint64_t(index), ZIP_CM_STORE, 0) != 0 ||
        zip_file_set_mtime(archive, zip_uint64_t(index), kFixedTime, 0) != 0) {
      if (src && index < 0) zip_source_free(src);
      zip_discard(archive);
      fail(path, "cannot add array " + name);
    }
    buffers.push_back(std::move(bytes));
  }
  if (zip_close(archive) != 0) {
    std::string msg = zip_strerror(archive);
    zip_discard(archive);
    fail(path, "cannot write: " + msg);
  }
}

}  // namespace vkm::formats
