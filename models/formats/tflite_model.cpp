#include "models/formats/tflite_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>

#include "models/formats/mediapipe_operators.hpp"
#include "models/formats/npz.hpp"
#include "models/formats/tflite_schema.hpp"

namespace vkm::formats::tflite {
namespace {

using formats::FormatError;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw FormatError(where + ": " + what);
}

// IEEE half to float, subnormals included.
float half_to_float(uint16_t h) {
  const uint32_t sign = uint32_t(h >> 15) << 31;
  const uint32_t exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
  uint32_t bits;
  if (exponent == 0) {
    if (mantissa == 0) {
      bits = sign;
    } else {
      const float value = std::ldexp(float(mantissa), -24);
      std::memcpy(&bits, &value, 4);
      bits |= sign;
    }
  } else if (exponent == 31) {
    bits = sign | 0x7f800000u | (mantissa << 13);
  } else {
    bits = sign | ((exponent + 112) << 23) | (mantissa << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

std::size_t element_bytes(TensorType type, const std::string& where) {
  switch (type) {
    case TensorType::float32: case TensorType::int32: return 4;
    case TensorType::float16: return 2;
    case TensorType::uint8: case TensorType::int8: return 1;
    case TensorType::int64: return 8;
  }
  fail(where, "unsupported tensor type " + std::to_string(int(type)));
}

struct Reader {
  const std::string& bytes;
  const std::string& where;
  const fb::Model* model = nullptr;

  std::string tensor_where(const TensorInfo& t) const { return "tensor '" + t.name + "'"; }

  // The raw bytes of buffer `index` (empty for activations).
  std::pair<const uint8_t*, std::size_t> buffer_bytes(uint32_t index) const {
    const auto* buffers = model->buffers();
    if (!buffers || index >= buffers->size()) fail(where, "buffer index " + std::to_string(index) + " out of range");
    const fb::Buffer* buffer = buffers->Get(index);
    if (buffer->data() && buffer->data()->size() > 0) return {buffer->data()->data(), buffer->data()->size()};
    if (buffer->offset() > 1) {
      if (buffer->offset() > bytes.size() || buffer->size() > bytes.size() - buffer->offset())
        fail(where, "buffer " + std::to_string(index) + " lies outside the file (truncated?)");
      return {reinterpret_cast<const uint8_t*>(bytes.data()) + buffer->offset(), std::size_t(buffer->size())};
    }
    return {nullptr, 0};
  }
};

std::size_t count_elements(const std::vector<int32_t>& shape) {
  std::size_t n = 1;
  for (int32_t d : shape) n *= std::size_t(std::max(d, 0));
  return n;
}

// Reads the CSR-style sparse layout (TFLite's SparsityParameters) into a dense
// row-major array. `values` are the stored (non-zero) elements in traversal order.
template <typename T>
std::vector<T> densify(const fb::SparsityParameters& sparsity, const std::vector<int32_t>& shape,
                       const std::vector<T>& values, const std::string& where) {
  const auto* order = sparsity.traversal_order();
  const auto* dims = sparsity.dim_metadata();
  if (!order || !dims || order->size() != dims->size() || order->size() < shape.size())
    fail(where, "inconsistent sparsity parameters");
  const std::size_t rank = shape.size(), levels = order->size();
  const auto* block_map = sparsity.block_map();
  if (levels - rank != (block_map ? block_map->size() : 0)) fail(where, "sparsity block map does not match the levels");
  if (levels > 16) fail(where, "sparsity with more than 16 levels");
  // The first `rank` levels walk the tensor's dimensions (a permutation of
  // them), the rest the block dimensions rank.. in some order: anything else
  // would index past the coordinates below.
  std::vector<bool> seen(levels, false);
  for (std::size_t l = 0; l < levels; ++l) {
    const int32_t o = order->Get(flatbuffers::uoffset_t(l));
    const bool in_range = l < rank ? (o >= 0 && std::size_t(o) < rank) : (std::size_t(o) >= rank && std::size_t(o) < levels);
    if (o < 0 || !in_range || seen[std::size_t(o)]) fail(where, "bad traversal order");
    seen[std::size_t(o)] = true;
  }
  for (std::size_t b = 0; b < levels - rank; ++b)
    if (block_map->Get(flatbuffers::uoffset_t(b)) < 0 || std::size_t(block_map->Get(flatbuffers::uoffset_t(b))) >= rank)
      fail(where, "bad block map");
  std::vector<T> dense(count_elements(shape), T(0));
  std::vector<int64_t> coord(levels, 0);
  std::size_t next_value = 0;

  auto index_at = [&](const fb::IndexVector* vec, fb::IndexType type, std::size_t i) -> int64_t {
    if (!vec) fail(where, "sparse dimension without index arrays");
    switch (type) {
      case fb::IndexType::int32: {
        auto* v = vec->values<int32_t>();
        if (!v || i >= v->size()) break;
        return v->Get(i);
      }
      case fb::IndexType::uint16: {
        auto* v = vec->values<uint16_t>();
        if (!v || i >= v->size()) break;
        return v->Get(i);
      }
      case fb::IndexType::uint8: {
        auto* v = vec->values<uint8_t>();
        if (!v || i >= v->size()) break;
        return v->Get(i);
      }
      default: break;
    }
    fail(where, "sparse index out of range");
  };

  auto write = [&]() {
    // Level l walks original dimension order[l]; levels past the rank are the
    // inner block dimensions of the dimensions block_map names.
    std::vector<int64_t> original(rank, 0);
    for (std::size_t l = 0; l < rank; ++l) original[std::size_t(order->Get(l))] = coord[l];
    for (std::size_t b = 0; b < levels - rank; ++b) {
      const int32_t d = block_map->Get(b);
      if (d < 0 || std::size_t(d) >= rank) fail(where, "bad block map");
      const std::size_t level = std::find(order->begin(), order->end(), int32_t(rank + b)) - order->begin();
      if (level >= levels) fail(where, "block dimension missing from the traversal order");
      original[std::size_t(d)] = original[std::size_t(d)] * dims->Get(level)->dense_size() + coord[level];
    }
    std::size_t flat = 0;
    for (std::size_t d = 0; d < rank; ++d) {
      if (original[d] < 0 || original[d] >= shape[d]) fail(where, "sparse coordinate outside the shape");
      flat = flat * std::size_t(shape[d]) + std::size_t(original[d]);
    }
    if (next_value >= values.size()) fail(where, "fewer stored values than the sparsity needs");
    dense[flat] = values[next_value++];
  };

  std::function<void(std::size_t, int64_t)> walk = [&](std::size_t level, int64_t parent) {
    if (level == levels) return write();
    const fb::DimensionMetadata* dm = dims->Get(level);
    if (dm->format() == 0) {
      if (dm->dense_size() < 0 || dm->dense_size() > (1 << 24)) fail(where, "bad dense size");
      for (int64_t i = 0; i < dm->dense_size(); ++i) {
        coord[level] = i;
        walk(level + 1, parent * dm->dense_size() + i);
      }
    } else {
      const int64_t begin = index_at(dm->segments(), dm->segments_type(), std::size_t(parent));
      const int64_t end = index_at(dm->segments(), dm->segments_type(), std::size_t(parent) + 1);
      if (begin > end) fail(where, "decreasing sparse segments");
      for (int64_t j = begin; j < end; ++j) {
        coord[level] = index_at(dm->indices(), dm->indices_type(), std::size_t(j));
        walk(level + 1, j);
      }
    }
  };
  walk(0, 0);
  if (next_value != values.size()) fail(where, "more stored values than the sparsity uses");
  return dense;
}

// The fields of one operator's options table, each checked before it is read.
class OptionsFields {
 public:
  OptionsFields(const fb::Options& table, flatbuffers::Verifier& verifier, const std::string& where)
      : t_(table), verifier_(verifier), where_(where) {}
  int8_t i8(int index, int8_t fallback) const {
    if (!t_.verify_scalar<int8_t>(verifier_, index)) fail(where_, "corrupt operator options");
    return t_.get<int8_t>(index, fallback);
  }
  int32_t i32(int index, int32_t fallback) const {
    if (!t_.verify_scalar<int32_t>(verifier_, index)) fail(where_, "corrupt operator options");
    return t_.get<int32_t>(index, fallback);
  }
  bool flag(int index) const { return i8(index, 0) != 0; }
  void int_vector(int index) const {
    if (!t_.verify_int_vector(verifier_, index)) fail(where_, "corrupt operator options");
  }

 private:
  const fb::Options& t_;
  flatbuffers::Verifier& verifier_;
  const std::string& where_;
};

// The operators the reader accepts, one row each: the opcode and how its
// options table (TFLite's schema, field by field) is read; null for
// operators without options. DENSIFY and DEQUANTIZE are folded at load.
struct OperatorFormat {
  OpCode code;
  void (*read)(const OptionsFields& f, OpOptions& o);
};

void conv_2d_options(const OptionsFields& f, OpOptions& o) {
  o.padding = Padding(f.i8(0, 0));
  o.stride_w = f.i32(1, 1), o.stride_h = f.i32(2, 1);
  o.activation = Fused(f.i8(3, 0));
  o.dilation_w = f.i32(4, 1), o.dilation_h = f.i32(5, 1);
}
void depthwise_conv_2d_options(const OptionsFields& f, OpOptions& o) {
  o.padding = Padding(f.i8(0, 0));
  o.stride_w = f.i32(1, 1), o.stride_h = f.i32(2, 1);
  o.depth_multiplier = f.i32(3, 1);
  o.activation = Fused(f.i8(4, 0));
  o.dilation_w = f.i32(5, 1), o.dilation_h = f.i32(6, 1);
}
void pool_2d_options(const OptionsFields& f, OpOptions& o) {
  o.padding = Padding(f.i8(0, 0));
  o.stride_w = f.i32(1, 1), o.stride_h = f.i32(2, 1);
  o.filter_w = f.i32(3, 1), o.filter_h = f.i32(4, 1);
  o.activation = Fused(f.i8(5, 0));
}
void fully_connected_options(const OptionsFields& f, OpOptions& o) {
  o.activation = Fused(f.i8(0, 0));
  o.keep_num_dims = f.flag(2);
}
void concatenation_options(const OptionsFields& f, OpOptions& o) {
  o.axis = f.i32(0, 0);
  o.activation = Fused(f.i8(1, 0));
}
void activation_only_options(const OptionsFields& f, OpOptions& o) { o.activation = Fused(f.i8(0, 0)); }
void resize_bilinear_options(const OptionsFields& f, OpOptions& o) {
  o.align_corners = f.flag(2);
  o.half_pixel_centers = f.flag(3);
}
void mean_options(const OptionsFields& f, OpOptions& o) { o.keep_dims = f.flag(0); }
void strided_slice_options(const OptionsFields& f, OpOptions& o) {
  o.begin_mask = f.i32(0, 0), o.end_mask = f.i32(1, 0), o.ellipsis_mask = f.i32(2, 0);
  o.new_axis_mask = f.i32(3, 0), o.shrink_axis_mask = f.i32(4, 0);
}
void depth_to_space_options(const OptionsFields& f, OpOptions& o) { o.block_size = f.i32(0, 1); }
void reshape_options(const OptionsFields& f, OpOptions&) { f.int_vector(0); }

constexpr OperatorFormat kOperatorFormats[] = {
    {OpCode::add, activation_only_options},
    {OpCode::average_pool_2d, pool_2d_options},
    {OpCode::concatenation, concatenation_options},
    {OpCode::conv_2d, conv_2d_options},
    {OpCode::depthwise_conv_2d, depthwise_conv_2d_options},
    {OpCode::depth_to_space, depth_to_space_options},
    {OpCode::dequantize, nullptr},
    {OpCode::fully_connected, fully_connected_options},
    {OpCode::logistic, nullptr},
    {OpCode::max_pool_2d, pool_2d_options},
    {OpCode::mul, activation_only_options},
    {OpCode::relu, nullptr},
    {OpCode::relu6, nullptr},
    {OpCode::reshape, reshape_options},
    {OpCode::resize_bilinear, resize_bilinear_options},
    {OpCode::pad, nullptr},
    {OpCode::mean, mean_options},
    {OpCode::strided_slice, strided_slice_options},
    {OpCode::prelu, nullptr},
    {OpCode::densify, nullptr},
};

const OperatorFormat* operator_format(int32_t code) {
  for (const OperatorFormat& f : kOperatorFormats)
    if (int32_t(f.code) == code) return &f;
  return nullptr;
}

OpOptions read_options(const fb::Operator& op, const OperatorFormat& format, flatbuffers::Verifier& verifier,
                       const std::string& where) {
  OpOptions o;
  const fb::Options* t = op.builtin_options();
  if (!t) return o;
  if (!t->VerifyTableStart(verifier)) fail(where, "corrupt operator options");
  if (format.read) format.read(OptionsFields(*t, verifier, where), o);
  if (!verifier.EndTable()) fail(where, "corrupt operator options");
  return o;
}

}  // namespace

const char* op_name(int32_t code) {
  static const char* const names[] = {
      "ADD", "AVERAGE_POOL_2D", "CONCATENATION", "CONV_2D", "DEPTHWISE_CONV_2D", "DEPTH_TO_SPACE", "DEQUANTIZE",
      "EMBEDDING_LOOKUP", "FLOOR", "FULLY_CONNECTED", "HASHTABLE_LOOKUP", "L2_NORMALIZATION", "L2_POOL_2D",
      "LOCAL_RESPONSE_NORMALIZATION", "LOGISTIC", "LSH_PROJECTION", "LSTM", "MAX_POOL_2D", "MUL", "RELU",
      "RELU_N1_TO_1", "RELU6", "RESHAPE", "RESIZE_BILINEAR", "RNN", "SOFTMAX", "SPACE_TO_DEPTH", "SVDF", "TANH",
      "CONCAT_EMBEDDINGS", "SKIP_GRAM", "CALL", "CUSTOM", "EMBEDDING_LOOKUP_SPARSE", "PAD",
      "UNIDIRECTIONAL_SEQUENCE_RNN", "GATHER", "BATCH_TO_SPACE_ND", "SPACE_TO_BATCH_ND", "TRANSPOSE", "MEAN", "SUB",
      "DIV", "SQUEEZE", "UNIDIRECTIONAL_SEQUENCE_LSTM", "STRIDED_SLICE", "BIDIRECTIONAL_SEQUENCE_RNN", "EXP",
      "TOPK_V2", "SPLIT", "LOG_SOFTMAX", "DELEGATE", "BIDIRECTIONAL_SEQUENCE_LSTM", "CAST", "PRELU", "MAXIMUM",
      "ARG_MAX", "MINIMUM", "LESS", "NEG", "PADV2", "GREATER", "GREATER_EQUAL", "LESS_EQUAL", "SELECT", "SLICE",
      "SIN", "TRANSPOSE_CONV", "SPARSE_TO_DENSE", "TILE", "EXPAND_DIMS", "EQUAL", "NOT_EQUAL", "LOG", "SUM", "SQRT",
      "RSQRT", "SHAPE", "POW", "ARG_MIN", "FAKE_QUANT", "REDUCE_PROD", "REDUCE_MAX", "PACK", "LOGICAL_OR", "ONE_HOT",
      "LOGICAL_AND", "LOGICAL_NOT", "UNPACK", "REDUCE_MIN", "FLOOR_DIV", "REDUCE_ANY", "SQUARE", "ZEROS_LIKE", "FILL",
      "FLOOR_MOD", "RANGE", "RESIZE_NEAREST_NEIGHBOR", "LEAKY_RELU", "SQUARED_DIFFERENCE", "MIRROR_PAD", "ABS",
      "SPLIT_V", "UNIQUE", "CEIL", "REVERSE_V2", "ADD_N", "GATHER_ND", "COS", "WHERE", "RANK", "ELU",
      "REVERSE_SEQUENCE", "MATRIX_DIAG", "QUANTIZE", "MATRIX_SET_DIAG", "ROUND", "HARD_SWISH", "IF", "WHILE",
      "NON_MAX_SUPPRESSION_V4", "NON_MAX_SUPPRESSION_V5", "SCATTER_ND", "SELECT_V2", "DENSIFY", "SEGMENT_SUM",
      "BATCH_MATMUL"};
  if (code >= 0 && std::size_t(code) < std::size(names)) return names[code];
  switch (OpCode(code)) {
    case OpCode::landmarks_to_transform_matrix: return "Landmarks2TransformMatrix";
    case OpCode::transform_tensor_bilinear: return "TransformTensorBilinear";
    case OpCode::transform_landmarks: return "TransformLandmarks";
    default: break;
  }
  static thread_local std::string unknown;
  unknown = "builtin code " + std::to_string(code);
  return unknown.c_str();
}

std::size_t TensorInfo::elements() const { return count_elements(shape); }

int32_t Model::find_tensor(const std::string& name) const {
  for (std::size_t i = 0; i < tensors.size(); ++i)
    if (tensors[i].name == name) return int32_t(i);
  return -1;
}

Model parse_tflite(const std::string& bytes, const std::string& where) {
  if (bytes.size() < 8) fail(where, "too short for a TFLite file (" + std::to_string(bytes.size()) + " bytes)");
  if (std::memcmp(bytes.data() + 4, "TFL3", 4) != 0) fail(where, "not a TFLite file (no TFL3 identifier)");
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  flatbuffers::Verifier verifier(data, bytes.size(), 128, 10'000'000);
  if (!verifier.VerifyBuffer<fb::Model>("TFL3")) fail(where, "corrupt or truncated flatbuffer");
  Reader r{bytes, where, flatbuffers::GetRoot<fb::Model>(data)};
  const fb::Model& fm = *r.model;
  if (fm.version() != 3) fail(where, "unsupported schema version " + std::to_string(fm.version()));
  if (!fm.subgraphs() || fm.subgraphs()->size() != 1)
    fail(where, "expected exactly one subgraph, found " + std::to_string(fm.subgraphs() ? fm.subgraphs()->size() : 0));
  const fb::SubGraph& graph = *fm.subgraphs()->Get(0);
  if (!graph.tensors() || !graph.operators() || !graph.inputs() || !graph.outputs()) fail(where, "incomplete subgraph");

  Model m;
  m.path = where;
  const std::size_t tensor_count = graph.tensors()->size();
  std::vector<const fb::SparsityParameters*> sparsity(tensor_count, nullptr);
  for (std::size_t i = 0; i < tensor_count; ++i) {
    const fb::Tensor& ft = *graph.tensors()->Get(flatbuffers::uoffset_t(i));
    TensorInfo t;
    t.name = ft.name() ? ft.name()->str() : "tensor " + std::to_string(i);
    if (ft.shape()) t.shape.assign(ft.shape()->begin(), ft.shape()->end());
    if (t.shape.size() > 8) fail(where, "tensor '" + t.name + "' has rank " + std::to_string(t.shape.size()) + " (at most 8)");
    std::size_t elements = 1;
    for (int32_t d : t.shape) {
      if (d < 0 || d > (1 << 26)) fail(where, "tensor '" + t.name + "' has a bad dimension " + std::to_string(d));
      // Checked so that no element count wraps (a (2^26, 2^26, 2^12) shape was 0 elements).
      elements *= std::size_t(d);
      if (elements > (std::size_t(1) << 31)) fail(where, "tensor '" + t.name + "' has implausibly many elements");
    }
    t.type = TensorType(ft.type());
    const std::size_t esize = element_bytes(t.type, where + ": tensor '" + t.name + "'");
    auto [raw, size] = r.buffer_bytes(ft.buffer());
    sparsity[i] = ft.sparsity();
    if (raw) {
      t.constant = true;
      const std::size_t stored = sparsity[i] ? size / esize : t.elements();
      if (size != stored * esize)
        fail(where, "tensor '" + t.name + "' has " + std::to_string(size) + " bytes of data, its shape needs " +
                        std::to_string(stored * esize));
      if (t.type == TensorType::float32) {
        t.values.resize(stored);
        std::memcpy(t.values.data(), raw, size);
      } else if (t.type == TensorType::float16) {
        t.values.resize(stored);
        for (std::size_t k = 0; k < stored; ++k) {
          uint16_t h;
          std::memcpy(&h, raw + 2 * k, 2);
          t.values[k] = half_to_float(h);
        }
      } else if (t.type == TensorType::int32) {
        t.integers.resize(stored);
        std::memcpy(t.integers.data(), raw, size);
      } else if (t.type == TensorType::int64) {
        t.integers.resize(stored);
        for (std::size_t k = 0; k < stored; ++k) {
          int64_t v;
          std::memcpy(&v, raw + 8 * k, 8);
          if (v < INT32_MIN || v > INT32_MAX) fail(where, "tensor '" + t.name + "' has an int64 out of int32 range");
          t.integers[k] = int32_t(v);
        }
      } else {
        fail(where, "tensor '" + t.name + "' holds quantized (8-bit) data, which vkmocap does not run");
      }
    }
    m.tensors.push_back(std::move(t));
  }
  auto check_index = [&](int32_t index, bool optional) {
    if (optional && index == -1) return;
    if (index < 0 || std::size_t(index) >= tensor_count)
      fail(where, "tensor index " + std::to_string(index) + " out of range");
  };
  for (int32_t i : *graph.inputs()) check_index(i, false), m.inputs.push_back(i);
  for (int32_t i : *graph.outputs()) check_index(i, false), m.outputs.push_back(i);

  const auto* codes = fm.operator_codes();
  for (flatbuffers::uoffset_t k = 0; k < graph.operators()->size(); ++k) {
    const fb::Operator& fop = *graph.operators()->Get(k);
    if (!codes || fop.opcode_index() >= codes->size()) fail(where, "operator " + std::to_string(k) + " has a bad opcode index");
    const fb::OperatorCode& fcode = *codes->Get(fop.opcode_index());
    // Schema 3a moved codes above 127 to builtin_code; older files only set the deprecated byte.
    const int32_t code = std::max<int32_t>(fcode.builtin_code(), fcode.deprecated_builtin_code());
    Operator op;
    const OperatorFormat* format = nullptr;
    if (code == 32) {
      const std::string name = fcode.custom_code() ? fcode.custom_code()->str() : std::string();
      if (!mediapipe_operator(name, op.code)) fail(where, "custom operator '" + name + "' is not supported");
    } else {
      format = operator_format(code);
      if (!format) fail(where, std::string("operator ") + op_name(code) + " (operator " + std::to_string(k) + ") is not supported");
      op.code = OpCode(code);
    }
    const std::string op_where = where + ": operator " + std::to_string(k) + " (" + op_name(int32_t(op.code)) + ")";
    if (fop.inputs()) for (int32_t i : *fop.inputs()) check_index(i, true), op.inputs.push_back(i);
    if (fop.outputs()) for (int32_t i : *fop.outputs()) check_index(i, false), op.outputs.push_back(i);
    if (op.outputs.empty()) fail(op_where, "no output");
    if (format) {
      op.options = read_options(fop, *format, verifier, op_where);
    } else {
      if (fop.custom_options_format() != 0) fail(op_where, "custom options are not a FlexBuffer");
      const auto* custom = fop.custom_options();
      op.options = read_mediapipe_options(op.code, fcode.version(), custom ? custom->data() : nullptr,
                                          custom ? custom->size() : 0, op_where);
    }
    m.operators.push_back(std::move(op));
  }

  // Fold DENSIFY and DEQUANTIZE of constants: the result becomes a constant.
  // A DEQUANTIZE input that nothing else reads hands its values over (the
  // float16 weights of MediaPipe's models would otherwise be held twice).
  std::vector<int> readers(tensor_count, 0);
  for (const Operator& op : m.operators)
    for (int32_t i : op.inputs)
      if (i >= 0) ++readers[std::size_t(i)];
  std::vector<Operator> computing;
  for (Operator& op : m.operators) {
    const std::string op_where = where + ": " + op_name(int32_t(op.code));
    if (op.code == OpCode::densify || op.code == OpCode::dequantize) {
      if (op.inputs.size() != 1 || op.inputs[0] < 0) fail(op_where, "expects one input");
      TensorInfo& in = m.tensors[std::size_t(op.inputs[0])];
      TensorInfo& out = m.tensors[std::size_t(op.outputs[0])];
      if (!in.constant) fail(op_where, "of a non-constant tensor '" + in.name + "' is not supported");
      if (op.code == OpCode::densify) {
        const auto* sp = sparsity[std::size_t(op.inputs[0])];
        if (!sp) fail(op_where, "input '" + in.name + "' has no sparsity parameters");
        out.values = densify(*sp, in.shape, in.values, where + ": tensor '" + in.name + "'");
      } else {
        if (sparsity[std::size_t(op.inputs[0])]) fail(op_where, "of a sparse tensor needs DENSIFY first");
        if (readers[std::size_t(op.inputs[0])] == 1 && &in != &out) {
          out.values = std::move(in.values);
          in.values.clear();  // moved-from: left empty, not unspecified
        } else {
          out.values = in.values;
        }
      }
      if (out.values.size() != out.elements()) fail(op_where, "output '" + out.name + "' does not match its shape");
      out.constant = true;
      out.type = TensorType::float32;
      continue;
    }
    computing.push_back(std::move(op));
  }
  m.operators = std::move(computing);
  for (std::size_t i = 0; i < tensor_count; ++i)
    if (sparsity[i] && m.tensors[i].constant) {
      bool consumed_by_compute = false;
      for (const Operator& op : m.operators)
        consumed_by_compute |= std::find(op.inputs.begin(), op.inputs.end(), int32_t(i)) != op.inputs.end();
      if (consumed_by_compute) fail(where, "sparse tensor '" + m.tensors[i].name + "' is used without DENSIFY");
    }
  return m;
}

Model read_tflite(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw formats::FormatError(path + ": is a folder, not a .tflite file");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw formats::FormatError(path + ": cannot open");
  std::string bytes;
  if (std::filesystem::is_regular_file(path, ec)) {
    // One allocation of the file's size and one read: a stringstream grows by
    // doubling and its str() copies again, which for 6 MB models was a third
    // of a detector's start-up (every fresh page is a page fault).
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec || size > (std::uintmax_t(1) << 31)) throw formats::FormatError(path + ": cannot tell its size, or over 2 GiB");
    bytes.resize(std::size_t(size));
    if (!file.read(bytes.data(), std::streamsize(size))) throw formats::FormatError(path + ": cannot read");
  } else {  // a pipe or a device: read to its end
    bytes.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
    if (file.bad()) throw formats::FormatError(path + ": cannot read");
  }
  return parse_tflite(bytes, path);
}

}  // namespace vkm::formats::tflite
