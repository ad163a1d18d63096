// Every analysis plugin of this folder: one line each. A new plugin is its own file(s) plus its
// line here; tests/unit/registry_contract_test.cpp names the line a defined plugin is missing.
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {

void register_analyses(Registry& registry) {
  VIBROHEAP_REGISTER(analysis, profile_analysis);
}

}  // namespace vibroheap
