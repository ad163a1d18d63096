#include "ndt_surface.hpp"

#include "law_registration.hpp"

namespace vibroheap {

VIBROHEAP_PLUGIN(transport_law, ndt_surface) {
  Schema s;
  s.real("surface_efficiency", "1", "c₀: surface energy conversion efficiency; experiments 0.11 ± 0.022 (3.11)").defaults(0.11).greater_than(0);
  s.real("friction", "1", "μ: effective friction; the law diverges at S = μ").defaults(0.45).greater_than(0);
  s.real("depth_average_ratio", "1", "v̄/v_t0 used for the flux; c₀ ≈ 2c (3.12) gives 0.5").defaults(0.5).greater_than(0).at_most(1);
  add_singular_margin(s);
  add_transport_law<NdtSurface>(
      registry,
      PluginInfo{.name = "ndt_surface",
                 .summary = "NDT law for the surface velocity (3.10): v_t0 = (c₀ v_vib/μ²) S/(1 − (S/μ)²)",
                 .doc = "v_t0 = (c₀ v_vib/μ²)·S/(1 − (S/μ)²) (thesis 3.10), the velocity of the surface grains measured by\n"
                        "profile pattern matching. As a transport law the flux is q = h·r·v_t0 with r = v̄/v_t0 ≈ 1/2 (3.12).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)});
}

}  // namespace vibroheap
