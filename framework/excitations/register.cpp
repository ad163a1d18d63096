// Every excitation plugin of this folder: one line each. A new plugin is its own file(s) plus its
// line here; tests/unit/registry_contract_test.cpp names the line a defined plugin is missing.
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {

void register_excitations(Registry& registry) {
  VIBROHEAP_REGISTER(excitation, random_acoustic);
  VIBROHEAP_REGISTER(excitation, seismic_decay);
  VIBROHEAP_REGISTER(excitation, sinusoidal);
  VIBROHEAP_REGISTER(excitation, square_wave);
}

}  // namespace vibroheap
