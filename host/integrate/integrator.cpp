#include "host/integrate/integrator.hpp"

#include <stdexcept>

#include "host/integrate/copy_paste_integrator.hpp"
#include "host/integrate/optimize_integrator.hpp"

namespace vkm::host::integrate {

const std::vector<IntegrationMode>& integration_modes() {
  static const std::vector<IntegrationMode> modes = {
      {"copy-paste", "FM-CP: the hand modules' wrists pasted onto the body", true,
       [](const smplx::Model&, const IntegrationOptions&) -> std::unique_ptr<Integrator> {
         return std::make_unique<CopyPasteIntegrator>();
       }},
      {"optimize", "FM-OPT: the whole body fitted to the keypoints (without checkpoints from the mean pose)", false,
       [](const smplx::Model& model, const IntegrationOptions& o) -> std::unique_ptr<Integrator> {
         return std::make_unique<OptimizeIntegrator>(model, o.fit);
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
