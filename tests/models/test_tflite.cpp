// MediaPipe's TFLite models on the Vulkan engine against a real TFLite
// runtime (../shared/golden/mediapipe, every case found there), and the
// reader's behaviour on corrupted, truncated and unsupported files.
#include <gtest/gtest.h>

#include <cstdio>

#include <optional>
#include <flatbuffers/flatbuffers.h>
#include <flatbuffers/flexbuffers.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "compute/device.hpp"
#include "compute/error.hpp"
#include "compute/gemm.hpp"
#include "models/formats/npz.hpp"
#include "models/tflite/network.hpp"
#include "tests/golden.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::models {
namespace {

namespace fs = std::filesystem;

fs::path model_dir() { return fs::path(VKMOCAP_SOURCE_DIR) / "data" / "mediapipe"; }
fs::path golden() { return test::golden_dir() / "mediapipe"; }

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The SHA-256 that scripts/fetch_mediapipe.sh recorded for each fetched model.
std::map<std::string, std::string> fetched_hashes() {
  std::map<std::string, std::string> hashes;
  std::ifstream in(model_dir() / "SHA256SUMS");
  std::string hash, name;
  while (in >> hash >> name) hashes[name] = hash;
  return hashes;
}

// The layouts a TFLite graph can run in on this device: plain everywhere, C4
// where the device has subgroup shuffles.
std::vector<tflite::Network::Layout> test_layouts(Context& ctx) {
  std::vector<tflite::Network::Layout> layouts = {tflite::Network::Layout::plain};
  if (ctx.device().info().runs_shuffle_kernels()) layouts.push_back(tflite::Network::Layout::c4);
  return layouts;
}
const char* layout_name(tflite::Network::Layout layout) {
  return layout == tflite::Network::Layout::c4 ? "C4 layout" : "plain layout";
}

class MediapipeGolden : public test::VulkanTest, public ::testing::WithParamInterface<std::string> {};

// Segmentation logits reach +-2000 and are saturated; the reference itself
// differs by 7e-4 of their range between two builds, so they are compared as
// probabilities (see the golden README).
bool is_segmentation(const std::string& model, const std::string& output) {
  return model.rfind("pose_landmark", 0) == 0 && output == "Identity_2";
}

TEST_P(MediapipeGolden, OutputsMatchTheTfliteRuntime) {
  const std::string name = GetParam();
  const nlohmann::json manifest = nlohmann::json::parse(read_bytes(golden() / "manifest.json"));
  const nlohmann::json& entry = manifest.at("models").at(name);
  const fs::path model_path = model_dir() / entry.at("file").get<std::string>();
  ASSERT_TRUE(fs::exists(model_path)) << model_path << " is missing: run scripts/setup.sh (fetches the models)";
  ASSERT_EQ(fetched_hashes()[entry.at("file").get<std::string>()], entry.at("sha256").get<std::string>())
      << "the fetched model is not the one the golden outputs belong to";

  Gemm gemm(ctx());
  tflite::Network net(ctx(), gemm, formats::tflite::read_tflite(model_path.string()));
  int cases = 0;
  for (const auto& file : fs::directory_iterator(golden())) {
    const std::string stem = file.path().stem().string();
    if (file.path().extension() != ".npz" || stem.rfind(name + "__", 0) != 0) continue;
    SCOPED_TRACE(stem);
    formats::NpzFile arrays = formats::read_npz(file.path().string());
    std::vector<std::vector<float>> inputs;
    for (int32_t t : net.model().inputs) {
      const formats::NpyArray& a = arrays.at(net.model().tensor(t).name);
      inputs.emplace_back(a.values.begin(), a.values.end());
    }
    const std::vector<std::vector<float>> outputs = net.run(inputs);
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      const std::string out_name = net.model().tensor(net.model().outputs[i]).name;
      const formats::NpyArray& ref = arrays.at(out_name);
      ASSERT_EQ(ref.size(), outputs[i].size()) << out_name;
      const bool probabilities = is_segmentation(name, out_name);
      auto value = [&](double x) { return probabilities ? 1.0 / (1.0 + std::exp(-x)) : x; };
      double max_ref = 0, max_diff = 0;
      for (std::size_t j = 0; j < ref.size(); ++j) {
        max_ref = std::max(max_ref, std::abs(value(ref.values[j])));
        max_diff = std::max(max_diff, std::abs(value(outputs[i][j]) - value(ref.values[j])));
      }
      // Landmark outputs within 1e-3 relative (the acceptance bound); probabilities within 1e-2.
      const double bound = probabilities ? 1e-2 : 2e-5 + 1e-3 * max_ref;
      EXPECT_LE(max_diff, bound) << out_name << ": max |diff| " << max_diff << ", max |ref| " << max_ref;
    }
    ++cases;
  }
  EXPECT_GE(cases, 5) << "golden cases of " << name;
}

