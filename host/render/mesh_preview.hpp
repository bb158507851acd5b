#pragma once
// A small software renderer for previews of a mesh (orthographic, Lambert
// shading, painter's algorithm) with OpenCV: pictures of the body model for
// the README and for looking at a fit without a GPU.
#include <opencv2/core.hpp>

#include <Eigen/Dense>

namespace vkm::host::render {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

// yaw_degrees turns the camera about the vertical axis (0 = front view).
cv::Mat mesh_preview(const Vertices& vertices, const Faces& faces, int width, int height, double yaw_degrees = 0);

}  // namespace vkm::host::render
