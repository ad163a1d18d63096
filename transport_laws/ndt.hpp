#pragma once
// ndt — the nonlinear diffusion transport law (thesis (3.8), Tsuji, Otsuki & Katsuragi 2018)
//
//   v̄ = (c v_vib/μ²) · S/(1 − (S/μ)²),   q = h v̄,   S = |∇h|
//
// c: energy conversion efficiency from vertical vibration to horizontal transport (0.068 ± 0.014
// in the experiments, (3.9)); μ: effective friction (tan θ_c = 0.45 for material 1). Assumes all
// layers fluidised (Γ > Γ_c, (3.7)) and the sliding-block energy balance (3.4)–(3.6); diverges at
// S = μ. For S ≪ μ it is the porous-medium equation ∂h/∂t = U∇²(h²), U = c v_vib/(2μ²).

#include <array>
#include <string_view>

namespace vibroheap {

template <class P = double>
struct BasicNdt {
  static constexpr bool kDepthWeighted = true;
  static constexpr std::array<std::string_view, 2> kParameters{"efficiency", "friction"};
  template <class Q>
  using Rebind = BasicNdt<Q>;
  P efficiency{0.068};  // c
  P friction{0.45};     // μ

  template <class T>
  static T mean_velocity(const T& slope, const T& c, const T& mu, double v_vib) {
    const T s = slope / mu;
    return c * v_vib / (mu * mu) * slope / (1.0 - s * s);
  }
  template <class T>
  T velocity(const T& slope, double v_vib) const {
    return mean_velocity(slope, T(efficiency), T(friction), v_vib);
  }
  double critical_slope() const { return friction; }
};
using Ndt = BasicNdt<double>;

}  // namespace vibroheap
