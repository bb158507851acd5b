#include "host/detect/holistic_detector.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <functional>
#include <future>
#include <map>
#include <thread>
#include <utility>

#include "compute/context.hpp"
#include "compute/device.hpp"
#include "compute/error.hpp"
#include "models/formats/npz.hpp"
#include "host/detect/landmark_rois.hpp"

namespace vkm::host::detect {
namespace {

float sigmoid(float x) { return 1.f / (1.f + std::exp(-x)); }
cv::Point2d xy(const Landmark& l) { return {l.x, l.y}; }

// Whether two pose crops hold the same person: their centres (the hips) are
// within a tenth of the crop's side. Crops of people standing side by side
// overlap a lot, so box overlap would merge them.
bool same_person(const Roi& a, const Roi& b) {
  return std::hypot(a.cx - b.cx, a.cy - b.cy) < 0.1 * std::min(a.w, b.w);
}

// Half the sum of the width and height of the points' bounding box: the
// object scale MediaPipe's face landmarker measures its points' speed in.
double object_scale(const Landmark* points, std::size_t n) {
  double x0 = points[0].x, y0 = points[0].y, x1 = x0, y1 = y0;
  for (std::size_t k = 1; k < n; ++k)
    x0 = std::min(x0, points[k].x), y0 = std::min(y0, points[k].y), x1 = std::max(x1, points[k].x),
    y1 = std::max(y1, points[k].y);
  return ((x1 - x0) + (y1 - y0)) / 2;
}

// n points (x, y, z) through one filter, in place.
void smooth(LandmarkSmoother& filter, Landmark* points, std::size_t n, double scale, double seconds) {
  std::vector<double> values;
  for (std::size_t k = 0; k < n; ++k) values.insert(values.end(), {points[k].x, points[k].y, points[k].z});
  filter.apply(seconds, scale, values);
  for (std::size_t k = 0; k < n; ++k) points[k].x = values[k * 3], points[k].y = values[k * 3 + 1], points[k].z = values[k * 3 + 2];
}

}  // namespace

// One model with its input conventions (golden README: size, value range,
// border, letterbox), and its networks: batch 1, and one per batch size that
// calls have needed more than once (sharing batch 1's weights and running the
// same pipelines, so warm-up and the caches cover them). A model that cannot
// run batches (the attention face mesh's crop operators) runs its crops one
// by one.
struct HolisticDetector::Net {
  // On a CPU device a batch pays for leaving the caches: measured on
  // lavapipe (bench/README.md, "Batches of crops"), calls whose largest layer
  // read and wrote up to about 32 MB ran 1.06-1.10x faster per crop than a
  // call per crop, and 39 MB (6 pose-detector crops) no faster, 45-68 MB
  // (7 of them, 8 pose-landmark crops) 0.85-0.92x. A GPU takes max_batch.
  static constexpr std::size_t kCpuBatchBytes = std::size_t(32) << 20;

  Net(Context& ctx, const Gemm& gemm, std::string name, formats::tflite::Model m, std::vector<std::size_t> outputs,
      float lo, Border border, bool keep_aspect, const DetectorOptions& options, std::shared_ptr<TensorPool> pool)
      : name(std::move(name)),
        network(ctx, gemm, std::move(m), outputs, models::tflite::Network::layout_for(ctx), 1, std::move(pool)),
        size(network.model().tensor(network.model().inputs[0]).shape[1]), lo(lo), border(border),
        keep_aspect(keep_aspect), max_batch(std::size_t(std::max(1, options.max_batch))),
        batch_after(std::max(1, options.batch_after)) {
    if (ctx.device().info().kind == DeviceKind::cpu)
      this->max_batch = std::clamp<std::size_t>(kCpuBatchBytes / std::max<std::size_t>(network.largest_layer_bytes(), 1), 1,
                                                this->max_batch);
  }

