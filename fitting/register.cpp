// Every fitting-model plugin of this folder: one line each. A new plugin is its own file(s) plus its
// line here; tests/unit/registry_contract_test.cpp names the line a defined plugin is missing.
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {

void register_fitting_models(Registry& registry) {
  VIBROHEAP_REGISTER(fitting_model, aggregate);
  VIBROHEAP_REGISTER(fitting_model, exponential_profile);
  VIBROHEAP_REGISTER(fitting_model, law);
  VIBROHEAP_REGISTER(fitting_model, linear);
  VIBROHEAP_REGISTER(fitting_model, ndt);
  VIBROHEAP_REGISTER(fitting_model, ndt_shear_band);
  VIBROHEAP_REGISTER(fitting_model, ndt_steady_flow);
  VIBROHEAP_REGISTER(fitting_model, ndt_surface);
  VIBROHEAP_REGISTER(fitting_model, random_walk);
  VIBROHEAP_REGISTER(fitting_model, relaxation_sequence);
  VIBROHEAP_REGISTER(fitting_model, roering1999);
  VIBROHEAP_REGISTER(fitting_model, saturating_exponential);
  VIBROHEAP_REGISTER(fitting_model, shear_band_ratio);
}

}  // namespace vibroheap
