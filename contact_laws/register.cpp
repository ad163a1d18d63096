// Every contact-law plugin (DEM pair forces), listed by hand (DESIGN §1);
// tests/unit/registry_contract_test.cpp checks that each VIBROHEAP_PLUGIN(contact_law, ...) appears here.
#include "vibroheap/app/plugins.hpp"

namespace vibroheap {

VIBROHEAP_DECLARE_PLUGIN(contact_law, hertz_mindlin)
VIBROHEAP_DECLARE_PLUGIN(contact_law, linear_spring_dashpot)

void register_contact_laws(Registry& registry) {
  VIBROHEAP_CALL_PLUGIN(contact_law, hertz_mindlin)
  VIBROHEAP_CALL_PLUGIN(contact_law, linear_spring_dashpot)
}

}  // namespace vibroheap
