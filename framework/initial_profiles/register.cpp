// Every initial-profile plugin of this folder: one line each. A new plugin is its own file(s) plus its
// line here; tests/unit/registry_contract_test.cpp names the line a defined plugin is missing.
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {

void register_initial_profiles(Registry& registry) {
  VIBROHEAP_REGISTER(initial_profile, cone);
  VIBROHEAP_REGISTER(initial_profile, crater);
  VIBROHEAP_REGISTER(initial_profile, power_law);
  VIBROHEAP_REGISTER(initial_profile, profile_file);
}

}  // namespace vibroheap
