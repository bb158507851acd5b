#pragma once
// NumPy .npy / .npz files (read with libzip). Headers are parsed strictly;
// every error names the file, the array and the problem. Object arrays
// (pickled Python objects) are listed but never unpickled.
#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace vkm::formats {

class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class DType { f4, f8, i1, i2, i4, i8, u1, u2, u4, u8, b1, str, object };

struct NpyArray {
  DType dtype = DType::f8;
  std::vector<std::size_t> shape;
  std::vector<double> values;  // C order, converted to double (empty for str/object)
  std::string text;            // the raw bytes of a byte-string array ('S' dtype)

  std::size_t size() const;
  std::size_t dim(std::size_t i) const { return i < shape.size() ? shape[i] : 1; }
};

// Parses one .npy file held in memory. `where` names it in errors.
NpyArray parse_npy(const std::string& bytes, const std::string& where);

using NpzFile = std::map<std::string, NpyArray>;

// Reads every array of an .npz (stored or deflated). Keys lose their ".npy".
NpzFile read_npz(const std::string& path);

// Writes float64 arrays (and byte strings) to an uncompressed .npz.
struct NpzEntry {
  std::vector<std::size_t> shape;
  std::vector<double> values;
  bool as_float32 = false;
  bool as_int64 = false;
};
void write_npz(const std::string& path, const std::map<std::string, NpzEntry>& arrays);

}  // namespace vkm::formats