  std::string name;
  models::tflite::Network network;  // batch 1; the batch networks share its weights
  int size;
  float lo, hi = 1.f;
  Border border;
  bool keep_aspect;
  std::size_t max_batch;  // crops per call at most (DetectorOptions::max_batch; less on CPUs, above)
  int batch_after;        // DetectorOptions::batch_after
  ModelTime time{name};  // the crops and the networks, every call
  std::map<std::size_t, std::unique_ptr<models::tflite::Network>> batches;
  std::map<std::size_t, int> asked;  // calls of each batch size so far
  bool runs_batches = true;
  std::function<void()> before_first_batch;  // the detector's: every model's batch networks built (below)

  // This model's batch networks, every size from the largest down, where it can batch.
  void build_batches() {
    try {
      for (std::size_t n = max_batch; runs_batches && n >= 2; --n)
        if (!batches[n]) batches[n] = std::make_unique<models::tflite::Network>(network, uint32_t(n));
    } catch (const std::exception&) {
      runs_batches = false;  // (see network_for)
      batches.clear();
    }
  }

  // The network for n crops; null where the model cannot run batches, or
  // while n crops have been asked for fewer than batch_after times (unless
  // build_now).
  models::tflite::Network* network_for(std::size_t n, bool build_now) {
    if (n == 1) return &network;
    if (!runs_batches) return nullptr;
    if (!batches[n] && (build_now || ++asked[n] >= batch_after)) try {
        // Every network of the detector shares one pool of intermediate
        // tensors (they run one after another). At the first batch network
        // of any model, every model's batch networks are built, largest
        // first, so the pool reaches its final size at once: a video's memory
        // stops growing at its first batch instead of growing with each new
        // batch size or each model's first batch (which the soak test saw as
        // growth late in vtest.avi, as its crowd grows).
        if (before_first_batch) std::exchange(before_first_batch, nullptr)();
        if (!runs_batches) return nullptr;
        std::unique_ptr<models::tflite::Network>& net = batches[n];
        if (!net) net = std::make_unique<models::tflite::Network>(network, uint32_t(n));
      } catch (const std::exception&) {
        // A graph that cannot run batches (a FormatError: the batch-1 network
        // of the same graph was built, so what failed is the batch), or a
        // batch the device cannot hold: batches are an optimisation, the
        // crops run one by one instead.
        runs_batches = false;
        batches.clear();
        return nullptr;
      }
    return batches[n].get();
  }

