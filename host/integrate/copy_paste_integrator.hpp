#pragma once
// FM-CP: copy-paste (integrate/copy_paste.hpp) for every regressed person.
#include "host/integrate/integrator.hpp"

namespace vkm::host::integrate {

class CopyPasteIntegrator final : public Integrator {
 public:
  void integrate(std::vector<PersonResult>& people, StageTimer& timer) override;
};

}  // namespace vkm::host::integrate
