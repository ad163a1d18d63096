// Every analysis plugin, listed by hand (DESIGN §1).
#include "vibroheap/app/plugins.hpp"

namespace vibroheap {

VIBROHEAP_DECLARE_PLUGIN(analysis, profile_analysis)

void register_analyses(Registry& registry) { VIBROHEAP_CALL_PLUGIN(analysis, profile_analysis) }

}  // namespace vibroheap
