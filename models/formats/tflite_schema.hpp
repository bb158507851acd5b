#pragma once
// The few tables of TensorFlow Lite's flatbuffer schema (schema.fbs) that
// vkmocap reads, written by hand on libflatbuffers' Table: a field's vtable
// slot is 4 + 2 * (its index in the schema). Every accessor is only used
// after Verify() has checked the table, its vectors and strings against the
// file's bytes.
#include <flatbuffers/flatbuffers.h>

#include <cstdint>

namespace vkm::formats::tflite::fb {

using flatbuffers::Offset;
using flatbuffers::String;
using flatbuffers::Vector;
using flatbuffers::Verifier;

constexpr flatbuffers::voffset_t slot(int index) { return flatbuffers::voffset_t(4 + 2 * index); }

// Options tables hold only scalars (ReshapeOptions' vector aside), so one view
// reads them all; the caller names the field index and type.
struct Options : flatbuffers::Table {
  template <typename T>
  T get(int index, T fallback) const { return GetField<T>(slot(index), fallback); }
  template <typename T>
  bool verify_scalar(Verifier& v, int index) const { return VerifyField<T>(v, slot(index), sizeof(T)); }
  const Vector<int32_t>* int_vector(int index) const { return GetPointer<const Vector<int32_t>*>(slot(index)); }
  bool verify_int_vector(Verifier& v, int index) const {
    return VerifyOffset(v, slot(index)) && v.VerifyVector(int_vector(index));
  }
};

// Int32Vector, Uint16Vector and Uint8Vector: one field `values`.
struct IndexVector : flatbuffers::Table {
  template <typename T>
  const Vector<T>* values() const { return GetPointer<const Vector<T>*>(slot(0)); }
  template <typename T>
  bool Verify(Verifier& v) const {
    return VerifyTableStart(v) && VerifyOffset(v, slot(0)) && v.VerifyVector(values<T>()) && v.EndTable();
  }
};

enum class IndexType : uint8_t { none = 0, int32 = 1, uint16 = 2, uint8 = 3 };

inline bool verify_index_vector(Verifier& v, const IndexVector* table, IndexType type) {
  if (!table) return true;
  switch (type) {
    case IndexType::int32: return table->Verify<int32_t>(v);
    case IndexType::uint16: return table->Verify<uint16_t>(v);
    case IndexType::uint8: return table->Verify<uint8_t>(v);
    default: return false;
  }
}

struct DimensionMetadata : flatbuffers::Table {
  int8_t format() const { return GetField<int8_t>(slot(0), 0); }  // 0 dense, 1 sparse CSR
  int32_t dense_size() const { return GetField<int32_t>(slot(1), 0); }
  IndexType segments_type() const { return IndexType(GetField<uint8_t>(slot(2), 0)); }
  const IndexVector* segments() const { return GetPointer<const IndexVector*>(slot(3)); }
  IndexType indices_type() const { return IndexType(GetField<uint8_t>(slot(4), 0)); }
  const IndexVector* indices() const { return GetPointer<const IndexVector*>(slot(5)); }
  bool Verify(Verifier& v) const {
    return VerifyTableStart(v) && VerifyField<int8_t>(v, slot(0), 1) && VerifyField<int32_t>(v, slot(1), 4) &&
           VerifyField<uint8_t>(v, slot(2), 1) && VerifyOffset(v, slot(3)) &&
           verify_index_vector(v, segments(), segments_type()) && VerifyField<uint8_t>(v, slot(4), 1) &&
           VerifyOffset(v, slot(5)) && verify_index_vector(v, indices(), indices_type()) && v.EndTable();
  }
};

struct SparsityParameters : flatbuffers::Table {
  const Vector<int32_t>* traversal_order() const { return GetPointer<const Vector<int32_t>*>(slot(0)); }
  const Vector<int32_t>* block_map() const { return GetPointer<const Vector<int32_t>*>(slot(1)); }
  const Vector<Offset<DimensionMetadata>>* dim_metadata() const {
    return GetPointer<const Vector<Offset<DimensionMetadata>>*>(slot(2));
  }
  bool Verify(Verifier& v) const {
    return VerifyTableStart(v) && VerifyOffset(v, slot(0)) && v.VerifyVector(traversal_order()) &&
           VerifyOffset(v, slot(1)) && v.VerifyVector(block_map()) && VerifyOffset(v, slot(2)) &&
           v.VerifyVector(dim_metadata()) && v.VerifyVectorOfTables(dim_metadata()) && v.EndTable();
  }
};

struct Tensor : flatbuffers::Table {
  const Vector<int32_t>* shape() const { return GetPointer<const Vector<int32_t>*>(slot(0)); }
  int8_t type() const { return GetField<int8_t>(slot(1), 0); }
  uint32_t buffer() const { return GetField<uint32_t>(slot(2), 0); }
  const String* name() const { return GetPointer<const String*>(slot(3)); }
  const SparsityParameters* sparsity() const { return GetPointer<const SparsityParameters*>(slot(6)); }
  bool Verify(Verifier& v) const {
    return VerifyTableStart(v) && VerifyOffset(v, slot(0)) && v.VerifyVector(shape()) &&
           VerifyField<int8_t>(v, slot(1), 1) && VerifyField<uint32_t>(v, slot(2), 4) && VerifyOffset(v, slot(3)) &&
           v.VerifyString(name()) && VerifyOffset(v, slot(6)) && v.VerifyTable(sparsity()) && v.EndTable();
  }
};

struct Operator : flatbuffers::Table {
  uint32_t opcode_index() const { return GetField<uint32_t>(slot(0), 0); }
  const Vector<int32_t>* inputs() const { return GetPointer<const Vector<int32_t>*>(slot(1)); }
  const Vector<int32_t>* outputs() const { return GetPointer<const Vector<int32_t>*>(slot(2)); }
  const Options* builtin_options() const { return GetPointer<const Options*>(slot(4)); }
  // A custom operator's options: a FlexBuffer (custom_options_format 0).
  const Vector<uint8_t>* custom_options() const { return GetPointer<const Vector<uint8_t>*>(slot(5)); }
  int8_t custom_options_format() const { return GetField<int8_t>(slot(6), 0); }
  // The options table itself is verified by the reader, which knows its fields.
  bool Verify(Verifier& v) const {
    return VerifyTableStart(v) && VerifyField<uint32_t>(v, slot(0), 4) && VerifyOffset(v, slot(1)) &&
           v.VerifyVector(inputs()) && VerifyOffset(v, slot(2)) && v.VerifyVector(outputs()) &&
           VerifyField<uint8_t>(v, slot(3), 1) && VerifyOffset(v, slot(4)) && VerifyOffset(v, slot(5)) &&
           v.VerifyVector(custom_options()) && VerifyField<int8_t>(v, slot(6), 1) && v.EndTable();
  }
};

struct SubGraph : flatbuffers::Table {
  const Vector<Offset<Tensor>>* tensors() const { return GetPointer<const Vector<Offset<Tensor>>*>(slot(0)); }
  const Vector<int32_t>* inputs() const { return GetPointer<const Vector<int32_t>*>(slot(1)); }
  const Vector<int32_t>* outputs() const { return GetPointer<const Vector<int32_t>*>(slot(2)); }
  const Vector<Offset<Operator>>* operators() const { return GetPointer<const Vector<Offset<Operator>>*>(slot(3)); }
  bool Verify(Verifier& v) const {
    return VerifyTableStart(v) && VerifyOffset(v, slot(0)) && v.VerifyVector(tensors()) &&
           v.VerifyVectorOfTables(tensors()) && VerifyOffset(v, slot(1)) && v.VerifyVector(inputs()) &&
           VerifyOffset(v, slot(2)) && v.VerifyVector(outputs()) && VerifyOffset(v, slot(3)) &&
           v.VerifyVector(operators()) && v.VerifyVectorOfTables(operators()) && v.EndTable();
  }
};

struct Buffer : flatbuffers::Table {
  const Vector<uint8_t>* data() const { return GetPointer<const Vector<uint8_t>*>(slot(0)); }
  // Large models keep a buffer outside the flatbuffer, at this file offset.
  uint64_t offset() const { return GetField<uint64_t>(slot(1), 0); }
  uint64_t size() const { return GetField<uint64_t>(slot(2), 0); }
  bool Verify(Verifier& v) const {
    return VerifyTableStart(v) && VerifyOffset(v, slot(0)) && v.VerifyVector(data()) &&
           VerifyField<uint64_t>(v, slot(1), 8) && VerifyField<uint64_t>(v, slot(2), 8) && v.EndTable();
  }
};

struct OperatorCode : flatbuffers::Table {
  int8_t deprecated_builtin_code() const { return GetField<int8_t>(slot(0), 0); }
  const String* custom_code() const { return GetPointer<const String*>(slot(1)); }
  int32_t version() const { return GetField<int32_t>(slot(2), 1); }
  int32_t builtin_code() const { return GetField<int32_t>(slot(3), 0); }
  bool Verify(Verifier& v) const {
    return VerifyTableStart(v) && VerifyField<int8_t>(v, slot(0), 1) && VerifyOffset(v, slot(1)) &&
           v.VerifyString(custom_code()) && VerifyField<int32_t>(v, slot(2), 4) &&
           VerifyField<int32_t>(v, slot(3), 4) && v.EndTable();
  }
};

struct Model : flatbuffers::Table {
  uint32_t version() const { return GetField<uint32_t>(slot(0), 0); }
  const Vector<Offset<OperatorCode>>* operator_codes() const {
    return GetPointer<const Vector<Offset<OperatorCode>>*>(slot(1));
  }
  const Vector<Offset<SubGraph>>* subgraphs() const { return GetPointer<const Vector<Offset<SubGraph>>*>(slot(2)); }
  const Vector<Offset<Buffer>>* buffers() const { return GetPointer<const Vector<Offset<Buffer>>*>(slot(4)); }
  bool Verify(Verifier& v) const {
    return VerifyTableStart(v) && VerifyField<uint32_t>(v, slot(0), 4) && VerifyOffset(v, slot(1)) &&
           v.VerifyVector(operator_codes()) && v.VerifyVectorOfTables(operator_codes()) && VerifyOffset(v, slot(2)) &&
           v.VerifyVector(subgraphs()) && v.VerifyVectorOfTables(subgraphs()) && VerifyOffset(v, slot(4)) &&
           v.VerifyVector(buffers()) && v.VerifyVectorOfTables(buffers()) && v.EndTable();
  }
};

}  // namespace vkm::formats::tflite::fb
