#pragma once
// MediaPipe's custom TFLite operators (mediapipe/util/tflite/operations):
// the three that face_landmark_with_attention.tflite uses to crop its
// feature map around the lips and eyes and to map the crops' landmarks back.
// A custom operator is TFLite's CUSTOM with a name, a version and options in
// a FlexBuffer map; this reads the name and the options into the engine's
// OpCode and OpOptions, verified and range-checked.
#include <cstddef>
#include <cstdint>
#include <string>

#include "models/formats/tflite_model.hpp"

namespace vkm::formats::tflite {

// Sets `code` for a custom operator's name; false when vkmocap does not
// implement the operator.
bool mediapipe_operator(const std::string& name, OpCode& code);

// Reads the options of `code` (a MediaPipe operator) from its FlexBuffer;
// throws FormatError (prefixed with `where`) on a version other than 2, a
// corrupt buffer, a missing or out-of-range field.
OpOptions read_mediapipe_options(OpCode code, int32_t version, const uint8_t* options, std::size_t size,
                                 const std::string& where);

}  // namespace vkm::formats::tflite
