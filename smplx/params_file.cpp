#include "smplx/params_file.hpp"

#include <nlohmann/json.hpp>

namespace vkm::smplx {

CaseFile case_from_npz(const formats::NpzFile& file, const std::string& path) {
  CaseFile c;
  auto opt = file.find("options");
  if (opt != file.end()) {
    std::string text = opt->second.text;
    text.erase(std::find(text.begin(), text.end(), '\0'), text.end());  // fixed-width 'S' strings are padded
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
      throw formats::FormatError(path + ": key 'options': not valid JSON (" + e.what() + ")");
    }
    c.options.use_pca = j.value("use_pca", true);
    c.options.num_pca_comps = j.value("num_pca_comps", 6);
    c.options.flat_hand_mean = j.value("flat_hand_mean", false);
    c.options.use_face_contour = j.value("use_face_contour", false);
    c.num_betas = j.value("num_betas", 10);
    c.num_expression = j.value("num_expression_coeffs", 10);
  }
  auto global = file.find("global_orient");
  int batch = global != file.end() ? int(global->second.dim(0)) : 1;
  int hand_dims = c.options.use_pca ? c.options.num_pca_comps : 45;
  c.params = Params<double>::zeros(batch, c.num_betas, c.num_expression, hand_dims);
  auto take = [&](const char* key, RowMatrix<double>& target) {
    auto it = file.find(key);
    if (it == file.end()) return;
    const formats::NpyArray& a = it->second;
    if (a.values.size() != std::size_t(target.size()))
      throw formats::FormatError(path + ": key '" + key + "': has " + std::to_string(a.values.size()) +
                            " values, expected " + std::to_string(target.rows()) + " x " +
                            std::to_string(target.cols()));
    target = Eigen::Map<const RowMatrix<double>>(a.values.data(), target.rows(), target.cols());
  };
  take("betas", c.params.betas);
  take("expression", c.params.expression);
  take("global_orient", c.params.global_orient);
  take("body_pose", c.params.body_pose);
  take("left_hand_pose", c.params.left_hand_pose);
  take("right_hand_pose", c.params.right_hand_pose);
  take("jaw_pose", c.params.jaw_pose);
  take("leye_pose", c.params.leye_pose);
  take("reye_pose", c.params.reye_pose);
  take("transl", c.params.transl);
  return c;
}

CaseFile read_case_file(const std::string& path) { return case_from_npz(formats::read_npz(path), path); }

}  // namespace vkm::smplx
