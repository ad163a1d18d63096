// Every excitation plugin, listed by hand (DESIGN §1): a plugin that is defined but not listed
// here is caught by tests/unit/registry_contract_test.cpp.
#include "vibroheap/app/plugins.hpp"

#include "vibroheap/core/registry.hpp"

namespace vibroheap {

VIBROHEAP_DECLARE_PLUGIN(excitation, random_acoustic)
VIBROHEAP_DECLARE_PLUGIN(excitation, seismic_decay)
VIBROHEAP_DECLARE_PLUGIN(excitation, sinusoidal)

void register_excitations(Registry& registry) {
  VIBROHEAP_CALL_PLUGIN(excitation, random_acoustic)
  VIBROHEAP_CALL_PLUGIN(excitation, seismic_decay)
  VIBROHEAP_CALL_PLUGIN(excitation, sinusoidal)
}

}  // namespace vibroheap
