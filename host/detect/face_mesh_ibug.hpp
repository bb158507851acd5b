#pragma once
// Which of MediaPipe's 468 face-mesh points stands for each of the 68 iBUG
// (OpenPose) face points: the detector's face keypoints, and the anchors
// that register the canonical face mesh onto a body model's face landmarks.
namespace vkm::host::detect {

// Face-mesh vertex behind each of the 68 iBUG face points (defined in openpose_keypoints.cpp).
extern const int kFaceMeshToIbug68[68];

}  // namespace vkm::host::detect
