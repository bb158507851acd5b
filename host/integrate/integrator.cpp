#include "host/integrate/integrator.hpp"

#include <stdexcept>

#include "host/integrate/copy_paste_integrator.hpp"
#include "host/integrate/optimize_integrator.hpp"
#include "host/integrate/wrist_integrator.hpp"

namespace vkm::host::integrate {

const std::vector<IntegrationMode>& integration_modes() {
  static const std::vector<IntegrationMode> modes = {
      {"copy-paste", "FM-CP: the hand modules' wrists pasted onto the body", true,
       [](Context&, const smplx::Model&, const IntegrationOptions&) -> std::unique_ptr<Integrator> {
         return std::make_unique<CopyPasteIntegrator>();
       }},
      {"optimize", "FM-OPT: the whole body fitted to the keypoints (without checkpoints: from the mean pose and with the arms down)", false,
       [](Context&, const smplx::Model& model, const IntegrationOptions& o) -> std::unique_ptr<Integrator> {
         return std::make_unique<OptimizeIntegrator>(model, o.fit);
       }},
      {"wrist", "FM-WI: copy-paste, then the wrist network moves each arm toward its hand's wrist", true,
       [](Context& ctx, const smplx::Model& model, const IntegrationOptions& o) -> std::unique_ptr<Integrator> {
         return std::make_unique<WristIntegrator>(ctx, model, o.wrist_weights, o.wrist_target);
       }},
  };
  return modes;
}

const IntegrationMode& integration_mode(const std::string& name) {
  std::string known;
  for (const IntegrationMode& m : integration_modes()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw std::invalid_argument("unknown integration '" + name + "' (known: " + known + ")");
}

}  // namespace vkm::host::integrate
