#include "host/integrate/copy_paste_integrator.hpp"

#include "host/integrate/copy_paste.hpp"

namespace vkm::host::integrate {

void paste_hands(std::vector<PersonResult>& people, StageTimer& timer) {
  ScopedStage s(timer, "integration");
  for (PersonResult& p : people)
    if (p.estimates) p.params = copy_paste(*p.estimates);
}

}  // namespace vkm::host::integrate
