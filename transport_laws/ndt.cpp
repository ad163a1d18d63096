#include "ndt.hpp"

#include "law_registration.hpp"

namespace vibroheap {

VIBROHEAP_PLUGIN(transport_law, ndt) {
  Schema s;
  s.real("efficiency", "1", "c: energy conversion efficiency (3.6); experiments: 0.068 ± 0.014 (3.9)").defaults(0.068).greater_than(0);
  s.real("friction", "1", "μ: effective friction; the law diverges at S = μ (material 1: tan θ_c = 0.45)").defaults(0.45).greater_than(0);
  add_singular_margin(s);
  add_transport_law<Ndt>(
      registry,
      PluginInfo{.name = "ndt",
                 .summary = "NDT law (3.8): v̄ = (c v_vib/μ²) S/(1 − (S/μ)²), q = h v̄",
                 .doc = "v̄ = (c v_vib/μ²)·S/(1 − (S/μ)²), q = h·v̄, S = |∇h| (thesis 3.8). All layers fluidised;\n"
                        "energy balance of a sliding block driven by W = c·m·g·v_vib (3.4)–(3.6). v_vib comes from the\n"
                        "study's excitation. Small-slope limit: ∂h/∂t = U∇²(h²), U = c v_vib/(2μ²).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)});
}

}  // namespace vibroheap
