#pragma once
// One tracked person's motion as a finished run left it in `<stem>_tracks.npz`
// (host/io/tracks_writer.hpp): the SMPL-X parameters of every frame the
// person was seen in, in frame order, and the joints vkmocap posed from them.
// What the exporters (glTF, BVH, FBX) turn into an animated skeleton.
#include <Eigen/Dense>

#include <string>
#include <vector>

#include "host/body_params.hpp"

namespace vkm::host::animation {

struct TrackFrame {
  int frame = 0;        // index in the source
  BodyParams params;    // only the SMPL-X parameter fields are filled
  Eigen::Vector3d transl = Eigen::Vector3d::Zero();  // metres, camera frame
  Eigen::MatrixXd joints_3d;                         // OpenPose order, model frame (metres), without transl
};

struct TrackMotion {
  int person_id = -1;
  std::vector<TrackFrame> frames;  // increasing frame index; gaps where the person was not seen
};

struct TracksFile {
  double fps = 0;  // frames per second of the source
  std::vector<TrackMotion> tracks;  // by person_id
};

// Reads a per-track file; throws naming the file and the problem (a missing
// or mis-shaped key, rows out of order, a person seen twice in one frame).
TracksFile read_tracks(const std::string& path);

}  // namespace vkm::host::animation
