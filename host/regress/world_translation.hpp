#pragma once
// From weak perspective to a position in the world: the body's translation
// `transl` (metres) in the camera's frame (x right, y down, z forward from
// the camera; the model's points as the results hold them are already in
// these axes, after global_orient), for a pinhole camera of focal length f
// (pixels) and principal point c.
// The weak-perspective projection image = S p_xy + T is the pinhole
// projection f (p + transl)_xy / Z + c with every point at one depth Z, so
// Z = f / S and transl_xy = (T - c) / S; that depth is given to an anchor
// point (the mid-hip: transl_z = Z - anchor_z, the model's origin is not
// the body's middle). Then
//   joints_2d ~ f (joints_3d + transl)_xy / (joints_3d + transl)_z + c,
// exact at the anchor's depth; elsewhere off by the body's depth around the
// anchor over Z (a few %) times the distance from the principal point.
#include <Eigen/Dense>

namespace vkm::host::regress {

struct PinholeCamera {
  double focal_px = 0;
  Eigen::Vector2d principal;  // pixels
};

// --focal PX, or (<= 0) the focal length of a 60-degree horizontal field of
// view; the principal point at the image's centre.
PinholeCamera pinhole_camera(int image_width, int image_height, double focal_px);

// transl for image_scale S (> 0), image_translation T and the anchor's
// model-space depth; NaN for S <= 0.
Eigen::Vector3d world_translation(double image_scale, const Eigen::Vector2d& image_translation, double anchor_z,
                                  const PinholeCamera& camera);

}  // namespace vkm::host::regress
