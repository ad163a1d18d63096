// Every transport-law plugins (NDT, χ-NDT, Roering1999, ...; issue 3), listed by hand (DESIGN §1). None is defined yet; each new plugin file ends with
// VIBROHEAP_PLUGIN(<kind>, <name>) and is declared and called here.
#include "vibroheap/app/plugins.hpp"

namespace vibroheap {

void register_transport_laws(Registry& registry) { (void)registry; }

}  // namespace vibroheap
