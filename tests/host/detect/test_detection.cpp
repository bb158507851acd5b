// MediaPipe's pre- and post-processing against the golden manifest: the
// image-to-tensor warp reproduces the stored input tensors, decoding and
// weighted NMS reproduce the reference's decoded detections, and the crops
// derived from detections and landmarks reproduce the reference's ROIs.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <fstream>
#include <iostream>
#include <sstream>

#include "compute/gemm.hpp"
#include "host/detect/holistic_detector.hpp"
#include "host/detect/image_roi.hpp"
#include "host/detect/landmark_rois.hpp"
#include "host/detect/ssd_decoder.hpp"
#include "models/formats/npz.hpp"
#include "tests/golden.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::host::detect {
namespace {

const std::string kData = "/usr/share/doc/opencv-doc/examples/data/";

nlohmann::json case_entry(const std::string& file) {
  std::ifstream in(test::golden_dir() / "mediapipe" / "manifest.json");
  std::stringstream s;
  s << in.rdbuf();
  const nlohmann::json manifest = nlohmann::json::parse(s.str());
  for (const auto& c : manifest.at("cases"))
    if (c.at("file") == file) return c;
  ADD_FAILURE() << "no manifest case " << file;
  return {};
}

formats::NpzFile golden(const std::string& file) { return formats::read_npz((test::golden_dir() / "mediapipe" / file).string()); }

std::vector<float> floats(const formats::NpyArray& a) { return {a.values.begin(), a.values.end()}; }

Roi roi_of(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>(), j[3].get<double>(), j[4].get<double>()};
}

