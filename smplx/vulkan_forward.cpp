#include "smplx/vulkan_forward.hpp"

#include "compute/sequence.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm::smplx {
namespace {

struct Csr {
  std::vector<uint32_t> row_ptr, cols;
  std::vector<float> vals;
};

Csr to_csr(const Eigen::SparseMatrix<float, Eigen::RowMajor>& m) {
  Csr csr;
  csr.row_ptr.push_back(0);
  for (int r = 0; r < m.outerSize(); ++r) {
    for (Eigen::SparseMatrix<float, Eigen::RowMajor>::InnerIterator it(m, r); it; ++it) {
      csr.cols.push_back(uint32_t(it.col()));
      csr.vals.push_back(it.value());
    }
    csr.row_ptr.push_back(uint32_t(csr.cols.size()));
  }
  return csr;
}

template <class T>
Tensor upload(Context& ctx, const std::vector<T>& v) {
  return Tensor::from<T>(ctx, std::span<const T>(v.data(), v.size()));
}

uint32_t groups_for(uint64_t n, uint32_t per_group) { return uint32_t((n + per_group - 1) / per_group); }

}  // namespace

VulkanForward::VulkanForward(Context& ctx, const ModelData<float>& m, const ForwardOptions& options)
    : ctx_(ctx),
      model_(m),
      options_(options),
      gemm_(ctx),
      rows_(kJoints + 21 + kStaticLandmarks + (options.use_face_contour ? kContourLandmarks : 0)),
      template_(upload(ctx, std::vector<float>(m.v_template.data(), m.v_template.data() + m.v_template.size()))),
      blend_dirs_(ctx, 4),
      posedirs_(ctx, 4), corrective_index_(ctx, 4),
      jreg_ptr_(ctx, 4), jreg_cols_(ctx, 4), jreg_vals_(ctx, 4),
      w_ptr_(ctx, 4), w_cols_(ctx, 4), w_vals_(ctx, 4),
      parents_(upload(ctx, std::vector<int32_t>(m.parents.begin(), m.parents.end()))),
      faces_(upload(ctx, std::vector<uint32_t>(m.faces.data(), m.faces.data() + m.faces.size()))),
      extra_(upload(ctx, std::vector<uint32_t>(kExtraJointVertices.begin(), kExtraJointVertices.end()))),
      lmk_faces_(ctx, 4), lmk_bary_(ctx, 4) {
  if (options.use_face_contour && !m.has_contour())
    throw std::invalid_argument("use_face_contour needs the dynamic landmark tables in the model file");
  // [shapedirs | exprdirs]: one GEMM for both kinds of blend shapes.
  const int L = m.num_betas() + m.num_expression();
  ModelData<float>::Matrix dirs(m.num_vertices * 3, std::max(L, 1));
  dirs.setZero();
  dirs.leftCols(m.num_betas()) = m.shapedirs;
  dirs.middleCols(m.num_betas(), m.num_expression()) = m.exprdirs;
  blend_dirs_ = upload(ctx, std::vector<float>(dirs.data(), dirs.data() + dirs.size()));

  // Pose correctives: only the rows (vertex coordinates) that have any non-zero entry take part in the
  // GEMM — exact, and most of the mesh away from the joints has none in many models.
  std::vector<uint32_t> corrective_row(std::size_t(m.num_vertices) * 3, 0xffffffffu);
  std::vector<float> compact;
  for (Eigen::Index r = 0; r < m.posedirs.rows(); ++r) {
    if (m.posedirs.row(r).cwiseAbs().maxCoeff() == 0.f) continue;
    corrective_row[r] = uint32_t(compact.size() / kPoseFeatures);
    compact.insert(compact.end(), m.posedirs.row(r).data(), m.posedirs.row(r).data() + kPoseFeatures);
  }
  corrective_rows_ = uint32_t(compact.size() / kPoseFeatures);
  if (compact.empty()) compact.assign(kPoseFeatures, 0.f), corrective_rows_ = 1;
  posedirs_ = upload(ctx, compact);
  corrective_index_ = upload(ctx, corrective_row);

  Csr jreg = to_csr(m.joint_regressor), weights = to_csr(m.weights);
  jreg_ptr_ = upload(ctx, jreg.row_ptr), jreg_cols_ = upload(ctx, jreg.cols), jreg_vals_ = upload(ctx, jreg.vals);
  w_ptr_ = upload(ctx, weights.row_ptr), w_cols_ = upload(ctx, weights.cols), w_vals_ = upload(ctx, weights.vals);

  // Static landmarks first, then the 79 x 17 contour table.
  std::vector<uint32_t> lf(m.landmark_faces.begin(), m.landmark_faces.end());
  std::vector<float> lb(m.landmark_bary.data(), m.landmark_bary.data() + m.landmark_bary.size());
  lf.insert(lf.end(), m.contour_faces.begin(), m.contour_faces.end());
  lb.insert(lb.end(), m.contour_bary.data(), m.contour_bary.data() + m.contour_bary.size());
  lmk_faces_ = upload(ctx, lf), lmk_bary_ = upload(ctx, lb);
}