  // Per crop: the graph's outputs; crops[i] is roi i's crop. build_batches:
  // make the batch networks now (warm-up).
  std::vector<std::vector<std::vector<float>>> run(const cv::Mat& rgb, const std::vector<Roi>& rois,
                                                   std::vector<TensorCrop>& crops, bool build_batches = false) {
    const auto start = std::chrono::steady_clock::now();
    crops.clear();
    for (const Roi& roi : rois) crops.push_back(crop_to_tensor(rgb, roi, size, keep_aspect, border, lo, hi));
    std::vector<std::vector<std::vector<float>>> per_crop;
    // As few calls as the limit allows, of sizes as even as they can be (7
    // crops at 4 a call: 4 and 3).
    for (std::size_t first = 0; first < rois.size();) {
      const std::size_t left = rois.size() - first, calls = (left + max_batch - 1) / max_batch;
      const std::size_t n = (left + calls - 1) / calls;
      models::tflite::Network* batch = network_for(n, build_batches);
      // Without that batch's network, these n crops one by one.
      for (std::size_t done = 0; done < n;) {
        models::tflite::Network& net = batch ? *batch : network;
        const std::size_t m = batch ? n : 1;
        std::vector<float> input;
        for (std::size_t k = first; k < first + m; ++k) input.insert(input.end(), crops[k].nhwc.begin(), crops[k].nhwc.end());
        const std::vector<std::vector<float>> out = net.run({input});
        for (std::size_t k = 0; k < m; ++k) {
          std::vector<std::vector<float>> mine(out.size());
          for (std::size_t i = 0; i < out.size(); ++i) {
            const std::size_t each = out[i].size() / m;
            mine[i].assign(out[i].begin() + std::ptrdiff_t(k * each), out[i].begin() + std::ptrdiff_t((k + 1) * each));
          }
          per_crop.push_back(std::move(mine));
        }
        time.calls += 1;
        time.crops += int(m);
        first += m, done += m;
      }
    }
    time.milliseconds += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return per_crop;
  }

};

HolisticDetector::HolisticDetector(Context& ctx, const Gemm& gemm, DetectorOptions o) : options_(std::move(o)) {
  // One pool of intermediate tensors for all the detector's networks: they run one after another.
  const auto pool = std::make_shared<TensorPool>(ctx);
  // The six models are read and parsed on a thread of their own, in this
  // order (the order they are built below), while this thread records each network (and creates
  // its pipelines) as soon as its model is there: reading is host work that
  // needs no Vulkan, and it was a third of the detector's start-up.
  const std::vector<std::string> names = {"pose_detection",      options_.pose_model,          "palm_detection_full",
                                          "hand_landmark_full",  "face_detection_short_range", options_.face_model};
  std::vector<std::promise<formats::tflite::Model>> read(names.size());
  std::vector<std::future<formats::tflite::Model>> models;
  for (auto& r : read) models.push_back(r.get_future());
  std::atomic<bool> abandoned = false;
  std::thread reader([&] {
    for (std::size_t k = 0; k < names.size(); ++k) {
      try {
        if (abandoned) throw Error("not read");  // the constructor threw: nobody waits for the rest
        const std::string path = (std::filesystem::path(options_.model_dir) / (names[k] + ".tflite")).string();
        if (!std::filesystem::exists(path))
          throw Error(path + ": MediaPipe model missing (scripts/fetch_mediapipe.sh fetches it; setup runs it)");
        read[k].set_value(formats::tflite::read_tflite(path));
      } catch (...) {
        read[k].set_exception(std::current_exception());
      }
    }
  });
  struct JoinReader {  // on every way out of the constructor, the thread ends first
    std::thread& thread;
    std::atomic<bool>& abandoned;
    ~JoinReader() {
      abandoned = true;
      thread.join();
    }
  } join_reader{reader, abandoned};
  // outputs: the graph outputs this detector reads (empty: all).
  auto load = [&](const std::string& name, float lo, Border border, bool keep_aspect,
                  const std::vector<std::size_t>& outputs = {}, const std::vector<std::size_t>& output_sizes = {}) {
    formats::tflite::Model model = models.at(std::size_t(std::find(names.begin(), names.end(), name) - names.begin())).get();
    const std::string& path = model.path;
    if (model.inputs.size() != 1 || model.tensor(model.inputs[0]).shape.size() != 4)
      throw Error(path + ": expected one image input");
    // The outputs read, and how many values each must hold (0: any).
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      const std::size_t least = i < output_sizes.size() ? output_sizes[i] : 0;
      if (outputs[i] >= model.outputs.size() || model.tensor(model.outputs[outputs[i]]).elements() < least)
        throw Error(path + ": output " + std::to_string(outputs[i]) + " missing or smaller than " +
                    std::to_string(least) + " values");
    }
    return std::make_unique<Net>(ctx, gemm, name, std::move(model), outputs, lo, border, keep_aspect, options_, pool);
  };
  pose_detector_ = load("pose_detection", -1.f, Border::zero, true);
  // The pose landmark models' outputs: landmarks, presence, segmentation
  // mask, heatmap, world landmarks. The mask and the heatmap are not read
  // (their layers are a third of the model's time).
  pose_landmarks_ = load(options_.pose_model, 0.f, Border::replicate, true, {0, 1, 4}, {39 * 5, 1, 33 * 3});
  palm_detector_ = load("palm_detection_full", 0.f, Border::zero, true);
  hand_landmarks_ = load("hand_landmark_full", 0.f, Border::replicate, true);
  face_detector_ = load("face_detection_short_range", -1.f, Border::zero, true);
  face_mesh_ = load(options_.face_model, 0.f, Border::replicate, false);
  // face_landmark: mesh, presence; face_landmark_with_attention: mesh, lips,
  // eyes, irises (the subject's right eye's, then the left's), face flag.
  auto output_named = [&](const std::string& name) {
    const auto& m = face_mesh_->network.model();
    for (std::size_t i = 0; i < m.outputs.size(); ++i)
      if (m.tensor(m.outputs[i]).name == name) return int(i);
    return -1;
  };
  face_outputs_ = {output_named("output_mesh_identity"), output_named("conv_faceflag"), output_named("output_left_iris"),
                   output_named("output_right_iris"), {}};
  if (face_outputs_.mesh < 0) face_outputs_ = {0, 1, -1, -1, {}};  // the plain model
  const auto& fm = face_mesh_->network.model();
  // The attention model's three crops, in its order (lips, the subject's
  // right eye, the left eye), re-read points of the mesh: their subsets, in
  // the order of the refined outputs (tests/models/test_tflite.cpp checks the pairing).
  std::vector<const std::vector<int32_t>*> subsets;
  for (const formats::tflite::Operator& op : fm.operators)
    if (op.code == formats::tflite::OpCode::landmarks_to_transform_matrix) subsets.push_back(&op.options.subset_idxs);
  const char* refined[] = {"output_lips", "output_left_eye", "output_right_eye"};
  if (face_outputs_.right_iris >= 0 && subsets.size() == 3)
    for (int k = 0; k < 3; ++k) {
      const int out = output_named(refined[k]);
      if (out < 0 || fm.tensor(fm.outputs[std::size_t(out)]).elements() != subsets[std::size_t(k)]->size() * 2) continue;
      bool in_mesh = true;
      for (int32_t i : *subsets[std::size_t(k)]) in_mesh &= i >= 0 && i < 468;
      if (in_mesh) face_outputs_.refinements.push_back({out, *subsets[std::size_t(k)]});
    }
  auto outputs_hold = [&](int i, std::size_t n) { return i >= 0 && fm.tensor(fm.outputs[std::size_t(i)]).elements() == n; };
  if (!outputs_hold(face_outputs_.mesh, 468 * 3) || !outputs_hold(face_outputs_.presence, 1) ||
      (face_outputs_.right_iris >= 0 && (!outputs_hold(face_outputs_.right_iris, 10) || !outputs_hold(face_outputs_.left_iris, 10))))
    throw Error(fm.path + ": not a MediaPipe face mesh model (468 x 3 points and a presence score)");
  pose_anchors_ = ssd_anchors(224, {8, 16, 32, 32, 32});
  palm_anchors_ = ssd_anchors(192, {8, 16, 16, 16});
  face_anchors_ = ssd_anchors(128, {8, 16, 16, 16});
  // Before any model's first batch network, every model's batch networks (Net::network_for).
  for (Net* net : nets())
    net->before_first_batch = [this] {
      for (Net* n : nets()) n->before_first_batch = nullptr;
      for (Net* n : nets()) n->build_batches();
    };
}

