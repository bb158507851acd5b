#include "host/pipeline.hpp"

#include <algorithm>

#include "host/integrate/copy_paste.hpp"
#include "host/regress/weak_perspective.hpp"
#include "host/smooth/offline_smoother.hpp"

namespace vkm::host {

Pipeline::Pipeline(Context& ctx, const PipelineFiles& f, PipelineOptions options) : options_(std::move(options)) {
  const integrate::IntegrationMode& mode = integrate::integration_mode(options_.integration);
  regress::require_file(f.smplx_model, "SMPL-X body model",
                        "--smplx: the official SMPLX_NEUTRAL.npz, or data/smplx_default.npz made by setup");
  // A mode that can run without regression does so when no checkpoint is
  // given (the optimiser then poses the body from the keypoints alone).
  const bool use_regression = mode.needs_regression || !f.body_checkpoint.empty() || !f.hand_checkpoint.empty();
  const regress::RegressionFiles rf{f.body_checkpoint, f.hand_checkpoint, f.hand_mean};
  if (use_regression) regress::Regression::check_files(rf);  // every file before the (slow) reading
  model_ = smplx::load_model(f.smplx_model);
  model_f_ = model_.cast<float>();
  if (use_regression) regression_ = std::make_unique<regress::Regression>(ctx, rf);
  integrate::IntegrationOptions integration = options_.integration_options;
  if (options_.smooth == smooth::SmoothLevel::offline) integration.fit.weights.warm_pose = smooth::kOfflineWarmPoseWeight;
  integrator_ = mode.make(ctx, model_, integration);
  if (options_.face) {
    if (f.face_mesh.empty()) {
      face_ = std::make_unique<face::FaceStage>(model_);
    } else {
      const formats::CanonicalFaceMesh mesh = formats::read_canonical_face_mesh(f.face_mesh);
      face_ = std::make_unique<face::FaceStage>(model_, &mesh);
    }
  }
  tracker_ = track::Tracker(options_.tracking);
  if (options_.smooth == smooth::SmoothLevel::light || options_.smooth == smooth::SmoothLevel::strong) {
    smooth::SmootherSettings settings = smooth::smoother_settings(options_.smooth);
    if (options_.smooth_cutoff > 0) settings.motion.min_cutoff = options_.smooth_cutoff;
    if (options_.smooth_beta >= 0) settings.motion.beta = options_.smooth_beta;
    smoother_ = std::make_unique<smooth::MotionSmoother>(settings);
  }
}

Pipeline::~Pipeline() = default;

smplx::Output<float> Pipeline::skin(const std::vector<PersonResult>& people, bool with_hands) const {
  const int B = int(people.size());
  smplx::Params<float> params = smplx::Params<float>::zeros(B, model_f_.num_betas(), model_f_.num_expression(), 45);
  for (int b = 0; b < B; ++b) set_smplx_row(params, b, people[b].params, with_hands);
  return smplx::forward(model_f_, params, smplx_forward_options());
}

void Pipeline::project(PersonResult& r, const smplx::Output<float>& out, int b, const regress::PinholeCamera& camera) const {
  static const std::vector<int> openpose = smplx::openpose_joint_map(false);
  const double ratio = r.body_crop.scale_ratio;
  const Eigen::Vector2d tl(r.body_crop.top_left.x, r.body_crop.top_left.y);
  using regress::CameraModel;
  r.vertices = regress::crop_to_image(regress::camera_to_crop(out.vertices[b], r.body_camera, CameraModel::body), ratio, tl);
  r.vertices_model = out.vertices[b];
  r.joints_3d.resize(Eigen::Index(openpose.size()), 3);
  for (std::size_t k = 0; k < openpose.size(); ++k) r.joints_3d.row(Eigen::Index(k)) = out.joints[b].row(openpose[k]);
  r.joints_2d =
      regress::crop_to_image(regress::camera_to_crop(r.joints_3d, r.body_camera, CameraModel::body), ratio, tl).leftCols(2);
  const Eigen::Vector3d image_camera = regress::body_camera_in_image(r.body_camera, ratio, tl);
  r.image_scale = image_camera[0];
  r.image_translation = image_camera.tail<2>();
  r.transl = regress::world_translation(r.image_scale, r.image_translation, r.joints_3d(8, 2), camera);  // the mid-hip
  r.focal_px = camera.focal_px;
}

void Pipeline::fast_hand_boxes(std::vector<PersonResult>& people, StageTimer& timer) const {
  // Hand boxes from the body's own hand joints (OpenPose rows 25..45 left, 46..66 right).
  ScopedStage s(timer, "fast hand boxes");
  for (PersonResult& p : people) p.params = integrate::copy_paste(*p.estimates);  // the body alone
  smplx::Output<float> out = skin(people, false);
  for (std::size_t p = 0; p < people.size(); ++p) {
    project(people[p], out, int(p), regress::PinholeCamera{});  // only joints_2d is read
    std::vector<Keypoint> pts;
    for (Eigen::Index k = 0; k < people[p].joints_2d.rows(); ++k)
      pts.push_back({people[p].joints_2d(k, 0), people[p].joints_2d(k, 1), 1.f});
    PersonDetection& d = people[p].detection;
    if (!d.left_hand) d.left_hand = box_of(pts, kLeftHandFirst, kHandKeypoints, 0.5f);
    if (!d.right_hand) d.right_hand = box_of(pts, kRightHandFirst, kHandKeypoints, 0.5f);
  }
}

std::vector<PersonResult> Pipeline::process(const cv::Mat& image, std::vector<PersonDetection> people,
                                            StageTimer& timer, std::optional<SequenceTime> time) {
  std::vector<PersonResult> results = estimate(image, std::move(people), timer, time);
  if (time && smoother_ && !results.empty()) {
    ScopedStage s(timer, "smooth");
    smoother_->smooth(results, time->seconds);
  }
  pose(results, image.size(), timer);
  return results;
}

std::vector<PersonResult> Pipeline::estimate(const cv::Mat& image, std::vector<PersonDetection> people,
                                             StageTimer& timer, std::optional<SequenceTime> time) {
  if (time) {
    track(people, timer);
  } else {
    // A lone image: larger bodies first.
    std::stable_sort(people.begin(), people.end(),
                     [](const auto& a, const auto& b) { return a.body.w * a.body.h > b.body.w * b.body.h; });
  }
  return estimate_tracked(image, people, timer, time);
}

void Pipeline::track(std::vector<PersonDetection>& people, StageTimer& timer) {
  // Stable order by track (the same person in the same place from frame to
  // frame); new people, larger first, take the next ids.
  std::stable_sort(people.begin(), people.end(),
                   [](const auto& a, const auto& b) { return a.body.w * a.body.h > b.body.w * b.body.h; });
  ScopedStage s(timer, "track");
  tracker_.assign(people);
  std::stable_sort(people.begin(), people.end(), [](const auto& a, const auto& b) { return a.track_id < b.track_id; });
}

std::vector<PersonResult> Pipeline::estimate_tracked(const cv::Mat& image, const std::vector<PersonDetection>& people,
                                                     StageTimer& timer, std::optional<SequenceTime> time) {
  std::vector<PersonResult> results;
  for (const PersonDetection& d : people) {
    PersonResult r;
    r.detection = d;
    if (!regress::body_crop_geometry(d.body, r.body_crop)) continue;
    results.push_back(std::move(r));
  }
  if (results.empty()) {
    if (face_ && time) face_->fit(results, timer);  // an empty frame ages the faces the stage keeps
    return results;
  }
  if (regression_) {
    regression_->bodies(image, results, timer);
    if (options_.fast) fast_hand_boxes(results, timer);
    regression_->hands(image.size(), results, timer);
  }
  integrator_->integrate(results, timer);
  if (face_) face_->fit(results, timer);
  for (PersonResult& r : results) wrap_axis_angles(r.params);
  return results;
}

std::vector<smplx::RowMatrix<float>> Pipeline::openpose_joints(const std::vector<BodyParams>& params) const {
  static const std::vector<int> openpose = smplx::openpose_joint_map(false);
  std::vector<smplx::RowMatrix<float>> joints;
  constexpr std::size_t kChunk = 32;  // bodies per forward pass: bounded memory
  for (std::size_t first = 0; first < params.size(); first += kChunk) {
    std::vector<PersonResult> people(std::min(kChunk, params.size() - first));
    for (std::size_t k = 0; k < people.size(); ++k) people[k].params = params[first + k];
    const smplx::Output<float> out = skin(people, true);
    for (std::size_t k = 0; k < people.size(); ++k) {
      smplx::RowMatrix<float> j(Eigen::Index(openpose.size()), 3);
      for (std::size_t i = 0; i < openpose.size(); ++i) j.row(Eigen::Index(i)) = out.joints[k].row(openpose[i]);
      joints.push_back(std::move(j));
    }
  }
  return joints;
}

void Pipeline::pose(std::vector<PersonResult>& people, cv::Size image_size, StageTimer& timer) const {
  if (people.empty()) return;
  ScopedStage s(timer, "skinning");
  smplx::Output<float> out = skin(people, true);
  const regress::PinholeCamera camera = regress::pinhole_camera(image_size.width, image_size.height, options_.focal_px);
  for (std::size_t p = 0; p < people.size(); ++p) project(people[p], out, int(p), camera);
}

}  // namespace vkm::host
