#pragma once
// sanchez2007 — spreading of a horizontally vibrated heap, Sánchez et al. 2007 (thesis (1.50))
//
//   ∂h/∂t = ∂ₓ(U ∂ₓh²)  ⇔  q = 2U h S,   U = A(2πf) α(Γ/μ)/(2μ)
//
// All layers fluidised, sliding block on a horizontally shaken plate; self-similar parabolic
// "granular droplet" solutions. α(Γ/μ) is tabulated in Sánchez et al. (2007), so U is given here
// directly. The small-slope NDT law is this equation with U = c v_vib/(2μ²).

#include <limits>

#include <array>
#include <string_view>

namespace vibroheap {

template <class P = double>
struct BasicSanchez2007 {
  static constexpr bool kDepthWeighted = true;
  static constexpr std::array<std::string_view, 1> kParameters{"speed"};
  template <class Q>
  using Rebind = BasicSanchez2007<Q>;
  P speed{0.01};  // U [m/s]

  template <class T>
  T velocity(const T& slope, double) const {
    return 2.0 * T(speed) * slope;
  }
  double critical_slope() const { return std::numeric_limits<double>::infinity(); }
};
using Sanchez2007 = BasicSanchez2007<double>;

}  // namespace vibroheap
