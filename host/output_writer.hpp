#pragma once
// Per-frame outputs under --out: <name>.json (people: SMPL-X parameters under
// the smplx package's names, boxes, cameras, joints in OpenPose order),
// <name>.npz (the same arrays), meshes (OBJ and PLY) on request.
#include <string>
#include <vector>

#include "host/pipeline.hpp"

namespace vkm::host {

void write_frame_json(const std::string& path, const std::string& frame, const cv::Size& image_size,
                      const std::vector<PersonResult>& people);
void write_frame_npz(const std::string& path, const std::vector<PersonResult>& people);
void write_meshes(const std::string& stem, const std::vector<PersonResult>& people,
                  const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces);

}  // namespace vkm::host
