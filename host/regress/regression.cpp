#include "host/regress/regression.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "models/formats/checkpoint.hpp"

namespace vkm::host::regress {
// The 61 outputs are [camera 3, pose 48, betas 10]. Left hands go through the
// network mirrored: x of the translation and y, z of every axis-angle negate back.
HandEstimate hand_estimate_from_output(const models::RowMatrixF& out, Eigen::Index row, bool left) {
  HandEstimate h;
  Eigen::Matrix<float, 48, 1> pose = out.row(row).segment(3, 48).transpose();
  if (left)
    for (int k = 0; k < 16; ++k) pose[3 * k + 1] = -pose[3 * k + 1], pose[3 * k + 2] = -pose[3 * k + 2];
  h.global_orient = pose.head<3>();
  h.fingers = pose.tail<45>();
  h.camera = out.row(row).head(3).transpose();
  if (left) h.camera[1] = -h.camera[1];
  h.betas = out.row(row).segment(51, 10).transpose();
  return h;
}

namespace {

// What is wrong with a file argument, or "" (a missing path, a missing file,
// or, for `checkpoint`, a file that is neither a zip nor a pickle).
std::string problem(const std::string& path, const std::string& what, const std::string& where, bool checkpoint) {
  if (path.empty()) return "missing " + what + " (" + where + ")";
  if (!std::filesystem::is_regular_file(path)) return path + ": no such file; it is the " + what + " (" + where + ")";
  if (checkpoint) {
    std::ifstream in(path, std::ios::binary);
    char magic[2] = {0, 0};
    in.read(magic, 2);
    const bool zip = magic[0] == 'P' && magic[1] == 'K', pickle = uint8_t(magic[0]) == 0x80;
    if (!zip && !pickle) return path + ": not a PyTorch checkpoint (neither a zip nor a pickle); it is the " + what;
  }
  return "";
}

}  // namespace

void require_file(const std::string& path, const std::string& what, const std::string& where) {
  if (const std::string p = problem(path, what, where, false); !p.empty()) throw std::runtime_error(p);
}

void Regression::check_files(const RegressionFiles& f) {
  // Every file is looked at, and every problem told at once.
  std::string problems;
  for (const std::string& p :
       {problem(f.body_checkpoint, "body module checkpoint",
                "--body-checkpoint: FrankMocap's extra_data/body_module/pretrained_weights/*.pt", true),
        problem(f.hand_checkpoint, "hand module checkpoint",
                "--hand-checkpoint: FrankMocap's extra_data/hand_module/pretrained_weights/pose_shape_best.pth", true),
        problem(f.hand_mean, "hand module's mean parameters",
                "--hand-mean: FrankMocap's extra_data/hand_module/mean_mano_params.pkl", false)})
    if (!p.empty()) problems += (problems.empty() ? "" : "; ") + p;
  if (!problems.empty()) throw std::runtime_error(problems);
}

Regression::Regression(Context& ctx, const RegressionFiles& f) : cropper_(ctx) {
  check_files(f);
  body_ = std::make_unique<models::BodyRegressor>(ctx, formats::load_checkpoint(f.body_checkpoint));
  hand_ = std::make_unique<models::HandRegressor>(ctx, formats::load_checkpoint(f.hand_checkpoint),
                                                  models::read_hand_mean_pose(f.hand_mean));
}

Regression::~Regression() = default;

void Regression::bodies(const cv::Mat& image, std::vector<PersonResult>& people, StageTimer& timer) {
  std::vector<CropWindow> windows;
  for (const PersonResult& r : people) windows.push_back(body_window(r.body_crop, image.size()));
  {
    ScopedStage s(timer, "crop bodies");
    cropper_.upload_frame(image.isContinuous() ? image : image.clone());
    cropper_.crop(windows, body_->input(uint32_t(people.size())));
  }
  models::BodyOutput body;
  {
    ScopedStage s(timer, "body net");
    body = body_->run_on_input(uint32_t(people.size()));
  }
  for (std::size_t p = 0; p < people.size(); ++p) {
    Estimates e;
    for (int j = 0; j < 24; ++j)
      e.body.rotmat[j] = Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(&body.rotmat[(p * 24 + j) * 9]);
    e.body.betas = body.betas.row(Eigen::Index(p)).transpose();
    e.body.camera = body.camera.row(Eigen::Index(p)).transpose();
    people[p].estimates = e;
    people[p].body_camera = e.body.camera;
  }
}

void Regression::hands(cv::Size image_size, std::vector<PersonResult>& people, StageTimer& timer) {
  struct HandRef {
    std::size_t person;
    bool left;
    double scale_ratio;
    Eigen::Vector2d top_left;
  };
  std::vector<HandRef> hands;
  std::vector<CropWindow> windows;
  for (std::size_t p = 0; p < people.size(); ++p)
    for (bool left : {false, true}) {
      const std::optional<Box>& box = left ? people[p].detection.left_hand : people[p].detection.right_hand;
      HandCrop hc;
      if (!box || !hand_crop_geometry(image_size, *box, left, hc)) continue;
      windows.push_back(hand_window(hc));
      hands.push_back({p, left, hc.scale_ratio, Eigen::Vector2d(hc.top_left.x, hc.top_left.y)});
    }
  if (hands.empty()) return;
  {
    ScopedStage s(timer, "crop hands");
    cropper_.crop(windows, hand_->input(uint32_t(hands.size())));
  }
  models::HandOutput out;
  {
    ScopedStage s(timer, "hand nets");
    out = hand_->run_on_input(uint32_t(hands.size()));
  }
  for (std::size_t h = 0; h < hands.size(); ++h) {
    Estimates& e = *people[hands[h].person].estimates;
    HandEstimate hand = hand_estimate_from_output(out.output_61, Eigen::Index(h), hands[h].left);
    hand.crop_scale_ratio = hands[h].scale_ratio;
    hand.crop_top_left = hands[h].top_left;
    (hands[h].left ? e.left : e.right) = hand;
  }
}

}  // namespace vkm::host::regress
