// PyTorch checkpoints without Python: both serialisations, the safe pickle
// reader, and FrankMocap's regression heads against the reference outputs.
#include <gtest/gtest.h>

#include <zip.h>

#include <filesystem>
#include <fstream>

#include "models/formats/checkpoint.hpp"
#include "models/heads.hpp"
#include "models/formats/npz.hpp"
#include "tests/golden.hpp"

namespace vkm::models {
namespace {

std::string fm(const std::string& name) { return (test::golden_dir() / "frankmocap" / name).string(); }

RowMatrixF rows(const formats::NpyArray& a, std::size_t row_begin = 0, std::size_t row_count = 0) {
  // The last axis is the columns, all others are rows ((3, 2, 61) -> 6 rows of 61).
  std::size_t cols = a.shape.back();
  if (!row_count) row_count = a.size() / cols;
  RowMatrixF m(row_count, cols);
  for (std::size_t r = 0; r < row_count; ++r)
    for (std::size_t c = 0; c < cols; ++c) m(r, c) = float(a.values[(row_begin + r) * cols + c]);
  return m;
}

// Largest |got - expected| relative to the largest |expected|.
double relative_error(const RowMatrixF& got, const RowMatrixF& expected) {
  EXPECT_EQ(got.rows(), expected.rows());
  EXPECT_EQ(got.cols(), expected.cols());
  return double((got - expected).cwiseAbs().maxCoeff()) / std::max(1e-12, double(expected.cwiseAbs().maxCoeff()));
}

TEST(Checkpoint, ZipAndLegacyHoldTheSameTensors) {
  for (auto [zip, legacy] : {std::pair{"hand_head_ckpt.pth", "hand_head_ckpt_legacy.pth"},
                             std::pair{"body_head_ckpt.pt", "body_head_ckpt_legacy.pt"}}) {
    formats::StateDict a = formats::load_checkpoint(fm(zip)), b = formats::load_checkpoint(fm(legacy));
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [name, t] : a) {
      ASSERT_TRUE(b.count(name)) << name;
      EXPECT_EQ(t.shape, b.at(name).shape) << name;
      EXPECT_EQ(t.values, b.at(name).values) << name;
      EXPECT_EQ(t.dtype, "float32");
    }
  }
  formats::StateDict hand = formats::load_checkpoint(fm("hand_head_ckpt.pth"));
  EXPECT_EQ(hand.at("regressor.0.weight").shape, (std::vector<int64_t>{61, 1085}));
  formats::StateDict body = formats::load_checkpoint(fm("body_head_ckpt.pt"));  // nested under 'model'
  EXPECT_EQ(body.at("init_pose").shape, (std::vector<int64_t>{1, 144}));
  EXPECT_EQ(body.at("fc1.weight").shape, (std::vector<int64_t>{1024, 2205}));
}

TEST(Checkpoint, HandHeadReproducesTheReference) {
  formats::NpzFile ref = formats::read_npz(fm("hand_head.npz"));
  for (const char* file : {"hand_head_ckpt.pth", "hand_head_ckpt_legacy.pth"}) {
    HandHead head = HandHead::from(formats::load_checkpoint(fm(file)));
    HandHeadOutput out = head(rows(ref.at("feature_2048")), rows(ref.at("mean_params")));
    EXPECT_LT(relative_error(out.feature_1024, rows(ref.at("feat_1024"))), 1e-4);
    for (int it = 0; it < 3; ++it)
      EXPECT_LT(relative_error(out.iter_params[it], rows(ref.at("iter_params"), 2 * it, 2)), 1e-4) << it;
    EXPECT_LT(relative_error(out.output, rows(ref.at("output_61"))), 1e-4);
  }
}

TEST(Checkpoint, HandMeanParametersFollowTheReference) {
  formats::NpzFile ref = formats::read_npz(fm("hand_head.npz"));
  RowMatrixF expected = rows(ref.at("mean_params"));
  std::vector<float> pose48(48);
  for (int i = 0; i < 48; ++i) pose48[i] = i < 3 ? 0.f : expected(0, 3 + i);
  EXPECT_LT(relative_error(hand_mean_params(pose48, 2), expected), 1e-6);
}

TEST(Checkpoint, BodyHeadReproducesTheReference) {
  formats::NpzFile ref = formats::read_npz(fm("body_head.npz"));
  for (const char* file : {"body_head_ckpt.pt", "body_head_ckpt_legacy.pt"}) {
    BodyHead head = BodyHead::from(formats::load_checkpoint(fm(file)));
    BodyHeadOutput out = head(rows(ref.at("feature_2048")));
    EXPECT_LT(relative_error(out.pose6d, rows(ref.at("pred_pose6d"))), 1e-4);
    EXPECT_LT(relative_error(out.betas, rows(ref.at("pred_betas"))), 1e-4);
    EXPECT_LT(relative_error(out.camera, rows(ref.at("pred_camera"))), 1e-4);
    RowMatrixF rot(out.rotmat.size(), 9);
    for (std::size_t i = 0; i < out.rotmat.size(); ++i)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rot(i, 3 * r + c) = out.rotmat[i](r, c);
    formats::NpyArray rm = ref.at("pred_rotmat");
    EXPECT_LT(relative_error(rot, Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>>(
                                      rm.values.data(), 48, 9).cast<float>()),
              1e-4);
    EXPECT_LT(relative_error(out.smplx_global_orient, rows(ref.at("smplx_global_orient"))), 1e-4);
    EXPECT_LT(relative_error(out.smplx_body_pose, rows(ref.at("smplx_body_pose"))), 1e-4);
  }
}

std::string temp(const std::string& name) { return (std::filesystem::temp_directory_path() / name).string(); }

void write_zip_checkpoint(const std::string& path, const std::string& pickle) {
  int error = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  ASSERT_NE(z, nullptr);
  zip_source_t* src = zip_source_buffer(z, pickle.data(), pickle.size(), 0);
  zip_file_add(z, "evil/data.pkl", src, ZIP_FL_OVERWRITE);
  zip_close(z);
}

TEST(Checkpoint, RefusesAnyOtherGlobalAndExecutesNothing) {
  // A pickle that would run os.system("touch ...") if it were executed.
  const std::string marker = temp("vkmocap_pwned");
  std::filesystem::remove(marker);
  std::string cmd = "touch " + marker;
  uint32_t n = uint32_t(cmd.size());
  std::string pickle = std::string("\x80\x02") + "cos\nsystem\nX" + std::string(reinterpret_cast<char*>(&n), 4) + cmd + "\x85R.";
  for (bool zipped : {false, true}) {
    std::string path = temp(zipped ? "vkmocap_evil.pth" : "vkmocap_evil.pkl");
    if (zipped) {
      write_zip_checkpoint(path, pickle);
    } else {
      std::ofstream(path, std::ios::binary) << pickle;
    }
    try {
      if (zipped)
        formats::load_checkpoint(path);
      else
        formats::load_pickle_file(path);
      FAIL() << "expected a refusal";
    } catch (const formats::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("os.system"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(std::filesystem::exists(marker));
}

TEST(Checkpoint, TruncatedAndGarbageFilesAreErrors) {
  for (const char* file : {"hand_head_ckpt.pth", "hand_head_ckpt_legacy.pth"}) {
    std::ifstream in(fm(file), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    for (std::size_t keep : {std::size_t(1), std::size_t(100), bytes.size() / 2, bytes.size() - 1}) {
      std::string path = temp("vkmocap_truncated.pth");
      std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(keep));
      EXPECT_THROW(formats::load_checkpoint(path), formats::FormatError) << file << " cut at " << keep;
    }
  }
  std::string path = temp("vkmocap_garbage.pth");
  std::ofstream(path, std::ios::binary) << "this is not a checkpoint";
  EXPECT_THROW(formats::load_checkpoint(path), formats::FormatError);
}

TEST(Checkpoint, NumpyArraysInPython2Pickles) {
  // {'mean_pose': numpy.arange(48.) * 0.5} as Python 2's cPickle writes it (protocol 2, byte strings).
  std::string data;
  for (int i = 0; i < 48; ++i) {
    double v = 0.5 * i;
    data.append(reinterpret_cast<const char*>(&v), 8);
  }
  uint32_t n = uint32_t(data.size());
  std::string p = std::string("\x80\x02}") + "U\x09mean_pose" + "cnumpy.core.multiarray\n_reconstruct\n" +
                  "cnumpy\nndarray\n" + std::string("K\x00\x85", 3) + "U\x01" "b" + "\x87R(" + "K\x01" +
                  "K\x30\x85" + "cnumpy\ndtype\n" + "U\x02" "f8" + std::string("K\x00K\x01\x87R", 6) +
                  "(K\x03U\x01<NNN" + "J\xff\xff\xff\xffJ\xff\xff\xff\xff" + std::string("K\x00tb", 4) + "\x89" +
                  "T" + std::string(reinterpret_cast<char*>(&n), 4) + data + "tbs.";
  std::string path = temp("vkmocap_mean_mano_params.pkl");
  std::ofstream(path, std::ios::binary) << p;
  std::vector<float> mean = read_hand_mean_pose(path);
  ASSERT_EQ(mean.size(), 48u);
  EXPECT_EQ(mean[3], 1.5f);
  EXPECT_EQ(mean[47], 23.5f);
}

}  // namespace
}  // namespace vkm::models

namespace vkm::formats {
namespace {

// Pickle pieces for hand-made checkpoints (protocol 2).
std::string text(const std::string& s) {
  const uint32_t n = uint32_t(s.size());
  return "X" + std::string(reinterpret_cast<const char*>(&n), 4) + s;
}
std::string long8(int64_t v) { return std::string("\x8a\x08", 2) + std::string(reinterpret_cast<const char*>(&v), 8); }

// {'w': _rebuild_tensor_v2(storage '0' of 4 floats, offset, (size,), (stride,), False, OrderedDict())}
std::string one_tensor_pickle(int64_t offset, int64_t size, int64_t stride) {
  return std::string("\x80\x02}(", 4) + text("w") + "ctorch._utils\n_rebuild_tensor_v2\n(" + "(" + text("storage") +
         "ctorch\nFloatStorage\n" + text("0") + text("cpu") + "K\x04tQ" + long8(offset) + long8(size) + "\x85" +
         long8(stride) + "\x85\x89" + "ccollections\nOrderedDict\n)RtRu.";
}

void write_checkpoint_with_storage(const std::string& path, const std::string& pickle) {
  static const std::string storage(16, '\0');  // four floats
  int error = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  ASSERT_NE(z, nullptr);
  zip_file_add(z, "ckpt/data.pkl", zip_source_buffer(z, pickle.data(), pickle.size(), 0), ZIP_FL_OVERWRITE);
  zip_file_add(z, "ckpt/data/0", zip_source_buffer(z, storage.data(), storage.size(), 0), ZIP_FL_OVERWRITE);
  zip_close(z);
}

std::string load_error(const std::string& pickle) {
  const std::string path = (std::filesystem::temp_directory_path() / "vkmocap_hostile.pth").string();
  write_checkpoint_with_storage(path, pickle);
  try {
    load_checkpoint(path);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(HostileCheckpoint, AWellFormedTensorLoads) {
  const std::string path = (std::filesystem::temp_directory_path() / "vkmocap_fine.pth").string();
  write_checkpoint_with_storage(path, one_tensor_pickle(1, 3, 1));
  const StateDict sd = load_checkpoint(path);
  ASSERT_EQ(sd.count("w"), 1u);
  EXPECT_EQ(sd.at("w").values.size(), 3u);
}

TEST(HostileCheckpoint, StridesOffsetsAndSizesThatWrapAreErrors) {
  // A stride of 2^60 wrapped the byte-size check (SEGV reading the storage);
  // a negative offset overflowed the pointer.
  EXPECT_NE(load_error(one_tensor_pickle(0, 3, int64_t(1) << 60)).find("implausibly"), std::string::npos);
  EXPECT_NE(load_error(one_tensor_pickle(-8, 3, 1)).find("negative storage offset"), std::string::npos);
  EXPECT_NE(load_error(one_tensor_pickle(int64_t(1) << 62, 3, 1)).find("implausibly"), std::string::npos);
  EXPECT_NE(load_error(one_tensor_pickle(0, int64_t(1) << 62, 1)).find("implausibly"), std::string::npos);
  // Within bounds but past the storage's four floats.
  EXPECT_NE(load_error(one_tensor_pickle(0, 3, 2)).find("vkmocap_hostile.pth"), std::string::npos);
}

TEST(HostileCheckpoint, AContainerThatWouldContainItselfIsRefused) {
  // d = {}; d['a'] = d (memo put, then get): the state-dict search recursed
  // forever; now the pickle reader refuses the cycle (which would also never be freed).
  const std::string pickle = std::string("\x80\x02}q\x00", 5) + text("a") + std::string("h\x00s.", 4);
  EXPECT_NE(load_error(pickle).find("reference cycle"), std::string::npos) << load_error(pickle);
  // The 4-byte reproducer: EMPTY_DICT, DUP, BUILD, STOP.
  const std::string path = (std::filesystem::temp_directory_path() / "vkmocap_cycle.pkl").string();
  std::ofstream(path, std::ios::binary) << "}2b.";
  try {
    load_pickle_file(path);
    FAIL() << "a dict built with itself was accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("reference cycle"), std::string::npos) << e.what();
  }
  // Two lists that hold each other through the memo: a = []; b = [a]; a.append(b).
  const std::string nested = std::string("\x80\x02]q\x00]q\x01h\x00" "aa.", 13);
  EXPECT_NE(load_error(nested).find("reference cycle"), std::string::npos) << load_error(nested);
}

TEST(HostileCheckpoint, MemoIndicesAnywhereInTheirRangeCostOnlyTheirEntries) {
  // A fuzz find: LONG_BINPUT with a large index made the memo a vector of
  // that size (256 MB for a 7 KB pickle at 2^24; "too large" above it). Python's
  // memo is a dict: any 32-bit index is valid and costs one entry.
  std::string pickle("\x80\x02", 2);
  for (uint32_t index : {0xfffffff0u, 0x7fffffffu, 0x00ffffffu}) {
    pickle += "}r";  // EMPTY_DICT, LONG_BINPUT index
    for (int b = 0; b < 4; ++b) pickle.push_back(char((index >> (8 * b)) & 0xff));
    pickle += "0";  // POP
  }
  pickle += "j";  // LONG_BINGET 0xfffffff0
  for (int b = 0; b < 4; ++b) pickle.push_back(char((0xfffffff0u >> (8 * b)) & 0xff));
  pickle += ".";
  std::size_t offset = 0;
  const PickleRef v = parse_pickle(pickle, offset, "memo.pkl");
  EXPECT_TRUE(v->is(PickleValue::Kind::dict));
  // MEMOIZE stores at the memo's size, as Python does.
  // EMPTY_LIST, MEMOIZE (entry 0), POP, BINGET 0, STOP: the list back.
  std::string memoize("\x80\x04]\x94" "0h\x00.", 8);
  offset = 0;
  EXPECT_TRUE(parse_pickle(memoize, offset, "memoize.pkl")->is(PickleValue::Kind::list));
}

}  // namespace
}  // namespace vkm::formats
