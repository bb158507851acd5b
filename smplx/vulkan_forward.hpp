#pragma once
// The SMPL-X forward pass on a Vulkan device, batched, one submit per call:
//   shaped      = v_template + [shapedirs | exprdirs] [betas; expression]  (GEMM)
//   rest joints = sparse J_regressor x shaped                               (smplx_joints)
//   rotations, pose features, kinematic chain, contour row                  (smplx_kinematics)
//   corrective  = posedirs x features, over its non-zero rows only          (GEMM)
//   vertices    = skinning of shaped + corrective, translated               (smplx_skin)
//   joint rows  = skeleton, vertex joints, landmarks                        (smplx_landmarks)
// The model's matrices stay resident on the device. Same outputs as the CPU
// reference (float).
#include <memory>

#include "compute/context.hpp"
#include "compute/gemm.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "smplx/forward.hpp"

namespace vkm::smplx {

class VulkanForward {
 public:
  VulkanForward(Context& context, const ModelData<float>& model, const ForwardOptions& options);

  // Outputs as the CPU reference's (v_shaped is not produced here).
  Output<float> forward(const Params<float>& params);

  // Records and runs without reading the results back (for benchmarks).
  void run(const Params<float>& params);
  void read_outputs(Output<float>& out, int batch) const;

  // The recorded sequence of the last batch size (its timestamps when profiling).
  const Sequence* sequence() const { return seq_.get(); }

 private:
  void upload_inputs(const Params<float>& params);
  void ensure_batch(int batch);
  void record(int batch);

  Context& ctx_;
  const ModelData<float>& model_;
  ForwardOptions options_;
  Gemm gemm_;
  int rows_ = 0;  // joint rows: 127 or 144

  // Resident model data.
  Tensor template_, blend_dirs_, posedirs_, corrective_index_;
  uint32_t corrective_rows_ = 0;  // rows of posedirs with any non-zero entry
  Tensor jreg_ptr_, jreg_cols_, jreg_vals_;
  Tensor w_ptr_, w_cols_, w_vals_;
  Tensor parents_, faces_, extra_, lmk_faces_, lmk_bary_;

  // Per-batch buffers.
  int batch_ = 0;
  std::unique_ptr<Tensor> coeffs_, poses_, transl_, shaped_, rest_, features_, transforms_, posed_,
      contour_, corrective_, vertices_, joints_;
  std::unique_ptr<Sequence> seq_;
};

}  // namespace vkm::smplx
