// Malformed model files give errors that name the file, the key and the problem.
#include <gtest/gtest.h>

#include <fstream>

#include "models/formats/npz.hpp"
#include "smplx/params_file.hpp"
#include "smplx/model.hpp"
#include "tests/golden.hpp"

namespace vkm::smplx {
namespace {

std::string golden_model_path() { return (test::golden_dir() / "smplx" / "SMPLX_NEUTRAL.npz").string(); }

// Writes the golden model's numeric arrays with `edit` applied, returns the path.
template <class Edit>
std::string modified_model(const std::string& name, Edit edit) {
  static const formats::NpzFile golden = formats::read_npz(golden_model_path());
  std::map<std::string, formats::NpzEntry> arrays;
  for (const auto& [key, a] : golden) {
    if (a.values.empty()) continue;  // object arrays
    arrays[key] = formats::NpzEntry{a.shape, a.values};
  }
  edit(arrays);
  std::string path = (std::filesystem::temp_directory_path() / ("vkmocap_" + name + ".npz")).string();
  formats::write_npz(path, arrays);
  return path;
}

void expect_error(const std::string& path, const std::vector<std::string>& fragments) {
  try {
    load_model(path);
    FAIL() << "expected an error for " << path;
  } catch (const formats::FormatError& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

TEST(SmplxFiles, TruncatedZip) {
  std::ifstream in(golden_model_path(), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::string path = (std::filesystem::temp_directory_path() / "vkmocap_truncated.npz").string();
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  expect_error(path, {path});
}

TEST(SmplxFiles, NotAFile) { expect_error("/nonexistent/model.npz", {"/nonexistent/model.npz"}); }

TEST(SmplxFiles, MissingKey) {
  expect_error(modified_model("missing", [](auto& a) { a.erase("posedirs"); }), {"missing key 'posedirs'"});
}

TEST(SmplxFiles, WrongShape) {
  expect_error(modified_model("shape", [](auto& a) { a["J_regressor"].shape = {54, 10475 * 55 / 54}; }),
               {"J_regressor", "shape"});
}

TEST(SmplxFiles, FaceIndexOutOfRange) {
  expect_error(modified_model("face", [](auto& a) { a["f"].values[100] = 10475; }), {"'f'", "out of range"});
}

TEST(SmplxFiles, NaN) {
  expect_error(modified_model("nan", [](auto& a) { a["v_template"].values[7] = std::nan(""); }),
               {"v_template", "NaN"});
}

TEST(SmplxFiles, TooManyBetasForTheFile) {
  try {
    load_model(golden_model_path(), ModelOptions{301, 10});
    FAIL();
  } catch (const formats::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("betas"), std::string::npos);
  }
}

TEST(Npy, FortranOrderAndIntegerTypes) {
  // A 2x3 int32 array in Fortran order: memory 0 3 1 4 2 5 means [[0,1,2],[3,4,5]].
  std::string header = "{'descr': '<i4', 'fortran_order': True, 'shape': (2, 3), }";
  header.append(128 - 10 - header.size() - 1, ' ');
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8) + char(header.size()) + '\0' + header;
  for (int32_t v : {0, 3, 1, 4, 2, 5}) bytes.append(reinterpret_cast<const char*>(&v), 4);
  formats::NpyArray a = formats::parse_npy(bytes, "test");
  ASSERT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(a.values, (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_THROW(formats::parse_npy(bytes.substr(0, bytes.size() - 3), "test"), formats::FormatError);
  EXPECT_THROW(formats::parse_npy("garbage", "test"), formats::FormatError);
}

}  // namespace
}  // namespace vkm::smplx

namespace vkm::smplx {
namespace {

// Parameter files' `options` are checked for type and range before they size
// anything: -1 betas aborted in an Eigen assertion, 1e9 tried to allocate
// 8 GB, 1e300 overflowed a float-to-int cast, a JSON array escaped as a
// nlohmann type_error.
TEST(ParamsFile, OptionsAreCheckedForTypeAndRange) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"num_betas": -1})", "'num_betas'"},         {R"({"num_betas": 1e9})", "'num_betas'"},
      {R"({"num_betas": 1e300})", "'num_betas'"},      {R"({"num_betas": 1000000000})", "'num_betas'"},
      {R"([1, 2])", "not a JSON object"},               {R"({"use_pca": 3})", "'use_pca'"},
      {R"({"num_pca_comps": 0})", "'num_pca_comps'"},  {R"({"num_expression_coeffs": "ten"})", "'num_expression_coeffs'"},
  };
  for (const auto& [json, words] : cases) {
    formats::NpzFile f;
    formats::NpyArray options;
    options.dtype = formats::DType::str;
    options.text = json;
    f["options"] = options;
    try {
      case_from_npz(f, "case.npz");
      ADD_FAILURE() << json << " was accepted";
    } catch (const formats::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("case.npz"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << json << ": " << e.what();
    }
  }
  formats::NpzFile fine;
  formats::NpyArray options;
  options.dtype = formats::DType::str;
  options.text = R"({"num_betas": 16, "use_pca": false})";
  fine["options"] = options;
  const CaseFile c = case_from_npz(fine, "fine.npz");
  EXPECT_EQ(c.num_betas, 16);
  EXPECT_FALSE(c.options.use_pca);
}

}  // namespace
}  // namespace vkm::smplx
