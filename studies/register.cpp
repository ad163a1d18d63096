// Every study plugin of this folder: one line each. A new plugin is its own file(s) plus its
// line here; tests/unit/registry_contract_test.cpp names the line a defined plugin is missing.
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {

void register_studies(Registry& registry) {
  VIBROHEAP_REGISTER(study, continuum_relaxation);
  VIBROHEAP_REGISTER(study, dem_heap);
  VIBROHEAP_REGISTER(study, excitation_trace);
  VIBROHEAP_REGISTER(study, fit_lab_data);
  VIBROHEAP_REGISTER(study, itokawa_crater);
  VIBROHEAP_REGISTER(study, random_walk);
  VIBROHEAP_REGISTER(study, roering_vs_ndt);
  VIBROHEAP_REGISTER(study, terrain_relaxation);
  VIBROHEAP_REGISTER(study, synthetic_profiler);
}

}  // namespace vibroheap
