// Every initial-terrain plugin of this folder: one line each (the terrain solver's shapes,
// docs/terrain.md). A new plugin is its own file(s) plus its line here.
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {

void register_initial_terrains(Registry& registry) {
  VIBROHEAP_REGISTER(initial_terrain, cone);
  VIBROHEAP_REGISTER(initial_terrain, crater_on_slope);
  VIBROHEAP_REGISTER(initial_terrain, grid_file);
  VIBROHEAP_REGISTER(initial_terrain, ridge);
}

}  // namespace vibroheap
