#include "host/animation/bvh_writer.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <stdexcept>
#include <vector>

#include "host/animation/joint_names.hpp"
#include "host/io/atomic_file.hpp"

namespace vkm::host::animation {
namespace {

// The turn of `angle` by 2 pi k closest to `near`.
double nearest_turn(double angle, double near) { return angle + 2 * M_PI * std::round((near - angle) / (2 * M_PI)); }

// A pose at every frame from the first key's to the last's.
std::vector<PoseKey> evenly_spaced(const std::vector<PoseKey>& keys) {
  std::vector<PoseKey> out;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    out.push_back(keys[i]);
    if (i + 1 == keys.size()) break;
    const PoseKey &a = keys[i], &b = keys[i + 1];
    for (int f = a.frame + 1; f < b.frame; ++f) {
      const double t = double(f - a.frame) / double(b.frame - a.frame);
      PoseKey k = a;
      k.frame = f;
      for (std::size_t j = 0; j < k.local.size(); ++j) k.local[j] = a.local[j].slerp(t, b.local[j]);
      k.root_position = (1 - t) * a.root_position + t * b.root_position;
      out.push_back(k);
    }
  }
  return out;
}

void hierarchy(std::ostream& out, const RestBody& rest, const std::vector<std::vector<int>>& children, int j, int depth) {
  const std::string pad(std::size_t(depth) * 2, ' ');
  const int p = rest.parents[std::size_t(j)];
  const Eigen::Vector3d offset = p < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(rest.joints.row(j) - rest.joints.row(p));
  out << pad << (p < 0 ? "ROOT " : "JOINT ") << kJointNames[std::size_t(j)] << "\n" << pad << "{\n";
  out << pad << "  OFFSET " << offset.x() << " " << offset.y() << " " << offset.z() << "\n";
  out << pad << "  CHANNELS " << (p < 0 ? "6 Xposition Yposition Zposition " : "3 ") << "Zrotation Xrotation Yrotation\n";
  if (children[std::size_t(j)].empty()) {
    // A leaf ends half its own bone's length further on (readers need an end).
    const Eigen::Vector3d tip = 0.5 * offset;
    out << pad << "  End Site\n" << pad << "  {\n" << pad << "    OFFSET " << tip.x() << " " << tip.y() << " " << tip.z()
        << "\n" << pad << "  }\n";
  }
  for (int c : children[std::size_t(j)]) hierarchy(out, rest, children, c, depth + 1);
  out << pad << "}\n";
}

// The joints in the order the hierarchy lists them (depth first).
void depth_first(const std::vector<std::vector<int>>& children, int j, std::vector<int>& order) {
  order.push_back(j);
  for (int c : children[std::size_t(j)]) depth_first(children, c, order);
}

}  // namespace

Eigen::Vector3d euler_zxy(const Eigen::Matrix3d& R, const Eigen::Vector3d& previous) {
  // R = Rz(a) Rx(b) Ry(c): row 2 is (-cos b sin c, sin b, cos b cos c); column 1 is (-sin a cos b, cos a cos b, sin b).
  const double b = std::asin(std::clamp(R(2, 1), -1.0, 1.0));
  double a, c;
  if (std::abs(R(2, 1)) < 1 - 1e-12) {
    a = std::atan2(-R(0, 1), R(1, 1));
    c = std::atan2(-R(2, 0), R(2, 2));
  } else {  // gimbal lock: only a + c (or a - c) is defined; keep c where it was
    c = previous.z();
    const Eigen::Matrix3d rest = R * Eigen::AngleAxisd(-c, Eigen::Vector3d::UnitY()).toRotationMatrix();
    a = std::atan2(rest(1, 0), rest(0, 0));
  }
  Eigen::Vector3d best;
  double best_distance = INFINITY;
  for (const Eigen::Vector3d& s : {Eigen::Vector3d(a, b, c), Eigen::Vector3d(a + M_PI, M_PI - b, c + M_PI)}) {
    const Eigen::Vector3d near(nearest_turn(s.x(), previous.x()), nearest_turn(s.y(), previous.y()),
                               nearest_turn(s.z(), previous.z()));
    const double d = (near - previous).squaredNorm();
    if (d < best_distance) best_distance = d, best = near;
  }
  return best;
}

void write_bvh(const std::string& path, const AnimatedBody& body) {
  if (body.keys.empty()) throw std::runtime_error(path + ": no frames to animate");
  const RestBody& rest = body.rest;
  std::vector<std::vector<int>> children(smplx::kJoints);
  for (int j = 1; j < smplx::kJoints; ++j) children[std::size_t(rest.parents[std::size_t(j)])].push_back(j);
  std::vector<int> order;
  depth_first(children, 0, order);
  const std::vector<PoseKey> frames = evenly_spaced(body.keys);
  {
    std::ofstream out(io::partial_path(path));
    if (!out) throw std::runtime_error(path + ": cannot write");
    out << std::setprecision(9) << "HIERARCHY\n";
    hierarchy(out, rest, children, 0, 0);
    out << "MOTION\nFrames: " << frames.size() << "\nFrame Time: " << 1.0 / body.fps << "\n";
    std::vector<Eigen::Vector3d> previous(smplx::kJoints, Eigen::Vector3d::Zero());
    constexpr double kDegrees = 180.0 / M_PI;
    for (const PoseKey& k : frames) {
      out << k.root_position.x() << " " << k.root_position.y() << " " << k.root_position.z();
      for (int j : order) {
        const Eigen::Vector3d e = euler_zxy(k.local[std::size_t(j)].toRotationMatrix(), previous[std::size_t(j)]);
        previous[std::size_t(j)] = e;
        out << " " << e.x() * kDegrees << " " << e.y() * kDegrees << " " << e.z() * kDegrees;
      }
      out << "\n";
    }
    if (!out.flush()) throw std::runtime_error(path + ": cannot write");
  }
  io::commit(path);
}

}  // namespace vkm::host::animation