HolisticDetector::~HolisticDetector() = default;

std::array<HolisticDetector::Net*, 6> HolisticDetector::nets() const {
  return {pose_detector_.get(), pose_landmarks_.get(), palm_detector_.get(), hand_landmarks_.get(), face_detector_.get(),
          face_mesh_.get()};
}

std::vector<ModelTime> HolisticDetector::model_times() const {
  std::vector<ModelTime> times;
  for (const Net* net : nets()) times.push_back(net->time);
  return times;
}

void HolisticDetector::warm_up() {
  // Two crops through every model: one call of batch 2 where the model runs
  // batches (recording the batch-1 network built its pipelines too; a batch
  // also converts some outputs between layouts, and every larger batch runs
  // the same pipelines as batch 2), two calls of batch 1 where it cannot.
  for (Net* net : nets()) {
    std::vector<TensorCrop> crops;
    net->run(cv::Mat(net->size, net->size, CV_8UC3, cv::Scalar(0, 0, 0)),
             std::vector<Roi>(2, Roi{net->size / 2.0, net->size / 2.0, double(net->size), double(net->size), 0}), crops,
             true);
  }
}

std::vector<std::vector<Detection>> HolisticDetector::run_detector(Net& net, const cv::Mat& rgb,
                                                                   const std::vector<Roi>& rois,
                                                                   const std::vector<Anchor>& anchors, int keypoints,
                                                                   float min_score) {
  std::vector<TensorCrop> crops;
  const std::vector<std::vector<std::vector<float>>> out = net.run(rgb, rois, crops);
  std::vector<std::vector<Detection>> detections;
  for (std::size_t k = 0; k < out.size(); ++k)
    detections.push_back(decode_detections(out[k][0], out[k][1], anchors, {net.size, keypoints, min_score}, crops[k]));
  return detections;
}

