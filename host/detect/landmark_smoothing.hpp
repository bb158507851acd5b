#pragma once
// Video-mode smoothing of a tracked person's landmarks, as MediaPipe's pose
// graph does it (its LandmarksSmoothingCalculator with One-Euro filters, in
// pose_landmark_filtering): each coordinate has a One-Euro filter whose
// cut-off rises with the point's speed measured in object sizes per second,
// so a still person's points hold still and a moving one's follow, with a
// lag of about 1 / (2 pi beta) of the object's size once the speed is known.
// The object scale makes the filter the same for a person near the camera
// and one far away.
//   speed  = (x_t - x_raw_{t-1}) / object_scale / dt          (raw, as MediaPipe)
//   speed^ = lowpass(speed, alpha(derivate_cutoff))
//   x^_t   = lowpass(x_t, alpha(min_cutoff + beta |speed^|)),  alpha(fc) = 1 / (1 + 1 / (2 pi fc dt))
// MediaPipe's pose settings: the 33 landmarks min_cutoff 0.05 Hz, beta 80,
// and the two auxiliary points that place the next frame's crop 0.01 Hz,
// beta 10 (a steadier crop gives steadier landmarks), both on the scale of
// that crop; the world landmarks 0.1 Hz, beta 40, in metres. Its face
// landmarker's video mode smooths the mesh as the landmarks (0.05 Hz, beta
// 80, on the mesh's box); the detector does the same for the hands.
#include <vector>

namespace vkm::host::detect {

struct OneEuroParameters {
  double min_cutoff = 0.05;      // Hz, when still
  double beta = 80;              // cut-off rise per object scale per second
  double derivate_cutoff = 1.0;  // Hz, the speed's own low-pass
};

class LandmarkSmoother {
 public:
  explicit LandmarkSmoother(OneEuroParameters parameters) : parameters_(parameters) {}

  // Smooths `values` (any number of coordinates, in pixels) in place at time
  // `seconds`. `object_scale` (pixels) scales the speed. The first call, a
  // call with another number of values, a time that does not increase or a
  // scale that is not positive pass the values through and start over.
  void apply(double seconds, double object_scale, std::vector<double>& values);
  bool started() const { return !raw_.empty(); }
  void reset() { raw_.clear(); }

 private:
  OneEuroParameters parameters_;
  double seconds_ = 0;
  std::vector<double> raw_, filtered_, speed_;
};

}  // namespace vkm::host::detect
