#pragma once
// ndt_surface — the NDT law written for the surface velocity (thesis (3.10))
//
//   v_t0 = (c₀ v_vib/μ²) · S/(1 − (S/μ)²),   q = h · r · v_t0
//
// c₀: surface energy conversion efficiency, 0.11 ± 0.022 (3.11). The flux needs the depth average,
// v̄ = r v_t0; the thesis finds c₀ ≈ 2c (3.12), i.e. r ≈ 1/2, the default.

#include "ndt.hpp"

#include <array>
#include <string_view>

namespace vibroheap {

template <class P = double>
struct BasicNdtSurface {
  static constexpr bool kDepthWeighted = true;
  static constexpr std::array<std::string_view, 3> kParameters{"surface_efficiency", "friction", "depth_average_ratio"};
  template <class Q>
  using Rebind = BasicNdtSurface<Q>;
  P surface_efficiency{0.11};  // c₀
  P friction{0.45};            // μ
  P depth_average_ratio{0.5};  // v̄/v_t0

  // (3.10) is (3.8) with c₀ for c: the surface grains move as NDT's mean.
  template <class T>
  static T surface_velocity(const T& slope, const T& c0, const T& mu, double v_vib) {
    return Ndt::mean_velocity(slope, c0, mu, v_vib);
  }
  template <class T>
  T velocity(const T& slope, double v_vib) const {
    return T(depth_average_ratio) * surface_velocity(slope, T(surface_efficiency), T(friction), v_vib);
  }
  double critical_slope() const { return friction; }
};
using NdtSurface = BasicNdtSurface<double>;

}  // namespace vibroheap