std::vector<Detection> HolisticDetector::detect_people(const cv::Mat& rgb) {
  const double W = rgb.cols, H = rgb.rows;
  std::vector<Roi> crops = {{W / 2, H / 2, W, H, 0}};
  if (options_.tiles) {
    // Overlapping square tiles (a quarter of their side overlaps), so that a
    // person a fraction of the frame tall fills the detector's input there.
    // Tiles are never smaller than that input: the second scale goes up to
    // the image's own resolution, not beyond (small photos get fewer tiles).
    const double tile = std::min(std::min(W, H), std::max<double>(options_.tile_fraction * std::min(W, H), pose_detector_->size));
    const double step = tile * 0.75;
    const int nx = std::max(1, int(std::ceil((W - tile) / step)) + 1), ny = std::max(1, int(std::ceil((H - tile) / step)) + 1);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double cx = nx == 1 ? W / 2 : tile / 2 + i * (W - tile) / (nx - 1);
        const double cy = ny == 1 ? H / 2 : tile / 2 + j * (H - tile) / (ny - 1);
        crops.push_back({cx, cy, tile, tile, 0});
      }
  }
  // The frame and its tiles in one batch.
  std::vector<Detection> all;
  for (const std::vector<Detection>& d : run_detector(*pose_detector_, rgb, crops, pose_anchors_, 4, options_.detection_score))
    all.insert(all.end(), d.begin(), d.end());
  return weighted_nms(std::move(all), 0.3);
}

std::vector<PersonLandmarks> HolisticDetector::landmarks(const cv::Mat& rgb, const std::vector<Roi>& rois) {
  std::vector<TensorCrop> crops;
  const std::vector<std::vector<std::vector<float>>> outs = pose_landmarks_->run(rgb, rois, crops);
  std::vector<PersonLandmarks> people(rois.size());
  for (std::size_t i = 0; i < rois.size(); ++i) {
    const std::vector<std::vector<float>>& out = outs[i];
    const TensorCrop& crop = crops[i];
    PersonLandmarks& p = people[i];
    p.roi = crop.roi;
    p.presence = out[1][0];
    if (p.presence < options_.presence) continue;
    const double z_scale = 1.0 / crop.tensor_px_per_image_px();
    for (int k = 0; k < 39; ++k) {
      const float* v = &out[0][std::size_t(k) * 5];
      const cv::Point2d image = crop.to_image({v[0], v[1]});
      p.body.push_back({image.x, image.y, v[2] * z_scale, sigmoid(v[3])});
    }
    for (int k = 0; k < 33; ++k) p.world.emplace_back(out[4][k * 3], out[4][k * 3 + 1], out[4][k * 3 + 2]);
  }
  return people;
}

std::vector<HandLandmarks> HolisticDetector::hand_landmarks(const cv::Mat& rgb, const std::vector<Roi>& rois) {
  std::vector<TensorCrop> crops;
  const std::vector<std::vector<std::vector<float>>> outs = hand_landmarks_->run(rgb, rois, crops);
  std::vector<HandLandmarks> hands(rois.size());
  for (std::size_t i = 0; i < rois.size(); ++i) {
    const std::vector<std::vector<float>>& out = outs[i];
    const TensorCrop& crop = crops[i];
    HandLandmarks& h = hands[i];
    h.roi = crop.roi;
    h.presence = out[1][0];
    h.handedness = out[2][0];
    h.found = h.presence >= options_.presence;
    const double z_scale = 1.0 / crop.tensor_px_per_image_px();
    for (int k = 0; k < 21; ++k) {
      const cv::Point2d image = crop.to_image({out[0][k * 3], out[0][k * 3 + 1]});
      h.points.push_back({image.x, image.y, out[0][k * 3 + 2] * z_scale, h.presence});
      h.world.emplace_back(out[3][k * 3], out[3][k * 3 + 1], out[3][k * 3 + 2]);
    }
  }
  return hands;
}

