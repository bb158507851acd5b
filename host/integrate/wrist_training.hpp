#pragma once
// Training data and training for the wrist integration network, the
// paper's recipe with vkmocap's optimiser: arm poses (sampled within
// anatomical limits, or taken from fits of photos), a random 2D translation
// of the hand's keypoints (up to half the arm's length in the image), and the
// arm-only optimisation (fit/arm_fitter.hpp) that follows it gives the
// target arm. Training runs on the engine (models::MlpTrainer), deterministic
// for a seed.
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "host/integrate/wrist_network.hpp"

namespace vkm::host::integrate {

struct WristSample {
  BodyParams body;          // the arm before (as copy-paste leaves it)
  fit::Camera camera;       // image form, crop pixels (224 x 224)
  smplx::Side side;
  Eigen::Vector2d shift;    // the hand keypoints' translation (image units)
  ArmPose fitted;           // the optimiser's arm that follows it
  WristInput input;
  WristOutput target;
};

using Progress = std::function<void(std::size_t done, std::size_t total, double loss)>;

struct WristDataOptions {
  std::size_t samples = 60000;
  uint32_t seed = 1;
  double max_shift = 0.5;  // of the arm's image length
  // Extra bodies to take arms from (both arms each), e.g. fits of photos.
  std::vector<BodyParams> poses;
};

// Bodies within anatomical limits: upright at any yaw, a random right
// shoulder and a bending elbow, the rest near its rest pose.
BodyParams sample_body(std::mt19937& rng);

std::vector<WristSample> make_wrist_samples(const fit::ArmFitter& arms, const WristDataOptions& options,
                                            const Progress& progress = {});

struct WristTrainOptions {
  uint32_t epochs = 25, batch = 256, seed = 1;
  float learning_rate = 1e-3f;
};

models::MlpWeights train_wrist_network(Context& context, const std::vector<WristSample>& train,
                                       const WristTrainOptions& options, const Progress& progress = {});

struct WristEvaluation {
  std::size_t cases = 0;
  // The wrist's 2D distance to its target, in units of the arm's image length.
  double before_mean = 0, before_median = 0;      // copy-paste (no change)
  double network_mean = 0, network_median = 0;    // FM-WI
  double optimiser_mean = 0, optimiser_median = 0;  // the arm-only optimisation (the training target)
  double shoulder_angle_deg = 0, elbow_angle_deg = 0;  // mean angle between FM-WI's and the optimiser's rotations
  // Each case's distances (the same units), in the order of the cases.
  struct Case {
    double before = 0, network = 0, optimiser = 0;
  };
  std::vector<Case> per_case;
};

WristEvaluation evaluate_wrist_network(WristNetwork& network, const std::vector<WristSample>& cases);

}  // namespace vkm::host::integrate
