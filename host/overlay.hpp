#pragma once
// The picture of a result: the input frame and, beside it, the posed meshes
// drawn over it (software rasterisation with OpenCV: depth-sorted triangles,
// shaded by their normal, blended over the frame).
#include <opencv2/core.hpp>

#include <vector>

#include "host/pipeline.hpp"

namespace vkm::host {

cv::Mat render_overlay(const cv::Mat& image, const std::vector<PersonResult>& people,
                       const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces);

}  // namespace vkm::host