cv::Mat rgb_of(const std::string& name) {
  cv::Mat bgr = cv::imread(kData + name, cv::IMREAD_COLOR), rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

void expect_roi_near(const Roi& got, const Roi& want, double px, const std::string& what) {
  EXPECT_NEAR(got.cx, want.cx, px) << what;
  EXPECT_NEAR(got.cy, want.cy, px) << what;
  EXPECT_NEAR(got.w, want.w, px) << what;
  EXPECT_NEAR(got.h, want.h, px) << what;
  EXPECT_NEAR(got.rotation, want.rotation, 2e-3) << what;
}

struct InputCase {
  std::string file, image;
  int size;
  bool keep_aspect;
  Border border;
  float lo;
};

class ImageToTensor : public ::testing::TestWithParam<InputCase> {};

TEST_P(ImageToTensor, ReproducesTheStoredInput) {
  const InputCase c = GetParam();
  const nlohmann::json entry = case_entry(c.file);
  TensorCrop crop = crop_to_tensor(rgb_of(c.image), roi_of(entry.at("roi_px")), c.size, c.keep_aspect, c.border, c.lo, 1.f);
  // The warp matrix.
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(crop.image_to_tensor(r, k), entry.at("image_px_to_tensor_px")[r][k].get<double>(), 1e-4 * (k == 2 ? 100 : 1));
  // The pixels: both sides ran OpenCV's fixed-point bilinear warp; rotated
  // crops land up to two 8-bit steps apart on under 1% of the values, from the
  // corners' float rounding in the matrix.
  const formats::NpzFile g = golden(c.file);
  const formats::NpyArray& want = g.at(entry.at("input_name").get<std::string>());
  ASSERT_EQ(want.size(), crop.nhwc.size());
  const double step = (1.0 - c.lo) / 255;
  std::size_t off = 0;
  double worst = 0;
  for (std::size_t i = 0; i < crop.nhwc.size(); ++i) {
    const double d = std::abs(crop.nhwc[i] - want.values[i]);
    worst = std::max(worst, d);
    off += d > 1e-6;
  }
  EXPECT_LE(worst, 2 * step * 1.01 + 1e-6) << "largest difference, in 8-bit steps: " << worst / step;
  EXPECT_LT(double(off) / crop.nhwc.size(), 0.01) << off << " values differ";
}

INSTANTIATE_TEST_SUITE_P(
    Golden, ImageToTensor,
    ::testing::Values(InputCase{"pose_detection__messi5.npz", "messi5.jpg", 224, true, Border::zero, -1.f},
                      InputCase{"pose_landmark_full__messi5.npz", "messi5.jpg", 256, true, Border::replicate, 0.f},
                      InputCase{"hand_landmark_full__messi5.npz", "messi5.jpg", 224, true, Border::replicate, 0.f},
                      InputCase{"face_landmark__messi5.npz", "messi5.jpg", 192, false, Border::replicate, 0.f},
                      InputCase{"palm_detection_full__basketball1.npz", "basketball1.png", 192, true, Border::zero, 0.f}));

// Decodes a detector case from its stored outputs.
std::vector<Detection> decode_case(const std::string& file, const std::string& image, int size,
                                   const std::vector<int>& strides, int keypoints, const char* boxes,
                                   const char* scores, Border border, float lo) {
  const nlohmann::json entry = case_entry(file);
  const formats::NpzFile g = golden(file);
  TensorCrop crop = crop_to_tensor(rgb_of(image), roi_of(entry.at("roi_px")), size, true, border, lo, 1.f);
  return weighted_nms(decode_detections(floats(g.at(boxes)), floats(g.at(scores)), ssd_anchors(size, strides),
                                        {size, keypoints, 0.5f}, crop),
                      0.3);
}

void expect_detection(const Detection& got, const nlohmann::json& want, cv::Size image) {
  EXPECT_NEAR(got.score, want.at("score").get<double>(), 1e-4);
  const auto& box = want.at("box_xywh_image_norm");
  EXPECT_NEAR(got.box.x / image.width, box[0].get<double>(), 1e-4);
  EXPECT_NEAR(got.box.y / image.height, box[1].get<double>(), 1e-4);
  EXPECT_NEAR(got.box.width / image.width, box[2].get<double>(), 1e-4);
  EXPECT_NEAR(got.box.height / image.height, box[3].get<double>(), 1e-4);
  const auto& kps = want.at("keypoints_image_norm");
  ASSERT_EQ(got.keypoints.size(), kps.size());
  for (std::size_t k = 0; k < kps.size(); ++k) {
    EXPECT_NEAR(got.keypoints[k].x / image.width, kps[k][0].get<double>(), 1e-4);
    EXPECT_NEAR(got.keypoints[k].y / image.height, kps[k][1].get<double>(), 1e-4);
  }
}

TEST(SsdDecoder, AnchorCountsMatchTheModels) {
  EXPECT_EQ(ssd_anchors(224, {8, 16, 32, 32, 32}).size(), 2254u);
  EXPECT_EQ(ssd_anchors(192, {8, 16, 16, 16}).size(), 2016u);
  EXPECT_EQ(ssd_anchors(128, {8, 16, 16, 16}).size(), 896u);
}

TEST(SsdDecoder, PoseDetectionAndItsLandmarkCrop) {
  const cv::Size image(548, 342);
  auto dets = decode_case("pose_detection__messi5.npz", "messi5.jpg", 224, {8, 16, 32, 32, 32}, 4, "Identity",
                          "Identity_1", Border::zero, -1.f);
  const nlohmann::json want = case_entry("pose_detection__messi5.npz").at("decoded_detections");
  ASSERT_EQ(dets.size(), want.size());
  expect_detection(dets[0], want[0], image);
  expect_roi_near(pose_roi(dets[0].keypoints[0], dets[0].keypoints[1]),
                  roi_of(case_entry("pose_landmark_full__messi5.npz").at("roi_px")), 0.1, "pose landmark crop");
}

TEST(SsdDecoder, PalmDetectionAndItsHandCrop) {
  auto dets = decode_case("palm_detection_full__messi5.npz", "messi5.jpg", 192, {8, 16, 16, 16}, 7, "Identity",
                          "Identity_1", Border::zero, 0.f);
  const nlohmann::json want = case_entry("palm_detection_full__messi5.npz").at("decoded_detections");
  ASSERT_GE(dets.size(), 1u);
  expect_detection(dets[0], want[0], {548, 342});
  expect_roi_near(hand_roi_from_palm(dets[0]), roi_of(case_entry("hand_landmark_full__messi5.npz").at("roi_px")), 0.1,
                  "hand crop from the palm");
}

TEST(SsdDecoder, FaceFromThePoseAndItsMeshCrop) {
  // The pose landmarks (pose_landmark_full) give the face re-crop ...
  const nlohmann::json lm_case = case_entry("pose_landmark_full__messi5.npz");
  const formats::NpzFile lm = golden("pose_landmark_full__messi5.npz");
  TensorCrop pose_crop = crop_to_tensor(rgb_of("messi5.jpg"), roi_of(lm_case.at("roi_px")), 256, true, Border::replicate, 0.f, 1.f);
  std::vector<cv::Point2d> points;
  for (int k = 0; k <= 10; ++k)
    points.push_back(pose_crop.to_image({lm.at("Identity").values[k * 5], lm.at("Identity").values[k * 5 + 1]}));
  expect_roi_near(face_roi_from_pose(points), roi_of(case_entry("face_detection_short_range__messi5_poseroi.npz").at("roi_px")),
                  0.1, "face crop from the pose");
  // ... where the face detector finds the face that gives the mesh's crop.
  auto faces = decode_case("face_detection_short_range__messi5_poseroi.npz", "messi5.jpg", 128, {8, 16, 16, 16}, 6,
                           "regressors", "classificators", Border::zero, -1.f);
  ASSERT_GE(faces.size(), 1u);
  expect_detection(faces[0], case_entry("face_detection_short_range__messi5_poseroi.npz").at("decoded_detections")[0],
                   {548, 342});
  expect_roi_near(face_roi_from_detection(faces[0]), roi_of(case_entry("face_landmark__messi5.npz").at("roi_px")), 0.1,
                  "face mesh crop");
}

// The face mesh gives the next frame's face crop (tracking): from the
// reference mesh of messi5's face (face_landmark__messi5, on the crop from
// the face detection), a crop close to that one: the same face, centred
// within a tenth of its side, the same size within 15%, level.
TEST(SsdDecoder, FaceMeshGivesTheNextFramesCrop) {
  const nlohmann::json entry = case_entry("face_landmark__messi5.npz");
  const Roi detected = roi_of(entry.at("roi_px"));
  const TensorCrop crop = crop_to_tensor(rgb_of("messi5.jpg"), detected, 192, false, Border::replicate, 0.f, 1.f);
  const formats::NpzFile g = golden("face_landmark__messi5.npz");
  std::vector<cv::Point2d> mesh;
  for (int k = 0; k < 468; ++k) mesh.push_back(crop.to_image({g.at("conv2d_21").values[k * 3], g.at("conv2d_21").values[k * 3 + 1]}));
  const Roi next = face_roi_from_mesh(mesh);
  EXPECT_LT(std::hypot(next.cx - detected.cx, next.cy - detected.cy), 0.1 * detected.w);
  EXPECT_NEAR(next.w / detected.w, 1.0, 0.15);
  EXPECT_EQ(next.w, next.h) << "square";
  EXPECT_LT(std::abs(next.rotation), 0.1) << "a level face";
  EXPECT_THROW(face_roi_from_mesh(std::vector<cv::Point2d>(10)), std::invalid_argument);
}

TEST(SsdDecoder, HandFromThePose) {
  // basketball1: the palm detector finds nothing; the hand crop comes from the pose's wrist, index and pinky.
  const nlohmann::json lm_case = case_entry("pose_landmark_full__basketball1.npz");
  const formats::NpzFile lm = golden("pose_landmark_full__basketball1.npz");
  TensorCrop crop = crop_to_tensor(rgb_of("basketball1.png"), roi_of(lm_case.at("roi_px")), 256, true, Border::replicate, 0.f, 1.f);
  auto point = [&](int k) { return crop.to_image({lm.at("Identity").values[k * 5], lm.at("Identity").values[k * 5 + 1]}); };
  const Roi want = roi_of(case_entry("hand_landmark_full__basketball1.npz").at("roi_px"));
  // Which hand the reference took is not recorded: one of the two must match.
  const Roi left = hand_roi_from_pose(point(15), point(19), point(17)), right = hand_roi_from_pose(point(16), point(20), point(18));
  const Roi& got = std::hypot(left.cx - want.cx, left.cy - want.cy) < std::hypot(right.cx - want.cx, right.cy - want.cy) ? left : right;
  expect_roi_near(got, want, 0.1, "hand crop from the pose");
}

class HolisticDetectorTest : public test::VulkanTest {};

// The palm-detector path end to end on messi5.jpg: palm detection, its hand
// crop and the hand landmarks mapped back to the image land where the
// reference's (hand_landmark_full__messi5, run on the crop of the top palm
// detection) do.
TEST_F(HolisticDetectorTest, HandsFromThePalmDetectorMatchTheReference) {
  Gemm gemm(ctx());
  DetectorOptions options;
  options.model_dir = std::string(VKMOCAP_SOURCE_DIR) + "/data/mediapipe";
  options.hands_from_pose = false;  // MediaPipe Hands: palms only
  HolisticDetector detector(ctx(), gemm, options);
  const cv::Mat bgr = cv::imread(kData + "messi5.jpg", cv::IMREAD_COLOR);
  const std::vector<PersonLandmarks> people = detector.detect(bgr, false);
  ASSERT_EQ(people.size(), 1u);
  const HandLandmarks* hand = nullptr;
  for (const HandLandmarks* h : {&people[0].left_hand, &people[0].right_hand})
    if (h->found && h->from_palm_detector) hand = h;
  ASSERT_NE(hand, nullptr) << "no hand came from the palm detector";
  const nlohmann::json entry = case_entry("hand_landmark_full__messi5.npz");
  expect_roi_near(hand->roi, roi_of(entry.at("roi_px")), 0.5, "hand crop");
  const TensorCrop crop = crop_to_tensor(rgb_of("messi5.jpg"), roi_of(entry.at("roi_px")), 224, true, Border::replicate, 0.f, 1.f);
  const formats::NpzFile g = golden("hand_landmark_full__messi5.npz");
  double worst = 0;
  for (int k = 0; k < 21; ++k) {
    const cv::Point2d want = crop.to_image({g.at("Identity").values[k * 3], g.at("Identity").values[k * 3 + 1]});
    worst = std::max(worst, std::hypot(hand->points[k].x - want.x, hand->points[k].y - want.y));
  }
  EXPECT_LT(worst, 1.0) << "largest landmark distance, pixels";
  EXPECT_NEAR(hand->presence, g.at("Identity_1").values[0], 1e-3);
}

// Batches: a frame of vtest.avi with several people and messi5.jpg (both
// hands and the face), detected with every stage's crops in one call per
// model and with a call per crop, give the same people, points, hands and
// faces; the batched detector makes fewer calls for the same crops.
TEST_F(HolisticDetectorTest, BatchedCallsFindWhatACallPerCropFinds) {
  Gemm gemm(ctx());
  cv::VideoCapture video(kData + "vtest.avi");
  cv::Mat frame;
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(video.read(frame)) << "vtest.avi frame " << i;
  DetectorOptions options;
  options.model_dir = std::string(VKMOCAP_SOURCE_DIR) + "/data/mediapipe";
  options.batch_after = 1;  // every batch size's network at its first call
  HolisticDetector batched(ctx(), gemm, options);
  options.max_batch = 1;
  HolisticDetector one_by_one(ctx(), gemm, options);
  auto expect_same = [](const std::vector<Landmark>& x, const std::vector<Landmark>& y, const std::string& what) {
    ASSERT_EQ(x.size(), y.size()) << what;
    for (std::size_t k = 0; k < x.size(); ++k) {
      EXPECT_NEAR(x[k].x, y[k].x, 1e-3) << what << " point " << k;
      EXPECT_NEAR(x[k].y, y[k].y, 1e-3) << what << " point " << k;
      EXPECT_NEAR(x[k].visibility, y[k].visibility, 1e-4) << what << " point " << k;
    }
  };
  int people = 0, hands = 0, faces = 0;
  for (const auto& [name, image] : {std::pair{std::string("vtest.avi frame 30"), frame},
                                    std::pair{std::string("messi5.jpg"), cv::imread(kData + "messi5.jpg", cv::IMREAD_COLOR)}}) {
    SCOPED_TRACE(name);
    const std::vector<PersonLandmarks> a = batched.detect(image, false), b = one_by_one.detect(image, false);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string who = "person " + std::to_string(i);
      expect_same(a[i].body, b[i].body, who);
      for (const auto& [x, y] : {std::pair{&a[i].left_hand, &b[i].left_hand}, std::pair{&a[i].right_hand, &b[i].right_hand}}) {
        EXPECT_EQ(x->found, y->found) << who;
        EXPECT_EQ(x->from_palm_detector, y->from_palm_detector) << who;
        expect_same(x->points, y->points, who + " hand");
        hands += x->found;
      }
      EXPECT_EQ(a[i].face.found, b[i].face.found) << who;
      expect_same(a[i].face.points, b[i].face.points, who + " face");
      expect_same(a[i].face.iris, b[i].face.iris, who + " irises");
      faces += a[i].face.found;
    }
    people += int(a.size());
  }
  EXPECT_GE(people, 4) << "vtest.avi's frame 30 shows several people, messi5.jpg one";
  EXPECT_GE(hands, 2);
  EXPECT_GE(faces, 1);
  const std::vector<ModelTime> ta = batched.model_times(), tb = one_by_one.model_times();
  ASSERT_EQ(ta.size(), tb.size());
  for (std::size_t m = 0; m < ta.size(); ++m) {
    EXPECT_EQ(ta[m].crops, tb[m].crops) << ta[m].model;
    EXPECT_EQ(tb[m].calls, tb[m].crops) << tb[m].model << ": a call per crop";
  }
  // The pose detector: the frames and their tiles in calls of several crops.
  EXPECT_EQ(ta[0].crops, 16 + 7) << "vtest.avi's frame and 15 tiles, messi5.jpg's and 6";
  EXPECT_LE(ta[0].calls, 4 + 2) << "4 crops a call at least";
  EXPECT_LT(ta[1].calls, ta[1].crops) << "the people's landmark crops in fewer calls";
  EXPECT_LT(ta[3].calls, ta[3].crops) << "both hands in one call";
}

