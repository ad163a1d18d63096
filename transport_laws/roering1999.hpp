#pragma once
// roering1999 — the nonlinear hillslope flux law of Roering, Kirchner & Dietrich (1999) (thesis (1.54))
//
//   q = K_d S / (1 − (S/S_c)²)
//
// K_d: transport coefficient (a diffusivity, m²/s); S_c: critical slope where q diverges (not
// necessarily tan θ_c). Independent of the layer thickness: a constant-thickness shear band.
// Roering et al. (2001) acoustic experiments: K_d = 0.77 g cm⁻¹ s⁻¹ (mass flux), S_c = 0.56;
// thesis fig 6.4 fit to NDT steady flows: K_d = 1.0×10³ mm²/s, S_c = 0.38.

#include <array>
#include <string_view>

namespace vibroheap {

template <class P = double>
struct BasicRoering1999 {
  static constexpr bool kDepthWeighted = false;
  static constexpr std::array<std::string_view, 2> kParameters{"diffusivity", "critical_slope"};
  template <class Q>
  using Rebind = BasicRoering1999<Q>;
  P diffusivity{1.0e-3};  // K_d [m²/s]
  P critical{0.38};       // S_c

  template <class T>
  static T flux(const T& slope, const T& kd, const T& sc) {
    const T s = slope / sc;
    return kd * slope / (1.0 - s * s);
  }
  template <class T>
  T velocity(const T& slope, double) const {
    return flux(slope, T(diffusivity), T(critical));
  }
  double critical_slope() const { return critical; }
};
using Roering1999 = BasicRoering1999<double>;

}  // namespace vibroheap
