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
    if (!j.is_object()) throw formats::FormatError(path + ": key 'options': not a JSON object");
    // Each option is checked for its type and range: the counts size arrays.
    auto flag = [&](const char* name, bool fallback) {
      if (!j.contains(name)) return fallback;
      if (!j[name].is_boolean()) throw formats::FormatError(path + ": options '" + name + "': not true or false");
      return j[name].get<bool>();
    };
    auto count = [&](const char* name, int fallback, int lo, int hi) {
      if (!j.contains(name)) return fallback;
      const nlohmann::json& v = j[name];
      if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
        throw formats::FormatError(path + ": options '" + name + "': must be a whole number from " + std::to_string(lo) +
                                   " to " + std::to_string(hi));
      return int(v.get<int64_t>());
    };
    c.options.use_pca = flag("use_pca", true);
    c.options.num_pca_comps = count("num_pca_comps", 6, 1, 45);
    c.options.flat_hand_mean = flag("flat_hand_mean", false);
    c.options.use_face_contour = flag("use_face_contour", false);
    c.num_betas = count("num_betas", 10, 1, 300);
    c.num_expression = count("num_expression_coeffs", 10, 0, 100);
  }
  auto global = file.find("global_orient");
  if (global != file.end() && (global->second.shape.empty() || global->second.shape[0] == 0 || global->second.shape[0] > 100000))
    throw formats::FormatError(path + ": key 'global_orient': needs a batch of 1 to 100000 rows");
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
