#pragma once
// What the pipeline knows about a frame when it is done with it: each person's
// detection, crop, regression estimates, integrated SMPL-X parameters and the
// posed model in the image; what the writers (host/io) and the overlay read.
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

#include "host/body_params.hpp"
#include "host/estimates.hpp"
#include "host/person.hpp"
#include "host/regress/crops.hpp"
#include "smplx/forward.hpp"

namespace vkm::host {

// What the face stage (host/face/) made of a person's face points.
struct FaceResult {
  std::string status = "not run";  // "fitted", or why the face was kept as integration gave it
  int points = 0;                  // face points used
  std::string source = "none";     // which: "face_mesh" (MediaPipe's 468), "openpose" (the 68), or "none"
  double error_px = -1;            // their mean distance to the fitted face's landmarks (-1: not fitted)
  std::string eyes = "not run";    // "fitted" (from the irises), or why the eyes are at rest
  double eye_error_px = -1;        // the iris centres' mean distance to the fitted eyes' (-1: not fitted)
};

struct PersonResult {
  PersonDetection detection;
  regress::BodyCrop body_crop;        // geometry (the pixels are made on the device)
  std::optional<Estimates> estimates;  // the regression modules' output (none without checkpoints)
  Eigen::Vector3f body_camera;        // (s, tx, ty) in crop terms
  BodyParams params;
  smplx::RowMatrix<float> vertices;   // V x 3, image coordinates (x, y pixels; z relative depth): what the overlay draws
  smplx::RowMatrix<float> vertices_model;  // V x 3, model space (metres, camera-aligned, as joints_3d)
  smplx::RowMatrix<float> joints_3d;  // OpenPose order (118), model space (metres, camera-aligned)
  smplx::RowMatrix<float> joints_2d;  // OpenPose order, image pixels
  double fit_error_px = -1;           // optimisation: mean 2D keypoint error after the fit (-1: not fitted)
  FaceResult face;
  double image_scale = 0;             // pixels per model unit in the original image
  Eigen::Vector2d image_translation;  // image position of the model origin
  // The body's translation in metres in the camera frame (regress/world_translation.hpp):
  // joints_3d + transl is where the joints are seen from a pinhole camera of `focal_px`.
  Eigen::Vector3d transl = Eigen::Vector3d::Zero();
  double focal_px = 0;
};

struct FrameResult {
  int index = 0;                            // frame number in the source
  std::string name;                         // output file stem
  cv::Mat image;                            // the input frame (BGR, 8-bit)
  std::vector<PersonDetection> detections;  // as the detector or the JSON gave them
  std::vector<PersonResult> people;         // those that could be cropped, larger bodies first
};

}  // namespace vkm::host
