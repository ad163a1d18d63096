#include "sanchez2007.hpp"

#include "law_registration.hpp"

namespace vibroheap {

VIBROHEAP_PLUGIN(transport_law, sanchez2007) {
  Schema s;
  s.real("speed", "mm/s", "U = A(2πf) α(Γ/μ)/(2μ) of (1.50)").defaults(10.0).greater_than(0);
  add_transport_law<Sanchez2007>(
      registry,
      PluginInfo{.name = "sanchez2007",
                 .summary = "Sánchez et al. 2007 (1.50): ∂h/∂t = ∂ₓ(U ∂ₓh²), i.e. q = 2U h S",
                 .doc = "q = 2U·h·S, the porous-medium equation ∂h/∂t = ∇·(U∇h²) of a horizontally vibrated heap (thesis 1.50;\n"
                        "Sánchez, Raynaud, Lanuza, Andreotti, Clément & Aranson, PRE 76, 060301, 2007). Self-similar\n"
                        "Barenblatt solutions. U = A(2πf)α(Γ/μ)/(2μ) is given directly.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)});
}

}  // namespace vibroheap
