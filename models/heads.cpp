#include "models/heads.hpp"

#include "models/rotations.hpp"

namespace vkm::models {
namespace {

const formats::TensorData& tensor(const formats::StateDict& sd, const std::string& name, std::vector<int64_t> shape) {
  auto it = sd.find(name);
  if (it == sd.end()) throw formats::FormatError("checkpoint: missing tensor '" + name + "'");
  if (it->second.shape != shape) {
    std::string got, want;
    for (auto d : it->second.shape) got += std::to_string(d) + " ";
    for (auto d : shape) want += std::to_string(d) + " ";
    throw formats::FormatError("checkpoint: tensor '" + name + "' has shape (" + got + "), expected (" + want + ")");
  }
  return it->second;
}

RowMatrixF relu(RowMatrixF x) { return x.cwiseMax(0.f); }

RowMatrixF concat(const std::vector<const RowMatrixF*>& parts) {
  Eigen::Index cols = 0;
  for (auto* p : parts) cols += p->cols();
  RowMatrixF out(parts[0]->rows(), cols);
  Eigen::Index c = 0;
  for (auto* p : parts) {
    out.middleCols(c, p->cols()) = *p;
    c += p->cols();
  }
  return out;
}

}  // namespace

Linear Linear::from(const formats::StateDict& sd, const std::string& name, int in, int out) {
  Linear l;
  const auto& w = tensor(sd, name + ".weight", {out, in});
  const auto& b = tensor(sd, name + ".bias", {out});
  l.weight = Eigen::Map<const RowMatrixF>(w.values.data(), out, in);
  l.bias = Eigen::Map<const Eigen::VectorXf>(b.values.data(), out);
  return l;
}

RowMatrixF Linear::operator()(const RowMatrixF& x) const {
  RowMatrixF y = x * weight.transpose();
  y.rowwise() += bias.transpose();
  return y;
}

HandHead HandHead::from(const formats::StateDict& sd) {
  return {Linear::from(sd, "main_encoder.fc1", 2048, 1024), Linear::from(sd, "feat_encoder.1", 1024, 1024),
          Linear::from(sd, "regressor.0", 1024 + kHandParams, kHandParams)};
}

HandHeadOutput HandHead::operator()(const RowMatrixF& feature, const RowMatrixF& mean) const {
  HandHeadOutput out;
  out.feature_1024 = relu(feat(relu(fc1(relu(feature)))));
  RowMatrixF p = mean;
  for (int it = 0; it < 3; ++it) {
    p += regressor(concat({&out.feature_1024, &p}));  // feature first, then the estimate
    out.iter_params.push_back(p);
  }
  out.output = p;
  return out;
}

RowMatrixF hand_mean_params(const std::vector<float>& mean_pose48, int batch) {
  if (mean_pose48.size() != 48) throw formats::FormatError("hand mean pose: expected 48 values");
  RowMatrixF m = RowMatrixF::Zero(batch, kHandParams);
  for (int b = 0; b < batch; ++b) {
    m(b, 0) = 5.0f;
    for (int i = 0; i < 45; ++i) m(b, 6 + i) = mean_pose48[3 + i];
  }
  return m;
}

std::vector<float> read_hand_mean_pose(const std::string& path) {
  formats::PickleRef root = formats::load_pickle_file(path);
  formats::PickleRef mean = formats::dict_get(root, "mean_pose");
  if (!mean) throw formats::FormatError(path + ": no 'mean_pose' entry");
  formats::NpyArray a = formats::numpy_array(mean, path + ": mean_pose");
  if (a.values.size() != 48) throw formats::FormatError(path + ": 'mean_pose' must hold 48 values");
  return std::vector<float>(a.values.begin(), a.values.end());
}

BodyHead BodyHead::from(const formats::StateDict& sd) {
  BodyHead h{Linear::from(sd, "fc1", 2048 + kBodyPose6d + 13, 1024), Linear::from(sd, "fc2", 1024, 1024),
             Linear::from(sd, "decpose", 1024, kBodyPose6d), Linear::from(sd, "decshape", 1024, 10),
             Linear::from(sd, "deccam", 1024, 3), {}, {}, {}};
  h.init_pose = Eigen::Map<const Eigen::RowVectorXf>(tensor(sd, "init_pose", {1, kBodyPose6d}).values.data(), kBodyPose6d);
  h.init_shape = Eigen::Map<const Eigen::RowVectorXf>(tensor(sd, "init_shape", {1, 10}).values.data(), 10);
  h.init_cam = Eigen::Map<const Eigen::RowVectorXf>(tensor(sd, "init_cam", {1, 3}).values.data(), 3);
  return h;
}

BodyHeadOutput BodyHead::operator()(const RowMatrixF& x) const {
  const Eigen::Index B = x.rows();
  BodyHeadOutput out;
  RowMatrixF pose = init_pose.replicate(B, 1), shape = init_shape.replicate(B, 1), cam = init_cam.replicate(B, 1);
  for (int it = 0; it < 3; ++it) {
    RowMatrixF z = fc2(fc1(concat({&x, &pose, &shape, &cam})));  // no activation; dropout is the identity
    pose += decpose(z);
    shape += decshape(z);
    cam += deccam(z);
    out.iter_pose6d.push_back(pose), out.iter_shape.push_back(shape), out.iter_cam.push_back(cam);
  }
  out.pose6d = pose, out.betas = shape, out.camera = cam;
  out.axis_angle_72.resize(B, 72);
  for (Eigen::Index b = 0; b < B; ++b)
    for (int j = 0; j < 24; ++j) {
      Eigen::Matrix3f R = rot6d_to_matrix(pose.row(b).data() + 6 * j);
      out.rotmat.push_back(R);
      out.axis_angle_72.block<1, 3>(b, 3 * j) = matrix_to_axis_angle(R).transpose();
    }
  // SMPL-X: global orient = joint 0, body pose = joints 1..21 (SMPL's 22, 23 are dropped).
  out.smplx_global_orient = out.axis_angle_72.leftCols(3);
  out.smplx_body_pose = out.axis_angle_72.middleCols(3, 63);
  return out;
}

}  // namespace vkm::models
