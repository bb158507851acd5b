#pragma once
// The per-track file of a sequence, `<stem>_tracks.npz`: one row per tracked
// person per frame, sorted by person then frame, so that one person's motion
// is one boolean mask away:
//   d = np.load("vtest_tracks.npz"); m = d["person_id"] == 3
//   d["frame"][m], d["body_pose"][m], d["joints_3d"][m] ...
// Keys: person_id, frame (int64, N); global_orient (N,3), body_pose (N,63),
// left_hand_pose, right_hand_pose (N,45), jaw_pose (N,3), betas (N,10),
// expression (N,10), leye_pose, reye_pose (N,3), image_scale (N), image_translation (N,2), transl (N,3), joints_3d
// (N,J,3, metres), joints_2d (N,J,2, pixels): float32, as in <frame>.npz; fps (float64 scalar).
// Rows are spooled to a file as frames come (memory stays flat over a long
// video) and gathered into the .npz by finish(); no file when no one was tracked.
// One shape per track: finish() gives every row of a track the mean of its
// betas and, with a Reposer, the joints that shape gives (joints_3d re-posed,
// joints_2d by the row's weak perspective, transl's depth kept at the
// mid-hip); the per-frame files hold the running mean known at their frame.
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "host/io/frame_writer.hpp"

namespace vkm::host::io {

class TracksWriter final : public FrameWriter {
 public:
  // The model's points (OpenPose order, model space) for parameter sets (Pipeline::openpose_joints).
  using Reposer = std::function<std::vector<smplx::RowMatrix<float>>(const std::vector<BodyParams>&)>;
  // `stem`: the sequence's name (the video's or folder's stem); `fps`: its frame rate (written as `fps`).
  TracksWriter(std::string out_dir, std::string stem, double fps, Reposer repose = {});
  ~TracksWriter() override;
  void write(const FrameResult& frame) override;
  void finish() override;

 private:
  std::string path_, spool_path_;
  std::FILE* spool_ = nullptr;
  long rows_ = 0;
  int joints_ = -1;
  double fps_ = 0;
  Reposer repose_;

  void one_shape_per_track(std::vector<float>& rows, const std::vector<std::size_t>& order) const;
};

}  // namespace vkm::host::io
