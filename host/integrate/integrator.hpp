#pragma once
// Integration: from the regression modules' estimates (and the detector's
// keypoints) to one SMPL-X body per person. Each mode of the paper is one
// Integrator, chosen by name:
//   copy-paste  FM-CP: the hands' global rotations pasted onto the body's wrists (Eq. 8);
//   optimize    FM-OPT: the whole body fitted to the 2D keypoints and hand meshes (Eq. 9), with Ceres;
//   wrist       FM-WI: copy-paste, then the wrist integration network moves each arm toward its hand.
// A new mode is a new class here and a row in integration_modes().
#include <memory>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "host/fit/fit_options.hpp"
#include "host/frame_result.hpp"
#include "host/stage_timer.hpp"
#include "smplx/model.hpp"

namespace vkm::host::integrate {

// Where FM-WI moves each arm's wrist to.
enum class WristTarget {
  automatic,    // the detected wrist where a detector saw it (confidence above 0.3), else the hand module's
  keypoints,    // only detected wrists (arms without one keep copy-paste's pose)
  hand_module,  // always the hand module's wrist (its crop camera), as the paper
};

struct IntegrationOptions {
  fit::FitOptions fit;                                   // optimize
  std::string wrist_weights = "data/wrist_default.npz";  // wrist (`vkmocap wrist train` makes them)
  WristTarget wrist_target = WristTarget::automatic;     // wrist
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Sets params (and, when it moves the camera, body_camera and fit_error_px)
  // of every person. `people[i].estimates` is set when the regression ran.
  virtual void integrate(std::vector<PersonResult>& people, StageTimer& timer) = 0;
};

struct IntegrationMode {
  std::string name;         // --integration NAME
  std::string description;  // one line for --help
  // Whether the mode needs the regression modules; one that does not runs
  // without them when no checkpoint is given (the optimiser, from the mean pose
  // and with the arms down).
  bool needs_regression;
  std::unique_ptr<Integrator> (*make)(Context& context, const smplx::Model& model, const IntegrationOptions& options);
};

// Every mode, in the order the CLI lists them.
const std::vector<IntegrationMode>& integration_modes();
// Throws std::invalid_argument naming the known modes for an unknown name.
const IntegrationMode& integration_mode(const std::string& name);

}  // namespace vkm::host::integrate
