#pragma once
// The networks' weak-perspective cameras (s, tx, ty) and the way back from
// crop coordinates to the original image, as the reference computes them
// (float32, see ../shared/golden/frankmocap/README.md section 5):
//   body (scale first):       b_xy = 112 (s p_xy + t),  b_z = 112 s p_z
//   hand (translation first): b_xy = 112 s (p_xy + t),  b_z = 112 s p_z
//   image:                    o = b / ratio;  o_xy += top_left + 112 / ratio
#include <Eigen/Dense>

namespace vkm::host::regress {

using Points = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

enum class CameraModel { body, hand };

Points camera_to_crop(const Points& points, const Eigen::Vector3f& camera, CameraModel model);
// ratio = crop pixels per image pixel (BodyCrop/HandCrop::scale_ratio).
Points crop_to_image(const Points& crop_points, double ratio, Eigen::Vector2d top_left);

// The body camera as it acts on the original image, (S, Tx, Ty) with
// image_xy = S p_xy + T: S = 112 s / ratio, T = top_left + 112 / ratio (1 + t);
// and back (the optimiser fits the image-space form).
Eigen::Vector3d body_camera_in_image(const Eigen::Vector3f& camera, double ratio, Eigen::Vector2d top_left);
Eigen::Vector3f body_camera_from_image(const Eigen::Vector3d& image_camera, double ratio, Eigen::Vector2d top_left);

}  // namespace vkm::host::regress