// Warm-up runs every model on two crops: one batched call where the model
// runs batches, two calls for the attention face mesh (its crop operators
// take one image), which must still give two crops' outputs.
TEST_F(HolisticDetectorTest, WarmUpRunsEveryModelOnTwoCrops) {
  Gemm gemm(ctx());
  DetectorOptions options;
  options.model_dir = std::string(VKMOCAP_SOURCE_DIR) + "/data/mediapipe";
  HolisticDetector detector(ctx(), gemm, options);
  detector.warm_up();
  for (const ModelTime& t : detector.model_times()) {
    EXPECT_EQ(t.crops, 2) << t.model;
    EXPECT_EQ(t.calls, t.model == "face_landmark_with_attention" ? 2 : 1) << t.model;
  }
}

// By default a batch size's network is built the second time a call needs
// it: a photo's first frame runs its crops one by one, the same photo again
// (as a video's next frame would) in batches.
TEST_F(HolisticDetectorTest, BatchNetworksAreBuiltForSizesThatRecur) {
  Gemm gemm(ctx());
  DetectorOptions options;
  options.model_dir = std::string(VKMOCAP_SOURCE_DIR) + "/data/mediapipe";
  HolisticDetector detector(ctx(), gemm, options);
  const cv::Mat bgr = cv::imread(kData + "messi5.jpg", cv::IMREAD_COLOR);
  ASSERT_EQ(detector.detect(bgr, false).size(), 1u);
  for (const ModelTime& t : detector.model_times()) EXPECT_EQ(t.calls, t.crops) << t.model << ": one by one at first";
  ASSERT_EQ(detector.detect(bgr, false).size(), 1u);
  const std::vector<ModelTime> times = detector.model_times();
  EXPECT_EQ(times[0].crops, 14) << "messi5.jpg's frame and 6 tiles, twice";
  EXPECT_LT(times[0].calls, 7 + 7) << "the second time in batches";
  EXPECT_EQ(times[3].crops, 4) << "both hands, twice";
  EXPECT_EQ(times[3].calls, 2 + 1);
}