INSTANTIATE_TEST_SUITE_P(Models, MediapipeGolden,
                         ::testing::Values("pose_detection", "pose_landmark_lite", "pose_landmark_full",
                                           "pose_landmark_heavy", "palm_detection_full", "hand_landmark_full",
                                           "face_detection_short_range", "face_landmark"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

// A batch of three crops in one call gives each crop what a call of its own
// gives, in both layouts: the golden inputs of three cases (two of them the
// same crop, flipped, where a model has fewer), every output compared; batch
// networks made from others (sharing their weights) give the same.
class MediapipeBatch : public test::VulkanTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(MediapipeBatch, EveryCropOfABatchGetsItsOwnOutputs) {
  const std::string name = GetParam();
  const fs::path model_path = model_dir() / (name + ".tflite");
  ASSERT_TRUE(fs::exists(model_path)) << model_path << " is missing: run scripts/setup.sh (fetches the models)";
  const formats::tflite::Model model = formats::tflite::read_tflite(model_path.string());
  ASSERT_EQ(model.inputs.size(), 1u);
  const std::size_t input_size = model.tensor(model.inputs[0]).elements();
  std::vector<std::vector<float>> crops;
  for (const auto& file : fs::directory_iterator(golden())) {
    const std::string stem = file.path().stem().string();
    if (file.path().extension() != ".npz" || stem.rfind(name + "__", 0) != 0 || crops.size() == 3) continue;
    const formats::NpzFile arrays = formats::read_npz(file.path().string());  // (kept: the input is read from it)
    const formats::NpyArray& a = arrays.at(model.tensor(model.inputs[0]).name);
    crops.emplace_back(a.values.begin(), a.values.end());
  }
  ASSERT_FALSE(crops.empty()) << "no golden inputs of " << name;
  while (crops.size() < 3) crops.emplace_back(crops.front().rbegin(), crops.front().rend());
  std::vector<float> batch;
  for (const std::vector<float>& c : crops) {
    ASSERT_EQ(c.size(), input_size);
    batch.insert(batch.end(), c.begin(), c.end());
  }
  Gemm gemm(ctx());
  for (const tflite::Network::Layout layout : test_layouts(ctx())) {
    SCOPED_TRACE(layout_name(layout));
    tflite::Network one(ctx(), gemm, model, {}, layout);
    tflite::Network three(ctx(), gemm, model, {}, layout, 3);
    // Batch networks made from another share its weights: from batch 1, and from a batch network.
    tflite::Network three_shared(one, 3), two_shared(three, 2);
    EXPECT_EQ(three.batch(), 3u);
    EXPECT_EQ(two_shared.batch(), 2u);
    const std::vector<std::vector<float>> together = three.run({batch});
    EXPECT_EQ(three_shared.run({batch}), together);
    const std::vector<float> first_two(batch.begin(), batch.begin() + std::ptrdiff_t(2 * input_size));
    const std::vector<std::vector<float>> pair = two_shared.run({first_two});
    for (std::size_t i = 0; i < pair.size(); ++i)
      EXPECT_TRUE(std::equal(pair[i].begin(), pair[i].end(), together[i].begin())) << "output " << i << " of the first two crops";
    for (std::size_t k = 0; k < crops.size(); ++k) {
      SCOPED_TRACE("crop " + std::to_string(k));
      const std::vector<std::vector<float>> alone = one.run({crops[k]});
      ASSERT_EQ(together.size(), alone.size());
      for (std::size_t i = 0; i < alone.size(); ++i) {
        ASSERT_EQ(together[i].size(), alone[i].size() * 3) << "output " << i;
        double max_ref = 0, max_diff = 0;
        for (std::size_t j = 0; j < alone[i].size(); ++j) {
          max_ref = std::max(max_ref, double(std::abs(alone[i][j])));
          max_diff = std::max(max_diff, double(std::abs(together[i][k * alone[i].size() + j] - alone[i][j])));
        }
        EXPECT_LE(max_diff, 1e-6 + 1e-5 * max_ref) << "output " << i << ": max |diff| " << max_diff;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, MediapipeBatch,
                         ::testing::Values("pose_detection", "pose_landmark_full", "palm_detection_full",
                                           "hand_landmark_full", "face_detection_short_range", "face_landmark"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

// --- The reader on bad files --------------------------------------------------------------------

TEST(TfliteReader, TruncatedFilesGiveClearErrors) {
  const std::string bytes = read_bytes(model_dir() / "face_detection_short_range.tflite");
  ASSERT_GT(bytes.size(), 1000u);
  for (std::size_t size : {std::size_t(0), std::size_t(3), std::size_t(8), std::size_t(64), std::size_t(1000),
                           bytes.size() / 3, bytes.size() / 2, bytes.size() - 100, bytes.size() - 1}) {
    try {
      formats::tflite::parse_tflite(bytes.substr(0, size), "cut.tflite");
      ADD_FAILURE() << "a file cut to " << size << " bytes was accepted";
    } catch (const formats::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("cut.tflite"), std::string::npos) << e.what();
    }
  }
}

// read_tflite sizes its buffer from the file: a folder (whose size the
// system reports as huge) is a named error, and a pipe is read to its end.
TEST(TfliteReader, FoldersAreNamedErrorsAndPipesAreRead) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path();
  try {
    formats::tflite::read_tflite(folder.string());
    ADD_FAILURE() << "a folder was read as a model";
  } catch (const formats::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
  }
  const std::filesystem::path model = model_dir() / "face_detection_short_range.tflite";
  FILE* pipe = ::popen(("cat '" + model.string() + "'").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  const std::string through = "/dev/fd/" + std::to_string(::fileno(pipe));
  const formats::tflite::Model piped = formats::tflite::read_tflite(through);
  ::pclose(pipe);
  const formats::tflite::Model direct = formats::tflite::read_tflite(model.string());
  EXPECT_EQ(piped.operators.size(), direct.operators.size());
  EXPECT_EQ(piped.tensors.size(), direct.tensors.size());
}

TEST(TfliteReader, CorruptedBytesNeverCrash) {
  const std::string bytes = read_bytes(model_dir() / "face_detection_short_range.tflite");
  std::mt19937 rng(7);
  int rejected = 0;
  // The flatbuffer's tables and vectors sit mostly near the start and the end; weights in between.
  for (int trial = 0; trial < 300; ++trial) {
    std::string damaged = bytes;
    const int flips = 1 + trial % 8;
    for (int f = 0; f < flips; ++f) {
      std::size_t at = trial % 2 ? rng() % 4096 : bytes.size() - 1 - rng() % 8192;
      damaged[at] = char(rng());
    }
    try {
      formats::tflite::Model m = formats::tflite::parse_tflite(damaged, "damaged.tflite");
      for (const formats::tflite::Operator& op : m.operators)
        for (int32_t t : op.inputs) ASSERT_LT(t, int32_t(m.tensors.size()));
    } catch (const formats::FormatError& e) {
      ++rejected;
      EXPECT_NE(std::string(e.what()).find("damaged.tflite"), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(rejected, 30);
}

// A graph built as a .tflite with libflatbuffers: tensors (constant ones
// carry float or int32 data) and operators, each with an optional options
// table of scalar fields — enough for the operators these tests build.
// TFLite's SparsityParameters (CSR-style): a traversal order over the
// dimensions (and block dimensions), and per level a dense size or sparse
// segments and indices (int32 here).
struct GraphSparsity {
  struct Level {
    int8_t format = 0;  // 0 dense, 1 sparse
    int32_t dense_size = 0;
    std::vector<int32_t> segments, indices;
  };
  std::vector<int32_t> order, block_map;
  std::vector<Level> levels;
};
struct GraphTensor {
  std::vector<int32_t> shape;
  std::vector<float> floats;  // constant float data; empty and no ints: computed
  std::vector<int32_t> ints;  // constant int32 data (the tensor is INT32)
  std::optional<GraphSparsity> sparsity;  // floats are the stored values of a sparse constant
};
struct OptionField {
  int slot;
  int32_t value;
  bool int8 = false;  // an int8 field (a fused activation), else int32
};
struct GraphOp {
  int32_t code;
  std::vector<int32_t> inputs, outputs;
  std::vector<OptionField> options;
  uint8_t options_type = 0;  // the BuiltinOptions union tag, where the reader needs none it may stay 0
  std::string custom;                 // a custom operator's name (code 32)
  int32_t version = 1;
  std::vector<uint8_t> custom_options;  // its FlexBuffer
};

std::string graph_model(const std::vector<GraphTensor>& tensors, const std::vector<GraphOp>& ops,
                        const std::vector<int32_t>& inputs, const std::vector<int32_t>& outputs) {
  flatbuffers::FlatBufferBuilder b;
  auto slot = [](int i) { return flatbuffers::voffset_t(4 + 2 * i); };
  std::vector<flatbuffers::Offset<void>> buffers, tensor_tables, op_tables, code_tables;
  buffers.push_back(flatbuffers::Offset<void>(b.EndTable(b.StartTable())));
  for (std::size_t i = 0; i < tensors.size(); ++i) {
    const GraphTensor& t = tensors[i];
    uint32_t buffer = 0;
    if (!t.floats.empty() || !t.ints.empty()) {
      const auto* bytes = t.ints.empty() ? reinterpret_cast<const uint8_t*>(t.floats.data())
                                         : reinterpret_cast<const uint8_t*>(t.ints.data());
      auto data = b.CreateVector(bytes, (t.ints.empty() ? t.floats.size() : t.ints.size()) * 4);
      auto start = b.StartTable();
      b.AddOffset(slot(0), data);
      buffers.push_back(flatbuffers::Offset<void>(b.EndTable(start)));
      buffer = uint32_t(buffers.size() - 1);
    }
    flatbuffers::Offset<void> sparsity;
    if (t.sparsity) {
      auto index_vector = [&](const std::vector<int32_t>& v) {
        auto values = b.CreateVector(v);
        auto start = b.StartTable();
        b.AddOffset(slot(0), values);
        return flatbuffers::Offset<void>(b.EndTable(start));
      };
      std::vector<flatbuffers::Offset<void>> levels;
      for (const GraphSparsity::Level& l : t.sparsity->levels) {
        flatbuffers::Offset<void> segments, indices;
        if (l.format == 1) segments = index_vector(l.segments), indices = index_vector(l.indices);
        auto start = b.StartTable();
        b.AddElement<int8_t>(slot(0), l.format, 0);
        b.AddElement<int32_t>(slot(1), l.dense_size, 0);
        if (l.format == 1) {
          b.AddElement<uint8_t>(slot(2), 1, 0);  // Int32Vector
          b.AddOffset(slot(3), segments);
          b.AddElement<uint8_t>(slot(4), 1, 0);
          b.AddOffset(slot(5), indices);
        }
        levels.push_back(flatbuffers::Offset<void>(b.EndTable(start)));
      }
      auto order = b.CreateVector(t.sparsity->order), block_map = b.CreateVector(t.sparsity->block_map);
      auto level_vec = b.CreateVector(levels);
      auto start = b.StartTable();
      b.AddOffset(slot(0), order);
      if (!t.sparsity->block_map.empty()) b.AddOffset(slot(1), block_map);
      b.AddOffset(slot(2), level_vec);
      sparsity = flatbuffers::Offset<void>(b.EndTable(start));
    }
    auto shape = b.CreateVector(t.shape);
    // (not "t" + std::to_string(i): GCC 12 reports a false -Wrestrict on it)
    auto name = b.CreateString(std::to_string(i).insert(0, 1, 't'));
    auto start = b.StartTable();
    b.AddOffset(slot(0), shape);
    b.AddElement<int8_t>(slot(1), t.ints.empty() ? 0 : 2, 0);  // FLOAT32 or INT32
    b.AddElement<uint32_t>(slot(2), buffer, 0);
    b.AddOffset(slot(3), name);
    if (t.sparsity) b.AddOffset(slot(6), sparsity);
    tensor_tables.push_back(flatbuffers::Offset<void>(b.EndTable(start)));
  }
  for (std::size_t k = 0; k < ops.size(); ++k) {
    auto in = b.CreateVector(ops[k].inputs), out = b.CreateVector(ops[k].outputs);
    flatbuffers::Offset<flatbuffers::Vector<uint8_t>> custom_options;
    if (!ops[k].custom_options.empty()) custom_options = b.CreateVector(ops[k].custom_options);
    flatbuffers::Offset<flatbuffers::String> custom_name;
    if (!ops[k].custom.empty()) custom_name = b.CreateString(ops[k].custom);
    flatbuffers::Offset<void> options;
    if (!ops[k].options.empty()) {
      auto start = b.StartTable();
      for (const OptionField& f : ops[k].options) {
        if (f.int8) b.AddElement<int8_t>(slot(f.slot), int8_t(f.value), 0);
        else b.AddElement<int32_t>(slot(f.slot), f.value, 0);
      }
      options = flatbuffers::Offset<void>(b.EndTable(start));
    }
    auto start = b.StartTable();
    b.AddElement<uint32_t>(slot(0), uint32_t(k), 0);
    b.AddOffset(slot(1), in);
    b.AddOffset(slot(2), out);
    b.AddElement<uint8_t>(slot(3), ops[k].options_type, 0);
    if (!ops[k].options.empty()) b.AddOffset(slot(4), options);
    if (!ops[k].custom_options.empty()) b.AddOffset(slot(5), custom_options);
    op_tables.push_back(flatbuffers::Offset<void>(b.EndTable(start)));
    auto code_start = b.StartTable();
    b.AddElement<int8_t>(slot(0), int8_t(std::min(ops[k].code, 127)), 0);
    if (!ops[k].custom.empty()) b.AddOffset(slot(1), custom_name);
    b.AddElement<int32_t>(slot(2), ops[k].version, 1);
    b.AddElement<int32_t>(slot(3), ops[k].code, 0);
    code_tables.push_back(flatbuffers::Offset<void>(b.EndTable(code_start)));
  }
  auto tensor_vec = b.CreateVector(tensor_tables), op_vec = b.CreateVector(op_tables);
  auto g_in = b.CreateVector(inputs), g_out = b.CreateVector(outputs);
  auto g_start = b.StartTable();
  b.AddOffset(slot(0), tensor_vec);
  b.AddOffset(slot(1), g_in);
  b.AddOffset(slot(2), g_out);
  b.AddOffset(slot(3), op_vec);
  auto graph = flatbuffers::Offset<void>(b.EndTable(g_start));
  auto codes = b.CreateVector(code_tables);
  auto graphs = b.CreateVector(std::vector<flatbuffers::Offset<void>>{graph});
  auto buffer_vec = b.CreateVector(buffers);
  auto m_start = b.StartTable();
  b.AddElement<uint32_t>(slot(0), 3, 0);
  b.AddOffset(slot(1), codes);
  b.AddOffset(slot(2), graphs);
  b.AddOffset(slot(4), buffer_vec);
  b.Finish(flatbuffers::Offset<void>(b.EndTable(m_start)), "TFL3");
  return std::string(reinterpret_cast<const char*>(b.GetBufferPointer()), b.GetSize());
}

// One operator `code` from a [1,4] float input to a [1,4] output.
std::string one_operator_model(int32_t code) {
  return graph_model({{{1, 4}}, {{1, 4}}}, {{code, {0}, {1}}}, {0}, {1});
}

// A sparse [2, 3] constant (CSR: row 0 holds column 2, row 1 columns 0 and 1)
// folded by DENSIFY into a dense tensor, and sparsity parameters that lie.
std::string sparse_model(const GraphSparsity& sparsity, std::vector<int32_t> shape = {2, 3}) {
  GraphTensor stored{shape, {7, 8, 9}};
  stored.sparsity = sparsity;
  return graph_model({stored, {shape}}, {{124, {0}, {1}}}, {}, {1});
}

GraphSparsity csr_2x3() {
  GraphSparsity s;
  s.order = {0, 1};
  s.levels = {{0, 2, {}, {}}, {1, 0, {0, 1, 3}, {2, 0, 1}}};
  return s;
}

TEST(TfliteReader, SparseConstantsAreDensified) {
  const formats::tflite::Model m = formats::tflite::parse_tflite(sparse_model(csr_2x3()), "sparse.tflite");
  EXPECT_EQ(m.tensor(1).values, (std::vector<float>{0, 0, 7, 8, 9, 0}));
}

TEST(TfliteReader, SparsityThatDisagreesWithTheShapeIsAnError) {
  auto error_of = [](const std::string& bytes) -> std::string {
    try {
      formats::tflite::parse_tflite(bytes, "lying.tflite");
    } catch (const formats::FormatError& e) {
      return e.what();
    }
    return "";
  };
  // A traversal order whose second level names a block dimension of a rank-2
  // tensor: this wrote past the coordinates while densifying (heap overflow).
  GraphSparsity order = csr_2x3();
  order.order = {0, 2, 1};
  order.block_map = {0};
  order.levels.push_back({0, 1, {}, {}});
  EXPECT_NE(error_of(sparse_model(order)).find("traversal order"), std::string::npos) << error_of(sparse_model(order));
  GraphSparsity block = csr_2x3();
  block.order = {0, 1, 2};
  block.block_map = {5};
  block.levels.push_back({0, 1, {}, {}});
  EXPECT_NE(error_of(sparse_model(block)).find("block map"), std::string::npos) << error_of(sparse_model(block));
  GraphSparsity repeated = csr_2x3();
  repeated.order = {0, 0};
  EXPECT_NE(error_of(sparse_model(repeated)).find("traversal order"), std::string::npos);
  // A shape whose element count wrapped to zero in 64 bits (a null dereference).
  const std::string wrap = error_of(sparse_model(csr_2x3(), {1 << 26, 1 << 26, 1 << 12}));
  EXPECT_NE(wrap.find("implausibly many elements"), std::string::npos) << wrap;
  EXPECT_NE(wrap.find("lying.tflite"), std::string::npos) << wrap;
}

TEST(TfliteReader, UnsupportedOperatorIsNamed) {
  try {
    formats::tflite::parse_tflite(one_operator_model(25), "softmax.tflite");
    ADD_FAILURE() << "SOFTMAX was accepted";
  } catch (const formats::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("SOFTMAX"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("softmax.tflite"), std::string::npos) << e.what();
  }
}
// A STRIDED_SLICE model: input x (float, `in_shape`), constant int32 begin,
// end and strides, output y (`out_shape`), with the given masks.
std::string strided_slice_model(const std::vector<int32_t>& in_shape, const std::vector<int32_t>& out_shape,
                                const std::vector<int32_t>& begin, const std::vector<int32_t>& end,
                                const std::vector<int32_t>& strides, int begin_mask, int end_mask, int shrink_mask) {
  const int32_t rank = int32_t(in_shape.size());
  const std::vector<GraphTensor> tensors = {
      {in_shape}, {{rank}, {}, begin}, {{rank}, {}, end}, {{rank}, {}, strides}, {out_shape}};
  // StridedSliceOptions (union tag 32): begin_mask, end_mask, shrink_axis_mask in fields 0, 1 and 4.
  const GraphOp slice{45, {0, 1, 2, 3}, {4}, {{0, begin_mask}, {1, end_mask}, {4, shrink_mask}}, 32};
  return graph_model(tensors, {slice}, {0}, {4});
}

// --- MediaPipe's custom operators -------------------------------------------------------------

// Landmarks2TransformMatrix's options as a FlexBuffer map; `drop` leaves one out.
std::vector<uint8_t> crop_options(const std::string& drop = "", int subset_last = 2) {
  flexbuffers::Builder fbb;
  fbb.Map([&]() {
    if (drop != "left_rotation_idx") fbb.Int("left_rotation_idx", 0);
    if (drop != "right_rotation_idx") fbb.Int("right_rotation_idx", 1);
    if (drop != "output_width") fbb.Int("output_width", 4);
    if (drop != "output_height") fbb.Int("output_height", 2);
    if (drop != "scale_x") fbb.Float("scale_x", 1.5f);
    if (drop != "scale_y") fbb.Float("scale_y", 1.25f);
    if (drop != "target_rotation_radians") fbb.Float("target_rotation_radians", 0.5f);
    if (drop != "subset_idxs") fbb.TypedVector("subset_idxs", [&]() {
      fbb.Int(0);
      fbb.Int(1);
      fbb.Int(subset_last);
    });
  });
  fbb.Finish();
  return fbb.GetBuffer();
}

// Landmarks [1, 3, 3] -> Landmarks2TransformMatrix -> [1, 4, 4].
std::string crop_matrix_model(std::vector<uint8_t> options, int32_t version = 2) {
  GraphOp op{32, {0}, {1}};
  op.custom = "Landmarks2TransformMatrix", op.version = version, op.custom_options = std::move(options);
  return graph_model({{{1, 3, 3}}, {{1, 4, 4}}}, {op}, {0}, {1});
}

std::string read_error(const std::string& bytes) {
  try {
    formats::tflite::parse_tflite(bytes, "custom.tflite");
  } catch (const formats::FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(TfliteReader, MediapipeOperatorOptionsAreRead) {
  const formats::tflite::Model m = formats::tflite::parse_tflite(crop_matrix_model(crop_options()), "custom.tflite");
  ASSERT_EQ(m.operators.size(), 1u);
  const formats::tflite::OpOptions& o = m.operators[0].options;
  EXPECT_EQ(m.operators[0].code, formats::tflite::OpCode::landmarks_to_transform_matrix);
  EXPECT_EQ(o.left_rotation_idx, 0);
  EXPECT_EQ(o.right_rotation_idx, 1);
  EXPECT_EQ(o.output_w, 4);
  EXPECT_EQ(o.output_h, 2);
  EXPECT_FLOAT_EQ(o.scale_x, 1.5f);
  EXPECT_FLOAT_EQ(o.scale_y, 1.25f);
  EXPECT_FLOAT_EQ(o.target_rotation, 0.5f);
  EXPECT_EQ(o.subset_idxs, (std::vector<int32_t>{0, 1, 2}));
}

TEST(TfliteReader, BadMediapipeOperatorsAreNamed) {
  // Version 1 (other conventions), a missing option, a corrupt FlexBuffer, a
  // negative index and an operator vkmocap does not know: errors naming the
  // file, the operator and what is wrong.
  std::string e = read_error(crop_matrix_model(crop_options(), 1));
  EXPECT_NE(e.find("version 1"), std::string::npos) << e;
  EXPECT_NE(e.find("Landmarks2TransformMatrix"), std::string::npos) << e;
  EXPECT_NE(e.find("custom.tflite"), std::string::npos) << e;
  for (const char* field : {"subset_idxs", "scale_x", "output_height", "left_rotation_idx"}) {
    e = read_error(crop_matrix_model(crop_options(field)));
    EXPECT_NE(e.find(std::string("'") + field + "' is missing"), std::string::npos) << e;
  }
  e = read_error(crop_matrix_model(crop_options("", -3)));
  EXPECT_NE(e.find("subset_idxs"), std::string::npos) << e;
  std::vector<uint8_t> corrupt = crop_options();
  corrupt.back() = 16;  // the root's byte width
  e = read_error(crop_matrix_model(corrupt));
  EXPECT_NE(e.find("FlexBuffer"), std::string::npos) << e;
  e = read_error(crop_matrix_model({}));
  EXPECT_NE(e.find("no options"), std::string::npos) << e;
  GraphOp unknown{32, {0}, {1}};
  unknown.custom = "MaxPoolingWithArgmax2D";
  e = read_error(graph_model({{{1, 4}}, {{1, 4}}}, {unknown}, {0}, {1}));
  EXPECT_NE(e.find("custom operator 'MaxPoolingWithArgmax2D' is not supported"), std::string::npos) << e;
}

TEST(TfliteReader, MediapipeOptionsNeverCrashTheReader) {
  // Every byte of the options, in turn, set to values that break offsets,
  // widths and types: an error or a model, never a crash (ASan run).
  const std::vector<uint8_t> good = crop_options();
  int rejected = 0;
  for (std::size_t i = 0; i < good.size(); ++i)
    for (uint8_t v : {uint8_t(0), uint8_t(0x7f), uint8_t(0xff), uint8_t(good[i] ^ 0x24)}) {
      std::vector<uint8_t> bytes = good;
      bytes[i] = v;
      rejected += !read_error(crop_matrix_model(bytes)).empty();
    }
  EXPECT_GT(rejected, int(good.size()));
}

class TfliteEngine : public test::VulkanTest {};

TEST_F(TfliteEngine, SubsetLandmarksOutsideTheTensorAreAnError) {
  // Index 7 of three landmarks: the reader cannot know the tensor's size, the
  // engine refuses to record it.
  Gemm gemm(ctx());
  formats::tflite::Model m = formats::tflite::parse_tflite(crop_matrix_model(crop_options("", 7)), "custom.tflite");
  try {
    tflite::Network net(ctx(), gemm, std::move(m));
    ADD_FAILURE() << "an out-of-range subset was recorded";
  } catch (const formats::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("subset landmark 7 of 3"), std::string::npos) << e.what();
  }
}

// face_landmark_with_attention on the golden face crops: its mesh agrees
// with face_landmark's golden mesh (another model: a few pixels), the lips
// and eyes it re-reads through the custom operators' crops lie on the mesh's
// lip and eye points, and each iris lies between its eye's corners. There is
// no reference output of this model to compare with: a transposed crop
// matrix puts the refined eye 7 px off (this fails); version 2's half-pixel
// sampling (taken from the TFLite GPU delegate's description) moves the
// refined points by up to 3 px against version 1's and fits the mesh better
// in 5 of 6 comparisons, which this test is too coarse to tell apart.
TEST_F(TfliteEngine, AttentionModelRefinesTheMeshThroughItsCrops) {
  const fs::path path = model_dir() / "face_landmark_with_attention.tflite";
  ASSERT_TRUE(fs::exists(path)) << path << " is missing: run scripts/setup.sh (fetches the models)";
  Gemm gemm(ctx());
  tflite::Network net(ctx(), gemm, formats::tflite::read_tflite(path.string()));
  const formats::tflite::Model& m = net.model();
  // The lips' and eyes' mesh indices are the subsets of the crops' options.
  std::vector<std::vector<int32_t>> subsets;
  for (const formats::tflite::Operator& op : m.operators)
    if (op.code == formats::tflite::OpCode::landmarks_to_transform_matrix) subsets.push_back(op.options.subset_idxs);
  ASSERT_EQ(subsets.size(), 3u);
  auto output = [&](const std::vector<std::vector<float>>& out, const std::string& name) {
    for (std::size_t i = 0; i < m.outputs.size(); ++i)
      if (m.tensor(m.outputs[i]).name == name) return out[i];
    ADD_FAILURE() << "no output " << name;
    return std::vector<float>{};
  };
  int cases = 0;
  for (const char* photo : {"messi5", "basketball1"}) {
    SCOPED_TRACE(photo);
    const fs::path file = golden() / (std::string("face_landmark__") + photo + ".npz");
    if (!fs::exists(file)) continue;
    formats::NpzFile arrays = formats::read_npz(file.string());
    const formats::NpyArray& crop = arrays.at("input_1");
    const std::vector<std::vector<float>> out = net.run({std::vector<float>(crop.values.begin(), crop.values.end())});
    const formats::NpyArray& plain = arrays.at("conv2d_21");
    const std::vector<float> mesh = output(out, "output_mesh_identity");
    ASSERT_EQ(mesh.size(), 468u * 3);
    double mesh_diff = 0;
    for (std::size_t k = 0; k < 468; ++k)
      mesh_diff += std::hypot(mesh[k * 3] - plain.values[k * 3], mesh[k * 3 + 1] - plain.values[k * 3 + 1]) / 468;
    EXPECT_LT(mesh_diff, 4.0);
    auto mean_distance = [&](const std::vector<float>& points, const std::vector<int32_t>& indices) {
      double sum = 0;
      for (std::size_t k = 0; k < indices.size(); ++k) {
        const std::size_t v = std::size_t(indices[k]);
        sum += std::hypot(points[k * 2] - mesh[v * 3], points[k * 2 + 1] - mesh[v * 3 + 1]);
      }
      return sum / double(indices.size());
    };
    EXPECT_LT(mean_distance(output(out, "output_lips"), subsets[0]), 5.0);
    EXPECT_LT(mean_distance(output(out, "output_left_eye"), subsets[1]), 4.0);
    EXPECT_LT(mean_distance(output(out, "output_right_eye"), subsets[2]), 4.0);
    // Each iris centre (point 0) between its eye's corners (the crops' rotation landmarks).
    for (const auto& [iris, eye] : {std::pair{"output_left_iris", 1}, std::pair{"output_right_iris", 2}}) {
      const std::vector<float> i = output(out, iris);
      const std::vector<int32_t>& s = subsets[std::size_t(eye)];
      const float x0 = mesh[std::size_t(s[0]) * 3], x1 = mesh[std::size_t(s[8]) * 3];
      EXPECT_GT(i[0], std::min(x0, x1)) << iris;
      EXPECT_LT(i[0], std::max(x0, x1)) << iris;
    }
    EXPECT_GT(output(out, "conv_faceflag")[0], 0.f);  // a face (logit)
    ++cases;
  }
  EXPECT_GE(cases, 1) << "no golden face crops";
}


// conv A -> conv B -> ADD(B, A) -> PRELU: B's GEMM takes A as its residual
// and the PReLU in its epilogue. When the ADD's other operand is computed
// after B (by conv C), C takes the ADD instead; when B's output is read twice
// (ADD(B, B)) nothing is fused. All three match a CPU reference on NHWC.
TEST_F(TfliteEngine, ConvolutionsTakeTheAddAndPreluThatFollowThem) {
  constexpr int32_t kAdd = 0, kConv = 3, kPrelu = 54;
  const int32_t H = 4, W = 5, C = 3, D = 8;
  std::vector<float> x = test::random_floats(std::size_t(H) * W * C, 61);
  std::vector<float> wa = test::random_floats(std::size_t(D) * C, 62), ba = test::random_floats(D, 63);
  std::vector<float> wb = test::random_floats(std::size_t(D) * D, 64), bb = test::random_floats(D, 65);
  std::vector<float> wc = test::random_floats(std::size_t(D) * D, 66), bc = test::random_floats(D, 67);
  std::vector<float> alpha = test::random_floats(D, 68);
  // 1x1 convolution on NHWC: y[p][o] = b[o] + sum_c w[o][c] x[p][c].
  auto conv1x1 = [&](const std::vector<float>& in, int32_t cin, const std::vector<float>& w, const std::vector<float>& bias) {
    std::vector<float> y(std::size_t(H) * W * D);
    for (int32_t p = 0; p < H * W; ++p)
      for (int32_t o = 0; o < D; ++o) {
        double v = bias[o];
        for (int32_t c = 0; c < cin; ++c) v += double(w[o * cin + c]) * in[p * cin + c];
        y[p * D + o] = float(v);
      }
    return y;
  };
  const std::vector<int32_t> image = {1, H, W, D};
  auto prelu_ref = [&](std::vector<float> v) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i] < 0) v[i] *= alpha[i % D];
    return v;
  };
  Gemm gemm(ctx());
  for (const tflite::Network::Layout layout : test_layouts(ctx())) {
    SCOPED_TRACE(layout_name(layout));
    const bool c4 = layout == tflite::Network::Layout::c4;
    auto run = [&](const std::vector<GraphTensor>& t, const std::vector<GraphOp>& ops, int32_t out, std::size_t& dispatches) {
      tflite::Network net(ctx(), gemm, formats::tflite::parse_tflite(graph_model(t, ops, {0}, {out}), "fusion.tflite"), {},
                          layout);
      std::vector<float> y = net.run({x})[0];
      dispatches = net.sequence().dispatch_count();
      return y;
    };
    const std::vector<float> a = conv1x1(x, C, wa, ba), bconv = conv1x1(a, D, wb, bb);
    // Tensors: 0 x, 1-2 conv A weights/bias, 3 a, 4-5 conv B, 6 b, 7 c = b + a, 8 alpha, 9 y.
    std::vector<GraphTensor> t = {{{1, H, W, C}, {}}, {{D, 1, 1, C}, wa}, {{D}, ba}, {image, {}},
                                  {{D, 1, 1, D}, wb}, {{D}, bb},        {image, {}}, {image, {}},
                                  {{1, 1, D}, alpha}, {image, {}}};
    // Each CONV_2D and ADD with its options table (fused activation: none).
    auto conv = [](std::vector<int32_t> in, int32_t out) { return GraphOp{kConv, in, {out}, {{3, 0, true}}}; };
    auto add = [](int32_t a, int32_t b, int32_t out) { return GraphOp{kAdd, {a, b}, {out}, {{0, 0, true}}}; };
    const GraphOp prelu{kPrelu, {7, 8}, {9}};
    std::vector<GraphOp> fused_ops = {conv({0, 1, 2}, 3), conv({3, 4, 5}, 6), add(6, 3, 7), prelu};
    std::size_t fused_dispatches = 0, plain_dispatches = 0;
    std::vector<float> got = run(t, fused_ops, 9, fused_dispatches);
    std::vector<float> want(a.size());
    for (std::size_t i = 0; i < want.size(); ++i) want[i] = bconv[i] + a[i];
    want = prelu_ref(want);
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(got[i], want[i], 1e-5) << i;
    // (C4: and the output's conversion to NHWC; the input goes up in quads)
    EXPECT_EQ(fused_dispatches, c4 ? 3u : 2u) << "conv A, and conv B with the ADD and the PRELU";
    // c = b + d with d = conv C(a) recorded after B: C takes the ADD (b is ready by then).
    t.push_back({{D, 1, 1, D}, wc});  // 10
    t.push_back({{D}, bc});           // 11
    t.push_back({image, {}});         // 12: d
    std::vector<GraphOp> later_ops = {conv({0, 1, 2}, 3), conv({3, 4, 5}, 6), conv({3, 10, 11}, 12), add(6, 12, 7), prelu};
    std::size_t later_dispatches = 0;
    got = run(t, later_ops, 9, later_dispatches);
    const std::vector<float> d = conv1x1(a, D, wc, bc);
    for (std::size_t i = 0; i < want.size(); ++i) want[i] = bconv[i] + d[i];
    want = prelu_ref(want);
    for (std::size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(got[i], want[i], 1e-5) << i;
    EXPECT_EQ(later_dispatches, c4 ? 4u : 3u) << "conv A, conv B, and conv C with the ADD and the PRELU";
    // c = b + b: B's output has two readers, so the ADD and the PRELU run on their own.
    std::vector<GraphOp> plain_ops = {conv({0, 1, 2}, 3), conv({3, 4, 5}, 6), add(6, 6, 7), prelu};
    got = run(t, plain_ops, 9, plain_dispatches);
    for (std::size_t i = 0; i < want.size(); ++i) want[i] = 2 * bconv[i];
    want = prelu_ref(want);
    for (std::size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(got[i], want[i], 1e-5) << i;
    EXPECT_EQ(plain_dispatches, c4 ? 5u : 4u) << "nothing fused";
  }
}

// x -> PAD (height and width, uneven) -> VALID convolution: the convolution
// pads instead, for a strided depthwise one and a 3x3 CONV_2D, and both match
// a CPU reference on NHWC, as do two convolutions that read one PAD. A PAD
// whose output has another reader (the graph's output too), or that pads
// channels, stays an operator of its own.
TEST_F(TfliteEngine, ConvolutionsTakeThePadBeforeThem) {
  constexpr int32_t kConv = 3, kDepthwise = 4, kPad = 34;
  const int32_t H = 7, W = 9, C = 5, D = 4;
  const std::vector<float> x = test::random_floats(std::size_t(H) * W * C, 71);
  const std::vector<int32_t> pads = {0, 0, 1, 2, 2, 1, 0, 0};  // NHWC (before, after)
  const int32_t Hp = H + 3, Wp = W + 3;
  auto padded = [&](int32_t y, int32_t x_, int32_t c) {
    const int32_t iy = y - pads[2], ix = x_ - pads[4];
    return iy < 0 || iy >= H || ix < 0 || ix >= W ? 0.f : x[(std::size_t(iy) * W + ix) * C + c];
  };
  Gemm gemm(ctx());
  for (const tflite::Network::Layout layout : test_layouts(ctx())) {
    SCOPED_TRACE(layout_name(layout));
    const bool c4 = layout == tflite::Network::Layout::c4;
    auto run = [&](const std::vector<GraphTensor>& t, const std::vector<GraphOp>& ops, const std::vector<int32_t>& outs,
                   std::size_t& dispatches) {
      tflite::Network net(ctx(), gemm, formats::tflite::parse_tflite(graph_model(t, ops, {0}, outs), "pad.tflite"), {},
                          layout);
      std::vector<std::vector<float>> y = net.run({x});
      dispatches = net.sequence().dispatch_count();
      return y;
    };
    // Depthwise 3x3, stride 2, VALID on the padded image: y[oy][ox][c].
    const std::vector<float> wd = test::random_floats(std::size_t(9) * C, 72), bd = test::random_floats(C, 73);
    const int32_t Hd = (Hp - 3) / 2 + 1, Wd = (Wp - 3) / 2 + 1;
    std::vector<float> want_d(std::size_t(Hd) * Wd * C);
    for (int32_t oy = 0; oy < Hd; ++oy)
      for (int32_t ox = 0; ox < Wd; ++ox)
        for (int32_t c = 0; c < C; ++c) {
          double v = bd[c];
          for (int32_t ky = 0; ky < 3; ++ky)
            for (int32_t kx = 0; kx < 3; ++kx) v += double(wd[(ky * 3 + kx) * C + c]) * padded(2 * oy + ky, 2 * ox + kx, c);
          want_d[(std::size_t(oy) * Wd + ox) * C + c] = float(v);
        }
    // Tensors: 0 x, 1 pads, 2 padded, 3-4 filter/bias, 5 y.
    const std::vector<GraphTensor> td = {{{1, H, W, C}}, {{4, 2}, {}, pads}, {{1, Hp, Wp, C}},
                                         {{1, 3, 3, C}, wd}, {{C}, bd},       {{1, Hd, Wd, C}}};
    const GraphOp pad{kPad, {0, 1}, {2}};
    // DepthwiseConv2DOptions: padding VALID, strides 2, depth multiplier 1.
    const GraphOp depthwise{kDepthwise, {2, 3, 4}, {5}, {{0, 1, true}, {1, 2}, {2, 2}, {3, 1}, {4, 0, true}}};
    std::size_t dispatches = 0;
    std::vector<std::vector<float>> got = run(td, {pad, depthwise}, {5}, dispatches);
    ASSERT_EQ(got[0].size(), want_d.size());
    for (std::size_t i = 0; i < want_d.size(); ++i) ASSERT_NEAR(got[0][i], want_d[i], 1e-5) << i;
    EXPECT_EQ(dispatches, c4 ? 2u : 1u) << "the depthwise convolution alone (C4: and the output's conversion)";
    // The padded image is an output too: the PAD runs, the results are the same.
    got = run(td, {pad, depthwise}, {5, 2}, dispatches);
    for (std::size_t i = 0; i < want_d.size(); ++i) ASSERT_NEAR(got[0][i], want_d[i], 1e-5) << i;
    ASSERT_EQ(got[1].size(), std::size_t(Hp) * Wp * C);
    for (int32_t y = 0; y < Hp; ++y)
      for (int32_t x_ = 0; x_ < Wp; ++x_)
        for (int32_t c = 0; c < C; ++c) ASSERT_EQ(got[1][(std::size_t(y) * Wp + x_) * C + c], padded(y, x_, c));
    EXPECT_EQ(dispatches, c4 ? 4u : 2u) << "the PAD and the convolution";
    // One PAD read by two convolutions (the pose detector's heads): both pad.
    // The PAD's input is made by an ADD (x = x0 + x0), so that it comes from
    // the pool and would be overwritten if it were handed back before the
    // second convolution read it.
    {
      std::vector<GraphTensor> td2 = td;
      td2.push_back({{1, Hd, Wd, C}});  // 6: the second convolution's output
      td2.push_back({{1, H, W, C}});    // 7: x0
      const GraphOp make_x{0, {7, 7}, {0}, {{0, 0, true}}};  // ADD
      const GraphOp depthwise2{kDepthwise, {2, 3, 4}, {6}, depthwise.options};
      tflite::Network net(ctx(), gemm,
                          formats::tflite::parse_tflite(graph_model(td2, {make_x, pad, depthwise, depthwise2}, {7}, {5, 6}),
                                                        "pad.tflite"),
                          {}, layout);
      std::vector<float> half_x(x.size());
      for (std::size_t i = 0; i < x.size(); ++i) half_x[i] = x[i] / 2;
      got = net.run({half_x});
      ASSERT_EQ(got.size(), 2u);
      for (const std::vector<float>& y : got) {
        ASSERT_EQ(y.size(), want_d.size());
        for (std::size_t i = 0; i < want_d.size(); ++i) ASSERT_NEAR(y[i], want_d[i], 1e-5) << i;
      }
      EXPECT_EQ(net.sequence().dispatch_count(), c4 ? 5u : 3u)
          << "the ADD and the two convolutions (C4: and their outputs' conversions), no PAD";
    }
    // CONV_2D 3x3, stride 1, VALID, C -> D channels.
    const std::vector<float> wc = test::random_floats(std::size_t(D) * 9 * C, 74), bc = test::random_floats(D, 75);
    const int32_t Hc = Hp - 2, Wc = Wp - 2;
    std::vector<float> want_c(std::size_t(Hc) * Wc * D);
    for (int32_t oy = 0; oy < Hc; ++oy)
      for (int32_t ox = 0; ox < Wc; ++ox)
        for (int32_t o = 0; o < D; ++o) {
          double v = bc[o];
          for (int32_t ky = 0; ky < 3; ++ky)
            for (int32_t kx = 0; kx < 3; ++kx)
              for (int32_t c = 0; c < C; ++c) v += double(wc[((o * 3 + ky) * 3 + kx) * C + c]) * padded(oy + ky, ox + kx, c);
          want_c[(std::size_t(oy) * Wc + ox) * D + o] = float(v);
        }
    const std::vector<GraphTensor> tc = {{{1, H, W, C}}, {{4, 2}, {}, pads}, {{1, Hp, Wp, C}},
                                         {{D, 3, 3, C}, wc}, {{D}, bc},       {{1, Hc, Wc, D}}};
    const GraphOp conv{kConv, {2, 3, 4}, {5}, {{0, 1, true}, {1, 1}, {2, 1}, {3, 0, true}}};
    got = run(tc, {pad, conv}, {5}, dispatches);
    ASSERT_EQ(got[0].size(), want_c.size());
    for (std::size_t i = 0; i < want_c.size(); ++i) ASSERT_NEAR(got[0][i], want_c[i], 1e-4) << i;
    EXPECT_EQ(dispatches, 2u) << "im2col and the GEMM (C4: the implicit GEMM and the conversion), no PAD";
    // A channel PAD is not folded (the convolution cannot pad channels).
    const std::vector<int32_t> channel_pads = {0, 0, 0, 0, 0, 0, 0, 3};
    const std::vector<GraphTensor> tp = {{{1, H, W, C}}, {{4, 2}, {}, channel_pads}, {{1, H, W, C + 3}},
                                         {{1, 3, 3, C + 3}, test::random_floats(std::size_t(9) * (C + 3), 76)},
                                         {{C + 3}, test::random_floats(C + 3, 77)}, {{1, H - 2, W - 2, C + 3}}};
    const GraphOp depthwise1{kDepthwise, {2, 3, 4}, {5}, {{0, 1, true}, {1, 1}, {2, 1}, {3, 1}, {4, 0, true}}};
    got = run(tp, {pad, depthwise1}, {5}, dispatches);
    EXPECT_EQ(dispatches, c4 ? 3u : 2u) << "the channel PAD and the convolution";
    // ... and what it computes: 3x3 VALID depthwise on x with 3 zero channels after.
    auto depthwise_reference = [&](const std::vector<GraphTensor>& tensors, int32_t before) {
      const int32_t Cp = C + 3;
      std::vector<float> want(std::size_t(H - 2) * (W - 2) * Cp);
      for (int32_t oy = 0; oy < H - 2; ++oy)
        for (int32_t ox = 0; ox < W - 2; ++ox)
          for (int32_t c = 0; c < Cp; ++c) {
            double v = tensors[4].floats[std::size_t(c)];
            const int32_t ci = c - before;
            for (int32_t ky = 0; ky < 3; ++ky)
              for (int32_t kx = 0; kx < 3; ++kx)
                if (ci >= 0 && ci < C)
                  v += double(tensors[3].floats[std::size_t((ky * 3 + kx) * Cp + c)]) *
                       x[(std::size_t(oy + ky) * W + ox + kx) * C + ci];
            want[(std::size_t(oy) * (W - 2) + ox) * Cp + c] = float(v);
          }
      return want;
    };
    std::vector<float> want_p = depthwise_reference(tp, 0);
    ASSERT_EQ(got[0].size(), want_p.size());
    for (std::size_t i = 0; i < want_p.size(); ++i) ASSERT_NEAR(got[0][i], want_p[i], 1e-5) << i;
    // Channels padded before by 2 (not whole quads: the plain PAD in C4 too).
    std::vector<GraphTensor> tb = tp;
    tb[1].ints = {0, 0, 0, 0, 0, 0, 2, 1};
    got = run(tb, {pad, depthwise1}, {5}, dispatches);
    want_p = depthwise_reference(tb, 2);
    for (std::size_t i = 0; i < want_p.size(); ++i) ASSERT_NEAR(got[0][i], want_p[i], 1e-5) << i;
  }
}

// x -> RESIZE_BILINEAR -> 1x1 CONV_2D [-> ADD s, ReLU6]: the convolution runs
// on x (before the resize: both are linear and the sampling weights sum to 1)
// and the resize takes its epilogue, which shows in the MACs counted. Channels
// that are not whole quads (6 -> 5), an upsampling that is not a whole factor
// (3x5 -> 7x9), half-pixel and corner-aligned sampling, both layouts, against
// a CPU reference on NHWC. A resize whose output is also read elsewhere (a
// graph output), or whose convolution ends in a PReLU, runs where it is.
TEST_F(TfliteEngine, ResizesBeforeOneByOneConvolutionsRunAfterThem) {
  constexpr int32_t kAdd = 0, kConv = 3, kResize = 23;
  const int32_t H = 3, W = 5, Ho = 7, Wo = 9, C = 18, D = 17;
  const std::vector<float> x = test::random_floats(std::size_t(H) * W * C, 81);
  const std::vector<float> res = test::random_floats(std::size_t(Ho) * Wo * D, 82);
  const std::vector<float> w = test::random_floats(std::size_t(D) * C, 83), b = test::random_floats(D, 84);
  auto resize_ref = [&](bool align, bool half) {
    auto source = [&](int32_t j, int32_t in, int32_t out, int32_t& lo, int32_t& hi, float& t) {
      const float scale = align && out > 1 ? float(in - 1) / float(out - 1) : float(in) / float(out);
      const float pos = half ? (float(j) + 0.5f) * scale - 0.5f : float(j) * scale;
      lo = std::max(int32_t(std::floor(pos)), 0), hi = std::min(int32_t(std::ceil(pos)), in - 1);
      t = pos - float(lo);
    };
    std::vector<float> u(std::size_t(Ho) * Wo * C);
    for (int32_t oy = 0; oy < Ho; ++oy)
      for (int32_t ox = 0; ox < Wo; ++ox) {
        int32_t y0, y1, x0, x1;
        float ty, tx;
        source(oy, H, Ho, y0, y1, ty), source(ox, W, Wo, x0, x1, tx);
        for (int32_t c = 0; c < C; ++c) {
          auto at = [&](int32_t yy, int32_t xx) { return double(x[(std::size_t(yy) * W + xx) * C + c]); };
          const double top = at(y0, x0) * (1 - tx) + at(y0, x1) * tx, bottom = at(y1, x0) * (1 - tx) + at(y1, x1) * tx;
          u[(std::size_t(oy) * Wo + ox) * C + c] = float(top * (1 - ty) + bottom * ty);
        }
      }
    return u;
  };
  auto conv_ref = [&](const std::vector<float>& u) {
    std::vector<float> v(std::size_t(Ho) * Wo * D);
    for (int32_t p = 0; p < Ho * Wo; ++p)
      for (int32_t o = 0; o < D; ++o) {
        double acc = b[o];
        for (int32_t c = 0; c < C; ++c) acc += double(w[o * C + c]) * u[std::size_t(p) * C + c];
        v[std::size_t(p) * D + o] = float(acc);
      }
    return v;
  };
  // Tensors: 0 x, 1 size, 2 u = resize(x), 3-4 filter/bias, 5 conv(u), 6 s, 7 y, 8 x0 (the input), 9 s0 (the
  // other input). x = x0 + x0 and s = s0 + s0 are made by ADDs, so that their storage comes from the pool and
  // is handed back after their last use: a resize input released too early would be overwritten.
  const std::vector<GraphTensor> t = {{{1, H, W, C}},    {{2}, {}, {Ho, Wo}}, {{1, Ho, Wo, C}}, {{D, 1, 1, C}, w},
                                      {{D}, b},           {{1, Ho, Wo, D}},    {{1, Ho, Wo, D}}, {{1, Ho, Wo, D}},
                                      {{1, H, W, C}},    {{1, Ho, Wo, D}}};
  std::vector<float> half_x(x.size()), half_res(res.size());
  for (std::size_t i = 0; i < x.size(); ++i) half_x[i] = x[i] / 2;
  for (std::size_t i = 0; i < res.size(); ++i) half_res[i] = res[i] / 2;
  const GraphOp make_x{kAdd, {8, 8}, {0}, {{0, 0, true}}}, make_s{kAdd, {9, 9}, {6}, {{0, 0, true}}};
  const double folded_macs = double(D) * C * H * W, unfolded_macs = double(D) * C * Ho * Wo;
  Gemm gemm(ctx());
  for (const tflite::Network::Layout layout : test_layouts(ctx())) {
    SCOPED_TRACE(layout_name(layout));
    for (const bool align : {false, true}) {
      SCOPED_TRACE(align ? "align_corners" : "half-pixel centres");
      const GraphOp resize{kResize, {0, 1}, {2}, {{2, align ? 1 : 0, true}, {3, align ? 0 : 1, true}}};
      const std::vector<float> v = conv_ref(resize_ref(align, !align));
      // conv -> ADD s with ReLU6 (TFLite's activation 3).
      {
        const std::vector<GraphOp> ops = {make_x, make_s, resize, {kConv, {2, 3, 4}, {5}, {{3, 0, true}}},
                                          {kAdd, {5, 6}, {7}, {{0, 3, true}}}};
        tflite::Network net(ctx(), gemm, formats::tflite::parse_tflite(graph_model(t, ops, {8, 9}, {7}), "resize.tflite"),
                            {}, layout);
        const std::vector<float> got = net.run({half_x, half_res})[0];
        ASSERT_EQ(got.size(), v.size());
        for (std::size_t i = 0; i < v.size(); ++i) ASSERT_NEAR(got[i], std::clamp(v[i] + res[i], 0.f, 6.f), 1e-5) << i;
        EXPECT_EQ(net.macs(), folded_macs) << "the convolution on the 3x5 input";
      }
      // conv with its own ReLU, the result the graph's output.
      {
        const std::vector<GraphOp> ops = {make_x, resize, {kConv, {2, 3, 4}, {5}, {{3, 1, true}}}};
        tflite::Network net(ctx(), gemm, formats::tflite::parse_tflite(graph_model(t, ops, {8}, {5}), "resize.tflite"), {},
                            layout);
        const std::vector<float> got = net.run({half_x})[0];
        for (std::size_t i = 0; i < v.size(); ++i) ASSERT_NEAR(got[i], std::max(v[i], 0.f), 1e-5) << i;
        EXPECT_EQ(net.macs(), folded_macs);
      }
      // The resized image is an output too: the resize runs first, as written.
      {
        const std::vector<GraphOp> ops = {make_x, resize, {kConv, {2, 3, 4}, {5}, {{3, 1, true}}}};
        tflite::Network net(ctx(), gemm, formats::tflite::parse_tflite(graph_model(t, ops, {8}, {5, 2}), "resize.tflite"),
                            {}, layout);
        const std::vector<std::vector<float>> got = net.run({half_x});
        for (std::size_t i = 0; i < v.size(); ++i) ASSERT_NEAR(got[0][i], std::max(v[i], 0.f), 1e-5) << i;
        const std::vector<float> u = resize_ref(align, !align);
        for (std::size_t i = 0; i < u.size(); ++i) ASSERT_NEAR(got[1][i], u[i], 1e-5) << i;
        EXPECT_EQ(net.macs(), unfolded_macs);
      }
      // A PReLU after the convolution (the palm detector's pyramid): the resize's epilogue cannot take it.
      {
        std::vector<GraphTensor> tp = t;
        const std::vector<float> alpha = test::random_floats(D, 85);
        tp.push_back({{1, 1, D}, alpha});  // 10
        tp.push_back({{1, Ho, Wo, D}});    // 11
        const std::vector<GraphOp> ops = {make_x, resize, {kConv, {2, 3, 4}, {5}, {{3, 0, true}}}, {54, {5, 10}, {11}}};
        tflite::Network net(ctx(), gemm, formats::tflite::parse_tflite(graph_model(tp, ops, {8}, {11}), "resize.tflite"),
                            {}, layout);
        const std::vector<float> got = net.run({half_x})[0];
        for (std::size_t i = 0; i < v.size(); ++i)
          ASSERT_NEAR(got[i], v[i] >= 0 ? v[i] : v[i] * alpha[i % D], 1e-5) << i;
        EXPECT_EQ(net.macs(), unfolded_macs);
      }
    }
  }
}

// Channel counts that are not whole quads through the C4 recorders: a 1x1
// convolution 5 -> 6 channels with its PReLU fused (filters, bias and slopes
// padded to 8 channels), then a 3x3 SAME depthwise convolution on the 6, the
// output read back in NHWC; both layouts against a CPU reference.
TEST_F(TfliteEngine, PartialChannelQuadsComputeWhatTfliteDoes) {
  constexpr int32_t kConv = 3, kDepthwise = 4, kPrelu = 54;
  const int32_t H = 6, W = 7, C = 5, D = 6;
  const std::vector<float> x = test::random_floats(std::size_t(H) * W * C, 91);
  const std::vector<float> wc = test::random_floats(std::size_t(D) * C, 92), bc = test::random_floats(D, 93);
  const std::vector<float> alpha = test::random_floats(D, 94);
  const std::vector<float> wd = test::random_floats(std::size_t(9) * D, 95), bd = test::random_floats(D, 96);
  // Tensors: 0 x, 1-2 conv, 3 conv out, 4 alpha, 5 prelu out, 6-7 depthwise, 8 y.
  const std::vector<int32_t> image = {1, H, W, D};
  const std::vector<GraphTensor> t = {{{1, H, W, C}}, {{D, 1, 1, C}, wc}, {{D}, bc}, {image}, {{1, 1, D}, alpha},
                                      {image},        {{1, 3, 3, D}, wd}, {{D}, bd}, {image}};
  const GraphOp conv{kConv, {0, 1, 2}, {3}, {{0, 1, true}, {1, 1}, {2, 1}, {3, 0, true}}};
  const GraphOp prelu{kPrelu, {3, 4}, {5}};
  // DepthwiseConv2DOptions: padding SAME, strides 1, depth multiplier 1.
  const GraphOp depthwise{kDepthwise, {5, 6, 7}, {8}, {{0, 0, true}, {1, 1}, {2, 1}, {3, 1}, {4, 0, true}}};
  std::vector<float> a(std::size_t(H) * W * D);
  for (int32_t p = 0; p < H * W; ++p)
    for (int32_t o = 0; o < D; ++o) {
      double v = bc[o];
      for (int32_t c = 0; c < C; ++c) v += double(wc[o * C + c]) * x[p * C + c];
      a[std::size_t(p) * D + o] = float(v < 0 ? v * alpha[o] : v);
    }
  std::vector<float> want(a.size());
  for (int32_t oy = 0; oy < H; ++oy)
    for (int32_t ox = 0; ox < W; ++ox)
      for (int32_t c = 0; c < D; ++c) {
        double v = bd[c];
        for (int32_t ky = 0; ky < 3; ++ky)
          for (int32_t kx = 0; kx < 3; ++kx) {
            const int32_t iy = oy + ky - 1, ix = ox + kx - 1;
            if (iy >= 0 && iy < H && ix >= 0 && ix < W) v += double(wd[(ky * 3 + kx) * D + c]) * a[(std::size_t(iy) * W + ix) * D + c];
          }
        want[(std::size_t(oy) * W + ox) * D + c] = float(v);
      }
  Gemm gemm(ctx());
  for (const tflite::Network::Layout layout : test_layouts(ctx())) {
    SCOPED_TRACE(layout_name(layout));
    tflite::Network net(ctx(), gemm, formats::tflite::parse_tflite(graph_model(t, {conv, prelu, depthwise}, {0}, {8}), "quads.tflite"),
                        {}, layout);
    const std::vector<float> got = net.run({x})[0];
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(got[i], want[i], 1e-4) << i;
  }
}

// Only the operators the requested outputs depend on are recorded: x -> RELU
// -> a (output 0) and x -> LOGISTIC -> b -> RELU -> c (output 1).
TEST_F(TfliteEngine, OnlyTheRequestedOutputsAreComputed) {
  constexpr int32_t kLogistic = 14, kRelu = 19;
  const std::vector<GraphTensor> t = {{{1, 2, 3, 4}}, {{1, 2, 3, 4}}, {{1, 2, 3, 4}}, {{1, 2, 3, 4}}};
  const std::vector<GraphOp> ops = {{kRelu, {0}, {1}}, {kLogistic, {0}, {2}}, {kRelu, {2}, {3}}};
  const std::string bytes = graph_model(t, ops, {0}, {1, 3});
  const std::vector<float> x = test::random_floats(24, 81);
  Gemm gemm(ctx());
  // Counted in the plain layout, where each of these operators is one
  // dispatch (in C4 the conversions between layouts add to the counts).
  const tflite::Network::Layout plain = tflite::Network::Layout::plain;
  tflite::Network all(ctx(), gemm, formats::tflite::parse_tflite(bytes, "two_outputs.tflite"), {}, plain);
  const std::vector<std::vector<float>> both = all.run({x});
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(all.sequence().dispatch_count(), 3u);
  tflite::Network second(ctx(), gemm, formats::tflite::parse_tflite(bytes, "two_outputs.tflite"), {1}, plain);
  const std::vector<std::vector<float>> got = second.run({x});
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(got[0].empty());
  ASSERT_EQ(got[1].size(), 24u);
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(both[0][i], std::max(x[i], 0.f));
    EXPECT_NEAR(got[1][i], 1 / (1 + std::exp(-x[i])), 1e-6) << i;
    EXPECT_EQ(got[1][i], both[1][i]);
  }
  EXPECT_EQ(second.sequence().dispatch_count(), 2u) << "LOGISTIC and its RELU";
  tflite::Network first(ctx(), gemm, formats::tflite::parse_tflite(bytes, "two_outputs.tflite"), {0}, plain);
  EXPECT_EQ(first.sequence().dispatch_count(), 1u);
  EXPECT_TRUE(first.run({x})[1].empty());
  try {
    tflite::Network bad(ctx(), gemm, formats::tflite::parse_tflite(bytes, "two_outputs.tflite"), {2});
    FAIL() << "output 2 of a graph with two";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("two_outputs.tflite"), std::string::npos) << e.what();
  }
}

TEST_F(TfliteEngine, StridedSliceOnImagesAndMatrices) {
  Gemm gemm(ctx());
  auto run = [&](const std::string& bytes, const std::vector<float>& x) {
    tflite::Network net(ctx(), gemm, formats::tflite::parse_tflite(bytes, "slice.tflite"));
    return net.run({x})[0];
  };
  std::vector<float> x(5 * 6 * 7);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = float(i);  // NHWC index as the value
  // y[0][i][j][k] = x[0][1 + 2i][5 - 2j][2 + 3k]: a negative stride and a clamped end.
  auto y = run(strided_slice_model({1, 5, 6, 7}, {1, 2, 3, 2}, {0, 1, 5, 2}, {1, 5, 0, 9}, {1, 2, -2, 3}, 0, 0, 0), x);
  ASSERT_EQ(y.size(), 12u);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k) EXPECT_EQ(y[(i * 3 + j) * 2 + k], float(((1 + 2 * i) * 6 + (5 - 2 * j)) * 7 + 2 + 3 * k));
  // Shrinking the batch and channel axes of a [1,4,4,3] image: y[i][j] = x[0][i][1 + 2j][1].
  std::vector<float> x2(4 * 4 * 3);
  for (std::size_t i = 0; i < x2.size(); ++i) x2[i] = float(i);
  y = run(strided_slice_model({1, 4, 4, 3}, {4, 2}, {0, 0, 1, 1}, {1, 4, 4, 2}, {1, 1, 2, 1}, 0, 0, 0b1001), x2);
  ASSERT_EQ(y.size(), 8u);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j) EXPECT_EQ(y[i * 2 + j], float((i * 4 + 1 + 2 * j) * 3 + 1));
  // Masks on a matrix: the whole first axis, the second reversed from index 4.
  std::vector<float> x3 = {0, 1, 2, 3, 4, 5};
  y = run(strided_slice_model({1, 6}, {1, 5}, {0, 4}, {0, 0}, {1, -1}, 0b01, 0b11, 0), x3);
  EXPECT_EQ(y, (std::vector<float>{4, 3, 2, 1, 0}));
}

TEST_F(TfliteEngine, NetworksThatNeverRunAreDestroyedCleanly) {
  // A network is recorded at construction; one that is never run (a palm
  // detector the pose made unnecessary) must go without validation messages.
  Gemm gemm(ctx());
  tflite::Network used(ctx(), gemm, formats::tflite::parse_tflite(one_operator_model(14), "used.tflite"));
  { tflite::Network unused(ctx(), gemm, formats::tflite::parse_tflite(one_operator_model(14), "unused.tflite")); }
  EXPECT_EQ(used.run({{1.f, 2.f, 3.f, 4.f}})[0].size(), 4u);
}

TEST_F(TfliteEngine, BuiltModelRunsLogistic) {
  // The same minimal model with LOGISTIC runs end to end; the code sits in
  // builtin_code only for codes above 127, in both fields here.
  formats::tflite::Model m = formats::tflite::parse_tflite(one_operator_model(14), "logistic.tflite");
  Gemm gemm(ctx());
  tflite::Network net(ctx(), gemm, std::move(m));
  std::vector<float> x = {-2.f, 0.f, 0.5f, 3.f};
  std::vector<float> y = net.run({x})[0];
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(y[i], 1.f / (1.f + std::exp(-x[i])), 1e-6f);
}

TEST_F(TfliteEngine, GraphsThatCannotRunBatchesSaySo) {
  Gemm gemm(ctx());
  const tflite::Network::Layout layout = tflite::Network::layout_for(ctx());
  // MediaPipe's crop operators take one matrix per call.
  const fs::path attention = model_dir() / "face_landmark_with_attention.tflite";
  ASSERT_TRUE(fs::exists(attention)) << attention << " is missing: run scripts/setup.sh";
  try {
    tflite::Network net(ctx(), gemm, formats::tflite::read_tflite(attention.string()), {}, layout, 2);
    FAIL() << "the attention model ran a batch";
  } catch (const formats::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("face_landmark_with_attention.tflite"), std::string::npos) << e.what();
  }
  auto model = [](const std::string& bytes) { return formats::tflite::parse_tflite(bytes, "slice.tflite"); };
  // An output [4, 2] has no batch dimension; a slice of the batch's first image only.
  const std::string shrunk = strided_slice_model({1, 4, 4, 3}, {4, 2}, {0, 0, 1, 1}, {1, 4, 4, 2}, {1, 1, 2, 1}, 0, 0, 0b1001);
  EXPECT_THROW(tflite::Network(ctx(), gemm, model(shrunk), {}, layout, 2), formats::FormatError);
  const std::string first = strided_slice_model({1, 5, 6, 7}, {1, 2, 3, 2}, {0, 1, 5, 2}, {1, 5, 0, 9}, {1, 2, -2, 3}, 0, 0, 0);
  EXPECT_THROW(tflite::Network(ctx(), gemm, model(first), {}, layout, 2), formats::FormatError);
  EXPECT_THROW(tflite::Network(ctx(), gemm, model(first), {}, layout, 0), Error);
  // The same slice over the whole batch (begin and end masks on it): each image sliced alike.
  const std::string whole = strided_slice_model({1, 5, 6, 7}, {1, 2, 3, 2}, {0, 1, 5, 2}, {1, 5, 0, 9}, {1, 2, -2, 3}, 1, 1, 0);
  tflite::Network net(ctx(), gemm, model(whole), {}, layout, 2);
  std::vector<float> x(2 * 5 * 6 * 7);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = float(i);
  const std::vector<float> y = net.run({x})[0];
  ASSERT_EQ(y.size(), 24u);
  for (int n = 0; n < 2; ++n)
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 2; ++k)
          EXPECT_EQ(y[((n * 2 + i) * 3 + j) * 2 + k], float(((n * 5 + 1 + 2 * i) * 6 + (5 - 2 * j)) * 7 + 2 + 3 * k));
}

}  // namespace
}  // namespace vkm::models
