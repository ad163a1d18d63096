#pragma once
// Initial terrains for the terrain solver (plugins of kind `initial_terrain`, framework/initial_terrains/):
// a surface on its raster, with the bedrock below it (the mobile layer is z − b).
#include <vector>

#include "vibroheap/core/parameters.hpp"
#include "vibroheap/terrain/raster.hpp"

namespace vibroheap {

struct TerrainState {
  Raster surface;               // z [m] on its grid (spacing and corner in m), nodata cells invalid
  std::vector<double> bedrock;  // b [m], one per cell
};

class InitialTerrain {
 public:
  static constexpr PluginKind kKind = PluginKind::kInitialTerrain;
  virtual ~InitialTerrain() = default;
  virtual TerrainState make() const = 0;
};

// The grid every synthetic terrain declares: `width` (x), `length` (y), `cell_size`, and the mobile
// `layer` over the bedrock; and the raster they describe (centres at (i + ½)dx, (j + ½)dy).
void add_terrain_grid(Schema& s, double width_mm, double length_mm, double cell_mm, double layer_mm);
Raster terrain_grid(const ParameterSet& p);

}  // namespace vibroheap
