// Every fitting-model plugins (Ceres; issue 5), listed by hand (DESIGN §1). None is defined yet; each new plugin file ends with
// VIBROHEAP_PLUGIN(<kind>, <name>) and is declared and called here.
#include "vibroheap/app/plugins.hpp"

namespace vibroheap {

void register_fitting_models(Registry& registry) { (void)registry; }

}  // namespace vibroheap
