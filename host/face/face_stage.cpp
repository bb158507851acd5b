#include "host/face/face_stage.hpp"

#include "host/regress/weak_perspective.hpp"

namespace vkm::host::face {

FaceStage::FaceStage(const smplx::Model& model, const formats::CanonicalFaceMesh* mesh, FaceFitOptions options)
    : fitter_(model, options, mesh), eyes_(model) {}

void FaceStage::fit(std::vector<PersonResult>& people, StageTimer& timer) const {
  ScopedStage s(timer, "face");
  for (PersonResult& p : people) {
    const std::vector<Keypoint>& k = p.detection.keypoints;
    std::vector<Keypoint> face;
    if (k.size() >= kOpenPoseKeypoints) face.assign(k.begin() + kFaceFirst, k.begin() + kFaceFirst + kFaceKeypoints);
    const fit::Camera camera = regress::body_camera_in_image(
        p.body_camera, p.body_crop.scale_ratio, Eigen::Vector2d(p.body_crop.top_left.x, p.body_crop.top_left.y));
    const FaceFit f = fitter_.fit(p.params, camera, face, p.detection.face_mesh);
    p.face = {to_string(f.status), f.points, f.points == 0 ? "none" : f.mesh ? "face_mesh" : "openpose", f.error_px};
    p.face.eyes = to_string(p.detection.iris.empty() ? EyeStatus::no_iris : EyeStatus::face_not_fitted);
    if (f.status != FaceStatus::fitted) continue;
    p.params.body_pose.segment<3>(3 * (smplx::kHead - 1)) = f.head_local;
    p.params.body_pose_72.segment<3>(3 * smplx::kHead) = f.head_local;
    p.params.jaw_pose = f.jaw;
    p.params.expression = f.expression;
    const EyeFit e = eyes_.fit(p.params, camera, p.detection.iris, p.detection.face_mesh);
    p.face.eyes = to_string(e.status);
    p.face.eye_error_px = e.error_px;
    if (e.status != EyeStatus::fitted) continue;
    p.params.leye_pose = e.left;
    p.params.reye_pose = e.right;
  }
}

}  // namespace vkm::host::face