void HolisticDetector::hands(const cv::Mat& rgb, std::vector<PersonLandmarks>& people) {
  // Every hand of every person: first from the pose's crops, all in one
  // batch; then, for those the pose's crop missed, from a palm detection near
  // the wrist (the palm detector on the frame once), again in one batch.
  struct Wanted {
    HandLandmarks* hand;
    cv::Point2d wrist;
    double reach;  // how far from the wrist a palm may be
  };
  std::vector<Wanted> wanted;
  std::vector<Roi> from_pose;
  for (PersonLandmarks& p : people)
    // BlazePose: 15/16 wrists, 17/18 pinkies, 19/20 index fingers (left, right).
    for (int side = 0; side < 2; ++side) {
      const cv::Point2d wrist = xy(p.body[15 + side]), pinky = xy(p.body[17 + side]), index = xy(p.body[19 + side]);
      const Roi roi = hand_roi_from_pose(wrist, index, pinky);
      if (roi.w < options_.min_part_px || p.body[15 + side].visibility < 0.3f) continue;
      wanted.push_back({side == 0 ? &p.left_hand : &p.right_hand, wrist, roi.w});
      from_pose.push_back(roi);
    }
  std::vector<Wanted> missed;
  if (options_.hands_from_pose) {
    std::vector<HandLandmarks> found = hand_landmarks(rgb, from_pose);
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      *wanted[i].hand = std::move(found[i]);
      if (!wanted[i].hand->found) missed.push_back(wanted[i]);
    }
  } else {
    missed = wanted;
  }
  if (missed.empty()) return;
  const double W = rgb.cols, H = rgb.rows;
  const std::vector<Detection> palms = weighted_nms(
      std::move(run_detector(*palm_detector_, rgb, {{W / 2, H / 2, W, H, 0}}, palm_anchors_, 7, options_.part_detection_score)
                    .front()),
      0.3);
  std::vector<Wanted> near_palms;
  std::vector<Roi> palm_rois;
  for (const Wanted& w : missed) {
    const Detection* best = nullptr;
    double best_distance = w.reach;
    for (const Detection& d : palms) {
      const double distance = cv::norm(d.keypoints[0] - w.wrist);
      if (distance < best_distance) best = &d, best_distance = distance;
    }
    if (!best) continue;
    near_palms.push_back(w);
    palm_rois.push_back(hand_roi_from_palm(*best));
  }
  std::vector<HandLandmarks> found = hand_landmarks(rgb, palm_rois);
  for (std::size_t i = 0; i < near_palms.size(); ++i)
    if (found[i].found) {
      found[i].from_palm_detector = true;
      *near_palms[i].hand = std::move(found[i]);
    }
}

void HolisticDetector::faces(const cv::Mat& rgb, std::vector<PersonLandmarks>& people,
                             const std::vector<std::optional<Roi>>& tracked) {
  // Each person's face crop: from the previous frame's mesh where the face
  // is tracked, else from the pose's face points through the face detector
  // (all such crops in one batch); then the mesh on every face crop.
  std::vector<PersonLandmarks*> with_face;
  std::vector<Roi> mesh_rois;
  std::vector<std::size_t> to_detect;  // indices into with_face
  std::vector<Roi> pose_faces;
  for (std::size_t i = 0; i < people.size(); ++i) {
    PersonLandmarks& p = people[i];
    std::vector<cv::Point2d> face_points;
    for (int k = 0; k <= 10; ++k) face_points.push_back(xy(p.body[k]));
    const Roi pose_face = face_roi_from_pose(face_points);
    if (pose_face.w < options_.min_part_px || p.body[0].visibility < 0.5f) continue;
    with_face.push_back(&p);
    if (i < tracked.size() && tracked[i]) {
      mesh_rois.push_back(*tracked[i]);
    } else {
      to_detect.push_back(with_face.size() - 1);
      pose_faces.push_back(pose_face);
      mesh_rois.emplace_back();  // from the detection, below
    }
  }
  if (with_face.empty()) return;
  const std::vector<std::vector<Detection>> detections =
      pose_faces.empty() ? std::vector<std::vector<Detection>>{}
                         : run_detector(*face_detector_, rgb, pose_faces, face_anchors_, 6, options_.part_detection_score);
  for (std::size_t d = 0; d < to_detect.size(); ++d) {
    const std::vector<Detection> faces = weighted_nms(detections[d], 0.3);
    // no detection: the pose's crop, tightened to the face
    mesh_rois[to_detect[d]] = faces.empty() ? transform_roi(pose_faces[d], 0.6) : face_roi_from_detection(faces.front());
  }
  std::vector<TensorCrop> crops;
  const std::vector<std::vector<std::vector<float>>> outs = face_mesh_->run(rgb, mesh_rois, crops);
  for (std::size_t i = 0; i < with_face.size(); ++i) face_mesh(outs[i], crops[i], with_face[i]->face);
}

