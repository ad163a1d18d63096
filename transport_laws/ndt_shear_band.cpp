#include "ndt_shear_band.hpp"

#include "law_registration.hpp"

namespace vibroheap {

VIBROHEAP_PLUGIN(transport_law, ndt_shear_band) {
  Schema s;
  s.real("surface_efficiency", "1", "c₀: surface energy conversion efficiency (fig 6.1: 0.12)").defaults(0.12).greater_than(0);
  s.real("friction", "1", "μ: effective friction; the law diverges at S = μ").defaults(0.45).greater_than(0);
  s.real("shear_band", "1", "a: shear-band thickness per height and slope, h_s/h = aS (5.6); fig 6.1: 3.6").defaults(3.6).greater_than(0);
  add_singular_margin(s);
  add_transport_law<NdtShearBand>(
      registry,
      PluginInfo{.name = "ndt_shear_band",
                 .summary = "χ-NDT law (6.1)–(6.2): NDT times χ(S) = aS(1 − e^{−1/(aS)}) for the shear band",
                 .doc = "v̄ = χ(S)·(c₀ v_vib/μ²)·S/(1 − (S/μ)²), χ(S) = aS(1 − e^{−1/(aS)}), q = h·v̄ (thesis 6.1–6.2, 6.6).\n"
                        "The depth average of the exponential velocity profile (5.5) with h_s/h = aS (5.6).\n"
                        "Fig 6.1: μ = 0.45, c₀ = 0.12, a = 3.6. For aS ≪ 1, q ≈ a h S²·c₀v_vib/μ² (flat parts freeze).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)});
}

}  // namespace vibroheap
