#include "linear_diffusion.hpp"

#include "law_registration.hpp"

namespace vibroheap {

VIBROHEAP_PLUGIN(transport_law, linear_diffusion) {
  Schema s;
  s.real("diffusivity", "mm^2/s", "K: hillslope diffusivity").defaults(1.0e3).greater_than(0);
  add_transport_law<LinearDiffusion>(
      registry,
      PluginInfo{.name = "linear_diffusion",
                 .summary = "linear hillslope diffusion: q = K S",
                 .doc = "q = K·S, the linear (Fickian) limit of the Roering law; ∂h/∂t = K∇²h. The law of most crater\n"
                        "degradation models (Fassett & Thomson 2014).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)});
}

}  // namespace vibroheap