void HolisticDetector::face_mesh(const std::vector<std::vector<float>>& out, const TensorCrop& crop,
                                 FaceLandmarks& f) const {
  f.roi = crop.roi;
  const std::vector<float>& mesh = out[std::size_t(face_outputs_.mesh)];
  f.presence = sigmoid(out[std::size_t(face_outputs_.presence)][0]);
  f.found = f.presence >= options_.presence;
  const double z_scale = 1.0 / crop.tensor_px_per_image_px();
  f.points.clear();
  for (int k = 0; k < 468; ++k) {
    const cv::Point2d image = crop.to_image({mesh[k * 3], mesh[k * 3 + 1]});
    f.points.push_back({image.x, image.y, mesh[k * 3 + 2] * z_scale, f.presence});
  }
  // As MediaPipe does with this model: the lips' and eyes' points from their
  // own crops replace the mesh's (x and y; the mesh keeps the depth).
  for (const FaceOutputs::Refinement& r : face_outputs_.refinements) {
    const std::vector<float>& v = out[std::size_t(r.output)];
    for (std::size_t k = 0; k < r.mesh_points.size(); ++k) {
      const cv::Point2d image = crop.to_image({v[k * 2], v[k * 2 + 1]});
      Landmark& l = f.points[std::size_t(r.mesh_points[k])];
      l.x = image.x, l.y = image.y;
    }
  }
  f.iris.clear();
  if (face_outputs_.right_iris < 0) return;
  // The model's "left" iris is the one on the image's left of a frontal face:
  // the subject's right eye (its crop follows mesh points 33 and 133).
  for (int eye : {face_outputs_.right_iris, face_outputs_.left_iris})
    for (int k = 0; k < 5; ++k) {
      const std::vector<float>& v = out[std::size_t(eye)];
      const cv::Point2d image = crop.to_image({v[std::size_t(k) * 2], v[std::size_t(k) * 2 + 1]});
      f.iris.push_back({image.x, image.y, 0.0, f.presence});
    }
}

void HolisticDetector::smooth_parts(PoseTrack& track, PersonLandmarks& p) const {
  // A part not found this frame restarts its filter: the next one found
  // (maybe far away, from the palm detector) passes through.
  auto part = [&](LandmarkSmoother& filter, bool found, std::vector<Landmark>& points) {
    if (!found || points.empty()) return filter.reset();
    smooth(filter, points.data(), points.size(), object_scale(points.data(), points.size()), seconds_);
  };
  part(track.left_hand, p.left_hand.found, p.left_hand.points);
  part(track.right_hand, p.right_hand.found, p.right_hand.points);
  // The mesh and the irises in one filter, on the mesh's scale.
  std::vector<Landmark> face = p.face.points;
  face.insert(face.end(), p.face.iris.begin(), p.face.iris.end());
  part(track.face, p.face.found, face);
  if (!p.face.found) return;
  std::copy(face.begin(), face.begin() + std::ptrdiff_t(p.face.points.size()), p.face.points.begin());
  std::copy(face.begin() + std::ptrdiff_t(p.face.points.size()), face.end(), p.face.iris.begin());
}

