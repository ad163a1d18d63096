#pragma once
// linear_diffusion — classical hillslope (Culling) diffusion: q = K S
//
// The small-slope limit of roering1999 and the law of most crater-degradation models
// (Fassett & Thomson 2014). K is a diffusivity (m²/s); the flux does not depend on h.

#include <limits>

#include <array>
#include <string_view>

namespace vibroheap {

template <class P = double>
struct BasicLinearDiffusion {
  static constexpr bool kDepthWeighted = false;
  static constexpr std::array<std::string_view, 1> kParameters{"diffusivity"};
  template <class Q>
  using Rebind = BasicLinearDiffusion<Q>;
  P diffusivity{1.0e-3};  // K [m²/s]

  template <class T>
  T velocity(const T& slope, double) const {
    return T(diffusivity) * slope;
  }
  double critical_slope() const { return std::numeric_limits<double>::infinity(); }
};
using LinearDiffusion = BasicLinearDiffusion<double>;

}  // namespace vibroheap
