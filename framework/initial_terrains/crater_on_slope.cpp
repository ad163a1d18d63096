// crater_on_slope — a crater (bowl and rim) in a mobile layer on a plane hillside (§6.4 on a slope).
#include <algorithm>
#include <cmath>

#include "synthetic.hpp"
#include "vibroheap/continuum/initial_profile.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap {

using terrain_shapes::synthetic;

VIBROHEAP_PLUGIN(initial_terrain, crater_on_slope) {
  Schema s;
  add_terrain_grid(s, 120.0, 120.0, 1.0, 10.0);
  s.real("slope_angle", "deg", "the hillside's dip, downhill towards +x (the issue's 20°)").defaults(20.0).at_least(0).less_than(89);
  s.real("diameter", "mm", "D_cra: rim-to-rim diameter").defaults(40.0).greater_than(0);
  s.real("depth", "mm", "H_cra: the bowl's depth below the undisturbed surface").defaults(4.0).greater_than(0);
  s.real("rim_height", "mm", "the rim crest above the undisturbed surface").defaults(1.0).at_least(0);
  s.real("rim_width", "mm", "1/e half-width of the Gaussian rim").defaults(4.0).greater_than(0);
  s.real("centre_x", "mm", "the crater's centre (unset: the middle)").unset_by_default();
  s.real("centre_y", "mm", "the crater's centre (unset: the middle)").unset_by_default();
  registry.add<InitialTerrain>(
      PluginInfo{.name = "crater_on_slope",
                 .summary = "a crater (bowl and rim, as initial_profile/crater) in a layer on a plane hillside",
                 .doc = "b = tan θ·(W − x) (downhill towards +x), h = layer − H(1 − (2r/D)²)₊ + rim·exp(−((r − D/2)/w)²)\n"
                        "around the centre: a crater of §6.4 on a slope, whose rim and floor relax asymmetrically.",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check =
                     [](const ParameterSet& p, Diagnostics& out) {
                       if (p.si("depth") >= p.si("layer"))
                         out.add(value_problem(p, "depth", "must be less than layer = " + p.shown("layer") + ": the bowl would cut the bedrock"));
                     }},
      Factory<InitialTerrain>([](const ParameterSet& p, const PluginContext&) {
        const double W = p.si("width"), tan_slope = std::tan(p.si("slope_angle"));
        const double cx = p.has("centre_x") ? p.si("centre_x") : W / 2, cy = p.has("centre_y") ? p.si("centre_y") : p.si("length") / 2;
        const double layer = p.si("layer"), radius = p.si("diameter") / 2, depth = p.si("depth"), rim = p.si("rim_height"),
                     rim_width = p.si("rim_width");
        return synthetic(p, [=](double x, double y) {
          return std::pair{tan_slope * (W - x), layer + crater_relief(std::hypot(x - cx, y - cy), radius, depth, rim, rim_width)};
        });
      }));
}

}  // namespace vibroheap
