// ridge — a straight ridge with planar flanks on flat bedrock: a hillslope crest (Roering et al. 1999).
#include <algorithm>
#include <cmath>

#include "synthetic.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap {

using terrain_shapes::synthetic;

VIBROHEAP_PLUGIN(initial_terrain, ridge) {
  Schema s;
  add_terrain_grid(s, 200.0, 50.0, 1.0, 1.0);
  s.real("height", "mm", "the crest above the layer").defaults(20.0).greater_than(0);
  s.real("half_width", "mm", "from the crest (x = width/2, along y) to the foot of each flank").defaults(60.0).greater_than(0);
  registry.add<InitialTerrain>(
      PluginInfo{.name = "ridge",
                 .summary = "a straight ridge along y with planar flanks of slope height/half_width, on flat bedrock",
                 .doc = "h = layer + H(1 − |x − W/2|/L)₊: a hillslope crest whose relaxation compares the laws (Roering et al.\n"
                        "1999: curved crests under a nonlinear law, fig 1.11).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<InitialTerrain>([](const ParameterSet& p, const PluginContext&) {
        const double cx = p.si("width") / 2, H = p.si("height"), L = p.si("half_width"), layer = p.si("layer");
        return synthetic(p, [=](double x, double) { return std::pair{0.0, layer + H * std::max(0.0, 1 - std::abs(x - cx) / L)}; });
      }));
}

}  // namespace vibroheap
