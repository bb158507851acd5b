#include "models/formats/face_geometry.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

#include "models/formats/npz.hpp"  // FormatError

namespace vkm::formats {
namespace {

// A protobuf message's bytes, read field by field.
class Wire {
 public:
  Wire(const char* data, std::size_t size, const std::string& where) : p_(data), end_(data + size), where_(where) {}
  bool done() const { return p_ == end_; }

  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (p_ == end_) fail("a varint runs past the end");
      const uint8_t byte = uint8_t(*p_++);
      if (shift == 63 && byte > 1) fail("a varint overflows 64 bits");
      v |= uint64_t(byte & 0x7f) << shift;
      if (!(byte & 0x80)) return v;
    }
    fail("a varint is longer than 10 bytes");
  }
  // A field's key: its number (1 .. 2^29 - 1, protobuf's range) and wire type.
  std::pair<int, int> key() {
    const uint64_t k = varint();
    if ((k >> 3) == 0 || (k >> 3) > (uint64_t(1) << 29) - 1) fail("field number " + std::to_string(k >> 3) + " out of range");
    return {int(k >> 3), int(k & 7)};
  }
  float fixed32() {
    if (end_ - p_ < 4) fail("a 32-bit value runs past the end");
    uint32_t bits = uint32_t(uint8_t(p_[0])) | uint32_t(uint8_t(p_[1])) << 8 | uint32_t(uint8_t(p_[2])) << 16 |
                    uint32_t(uint8_t(p_[3])) << 24;
    p_ += 4;
    float f;
    std::memcpy(&f, &bits, 4);
    return f;
  }
  Wire sub() {  // a length-delimited field's bytes
    const uint64_t n = varint();
    if (n > uint64_t(end_ - p_)) fail("a field's length (" + std::to_string(n) + " bytes) runs past the end");
    Wire w(p_, std::size_t(n), where_);
    p_ += n;
    return w;
  }
  void skip(int wire_type) {
    switch (wire_type) {
      case 0: varint(); return;
      case 1: if (end_ - p_ < 8) fail("a 64-bit value runs past the end"); p_ += 8; return;
      case 2: sub(); return;
      case 5: fixed32(); return;
      default: fail("unknown wire type " + std::to_string(wire_type));
    }
  }
  [[noreturn]] void fail(const std::string& what) const { throw FormatError(where_ + ": " + what); }

 private:
  const char* p_;
  const char* end_;
  const std::string& where_;
};

CanonicalFaceMesh parse_mesh(Wire w, const std::string& where) {
  std::vector<float> vertex_buffer;
  std::vector<uint64_t> index_buffer;
  uint64_t vertex_type = 0, primitive_type = 0;
  while (!w.done()) {
    const auto [field, type] = w.key();
    if (field == 1 && type == 0) {
      vertex_type = w.varint();
    } else if (field == 2 && type == 0) {
      primitive_type = w.varint();
    } else if (field == 3 && type == 5) {
      vertex_buffer.push_back(w.fixed32());
    } else if (field == 3 && type == 2) {  // packed
      Wire p = w.sub();
      while (!p.done()) vertex_buffer.push_back(p.fixed32());
    } else if (field == 4 && type == 0) {
      index_buffer.push_back(w.varint());
    } else if (field == 4 && type == 2) {
      Wire p = w.sub();
      while (!p.done()) index_buffer.push_back(p.varint());
    } else {
      w.skip(type);
    }
    if (vertex_buffer.size() > 5u * kFaceMeshPoints || index_buffer.size() > 3u * 4 * kFaceMeshPoints)
      throw FormatError(where + ": the canonical mesh is larger than a 468-point face mesh");
  }
  if (vertex_type != 0) throw FormatError(where + ": vertex type " + std::to_string(vertex_type) + " (expected 0, position and texture)");
  if (primitive_type != 0) throw FormatError(where + ": primitive type " + std::to_string(primitive_type) + " (expected 0, triangles)");
  if (vertex_buffer.size() != 5u * kFaceMeshPoints)
    throw FormatError(where + ": " + std::to_string(vertex_buffer.size()) + " vertex values, expected 5 for each of " +
                      std::to_string(kFaceMeshPoints) + " vertices");
  if (index_buffer.empty() || index_buffer.size() % 3 != 0)
    throw FormatError(where + ": " + std::to_string(index_buffer.size()) + " triangle indices, not a whole number of triangles");
  CanonicalFaceMesh m;
  for (int i = 0; i < kFaceMeshPoints; ++i) {
    const float* v = &vertex_buffer[std::size_t(5 * i)];
    for (int k = 0; k < 5; ++k)
      if (!std::isfinite(v[k])) throw FormatError(where + ": vertex " + std::to_string(i) + " is not finite");
    m.vertices.emplace_back(v[0], v[1], v[2]);
    m.uv.emplace_back(v[3], v[4]);
  }
  for (std::size_t t = 0; t < index_buffer.size(); t += 3) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      if (index_buffer[t + std::size_t(k)] >= uint64_t(kFaceMeshPoints))
        throw FormatError(where + ": triangle " + std::to_string(t / 3) + " names vertex " +
                          std::to_string(index_buffer[t + std::size_t(k)]) + " of " + std::to_string(kFaceMeshPoints));
      tri[std::size_t(k)] = int(index_buffer[t + std::size_t(k)]);
    }
    m.triangles.push_back(tri);
  }
  return m;
}

}  // namespace

CanonicalFaceMesh parse_canonical_face_mesh(const std::string& bytes, const std::string& where) {
  Wire w(bytes.data(), bytes.size(), where);
  bool found = false;
  CanonicalFaceMesh mesh;
  while (!w.done()) {
    const auto [field, type] = w.key();
    if (field == 1 && type == 2) {
      if (found) throw FormatError(where + ": two canonical meshes");
      mesh = parse_mesh(w.sub(), where);
      found = true;
    } else {
      w.skip(type);
    }
  }
  if (!found) throw FormatError(where + ": no canonical mesh (field 1) in the face geometry metadata");
  return mesh;
}

CanonicalFaceMesh read_canonical_face_mesh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path + ": cannot open (MediaPipe's canonical face mesh; scripts/fetch_mediapipe.sh fetches it)");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_canonical_face_mesh(s.str(), path);
}

}  // namespace vkm::formats
