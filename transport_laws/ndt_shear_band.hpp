#pragma once
// ndt_shear_band — the χ-NDT law: NDT with the height-proportional shear band (thesis (6.1)–(6.2))
//
//   v̄ = χ(S) (c₀ v_vib/μ²) · S/(1 − (S/μ)²),   χ(S) = aS (1 − e^{−1/(aS)}),   q = h v̄
//
// From integrating the exponential velocity profile v_t0 e^{−z'/h_s} (5.5) over the depth with
// h_s/h = aS (5.6). Fig 6.1: μ = 0.45, c₀ = 0.12, a = 3.6. χ → 1 for aS ≫ 1 (all layers move) and
// χ ≈ aS for aS ≪ 1, so flat regions freeze (q ∝ S²): a doubly degenerate equation.

#include <cmath>

#include "ndt.hpp"

#include <array>
#include <string_view>

namespace vibroheap {

template <class P = double>
struct BasicNdtShearBand {
  static constexpr bool kDepthWeighted = true;
  static constexpr std::array<std::string_view, 3> kParameters{"surface_efficiency", "friction", "shear_band"};
  template <class Q>
  using Rebind = BasicNdtShearBand<Q>;
  P surface_efficiency{0.12};  // c₀
  P friction{0.45};            // μ
  P shear_band{3.6};           // a

  template <class T>
  static T chi(const T& slope, const T& a) {
    const T x = a * slope;
    // −expm1 keeps 1 − e^{−1/x} accurate for x ≫ 1; for x → 0, e^{−1/x} underflows and χ = x.
    if (x < 1e-3) return x;
    using std::expm1;
    return -x * expm1(-1.0 / x);
  }
  // (6.1): χ(aS) times NDT's law with the surface efficiency c₀.
  template <class T>
  static T mean_velocity(const T& slope, const T& c0, const T& mu, const T& a, double v_vib) {
    return chi(slope, a) * Ndt::mean_velocity(slope, c0, mu, v_vib);
  }
  template <class T>
  T velocity(const T& slope, double v_vib) const {
    return mean_velocity(slope, T(surface_efficiency), T(friction), T(shear_band), v_vib);
  }
  double critical_slope() const { return friction; }
};
using NdtShearBand = BasicNdtShearBand<double>;

}  // namespace vibroheap
