// Every study plugin, listed by hand (DESIGN §1); tests/unit/registry_contract_test.cpp checks
// that each VIBROHEAP_PLUGIN(study, ...) under studies/ appears here.
#include "vibroheap/app/plugins.hpp"

#include "vibroheap/core/registry.hpp"

namespace vibroheap {

VIBROHEAP_DECLARE_PLUGIN(study, continuum_relaxation)
VIBROHEAP_DECLARE_PLUGIN(study, dem_heap)
VIBROHEAP_DECLARE_PLUGIN(study, excitation_trace)
VIBROHEAP_DECLARE_PLUGIN(study, fit_lab_data)
VIBROHEAP_DECLARE_PLUGIN(study, itokawa_crater)
VIBROHEAP_DECLARE_PLUGIN(study, random_walk)
VIBROHEAP_DECLARE_PLUGIN(study, roering_vs_ndt)
VIBROHEAP_DECLARE_PLUGIN(study, synthetic_profiler)

void register_studies(Registry& registry) {
  VIBROHEAP_CALL_PLUGIN(study, continuum_relaxation)
  VIBROHEAP_CALL_PLUGIN(study, dem_heap)
  VIBROHEAP_CALL_PLUGIN(study, excitation_trace)
  VIBROHEAP_CALL_PLUGIN(study, fit_lab_data)
  VIBROHEAP_CALL_PLUGIN(study, itokawa_crater)
  VIBROHEAP_CALL_PLUGIN(study, random_walk)
  VIBROHEAP_CALL_PLUGIN(study, roering_vs_ndt)
  VIBROHEAP_CALL_PLUGIN(study, synthetic_profiler)
}

}  // namespace vibroheap
