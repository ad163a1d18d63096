#pragma once
// linear_diffusion — classical hillslope (Culling) diffusion: q = K S
//
// The small-slope limit of roering1999 and the law of most crater-degradation models
// (Fassett & Thomson 2014). K is a diffusivity (m²/s); the flux does not depend on h.

#include <limits>

namespace vibroheap {

struct LinearDiffusion {
  static constexpr bool kDepthWeighted = false;
  double diffusivity = 1.0e-3;  // K [m²/s]

  template <class T>
  T velocity(const T& slope, double) const {
    return diffusivity * slope;
  }
  double critical_slope() const { return std::numeric_limits<double>::infinity(); }
};

}  // namespace vibroheap
