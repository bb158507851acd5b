#include "host/detect/openpose_keypoints.hpp"

namespace vkm::host::detect {

// Jaw 0-16 (the person's right ear, chin 8, left ear), brows 17-26, nose
// 27-35, eyes 36-47, lips 48-67: face-mesh vertices at those landmarks.
const int kFaceMeshToIbug68[68] = {
    127, 234, 93, 132, 58, 172, 136, 149, 152, 378, 365, 397, 288, 361, 323, 454, 356,  // jaw
    70, 63, 105, 66, 107, 336, 296, 334, 293, 300,                                     // brows
    168, 197, 5, 4, 98, 97, 2, 326, 327,                                               // nose
    33, 160, 158, 133, 153, 144, 362, 385, 387, 263, 373, 380,                         // eyes
    61, 40, 37, 0, 267, 270, 291, 321, 314, 17, 84, 91,                                // outer lips
    78, 81, 13, 311, 308, 402, 14, 178};                                               // inner lips

namespace {

Keypoint at(const Landmark& l) { return {float(l.x), float(l.y), l.visibility}; }

Keypoint mid(const Landmark& a, const Landmark& b) {
  return {float((a.x + b.x) / 2), float((a.y + b.y) / 2), std::min(a.visibility, b.visibility)};
}

}  // namespace

std::vector<Keypoint> openpose_keypoints(const PersonLandmarks& p) {
  std::vector<Keypoint> k(kOpenPoseKeypoints);
  const auto& b = p.body;
  if (b.size() >= 33) {
    // BODY_25 <- BlazePose (person's left/right on both sides).
    k[0] = at(b[0]);
    k[1] = mid(b[11], b[12]);  // neck: between the shoulders
    k[2] = at(b[12]), k[3] = at(b[14]), k[4] = at(b[16]);
    k[5] = at(b[11]), k[6] = at(b[13]), k[7] = at(b[15]);
    k[8] = mid(b[23], b[24]);
    k[9] = at(b[24]), k[10] = at(b[26]), k[11] = at(b[28]);
    k[12] = at(b[23]), k[13] = at(b[25]), k[14] = at(b[27]);
    k[15] = at(b[5]), k[16] = at(b[2]), k[17] = at(b[8]), k[18] = at(b[7]);
    // Feet: BlazePose has one toe point per foot (the tip of the foot), given to the big
    // toe. The small toes (20, 23) stay unseen (confidence 0, as OpenPose writes a point it
    // did not find): the tip is not where a model's small toe can be, so a fit pulled to it
    // would bend the foot, and the fit's error would count a point nobody detected.
    k[19] = at(b[31]), k[21] = at(b[29]);
    k[22] = at(b[32]), k[24] = at(b[30]);
  }
  for (int side = 0; side < 2; ++side) {
    const HandLandmarks& h = side == 0 ? p.left_hand : p.right_hand;
    if (!h.found) continue;
    for (int i = 0; i < 21; ++i) k[25 + 21 * side + i] = at(h.points[i]);
  }
  if (p.face.found && p.face.points.size() == 468) {
    for (int i = 0; i < 68; ++i) k[67 + i] = at(p.face.points[kFaceMeshToIbug68[i]]);
    k[67 + 68] = mid(p.face.points[33], p.face.points[133]);   // right pupil: between the eye corners
    k[67 + 69] = mid(p.face.points[362], p.face.points[263]);  // left pupil
  }
  return k;
}

std::vector<Eigen::Vector3f> openpose_world(const PersonLandmarks& p) {
  if (p.world.size() < 33) return {};
  auto at = [&](int k) { return Eigen::Vector3f(float(p.world[k].x), float(p.world[k].y), float(p.world[k].z)); };
  auto mid = [&](int a, int b) { return Eigen::Vector3f((at(a) + at(b)) / 2); };
  // The same BlazePose -> BODY_25 correspondence as the 2D keypoints. The small toes (20, 23)
  // repeat the foot's tip: the fit weighs a world point by its 2D keypoint's confidence,
  // which is 0 for them, so they are never used.
  const std::vector<Eigen::Vector3f> w = {
      at(0),  mid(11, 12), at(12), at(14), at(16), at(11), at(13), at(15), mid(23, 24), at(24), at(26), at(28), at(23),
      at(25), at(27),      at(5),  at(2),  at(8),  at(7),  at(31), at(31), at(29),      at(32), at(32), at(30)};
  std::vector<Eigen::Vector3f> out;
  for (const Eigen::Vector3f& v : w) out.push_back(v - w[8]);
  return out;
}

std::vector<PersonDetection> person_detections(const std::vector<PersonLandmarks>& people) {
  std::vector<PersonDetection> out;
  for (const PersonLandmarks& p : people)
    if (std::optional<PersonDetection> d = detection_from_keypoints(openpose_keypoints(p))) {
      d->world = openpose_world(p);
      if (p.face.found && p.face.points.size() == kFaceMeshKeypoints)
        for (const Landmark& l : p.face.points) d->face_mesh.push_back(at(l));  // as the 70 face points
      if (p.face.found && p.face.iris.size() == kIrisKeypoints)
        for (const Landmark& l : p.face.iris) d->iris.push_back(at(l));
      out.push_back(std::move(*d));
    }
  return out;
}

}  // namespace vkm::host::detect
