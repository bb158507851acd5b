#pragma once
// One body shape per tracked person: the running mean of the per-frame betas
// seen so far (a body's shape does not change; the mean's variance falls as
// 1/n), as both smoothers give every frame of a track.
#include <Eigen/Dense>

namespace vkm::host::smooth {

class TrackShape {
 public:
  void add(const Eigen::Matrix<float, 10, 1>& betas) {
    sum_ += betas.cast<double>();
    ++count_;
  }
  // The mean of what was added (zeros, SMPL-X's mean shape, before anything).
  Eigen::Matrix<float, 10, 1> mean() const {
    return count_ ? Eigen::Matrix<float, 10, 1>((sum_ / count_).cast<float>()) : Eigen::Matrix<float, 10, 1>::Zero();
  }
  int count() const { return count_; }

 private:
  Eigen::Matrix<double, 10, 1> sum_ = Eigen::Matrix<double, 10, 1>::Zero();
  int count_ = 0;
};

}  // namespace vkm::host::smooth
