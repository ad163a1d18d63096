#include "linear_spring_dashpot.hpp"

#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/contact_loop.hpp"

namespace vibroheap {

VIBROHEAP_PLUGIN(contact_law, linear_spring_dashpot) {
  Schema s;
  s.real("normal_stiffness", "m g/d", "k^(n): normal spring constant (table 4.1: 1e4)").defaults(1e4).greater_than(0);
  s.real("stiffness_ratio", "1", "k^(t)/k^(n): tangential to normal spring (table 4.1: 2/7)").defaults(2.0 / 7.0).at_least(0);
  s.real("normal_damping", "m sqrt(g/d)", "η^(n): normal viscous constant, the same for every pair (table 4.1: 10, e = 0.8 for two d = 1 grains)")
      .defaults(10.0)
      .at_least(0);
  s.real("restitution", "1", "e: normal restitution of two d = 1 grains; sets η^(n) by (4.10)–(4.11) instead of normal_damping "
                            "(table 4.1: 0.8; appendix D varies it 0.7–0.9)")
      .unset_by_default()
      .greater_than(0)
      .at_most(1);
  s.real("friction", "1", "μ_m: microscopic Coulomb friction coefficient (table 4.1: 0.8)").defaults(0.8).at_least(0);
  registry.add<dem::ContactLaw>(
      PluginInfo{.name = "linear_spring_dashpot",
                 .summary = "thesis (4.1)–(4.7): linear spring k_n δ − η_n v_n, tangential spring k_t u, Coulomb cap μ_m|f_n|",
                 .doc = "f_n = Θ(δ)(k_n δ − η_n v_n) n (4.3); f_t = −k_t u with u the tangential displacement integrated\n"
                        "while |f_t| < μ_m|f_n| and kept on the tangent plane (4.5); in slip |f_t| = μ_m|f_n|, the spring\n"
                        "following the slip. Torque −(d_i/2) n × f_t (4.7). No tangential damping. Collision time\n"
                        "t_col = π/√(k/m* − (η/2m*)²), e = exp(−η t_col/2m*) with m* = m_i m_j/(m_i + m_j) ((4.10)–(4.11)\n"
                        "for m* = m/2). Units: d = m = g = 1 (largest grain). Equals LAMMPS `pair_style granular` with\n"
                        "`hooke k_n η_n tangential linear_history k_t 0 μ damping velocity`.",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check =
                     [](const ParameterSet& p, Diagnostics& out) {
                       if (p.has("restitution") && p.given("normal_damping")) {
                         Diagnostic d = value_problem(p, "restitution", "sets normal_damping by (4.10)–(4.11); give one of the two");
                         d.notes.push_back("normal_damping is given at " + p.where("normal_damping").str());
                         out.add(std::move(d));
                       }
                     }},
      Factory<dem::ContactLaw>([](const ParameterSet& p, const PluginContext&) {
        const double kn = p.real("normal_stiffness");
        // e is that of two d = 1 grains (m = 1 in 2D and 3D): effective mass 1/2, as in (4.10).
        const double eta = p.has("restitution") ? dem::LinearSpringDashpot::damping_for_restitution(kn, p.real("restitution"), 0.5)
                                                : p.real("normal_damping");
        return std::make_unique<dem::ContactKernel<dem::LinearSpringDashpot>>(
            dem::LinearSpringDashpot{kn, kn * p.real("stiffness_ratio"), eta, p.real("friction")});
      }));
}

}  // namespace vibroheap