std::vector<PersonLandmarks> HolisticDetector::detect(const cv::Mat& bgr, bool video, double seconds) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  if (video) seconds_ = seconds >= 0 ? seconds : seconds_ + 1 / options_.fps;
  std::vector<PoseTrack> candidates = video ? std::move(tracks_) : std::vector<PoseTrack>{};
  tracks_.clear();
  std::vector<Roi> rois;
  for (const PoseTrack& t : candidates) rois.push_back(t.roi);
  std::vector<std::optional<Roi>> face_rois = video ? face_tracks_ : std::vector<std::optional<Roi>>{};
  std::vector<float> scores(rois.size(), 1.f);
  if (!video || rois.empty() || ++frames_since_detection_ >= options_.redetect_every) {
    frames_since_detection_ = 0;
    for (const Detection& d : detect_people(rgb)) {
      const Roi roi = pose_roi(d.keypoints[0], d.keypoints[1]);
      // A detection of someone already tracked keeps the track.
      const bool tracked = std::any_of(rois.begin(), rois.end(), [&](const Roi& t) { return same_person(t, roi); });
      if (tracked || int(rois.size()) >= options_.max_people) continue;
      rois.push_back(roi), scores.push_back(d.score);
      candidates.push_back(new_track(roi));
    }
  }
  std::vector<PersonLandmarks> found = landmarks(rgb, rois);
  face_rois.resize(rois.size());  // (people who walked in have no face track)
  std::vector<PersonLandmarks> people;
  std::vector<std::optional<Roi>> people_faces;
  for (std::size_t i = 0; i < found.size(); ++i) {
    PersonLandmarks& p = found[i];
    if (p.presence < options_.presence) continue;
    p.detection_score = scores[i];
    if (video && options_.smooth_landmarks) {
      // The 33 landmarks, and the two points that place the next crop (33,
      // 34), on the scale of the crop those two raw points give (MediaPipe's
      // OBJECT_SCALE_ROI: twice their distance, about the body's height);
      // the world landmarks in metres, unscaled.
      const double scale = 2 * std::hypot(p.body[34].x - p.body[33].x, p.body[34].y - p.body[33].y);
      smooth(candidates[i].landmarks, p.body.data(), 33, scale, seconds_);
      smooth(candidates[i].crop_points, p.body.data() + 33, 2, scale, seconds_);
      std::vector<double> world;
      for (const cv::Point3d& w : p.world) world.insert(world.end(), {w.x, w.y, w.z});
      candidates[i].world.apply(seconds_, 1.0, world);
      for (std::size_t k = 0; k < p.world.size(); ++k) p.world[k] = {world[k * 3], world[k * 3 + 1], world[k * 3 + 2]};
    }
    // Two tracks that converged on one person: keep the first.
    const Roi next = pose_roi(xy(p.body[33]), xy(p.body[34]));
    if (std::any_of(tracks_.begin(), tracks_.end(), [&](const PoseTrack& t) { return same_person(t.roi, next); }))
      continue;
    candidates[i].roi = next;
    tracks_.push_back(std::move(candidates[i]));
    people.push_back(std::move(p));
    people_faces.push_back(face_rois[i]);
  }
  hands(rgb, people);
  faces(rgb, people, people_faces);
  // The next frame's face crops: from each mesh that found its face.
  face_tracks_.clear();
  for (const PersonLandmarks& p : people) {
    std::optional<Roi> next;
    if (p.face.found) {
      std::vector<cv::Point2d> mesh;
      for (const Landmark& l : p.face.points) mesh.push_back(xy(l));
      next = face_roi_from_mesh(mesh);
    }
    face_tracks_.push_back(next);
  }
  if (video && options_.smooth_landmarks)
    for (std::size_t i = 0; i < people.size(); ++i) smooth_parts(tracks_[i], people[i]);
  for (PersonLandmarks& p : people) p.body.resize(33);  // the auxiliary alignment points have served
  return people;
}

}  // namespace vkm::host::detect