void VulkanForward::ensure_batch(int batch) {
  if (batch == batch_) return;
  const std::size_t B = std::size_t(batch), V3 = std::size_t(model_.num_vertices) * 3;
  const int L = std::max(model_.num_betas() + model_.num_expression(), 1);
  auto floats = [&](std::size_t n) { return std::make_unique<Tensor>(ctx_, n * 4); };
  coeffs_ = floats(L * B);
  poses_ = floats(B * kJoints * 3);
  transl_ = floats(B * 3);
  shaped_ = floats(V3 * B);
  rest_ = floats(B * kJoints * 3);
  features_ = floats(kPoseFeatures * B);
  transforms_ = floats(B * kJoints * 12);
  posed_ = floats(B * kJoints * 3);
  contour_ = floats(B);
  corrective_ = floats(std::size_t(corrective_rows_) * B);
  vertices_ = floats(V3 * B);
  joints_ = floats(B * rows_ * 3);
  batch_ = batch;
  record(batch);
}

void VulkanForward::record(int batch) {
  seq_ = std::make_unique<Sequence>(ctx_);
  Sequence& seq = *seq_;
  const uint32_t B = uint32_t(batch), V = uint32_t(model_.num_vertices);
  const uint32_t L = uint32_t(std::max(model_.num_betas() + model_.num_expression(), 1));

  // shaped (3V x B) = dirs (3V x L) coeffs (L x B) + v_template (one value per row).
  gemm_.record(seq, blend_dirs_, *coeffs_, &template_, *shaped_, {3 * V, B, L}, BiasMode::per_row);
  struct JointsPush {
    uint32_t batch, num_joints;
  } jp{B, kJoints};
  seq.dispatch(ctx_.kernel(shaders::id::smplx_joints), {in(jreg_ptr_), in(jreg_cols_), in(jreg_vals_), in(*shaped_), out(*rest_)},
               jp, {groups_for(uint64_t(B) * kJoints * 3, 64), 1, 1});
  struct KinPush {
    uint32_t batch;
  } kp{B};
  seq.dispatch(ctx_.kernel(shaders::id::smplx_kinematics),
               {in(*poses_), in(*rest_), in(parents_), out(*features_), inout(*transforms_), out(*posed_),
                out(*contour_)},
               kp, {B, 1, 1});
  gemm_.record(seq, posedirs_, *features_, nullptr, *corrective_, {corrective_rows_, B, uint32_t(kPoseFeatures)});
  // From 8 bodies on, a workgroup skins one vertex for many bodies: all lanes read the same weights and
  // neighbouring lanes neighbouring bodies' values (2.2x faster at batch 64 on lavapipe, bench/README.md).
  const bool body_major = B >= 8;
  struct SkinPush {
    uint32_t batch, num_vertices;
  } sp{B, V};
  seq.dispatch(ctx_.kernel(shaders::id::smplx_skin),
               {in(*shaped_), in(*corrective_), in(corrective_index_), in(w_ptr_), in(w_cols_), in(w_vals_),
                in(*transforms_), in(*transl_), out(*vertices_)},
               sp, body_major ? Groups{V, groups_for(B, 64), 1} : Groups{groups_for(uint64_t(B) * V, 64), 1, 1},
               {body_major ? std::min(B, 64u) : 64u, body_major ? 1u : 0u});
  struct LmkPush {
    uint32_t batch, num_vertices, rows;
  } lp{B, V, uint32_t(rows_)};
  seq.dispatch(ctx_.kernel(shaders::id::smplx_landmarks),
               {in(*vertices_), in(*posed_), in(*transl_), in(faces_), in(extra_), in(lmk_faces_), in(lmk_bary_),
                in(*contour_), out(*joints_)},
               lp, {groups_for(uint64_t(B) * rows_, 64), 1, 1});
}