// In a video a face found by the mesh is tracked by the mesh: messi5.jpg as
// two frames of a video runs the face detector once, and the second frame's
// mesh (on the crop the first mesh gave) lands where the first did.
TEST_F(HolisticDetectorTest, TrackedFacesSkipTheFaceDetector) {
  Gemm gemm(ctx());
  DetectorOptions options;
  options.model_dir = std::string(VKMOCAP_SOURCE_DIR) + "/data/mediapipe";
  HolisticDetector detector(ctx(), gemm, options);
  const cv::Mat bgr = cv::imread(kData + "messi5.jpg", cv::IMREAD_COLOR);
  const std::vector<PersonLandmarks> first = detector.detect(bgr, true), second = detector.detect(bgr, true);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(second.size(), 1u);
  ASSERT_TRUE(first[0].face.found);
  ASSERT_TRUE(second[0].face.found);
  const std::vector<ModelTime> times = detector.model_times();
  EXPECT_EQ(times[4].crops, 1) << times[4].model << ": once, for the first frame";
  EXPECT_EQ(times[5].crops, 2) << times[5].model << ": every frame";
  double worst = 0;
  for (std::size_t k = 0; k < first[0].face.points.size(); ++k)
    worst = std::max(worst, std::hypot(first[0].face.points[k].x - second[0].face.points[k].x,
                                       first[0].face.points[k].y - second[0].face.points[k].y));
  EXPECT_LT(worst, 2.0) << "largest mesh point distance between the frames, pixels (the face is 60 px wide)";
  // A photo (not a video) never tracks: the detector runs again.
  detector.detect(bgr, false);
  EXPECT_EQ(detector.model_times()[4].crops, 2);
}

