// cone — a heap on flat bedrock, centred on the raster: the axisymmetric heaps of §3 on the terrain grid.
#include <algorithm>
#include <cmath>

#include "synthetic.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap {

using terrain_shapes::synthetic;

VIBROHEAP_PLUGIN(initial_terrain, cone) {
  Schema s;
  add_terrain_grid(s, 100.0, 100.0, 1.0, 1.0);
  s.real("height", "mm", "the apex above the layer").defaults(10.0).greater_than(0);
  s.real("radius", "mm", "the base radius (the flank's slope is height/radius)").defaults(40.0).greater_than(0);
  s.real("exponent", "1", "h − layer ∝ 1 − (r/R)^n (1: a straight cone; 1.6: the power-law heap of fig 3.7)").defaults(1.0).greater_than(0);
  registry.add<InitialTerrain>(
      PluginInfo{.name = "cone",
                 .summary = "a heap h = layer + H(1 − (r/R)^n)₊ on flat bedrock, centred on the raster",
                 .doc = "The axisymmetric heaps of initial_profile/cone and power_law on the raster: the terrain solver's\n"
                        "cross-check against the axisymmetric solver.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<InitialTerrain>([](const ParameterSet& p, const PluginContext&) {
        const double cx = p.si("width") / 2, cy = p.si("length") / 2, H = p.si("height"), R = p.si("radius"), n = p.real("exponent"),
                     layer = p.si("layer");
        return synthetic(p, [=](double x, double y) {
          const double r = std::hypot(x - cx, y - cy);
          return std::pair{0.0, layer + (r < R ? H * (1 - std::pow(r / R, n)) : 0.0)};
        });
      }));
}

}  // namespace vibroheap
