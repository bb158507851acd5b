#pragma once
// Built-in detection with MediaPipe's pretrained models, run on the Vulkan
// engine: the pose detector (on the whole frame, and on overlapping tiles at
// a second scale to find small people) -> BlazePose landmarks per person ->
// hand landmarks from the pose's wrist, index and pinky points (the palm
// detector when the pose's hand crop holds no hand) -> face detector on a
// crop from the pose's face points -> the 468-point face mesh.
// For video, each person's landmarks give the next frame's crop (tracking),
// and a face mesh the next frame's face crop; detection runs again when a
// track is lost and every few frames for people who walk in. A tracked
// person's landmarks, hands and face are smoothed over time as MediaPipe's
// video graphs do (One-Euro filters, landmark_smoothing.hpp), and so is the
// crop that follows them.
#include <opencv2/core.hpp>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compute/gemm.hpp"
#include "host/detect/image_roi.hpp"
#include "host/detect/landmark_smoothing.hpp"
#include "host/detect/ssd_decoder.hpp"
#include "models/tflite/network.hpp"

namespace vkm::host::detect {

struct Landmark {
  double x = 0, y = 0, z = 0;  // image pixels; z on the scale of x (relative depth)
  float visibility = 1;        // probability that the point is visible
};

struct HandLandmarks {
  bool found = false;
  bool from_palm_detector = false;
  Roi roi;
  float presence = 0;
  // The model's handedness score: the probability that this is a right hand
  // in a mirrored (selfie) image, i.e. a left hand in an unmirrored one.
  float handedness = 0;
  std::vector<Landmark> points;     // 21, MediaPipe (= OpenPose) hand order
  std::vector<cv::Point3d> world;   // 21, metres
};

struct FaceLandmarks {
  bool found = false;
  Roi roi;
  float presence = 0;
  std::vector<Landmark> points;  // 468 face-mesh points
  // The irises (face_landmark_with_attention only; empty otherwise): the
  // subject's right eye's 5 points, then the left eye's; point 0 of each is
  // the iris centre, 1..4 its edge.
  std::vector<Landmark> iris;
};

struct PersonLandmarks {
  float detection_score = 0;
  float presence = 0;
  Roi roi;                          // the crop the landmarks came from
  std::vector<Landmark> body;       // 33 BlazePose points
  std::vector<cv::Point3d> world;   // 33 world landmarks, metres, hip-centred
  HandLandmarks left_hand, right_hand;  // the person's left and right
  FaceLandmarks face;
};

struct DetectorOptions {
  std::string model_dir = "data/mediapipe";
  std::string pose_model = "pose_landmark_full";  // or _lite, _heavy
  // The face mesh: with attention (the 468 points and the irises, which the
  // eye poses need) or the plain 468-point model (about 20 ms a face less).
  std::string face_model = "face_landmark_with_attention";  // or face_landmark
  float detection_score = 0.7f;  // people: above MediaPipe's 0.5, as the tiles see more clutter
  float part_detection_score = 0.5f;  // palms and faces (MediaPipe's threshold)
  // Hands from the pose's wrist, index and pinky points first (holistic), the
  // palm detector where that crop holds no hand; false: from the palm
  // detector only, as MediaPipe Hands does.
  bool hands_from_pose = true;
  float presence = 0.5f;
  bool tiles = true;        // second-scale tiles for small people
  double tile_fraction = 0.4;  // tile side, as a fraction of the frame's short side (at least the detector's input)
  int redetect_every = 10;  // video: frames between detector runs while tracking
  // Video: each tracked person's landmarks, world landmarks, hands, face
  // mesh and next crop smoothed over time as MediaPipe's video graphs do
  // (landmark_smoothing.hpp); false: each frame's as the model gave them.
  // (MediaPipe also low-passes the visibilities; here they stay each
  // frame's, so that a limb that goes out of sight stops weighing in the fit
  // at once.)
  bool smooth_landmarks = true;
  OneEuroParameters landmark_filter{0.05, 80, 1};  // the 33 points, speed in crop sizes per second
  OneEuroParameters crop_filter{0.01, 10, 1};      // the two points that place the next crop
  OneEuroParameters world_filter{0.1, 40, 1};      // world landmarks, speed in metres per second
  OneEuroParameters part_filter{0.05, 80, 1};      // hands and face mesh, speed in their boxes' sizes
  double fps = 30;  // video frames' times when detect() is not given them
  int max_people = 16;
  double min_part_px = 24;  // hands / faces with crops smaller than this are not refined
  // Crops per network call at most (the frame's tiles, people, hands; 1: a
  // call per crop); on CPU devices fewer where a model's batch would leave
  // the caches. A batch size gets its network when calls have asked for it
  // batch_after times; the networks stay for the detector's lifetime.
  int max_batch = 8;
  // A batch size's network is built the batch_after-th time a call asks for
  // that many crops; until then they run one by one. Building one and
  // touching its activations for the first time cost more than a batch saves
  // in one call (a photo's first frame: 0.46 s one by one, 0.70-0.77 s with
  // new batch networks), and videos ask for the same sizes frame after frame.
  int batch_after = 2;
};

// Where a detector's time went: per model, the network calls since
// construction, the crops they ran (a call runs a batch of crops) and their
// time (the crops into the model's input, the networks, and building a batch
// size's network when it is first needed).
struct ModelTime {
  std::string model;
  int calls = 0;
  int crops = 0;
  double milliseconds = 0;
};

class HolisticDetector {
 public:
  HolisticDetector(Context& context, const Gemm& gemm, DetectorOptions options = {});
  ~HolisticDetector();

