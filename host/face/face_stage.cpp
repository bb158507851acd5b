#include "host/face/face_stage.hpp"

#include "host/regress/weak_perspective.hpp"

namespace vkm::host::face {

FaceStage::FaceStage(const smplx::Model& model, const formats::CanonicalFaceMesh* mesh, FaceFitOptions options)
    : fitter_(model, options, mesh), eyes_(model) {}

void FaceStage::fit(std::vector<PersonResult>& people, StageTimer& timer) {
  ScopedStage s(timer, "face");
  ++frame_;
  for (PersonResult& p : people) {
    const std::vector<Keypoint>& k = p.detection.keypoints;
    std::vector<Keypoint> face;
    if (k.size() >= kOpenPoseKeypoints) face.assign(k.begin() + kFaceFirst, k.begin() + kFaceFirst + kFaceKeypoints);
    const fit::Camera camera = regress::body_camera_in_image(
        p.body_camera, p.body_crop.scale_ratio, Eigen::Vector2d(p.body_crop.top_left.x, p.body_crop.top_left.y));
    const int track = p.detection.track_id;
    auto last = track >= 0 ? tracks_.find(track) : tracks_.end();
    if (last != tracks_.end() && frame_ - last->second.last_frame > kKeepFrames) last = tracks_.end();
    // A tracked face starts where the track's last one ended (the head from
    // integration, which the body's own warm start and smoothing carry).
    FaceStart start;
    if (last != tracks_.end()) start = {last->second.jaw, last->second.expression};
    const FaceFit f =
        fitter_.fit(p.params, camera, face, p.detection.face_mesh, last != tracks_.end() ? &start : nullptr);
    p.face = {to_string(f.status), f.points, f.points == 0 ? "none" : f.mesh ? "face_mesh" : "openpose", f.error_px};
    p.face.eyes = to_string(p.detection.iris.empty() ? EyeStatus::no_iris : EyeStatus::face_not_fitted);
    if (f.status != FaceStatus::fitted) {
      if (last == tracks_.end()) continue;
      // The track's last face, jaw, expression and eyes, for a face that is
      // missing in this frame.
      p.face.status = std::string(reason(f.status)) + ": kept the previous frame's face";
      p.face.eyes = "kept the previous frame's eyes";
      p.params.jaw_pose = last->second.jaw;
      p.params.expression = last->second.expression;
      p.params.leye_pose = last->second.leye, p.params.reye_pose = last->second.reye;
      continue;
    }
    apply_face(p.params, f);
    const EyeFit e = eyes_.fit(p.params, camera, p.detection.iris, p.detection.face_mesh);
    p.face.eyes = to_string(e.status);
    p.face.eye_error_px = e.error_px;
    if (e.status == EyeStatus::fitted) p.params.leye_pose = e.left, p.params.reye_pose = e.right;
    if (track >= 0)
      tracks_[track] = {p.params.jaw_pose, p.params.leye_pose, p.params.reye_pose, p.params.expression, frame_};
  }
  // Tracks whose faces are too old to keep are forgotten.
  for (auto it = tracks_.begin(); it != tracks_.end();)
    it = frame_ - it->second.last_frame > kKeepFrames ? tracks_.erase(it) : std::next(it);
}

}  // namespace vkm::host::face
