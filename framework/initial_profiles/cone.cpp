// cone — h = h_R + S₀(R − r): a heap at a given slope, e.g. the angle of repose
#include <cmath>

#include "vibroheap/continuum/initial_profile.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap {
namespace {
class Cone final : public InitialProfile {
 public:
  explicit Cone(double slope) : slope_(slope) {}
  double height(double r, const ProfileFrame& f) const override {
    return f.edge_height + slope_ * std::max(f.radius - std::abs(r), 0.0);
  }

 private:
  double slope_;
};
}  // namespace

VIBROHEAP_PLUGIN(initial_profile, cone) {
  Schema s;
  s.real("slope", "1", "S₀ = tan θ: slope of the flanks (angle of repose: tan θ_c = 0.36 in 2D, 0.39 in 3D DEM, 0.45 material 1)")
      .defaults(0.36).greater_than(0);
  registry.add<InitialProfile>(
      PluginInfo{.name = "cone",
                 .summary = "a cone (or planar wedge) h = h_R + S₀(R − r)",
                 .doc = "h(r) = h_R + S₀(R − r). A cone at the angle of repose has S₀ = μ: the transport laws are singular\n"
                        "there and the solver relaxes it through their C¹ continuation (transport_law singular_margin).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<InitialProfile>([](const ParameterSet& p, const PluginContext&) {
        return std::make_unique<Cone>(p.real("slope"));
      }));
}

}  // namespace vibroheap
