// Every transport-law plugin, listed by hand (DESIGN §1); tests/unit/registry_contract_test.cpp
// checks that each VIBROHEAP_PLUGIN(transport_law, ...) appears here.
#include "vibroheap/app/plugins.hpp"

namespace vibroheap {

VIBROHEAP_DECLARE_PLUGIN(transport_law, linear_diffusion)
VIBROHEAP_DECLARE_PLUGIN(transport_law, ndt)
VIBROHEAP_DECLARE_PLUGIN(transport_law, ndt_shear_band)
VIBROHEAP_DECLARE_PLUGIN(transport_law, ndt_surface)
VIBROHEAP_DECLARE_PLUGIN(transport_law, roering1999)
VIBROHEAP_DECLARE_PLUGIN(transport_law, sanchez2007)

void register_transport_laws(Registry& registry) {
  VIBROHEAP_CALL_PLUGIN(transport_law, linear_diffusion)
  VIBROHEAP_CALL_PLUGIN(transport_law, ndt)
  VIBROHEAP_CALL_PLUGIN(transport_law, ndt_shear_band)
  VIBROHEAP_CALL_PLUGIN(transport_law, ndt_surface)
  VIBROHEAP_CALL_PLUGIN(transport_law, roering1999)
  VIBROHEAP_CALL_PLUGIN(transport_law, sanchez2007)
}

}  // namespace vibroheap
