#pragma once
// One TFLite operator as the engine records it. Each kind of operator is a
// row of the operator table (operator_table.cpp): its opcode and a recorder,
// a function that reads the operator's inputs and options through an
// OperatorRecorder and records the engine's kernels for it. Recorders are
// grouped by kind: ops_convolution.cpp, ops_elementwise.cpp, ops_pooling.cpp,
// ops_shape.cpp, ops_mediapipe.cpp (MediaPipe's custom operators). Adding an operator: its opcode (and options, if it has any)
// in the reader (models/formats/tflite_model.*), one row in the table, a
// recorder, and a test in tests/models/test_tflite.cpp.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "compute/activation.hpp"
#include "compute/conv2d.hpp"
#include "compute/conv2d_c4.hpp"
#include "compute/conv_depthwise_c4.hpp"
#include "compute/layout_ops.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor_pool.hpp"
#include "models/formats/tflite_model.hpp"

namespace vkm::models::tflite {

namespace fmt = formats::tflite;

class Network;

// What a recorder sees of its operator and of the graph around it.
class OperatorRecorder {
 public:
  OperatorRecorder(Network& network, std::size_t index);
  ~OperatorRecorder();  // hands back the temporaries nhwc() made
  OperatorRecorder(const OperatorRecorder&) = delete;
  OperatorRecorder& operator=(const OperatorRecorder&) = delete;

  const fmt::Model& model;
  const fmt::Operator& op;
  const fmt::OpOptions& options;
  Context& ctx;
  Sequence& seq;
  const Gemm& gemm;
  TensorPool& pool;
  double& macs;  // the network's multiply-accumulates per call

  const fmt::TensorInfo& in_info(std::size_t i) const;  // input i (an error if missing)
  const fmt::TensorInfo& out_info() const;              // output 0
  Chw need_chw(const fmt::TensorInfo& t) const;         // its [C][H][W] shape (an error unless rank 4)
  const std::vector<float>& constant_floats(std::size_t i) const;
  const std::vector<int32_t>& constant_ints(std::size_t i) const;
  Activation fused(fmt::Fused f) const;

  const Tensor& value(int32_t tensor);        // the device tensor holding a model tensor's value
  const Tensor& define(int32_t tensor);       // allocates a model tensor's output storage
  const Tensor& nhwc(int32_t tensor);         // its values in TFLite's row-major order (a temporary if needed)
  // The C4 layout (network.hpp): an image's C4 value (converted once if it
  // was computed plain), whether it has one, and its C4 output storage where
  // it may (the C4 layout and an image; a graph output is converted to its
  // own tensor after the last operator).
  const Tensor& quads(int32_t tensor);
  bool has_quads(int32_t tensor) const;
  bool may_define_quads(int32_t tensor) const;
  const Tensor& define_quads(int32_t tensor);
  const Tensor& constant(std::vector<float> values);
  const Tensor& constant_indices(const std::vector<int32_t>& values);  // uint32 on the device (non-negative values)
  // The network keeps its convolutions, shared with the networks of other
  // batch sizes made from it: `make` runs (packing the weights) only where
  // this operator has none yet; an operator's objects of one kind are told
  // apart by the order it asks for them in.
  const Conv2d& conv(const std::function<std::unique_ptr<Conv2d>()>& make);
  const Conv2dC4& conv_c4(const std::function<std::unique_ptr<Conv2dC4>()>& make);
  const DepthwiseConvC4& depthwise_c4(const std::function<std::unique_ptr<DepthwiseConvC4>()>& make);
  // A constant that does not depend on the batch, shared the same way.
  const Tensor& shared_constant(const std::function<std::vector<float>()>& values);

  // Operators fused into this one (see Network::find_fusions): the PAD or
  // the RESIZE_BILINEAR before a convolution, and CONV_2D epilogues.
  const fmt::Operator* fused_pad() const;
  const fmt::Operator* fused_resize() const;
  const fmt::Operator* fused_add() const;
  const fmt::Operator* fused_prelu() const;

  [[noreturn]] void unsupported(const std::string& what) const;

 private:
  Network& net_;
  std::size_t index_;
  std::vector<const Tensor*> temporaries_;
  int made_[4] = {0, 0, 0, 0};  // objects of each kind asked for (conv, conv_c4, depthwise_c4, constant)
};

using Recorder = void (*)(OperatorRecorder&);

struct OperatorKind {
  fmt::OpCode code;
  Recorder record;
};

// The table's row for an opcode, or null when the engine does not implement it.
const OperatorKind* find_operator_kind(fmt::OpCode code);

// The recorders (one per row of the table).
void op_convolution(OperatorRecorder& r);  // CONV_2D, DEPTHWISE_CONV_2D
void op_fully_connected(OperatorRecorder& r);
void op_add_mul(OperatorRecorder& r);
void op_activation(OperatorRecorder& r);  // RELU, RELU6, LOGISTIC
void op_prelu(OperatorRecorder& r);
void op_pool(OperatorRecorder& r);  // MAX_POOL_2D, AVERAGE_POOL_2D
void op_mean(OperatorRecorder& r);
void op_pad(OperatorRecorder& r);
void op_resize_bilinear(OperatorRecorder& r);
void op_depth_to_space(OperatorRecorder& r);
void op_reshape(OperatorRecorder& r);
void op_concatenation(OperatorRecorder& r);
void op_strided_slice(OperatorRecorder& r);
// MediaPipe's custom operators (ops_mediapipe.cpp).
void op_landmarks_to_transform_matrix(OperatorRecorder& r);
void op_transform_tensor_bilinear(OperatorRecorder& r);
void op_transform_landmarks(OperatorRecorder& r);

}  // namespace vkm::models::tflite
