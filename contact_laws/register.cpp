// Every contact-law plugins (DEM normal/tangential force laws; linear_spring_dashpot and hertz_mindlin arrive with the DEM engine, issue 6), listed by hand (DESIGN §1). None is defined yet; each new plugin file ends with
// VIBROHEAP_PLUGIN(<kind>, <name>) and is declared and called here.
#include "vibroheap/app/plugins.hpp"

namespace vibroheap {

void register_contact_laws(Registry& registry) { (void)registry; }

}  // namespace vibroheap
