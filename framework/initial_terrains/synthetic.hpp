#pragma once
// The synthetic initial terrains' shared part (crater_on_slope, cone, ridge): a surface z = b + h
// over a bedrock b, sampled at the cell centres of the grid add_terrain_grid declares.
#include <cmath>
#include <memory>
#include <utility>

#include "vibroheap/terrain/initial_terrain.hpp"

namespace vibroheap::terrain_shapes {

// `surface(x, y)` gives {b, h} at a cell centre [m].
template <class Surface>
class Synthetic final : public InitialTerrain {
 public:
  Synthetic(ParameterSet p, Surface surface) : p_(std::move(p)), surface_(std::move(surface)) {}
  TerrainState make() const override {
    TerrainState s{terrain_grid(p_), {}};
    Raster& r = s.surface;
    s.bedrock.resize(r.z.size());
    for (int j = 0; j < r.ny; ++j)
      for (int i = 0; i < r.nx; ++i) {
        const std::size_t c = std::size_t(j) * std::size_t(r.nx) + std::size_t(i);
        const auto [bed, height] = surface_((i + 0.5) * r.dx, (j + 0.5) * r.dy);
        s.bedrock[c] = bed;
        r.z[c] = bed + height;
      }
    return s;
  }

 private:
  ParameterSet p_;
  Surface surface_;
};

template <class Surface>
std::unique_ptr<InitialTerrain> synthetic(const ParameterSet& p, Surface surface) {
  return std::make_unique<Synthetic<Surface>>(p, std::move(surface));
}

}  // namespace vibroheap::terrain_shapes