  // One frame (BGR, 8-bit). With `video`, the previous frame's tracks are
  // used, and `seconds` is the frame's time (the smoothing's clock; below 0:
  // one frame at options.fps after the last).
  std::vector<PersonLandmarks> detect(const cv::Mat& bgr, bool video, double seconds = -1);
  void reset_tracking() { tracks_.clear(), face_tracks_.clear(); frames_since_detection_ = 0; }

  // Runs each of the six models once on a blank input, so every compute
  // pipeline detection uses is built (and lands in the pipeline caches)
  // before the first frame: what `vkmocap warmup` does.
  void warm_up();

  // Per model, in pipeline order (pose detector, pose landmarks, palm
  // detector, hand landmarks, face detector, face mesh).
  std::vector<ModelTime> model_times() const;

  // Pose detections on one frame (whole frame and tiles), merged.
  std::vector<Detection> detect_people(const cv::Mat& rgb);

 private:
  struct Net;
  std::array<Net*, 6> nets() const;  // the six models, in pipeline order
  // Each stage takes every crop of a frame at once (one batched call per
  // model where the model can run batches).
  // Per crop, in order (presence below the threshold: no person there).
  std::vector<PersonLandmarks> landmarks(const cv::Mat& rgb, const std::vector<Roi>& rois);
  void hands(const cv::Mat& rgb, std::vector<PersonLandmarks>& people);
  std::vector<HandLandmarks> hand_landmarks(const cv::Mat& rgb, const std::vector<Roi>& rois);
  // tracked[i]: person i's face crop from the previous frame's mesh (video), if any.
  void faces(const cv::Mat& rgb, std::vector<PersonLandmarks>& people, const std::vector<std::optional<Roi>>& tracked);
  void face_mesh(const std::vector<std::vector<float>>& outputs, const TensorCrop& crop, FaceLandmarks& face) const;
  // Detections per crop (decoded with the net's anchors), one batch for all crops.
  std::vector<std::vector<Detection>> run_detector(Net& net, const cv::Mat& rgb, const std::vector<Roi>& rois,
                                                   const std::vector<Anchor>& anchors, int keypoints, float min_score);

  DetectorOptions options_;
  std::unique_ptr<Net> pose_detector_, pose_landmarks_, palm_detector_, hand_landmarks_, face_detector_, face_mesh_;
  std::vector<Anchor> pose_anchors_, palm_anchors_, face_anchors_;
  // The face mesh model's outputs by index (-1: the model has none), the
  // eyes and irises by the subject's sides; and the mesh points the refined
  // lips and eyes replace (the model's crop subsets).
  struct FaceOutputs {
    int mesh = 0, presence = 1, right_iris = -1, left_iris = -1;
    struct Refinement {
      int output = -1;
      std::vector<int32_t> mesh_points;
    };
    std::vector<Refinement> refinements;  // lips, right eye, left eye
  } face_outputs_;
  // A person followed from frame to frame: the next frame's crop, and the
  // filters of their landmarks and of the crop's two points.
  struct PoseTrack {
    Roi roi;
    LandmarkSmoother landmarks, crop_points, world, left_hand, right_hand, face;
  };
  PoseTrack new_track(const Roi& roi) const {
    return {roi,
            LandmarkSmoother(options_.landmark_filter),
            LandmarkSmoother(options_.crop_filter),
            LandmarkSmoother(options_.world_filter),
            LandmarkSmoother(options_.part_filter),
            LandmarkSmoother(options_.part_filter),
            LandmarkSmoother(options_.part_filter)};
  }
  // The hands' and the face's points through the track's filters (video).
  void smooth_parts(PoseTrack& track, PersonLandmarks& p) const;
  std::vector<PoseTrack> tracks_;
  double seconds_ = 0;  // the last video frame's time
  // Per track, the next frame's face mesh crop from this frame's mesh (while
  // the mesh finds the face, the face detector does not run for it).
  std::vector<std::optional<Roi>> face_tracks_;
  int frames_since_detection_ = 0;
};

}  // namespace vkm::host::detect
