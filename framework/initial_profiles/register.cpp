// Every initial_profile plugin, listed by hand (DESIGN §1).
#include "vibroheap/app/plugins.hpp"

namespace vibroheap {

VIBROHEAP_DECLARE_PLUGIN(initial_profile, cone)
VIBROHEAP_DECLARE_PLUGIN(initial_profile, crater)
VIBROHEAP_DECLARE_PLUGIN(initial_profile, power_law)
VIBROHEAP_DECLARE_PLUGIN(initial_profile, profile_file)

void register_initial_profiles(Registry& registry) {
  VIBROHEAP_CALL_PLUGIN(initial_profile, cone)
  VIBROHEAP_CALL_PLUGIN(initial_profile, crater)
  VIBROHEAP_CALL_PLUGIN(initial_profile, power_law)
  VIBROHEAP_CALL_PLUGIN(initial_profile, profile_file)
}

}  // namespace vibroheap