// A still person under a still camera: messi5.jpg as eight video frames with
// their own sensor noise (sigma 4 of 255). The truth does not move, so the
// landmarks' motion is the detector's noise; smoothed as MediaPipe's pose
// tracking does, it is a fraction of the raw landmarks' (bench_detection
// --still measures it on 30 frames).
TEST_F(HolisticDetectorTest, StillPeopleHoldStillInVideo) {
  Gemm gemm(ctx());
  const cv::Mat photo = cv::imread(kData + "messi5.jpg", cv::IMREAD_COLOR);
  double motion[2] = {0, 0};
  for (bool smoothed : {false, true}) {
    DetectorOptions options;
    options.model_dir = std::string(VKMOCAP_SOURCE_DIR) + "/data/mediapipe";
    options.smooth_landmarks = smoothed;
    HolisticDetector detector(ctx(), gemm, options);
    std::vector<Landmark> last;
    for (int f = 0; f < 8; ++f) {
      cv::Mat noise(photo.size(), CV_32FC3), frame;
      cv::theRNG().state = 1000 + f;
      cv::randn(noise, 0, 4);
      photo.convertTo(frame, CV_32FC3);
      frame += noise;
      frame.convertTo(frame, CV_8UC3);
      const std::vector<PersonLandmarks> people = detector.detect(frame, true, f / 30.0);
      ASSERT_EQ(people.size(), 1u) << "frame " << f;
      if (f >= 3)
        for (std::size_t k = 0; k < 33; ++k)
          motion[smoothed] += std::hypot(people[0].body[k].x - last[k].x, people[0].body[k].y - last[k].y);
      last = people[0].body;
    }
  }
  EXPECT_GT(motion[0], 0) << "the noise moves the raw landmarks";
  EXPECT_LT(motion[1], 0.5 * motion[0]) << "raw " << motion[0] << " px, smoothed " << motion[1] << " px";
}

}  // namespace
}  // namespace vkm::host::detect
