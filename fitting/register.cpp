// Every fitting-model plugin, listed by hand (DESIGN §1).
#include "vibroheap/app/plugins.hpp"

namespace vibroheap {

VIBROHEAP_DECLARE_PLUGIN(fitting_model, aggregate)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, exponential_profile)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, linear)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, ndt)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, ndt_shear_band)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, ndt_steady_flow)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, ndt_surface)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, random_walk)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, relaxation_sequence)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, roering1999)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, saturating_exponential)
VIBROHEAP_DECLARE_PLUGIN(fitting_model, shear_band_ratio)

void register_fitting_models(Registry& registry) {
  VIBROHEAP_CALL_PLUGIN(fitting_model, aggregate)
  VIBROHEAP_CALL_PLUGIN(fitting_model, exponential_profile)
  VIBROHEAP_CALL_PLUGIN(fitting_model, linear)
  VIBROHEAP_CALL_PLUGIN(fitting_model, ndt)
  VIBROHEAP_CALL_PLUGIN(fitting_model, ndt_shear_band)
  VIBROHEAP_CALL_PLUGIN(fitting_model, ndt_steady_flow)
  VIBROHEAP_CALL_PLUGIN(fitting_model, ndt_surface)
  VIBROHEAP_CALL_PLUGIN(fitting_model, random_walk)
  VIBROHEAP_CALL_PLUGIN(fitting_model, relaxation_sequence)
  VIBROHEAP_CALL_PLUGIN(fitting_model, roering1999)
  VIBROHEAP_CALL_PLUGIN(fitting_model, saturating_exponential)
  VIBROHEAP_CALL_PLUGIN(fitting_model, shear_band_ratio)
}

}  // namespace vibroheap
