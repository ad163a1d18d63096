// crater — a bowl with a raised rim in a flat granular layer (thesis §6.4, crater relaxation)
#include <cmath>

#include "vibroheap/continuum/initial_profile.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap {
namespace {
class Crater final : public InitialProfile {
 public:
  Crater(double level, double diameter, double depth, double rim, double rim_width)
      : level_(level), radius_(diameter / 2), depth_(depth), rim_(rim), rim_width_(rim_width) {}
  double height(double r, const ProfileFrame&) const override { return level_ + crater_relief(r, radius_, depth_, rim_, rim_width_); }

 private:
  double level_, radius_, depth_, rim_, rim_width_;
};
}  // namespace

VIBROHEAP_PLUGIN(initial_profile, crater) {
  Schema s;
  s.real("level", "mm", "height of the surrounding flat surface").defaults(20.0).greater_than(0);
  s.real("diameter", "mm", "D_cra: rim-to-rim diameter").defaults(40.0).greater_than(0);
  s.real("depth", "mm", "H_cra: depth of the bowl below the level (depth/diameter ≈ 0.1 for fresh craters)").defaults(4.0).greater_than(0);
  s.real("rim_height", "mm", "height of the rim crest above the level").defaults(1.0).at_least(0);
  s.real("rim_width", "mm", "1/e half-width of the Gaussian rim").defaults(4.0).greater_than(0);
  registry.add<InitialProfile>(
      PluginInfo{.name = "crater",
                 .summary = "a parabolic bowl with a Gaussian rim in a flat layer (crater relaxation, §6.4)",
                 .doc = "h(r) = level − H(1 − (2r/D)²)₊ + rim·exp(−((r − D/2)/w)²). Axisymmetric geometry gives a circular\n"
                        "crater; the bowl's largest slope is 4H/D at the rim.",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check =
                     [](const ParameterSet& p, Diagnostics& out) {
                       if (p.si("depth") >= p.si("level"))
                         out.add(value_problem(p, "depth", "must be less than level = " + value_str(p.values().at("level")) +
                                                               " mm: the bowl would cut through the layer"));
                     }},
      Factory<InitialProfile>([](const ParameterSet& p, const PluginContext&) {
        return std::make_unique<Crater>(p.si("level"), p.si("diameter"), p.si("depth"),
                                        p.si("rim_height"), p.si("rim_width"));
      }));
}

}  // namespace vibroheap
