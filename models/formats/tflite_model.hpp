#pragma once
// A TensorFlow Lite model read into plain C++: tensors (shape, name, constant
// data as float32 or int32) and operators with their options. fp16 weights
// behind DEQUANTIZE and sparse weights behind DENSIFY are folded into float32
// constants at load, so the operator list holds only the ops that compute.
// The reader is strict: the flatbuffer is verified, every index and size is
// checked, and an operator vkmocap does not implement is an error naming it.
#include <cstdint>
#include <string>
#include <vector>

namespace vkm::formats::tflite {

// TFLite's BuiltinOperator values, for the operators vkmocap implements.
enum class OpCode : int32_t {
  add = 0,
  average_pool_2d = 1,
  concatenation = 2,
  conv_2d = 3,
  depthwise_conv_2d = 4,
  depth_to_space = 5,
  dequantize = 6,
  fully_connected = 9,
  logistic = 14,
  max_pool_2d = 17,
  mul = 18,
  relu = 19,
  relu6 = 21,
  reshape = 22,
  resize_bilinear = 23,
  pad = 34,
  mean = 40,
  strided_slice = 45,
  prelu = 54,
  densify = 124,
  // MediaPipe's custom operators (TFLite's CUSTOM, 32, with these names),
  // numbered by vkmocap outside TFLite's builtin range.
  landmarks_to_transform_matrix = 10001,  // "Landmarks2TransformMatrix" (version 2)
  transform_tensor_bilinear = 10002,      // "TransformTensorBilinear" (version 2)
  transform_landmarks = 10003,            // "TransformLandmarks" (version 2)
};
const char* op_name(int32_t code);  // TFLite's name for any builtin code or MediaPipe operator ("builtin code N" if unknown)

enum class Padding : int8_t { same = 0, valid = 1 };
// Fused activations (TFLite's ActivationFunctionType).
enum class Fused : int8_t { none = 0, relu = 1, relu_n1_to_1 = 2, relu6 = 3, tanh = 4 };

struct OpOptions {
  Padding padding = Padding::same;
  int stride_w = 1, stride_h = 1, dilation_w = 1, dilation_h = 1;
  int filter_w = 1, filter_h = 1;  // pooling window
  int depth_multiplier = 1;
  Fused activation = Fused::none;
  int axis = 0;                    // concatenation
  bool keep_dims = false;          // mean
  bool keep_num_dims = false;      // fully connected
  bool align_corners = false, half_pixel_centers = false;  // resize
  int block_size = 1;              // depth to space
  int begin_mask = 0, end_mask = 0, shrink_axis_mask = 0, ellipsis_mask = 0, new_axis_mask = 0;  // strided slice
  // MediaPipe's custom operators (their FlexBuffer options, mediapipe_operators.hpp).
  int output_w = 0, output_h = 0;                 // the crop's size (both operators that make or use crops)
  int left_rotation_idx = 0, right_rotation_idx = 0;  // the landmarks whose line sets the crop's rotation
  float scale_x = 1.f, scale_y = 1.f;             // the crop's size over the landmarks' extent
  float target_rotation = 0.f;                    // radians
  std::vector<int32_t> subset_idxs;               // the landmarks whose extent sets the crop
};

enum class TensorType : int8_t { float32 = 0, float16 = 1, int32 = 2, uint8 = 3, int64 = 4, int8 = 9 };

struct TensorInfo {
  std::string name;
  std::vector<int32_t> shape;
  TensorType type = TensorType::float32;
  bool constant = false;
  std::vector<float> values;      // float constants (after dequantize / densify)
  std::vector<int32_t> integers;  // int32 constants (shapes, paddings, axes, slices)
  std::size_t elements() const;
};

struct Operator {
  OpCode code;
  std::vector<int32_t> inputs, outputs;  // tensor indices; -1 = optional input left out
  OpOptions options;
};

struct Model {
  std::string path;
  std::vector<TensorInfo> tensors;
  std::vector<Operator> operators;  // in execution order
  std::vector<int32_t> inputs, outputs;

  const TensorInfo& tensor(int32_t index) const { return tensors.at(std::size_t(index)); }
  int32_t find_tensor(const std::string& name) const;  // -1 if absent
};

// Reads a .tflite file; throws formats::FormatError naming the file and the problem.
Model read_tflite(const std::string& path);
// The same on bytes in memory (`where` names them in errors).
Model parse_tflite(const std::string& bytes, const std::string& where);

}  // namespace vkm::formats::tflite
