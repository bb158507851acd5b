#include "host/pipeline.hpp"

#include <algorithm>
#include <filesystem>

#include "host/weak_perspective.hpp"
#include "models/checkpoint.hpp"

namespace vkm::host {
namespace {

void require(const std::string& path, const std::string& what, const std::string& where) {
  if (path.empty()) throw std::runtime_error("missing " + what + " (" + where + ")");
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error(path + ": no such file; it is the " + what + " (" + where + ")");
}

// Left hands go through the network mirrored: x of the translation and y, z of every axis-angle negate back.
HandEstimate unmirror(const models::RowMatrixF& out, Eigen::Index row, bool left) {
  HandEstimate h;
  Eigen::Matrix<float, 48, 1> pose = out.row(row).segment(3, 48).transpose();
  if (left)
    for (int k = 0; k < 16; ++k) pose[3 * k + 1] = -pose[3 * k + 1], pose[3 * k + 2] = -pose[3 * k + 2];
  h.global_orient = pose.head<3>();
  h.fingers = pose.tail<45>();
  return h;
}

}  // namespace

Pipeline::Pipeline(Context& ctx, const PipelineFiles& f, PipelineOptions options)
    : ctx_(ctx), cropper_(ctx), options_(options) {
  require(f.smplx_model, "SMPL-X body model",
          "--smplx: the official SMPLX_NEUTRAL.npz, or data/smplx_default.npz made by setup");
  const bool optimize = options_.integration == PipelineOptions::Integration::optimize;
  if (optimize && f.body_checkpoint.empty() && f.hand_checkpoint.empty()) {
    // No regression: the optimiser poses the body from the keypoints alone.
    model_ = smplx::load_model(f.smplx_model);
    model_f_ = model_.cast<float>();
    fitter_ = std::make_unique<BodyFitter>(model_);
    return;
  }
  require(f.body_checkpoint, "body module checkpoint",
          "--body-checkpoint: FrankMocap's extra_data/body_module/pretrained_weights/*.pt");
  require(f.hand_checkpoint, "hand module checkpoint",
          "--hand-checkpoint: FrankMocap's extra_data/hand_module/pretrained_weights/pose_shape_best.pth");
  require(f.hand_mean, "hand module's mean parameters", "--hand-mean: FrankMocap's extra_data/hand_module/mean_mano_params.pkl");
  model_ = smplx::load_model(f.smplx_model);
  model_f_ = model_.cast<float>();
  body_ = std::make_unique<models::BodyRegressor>(ctx, io::load_checkpoint(f.body_checkpoint));
  hand_ = std::make_unique<models::HandRegressor>(ctx, io::load_checkpoint(f.hand_checkpoint),
                                                  models::read_hand_mean_pose(f.hand_mean));
  if (optimize) fitter_ = std::make_unique<BodyFitter>(model_);
}

void Pipeline::optimise(std::vector<PersonResult>& results, bool regressed, StageTimer& timer) const {
  ScopedStage s(timer, "optimisation");
  for (PersonResult& r : results) {
    FitInput in;
    in.keypoints = r.detection.keypoints;
    in.world = r.detection.world;
    if (in.keypoints.empty()) continue;  // boxes only: nothing to fit to
    const double ratio = r.body_crop.scale_ratio;
    const Eigen::Vector2d tl(r.body_crop.top_left.x, r.body_crop.top_left.y);
    if (regressed) {
      in.regressed = r.params;
      in.camera = body_camera_in_image(r.body_camera, ratio, tl);
      in.left_hand_regressed = r.detection.left_hand.has_value();
      in.right_hand_regressed = r.detection.right_hand.has_value();
    }
    const FitResult fit = fitter_->fit(in, options_.fit);
    r.params = fit.params;
    r.fit_error_px = fit.stage2_error_px;
    r.body_camera = body_camera_from_image(fit.camera, ratio, tl);
  }
}

smplx::Output<float> Pipeline::skin(const std::vector<PersonResult>& people, bool with_hands) const {
  const int B = int(people.size());
  smplx::Params<float> params = smplx::Params<float>::zeros(B, model_f_.num_betas(), model_f_.num_expression(), 45);
  for (int b = 0; b < B; ++b) {
    const CopyPasteResult& c = people[b].params;
    params.global_orient.row(b) = c.global_orient.transpose();
    params.body_pose.row(b) = c.body_pose.transpose();
    params.jaw_pose.row(b) = c.jaw_pose.transpose();
    if (with_hands) {
      params.left_hand_pose.row(b) = c.left_hand_pose.transpose();
      params.right_hand_pose.row(b) = c.right_hand_pose.transpose();
    }
    const int nb = std::min(10, model_f_.num_betas());
    params.betas.row(b).head(nb) = c.betas.head(nb).transpose();
  }
  smplx::ForwardOptions options;
  options.use_pca = false;  // FrankMocap: 45-d hand poses relative to the mean hand
  options.flat_hand_mean = false;
  return smplx::forward(model_f_, params, options);
}

void Pipeline::project(PersonResult& r, const smplx::Output<float>& out, int b) const {
  static const std::vector<int> openpose = smplx::openpose_joint_map(false);
  const double ratio = r.body_crop.scale_ratio;
  const Eigen::Vector2d tl(r.body_crop.top_left.x, r.body_crop.top_left.y);
  r.vertices = crop_to_image(camera_to_crop(out.vertices[b], r.body_camera, CameraModel::body), ratio, tl);
  r.joints_3d.resize(Eigen::Index(openpose.size()), 3);
  for (std::size_t k = 0; k < openpose.size(); ++k) r.joints_3d.row(Eigen::Index(k)) = out.joints[b].row(openpose[k]);
  r.joints_2d = crop_to_image(camera_to_crop(r.joints_3d, r.body_camera, CameraModel::body), ratio, tl).leftCols(2);
  const Eigen::Vector3d image_camera = body_camera_in_image(r.body_camera, ratio, tl);
  r.image_scale = image_camera[0];
  r.image_translation = image_camera.tail<2>();
}

std::vector<PersonResult> Pipeline::process(const cv::Mat& image, std::vector<PersonDetection> people,
                                            StageTimer& timer) {
  // Stable order: larger bodies first.
  std::stable_sort(people.begin(), people.end(),
                   [](const auto& a, const auto& b) { return a.body.w * a.body.h > b.body.w * b.body.h; });
  std::vector<PersonResult> results;
  for (const PersonDetection& d : people) {
    PersonResult r;
    r.detection = d;
    if (!body_crop_geometry(d.body, r.body_crop)) continue;
    results.push_back(std::move(r));
  }
  if (results.empty()) return results;
  if (has_regressors()) regress(image, results, timer);
  if (fitter_) optimise(results, has_regressors(), timer);
  {
    ScopedStage s(timer, "skinning");
    smplx::Output<float> out = skin(results, true);
    for (std::size_t p = 0; p < results.size(); ++p) project(results[p], out, int(p));
  }
  return results;
}

void Pipeline::regress(const cv::Mat& image, std::vector<PersonResult>& results, StageTimer& timer) {
  std::vector<CropWindow> body_windows;
  for (const PersonResult& r : results) body_windows.push_back(body_window(r.body_crop, image.size()));
  {
    ScopedStage s(timer, "crop bodies");
    cropper_.upload_frame(image.isContinuous() ? image : image.clone());
    cropper_.crop(body_windows, body_->input(uint32_t(results.size())));
  }
  models::BodyOutput body;
  {
    ScopedStage s(timer, "body net");
    body = body_->run_on_input(uint32_t(results.size()));
  }
  // The body module's estimate of person p, before any hand is pasted in.
  auto body_estimate = [&](std::size_t p) {
    CopyPasteInput in;
    for (int j = 0; j < 24; ++j)
      in.body_rotmat[j] = Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(&body.rotmat[(p * 24 + j) * 9]);
    in.betas = body.betas.row(Eigen::Index(p)).transpose();
    return in;
  };
  for (std::size_t p = 0; p < results.size(); ++p) {
    results[p].params = copy_paste(body_estimate(p));  // the body alone; hands are pasted below
    results[p].body_camera = body.camera.row(Eigen::Index(p)).transpose();
  }
  if (options_.fast) {
    // Hand boxes from the body's own hand joints (OpenPose rows 25..45 left, 46..66 right).
    ScopedStage s(timer, "fast hand boxes");
    smplx::Output<float> out = skin(results, false);
    for (std::size_t p = 0; p < results.size(); ++p) {
      project(results[p], out, int(p));
      std::vector<Keypoint> pts;
      for (Eigen::Index k = 0; k < results[p].joints_2d.rows(); ++k)
        pts.push_back({results[p].joints_2d(k, 0), results[p].joints_2d(k, 1), 1.f});
      PersonDetection& d = results[p].detection;
      if (!d.left_hand) d.left_hand = box_of(pts, 25, 21, 0.5f);
      if (!d.right_hand) d.right_hand = box_of(pts, 46, 21, 0.5f);
    }
  }

  struct HandRef {
    std::size_t person;
    bool left;
  };
  std::vector<HandRef> hands;
  std::vector<CropWindow> hand_windows;
  for (std::size_t p = 0; p < results.size(); ++p)
    for (bool left : {false, true}) {
      const std::optional<Box>& box = left ? results[p].detection.left_hand : results[p].detection.right_hand;
      HandCrop hc;
      if (!box || !hand_crop_geometry(image.size(), *box, left, hc)) continue;
      hand_windows.push_back(hand_window(hc));
      hands.push_back({p, left});
    }
  models::HandOutput hand;
  if (!hands.empty()) {
    {
      ScopedStage s(timer, "crop hands");
      cropper_.crop(hand_windows, hand_->input(uint32_t(hands.size())));
    }
    ScopedStage s(timer, "hand nets");
    hand = hand_->run_on_input(uint32_t(hands.size()));
  }
  {
    ScopedStage s(timer, "integration");
    for (std::size_t p = 0; p < results.size(); ++p) {
      CopyPasteInput in = body_estimate(p);
      for (std::size_t h = 0; h < hands.size(); ++h)
        if (hands[h].person == p) (hands[h].left ? in.left : in.right) = unmirror(hand.output_61, Eigen::Index(h), hands[h].left);
      results[p].params = copy_paste(in);
    }
  }
}

}  // namespace vkm::host
