#include "smplx/model.hpp"

#include <cmath>

#include "models/formats/npz.hpp"

namespace vkm::smplx {

const std::array<int, 21> kExtraJointVertices = {9120, 9929, 9448, 616,  6,    5770, 5780, 8846, 8463, 8474, 8635,
                                                 5361, 4933, 5058, 5169, 5286, 8079, 7669, 7794, 7905, 8022};

namespace {

using formats::FormatError;
using formats::NpyArray;

struct Reader {
  const formats::NpzFile& file;
  const std::string& path;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw FormatError(path + ": key '" + key + "': " + what);
  }
  const NpyArray& get(const std::string& key) const {
    auto it = file.find(key);
    if (it == file.end()) throw FormatError(path + ": missing key '" + key + "'");
    if (it->second.values.empty() && it->second.size() != 0) fail(key, "is not a numeric array");
    for (double v : it->second.values)
      if (!std::isfinite(v)) fail(key, "contains NaN or infinite values");
    return it->second;
  }
  bool has(const std::string& key) const { return file.count(key) != 0; }
  const NpyArray& shaped(const std::string& key, std::vector<std::size_t> shape) const {
    const NpyArray& a = get(key);
    if (a.shape != shape) {
      auto text = [](const std::vector<std::size_t>& s) {
        std::string t = "(";
        for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
        return t + ")";
      };
      fail(key, "has shape " + text(a.shape) + ", expected " + text(shape));
    }
    return a;
  }
  void check_indices(const std::string& key, const NpyArray& a, double limit) const {
    for (double v : a.values)
      if (v < 0 || v >= limit || v != std::floor(v))
        fail(key, "index " + std::to_string(v) + " is out of range [0, " + std::to_string(std::size_t(limit)) + ")");
  }
};

Model::Matrix to_matrix(const NpyArray& a, std::size_t rows, std::size_t cols) {
  return Eigen::Map<const Model::Matrix>(a.values.data(), Eigen::Index(rows), Eigen::Index(cols));
}

Model::Sparse to_sparse(const Model::Matrix& dense) {
  return dense.sparseView(0.0, 0.0);  // exact zeros dropped, every other value kept
}

}  // namespace

Model load_model(const std::string& path, const ModelOptions& options) {
  formats::NpzFile file = formats::read_npz(path);
  Reader r{file, path};
  Model m;

  const NpyArray& vt = r.get("v_template");
  if (vt.shape.size() != 2 || vt.shape[1] != 3 || vt.shape[0] < 1) r.fail("v_template", "must have shape (V, 3)");
  const std::size_t V = vt.shape[0];
  m.num_vertices = int(V);
  m.v_template = to_matrix(vt, V, 3);

  const NpyArray& f = r.get("f");
  if (f.shape.size() != 2 || f.shape[1] != 3) r.fail("f", "must have shape (F, 3)");
  r.check_indices("f", f, double(V));
  m.faces.resize(Eigen::Index(f.shape[0]), 3);
  for (std::size_t i = 0; i < f.values.size(); ++i) m.faces.data()[i] = int(f.values[i]);

  m.joint_regressor = to_sparse(to_matrix(r.shaped("J_regressor", {kJoints, V}), kJoints, V));
  m.weights = to_sparse(to_matrix(r.shaped("weights", {V, kJoints}), V, kJoints));

  const NpyArray& kin = r.get("kintree_table");
  if (kin.shape != std::vector<std::size_t>{2, kJoints}) r.fail("kintree_table", "must have shape (2, 55)");
  for (int j = 0; j < kJoints; ++j) {
    double parent = kin.values[j];
    if (j == 0) {
      m.parents[0] = -1;  // stored as 4294967295 (uint32 -1) or -1
      continue;
    }
    if (parent < 0 || parent >= j) r.fail("kintree_table", "joint " + std::to_string(j) + " has parent " +
                                                               std::to_string(parent) + " (must precede it)");
    m.parents[j] = int(parent);
  }

  const NpyArray& sd = r.get("shapedirs");
  if (sd.shape.size() != 3 || sd.shape[0] != V || sd.shape[1] != 3) r.fail("shapedirs", "must have shape (V, 3, L)");
  const std::size_t L = sd.shape[2];
  // v1.1 files: 300 shape + 100 expression columns; v1.0: 10 + 10.
  const std::size_t max_betas = L >= 400 ? 300 : std::min<std::size_t>(L, 10);
  const std::size_t expr_start = L >= 400 ? 300 : 10;
  const std::size_t max_expr = L > expr_start ? std::min<std::size_t>(L - expr_start, 100) : 0;
  if (options.num_betas < 0 || std::size_t(options.num_betas) > max_betas)
    r.fail("shapedirs", "has " + std::to_string(L) + " columns: at most " + std::to_string(max_betas) + " betas");
  if (options.num_expression < 0 || std::size_t(options.num_expression) > max_expr)
    r.fail("shapedirs", "has " + std::to_string(L) + " columns: at most " + std::to_string(max_expr) +
                            " expression coefficients");
  Model::Matrix all = to_matrix(sd, V * 3, L);
  m.shapedirs = all.leftCols(options.num_betas);
  m.exprdirs = all.middleCols(Eigen::Index(expr_start), options.num_expression);

  m.posedirs = to_matrix(r.shaped("posedirs", {V, 3, kPoseFeatures}), V * 3, kPoseFeatures);

  for (const char* side : {"l", "r"}) {
    std::string comp = std::string("hands_components") + side, mean = std::string("hands_mean") + side;
    Model::Matrix c = to_matrix(r.shaped(comp, {45, 45}), 45, 45);
    Eigen::VectorXd mu = Eigen::Map<const Eigen::VectorXd>(r.shaped(mean, {45}).values.data(), 45);
    if (side[0] == 'l') m.hands_components_left = c, m.hands_mean_left = mu;
    else m.hands_components_right = c, m.hands_mean_right = mu;
  }

  const double F = double(m.faces.rows());
  const NpyArray& lf = r.shaped("lmk_faces_idx", {kStaticLandmarks});
  r.check_indices("lmk_faces_idx", lf, F);
  m.landmark_faces.assign(lf.values.begin(), lf.values.end());
  m.landmark_bary = to_matrix(r.shaped("lmk_bary_coords", {kStaticLandmarks, 3}), kStaticLandmarks, 3);
  if (r.has("dynamic_lmk_faces_idx")) {
    const NpyArray& df = r.shaped("dynamic_lmk_faces_idx", {kContourRows, kContourLandmarks});
    r.check_indices("dynamic_lmk_faces_idx", df, F);
    m.contour_faces.assign(df.values.begin(), df.values.end());
    m.contour_bary = to_matrix(r.shaped("dynamic_lmk_bary_coords", {kContourRows, kContourLandmarks, 3}),
                               kContourRows * kContourLandmarks, 3);
  }
  for (int v : kExtraJointVertices)
    if (std::size_t(v) >= V) r.fail("v_template", "has too few vertices for the extra joints");
  return m;
}

}  // namespace vkm::smplx
