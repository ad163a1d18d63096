#include "roering1999.hpp"

#include "law_registration.hpp"

namespace vibroheap {

VIBROHEAP_PLUGIN(transport_law, roering1999) {
  Schema s;
  s.real("diffusivity", "mm^2/s", "K_d: transport coefficient (thesis fig 6.4 fit: 1.0e3 mm²/s)").defaults(1.0e3).greater_than(0);
  s.real("critical_slope", "1", "S_c: slope where the flux diverges (fig 6.4 fit: 0.38; Roering et al. 2001: 0.56)").defaults(0.38).greater_than(0);
  add_singular_margin(s);
  add_transport_law<Roering1999>(
      registry,
      PluginInfo{.name = "roering1999",
                 .summary = "Roering et al. 1999 (1.54): q = K_d S/(1 − (S/S_c)²), independent of h",
                 .doc = "q = K_d·S/(1 − (S/S_c)²) (thesis 1.54; Roering, Kirchner & Dietrich 1999, WRR 35, 853).\n"
                        "Energy equipartition of a constant-thickness sliding block; q does not depend on h. v_vib does not\n"
                        "enter; the fluidisation threshold Γ_c of the study still switches transport off.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)});
}

}  // namespace vibroheap
