#pragma once
// FM-CP: copy-paste (integrate/copy_paste.hpp) for every regressed person.
#include "host/integrate/integrator.hpp"

namespace vkm::host::integrate {

// Copy-paste for every person the regression ran on (stage "integration"):
// FM-CP itself, and the start of FM-OPT and FM-WI.
void paste_hands(std::vector<PersonResult>& people, StageTimer& timer);

class CopyPasteIntegrator final : public Integrator {
 public:
  void integrate(std::vector<PersonResult>& people, StageTimer& timer) override { paste_hands(people, timer); }
};

}  // namespace vkm::host::integrate
