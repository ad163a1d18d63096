#include "hertz_mindlin.hpp"

#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/contact_loop.hpp"

namespace vibroheap {

VIBROHEAP_PLUGIN(contact_law, hertz_mindlin) {
  Schema s;
  s.real("youngs_modulus", "m g/d^2",
         "E: Young's modulus in DEM units (m g/d² = 9.8 Pa for the thesis's grains; the default is soft, like k_n = 1e4)")
      .defaults(2e5)
      .greater_than(0);
  s.real("poisson_ratio", "1", "ν").defaults(0.3).at_least(0).less_than(0.5);
  s.real("restitution", "1", "e: normal coefficient of restitution that sets the viscous damping").defaults(0.8).greater_than(0).at_most(1);
  s.real("friction", "1", "μ: Coulomb friction coefficient").defaults(0.8).at_least(0);
  s.real("impact_velocity", "sqrt(g d)", "impact speed used for the pre-run collision-time check (t_col ∝ v^(-1/5))")
      .defaults(1.0)
      .greater_than(0);
  registry.add<dem::ContactLaw>(
      PluginInfo{.name = "hertz_mindlin",
                 .summary = "Hertz normal + Mindlin tangential stiffness, damping from a restitution coefficient, Coulomb cap",
                 .doc = "E* = E/(2(1−ν²)), G* = E/(4(2−ν)(1+ν)), S_n = 2E*√(R*δ), S_t = 8G*√(R*δ).\n"
                        "f_n = (4/3)E*√R* δ^{3/2} − 2√(5/6) β √(S_n m*) v_n; f_t = −S_t u − 2√(5/6) β √(S_t m*) v_t, capped at\n"
                        "μ|f_n|, with β = −ln e/√(ln²e + π²) (Tsuji et al. 1992; the LIGGGHTS/LAMMPS hertz/mindlin form).\n"
                        "u is the integrated tangential displacement kept on the tangent plane. Elastic impact at v:\n"
                        "t_c = 2.94 (m*/k)^{2/5} v^{-1/5} with k = (4/3)E*√R*.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<dem::ContactLaw>([](const ParameterSet& p, const PluginContext&) {
        return std::make_unique<dem::ContactKernel<dem::HertzMindlin>>(dem::HertzMindlin::from_material(
            p.real("youngs_modulus"), p.real("poisson_ratio"), p.real("restitution"), p.real("friction"),
            p.real("impact_velocity")));
      }));
}

}  // namespace vibroheap
