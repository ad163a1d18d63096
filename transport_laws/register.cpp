// Every transport-law plugin of this folder: one line each. A new plugin is its own file(s) plus its
// line here; tests/unit/registry_contract_test.cpp names the line a defined plugin is missing.
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {

void register_transport_laws(Registry& registry) {
  VIBROHEAP_REGISTER(transport_law, linear_diffusion);
  VIBROHEAP_REGISTER(transport_law, ndt);
  VIBROHEAP_REGISTER(transport_law, ndt_shear_band);
  VIBROHEAP_REGISTER(transport_law, ndt_surface);
  VIBROHEAP_REGISTER(transport_law, power_law_creep);
  VIBROHEAP_REGISTER(transport_law, roering1999);
  VIBROHEAP_REGISTER(transport_law, sanchez2007);
}

}  // namespace vibroheap
