// Every DEM measurement plugin of this folder: one line each. A new measurement is its own file
// plus its line here; tests/unit/registry_contract_test.cpp names the line a defined plugin is missing.
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {

void register_measurements(Registry& registry) {
  VIBROHEAP_REGISTER(measurement, base_force);
  VIBROHEAP_REGISTER(measurement, depth_profiles);
  VIBROHEAP_REGISTER(measurement, kinetic_energy);
  VIBROHEAP_REGISTER(measurement, outflow);
  VIBROHEAP_REGISTER(measurement, potential_energy);
  VIBROHEAP_REGISTER(measurement, snapshots);
  VIBROHEAP_REGISTER(measurement, surface_profile);
  VIBROHEAP_REGISTER(measurement, vibration_power);
}

}  // namespace vibroheap
