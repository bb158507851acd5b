// The operators the engine implements: one row each (opcode, recorder).
#include "models/tflite/operator.hpp"

namespace vkm::models::tflite {

using fmt::OpCode;

namespace {

constexpr OperatorKind kOperators[] = {
    {OpCode::conv_2d, op_convolution},
    {OpCode::depthwise_conv_2d, op_convolution},
    {OpCode::fully_connected, op_fully_connected},
    {OpCode::add, op_add_mul},
    {OpCode::mul, op_add_mul},
    {OpCode::relu, op_activation},
    {OpCode::relu6, op_activation},
    {OpCode::logistic, op_activation},
    {OpCode::prelu, op_prelu},
    {OpCode::max_pool_2d, op_pool},
    {OpCode::average_pool_2d, op_pool},
    {OpCode::mean, op_mean},
    {OpCode::pad, op_pad},
    {OpCode::resize_bilinear, op_resize_bilinear},
    {OpCode::depth_to_space, op_depth_to_space},
    {OpCode::reshape, op_reshape},
    {OpCode::concatenation, op_concatenation},
    {OpCode::strided_slice, op_strided_slice},
    {OpCode::landmarks_to_transform_matrix, op_landmarks_to_transform_matrix},
    {OpCode::transform_tensor_bilinear, op_transform_tensor_bilinear},
    {OpCode::transform_landmarks, op_transform_landmarks},
};

}  // namespace

const OperatorKind* find_operator_kind(OpCode code) {
  for (const OperatorKind& k : kOperators)
    if (k.code == code) return &k;
  return nullptr;
}

}  // namespace vkm::models::tflite