void VulkanForward::upload_inputs(const Params<float>& p) {
  const int B = p.batch();
  const int nb = model_.num_betas(), ne = model_.num_expression();
  std::vector<float> coeffs(std::size_t(std::max(nb + ne, 1)) * B, 0.f);  // (L x B): coefficient-major
  for (int b = 0; b < B; ++b) {
    for (int l = 0; l < nb; ++l) coeffs[std::size_t(l) * B + b] = p.betas(b, l);
    for (int e = 0; e < ne; ++e) coeffs[std::size_t(nb + e) * B + b] = p.expression(b, e);
  }
  std::vector<float> poses(std::size_t(B) * kJoints * 3), transl(std::size_t(B) * 3);
  for (int b = 0; b < B; ++b) {
    Eigen::VectorXf pose = full_pose(model_, p, b, options_);
    std::copy(pose.data(), pose.data() + pose.size(), poses.begin() + std::ptrdiff_t(b) * kJoints * 3);
    for (int c = 0; c < 3; ++c) transl[std::size_t(b) * 3 + c] = p.transl(b, c);
  }
  coeffs_->upload<float>(coeffs);
  poses_->upload<float>(poses);
  transl_->upload<float>(transl);
}

void VulkanForward::run(const Params<float>& p) {
  if (p.batch() < 1) throw std::invalid_argument("SMPL-X forward: empty batch");
  if (p.betas.cols() != model_.num_betas() || p.expression.cols() != model_.num_expression())
    throw std::invalid_argument("SMPL-X forward: betas/expression do not match the model's counts");
  ensure_batch(p.batch());
  upload_inputs(p);
  seq_->submit();
}

void VulkanForward::read_outputs(Output<float>& out, int batch) const {
  // Straight from the mapped tensors into the result matrices (one copy).
  const std::size_t V = std::size_t(model_.num_vertices), rows = std::size_t(rows_);
  out.vertices.resize(batch);
  out.joints.resize(batch);
  for (int b = 0; b < batch; ++b) {
    out.vertices[b].resize(Eigen::Index(V), 3);
    out.joints[b].resize(Eigen::Index(rows), 3);
    vertices_->read(out.vertices[b].data(), V * 3 * 4, std::size_t(b) * V * 3 * 4);
    joints_->read(out.joints[b].data(), rows * 3 * 4, std::size_t(b) * rows * 3 * 4);
  }
}

Output<float> VulkanForward::forward(const Params<float>& p) {
  run(p);
  Output<float> out;
  out.full_pose.resize(p.batch(), kJoints * 3);
  for (int b = 0; b < p.batch(); ++b) out.full_pose.row(b) = full_pose(model_, p, b, options_).transpose();
  read_outputs(out, p.batch());
  return out;
}

}  // namespace vkm::smplx
