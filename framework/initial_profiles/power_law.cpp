// power_law — h = h_R + (h₀ − h_R)(1 − (r/R)^n): the thesis's fit to the initial heap (fig 3.7, n = 1.6)
#include <cmath>

#include "vibroheap/continuum/initial_profile.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap {
namespace {
class PowerLaw final : public InitialProfile {
 public:
  PowerLaw(double peak, double exponent) : peak_(peak), exponent_(exponent) {}
  double height(double r, const ProfileFrame& f) const override {
    const double x = std::min(std::abs(r) / f.radius, 1.0);
    return f.edge_height + (peak_ - f.edge_height) * (1 - std::pow(x, exponent_));
  }

 private:
  double peak_, exponent_;
};
}  // namespace

VIBROHEAP_PLUGIN(initial_profile, power_law) {
  Schema s;
  s.real("peak_height", "mm", "h₀ = h(0): height at the centre (fig 3.7: 10 mm)").defaults(10.0).greater_than(0);
  s.real("exponent", "1", "n in h − h_R ∝ R^n − r^n (fig 3.7: 1.6)").defaults(1.6).greater_than(0);
  registry.add<InitialProfile>(
      PluginInfo{.name = "power_law",
                 .summary = "h − h_R ∝ R^n − r^n with h(0) = h₀: the thesis's initial heap (fig 3.7, n = 1.6)",
                 .doc = "h(r) = h_R + (h₀ − h_R)(1 − (r/R)^n). With n = 1.6, h₀ = 10 mm, h_R = 1 mm, R = 40 mm it is the\n"
                        "approximation of the measured initial heap in thesis fig 3.7; the largest slope, at r = R, is\n"
                        "n(h₀ − h_R)/R = 0.36.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<InitialProfile>([](const ParameterSet& p, const PluginContext&) {
        return std::make_unique<PowerLaw>(p.si("peak_height"), p.real("exponent"));
      }));
}

}  // namespace vibroheap
