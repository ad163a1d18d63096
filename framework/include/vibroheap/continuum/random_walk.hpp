#pragma once
// The energy-balance random walk of a sliding granular slice (thesis §6.3, (6.10)–(6.19)).
//
// In units of A (length) and 1/f (time), with Ê = sgn(v̂) v̂²/2 the signed kinetic energy per mass
// (6.11), (6.14) and v̂ = sgn(Ê)√(2|Ê|) (6.12):
//   (Γ/(2π)²) dÊ/dt̂ = Ω(t̂)·2πc − (μ − S·sgn v̂)·v̂                                   (6.15)
// Ω = ±1 switches every T̂_c = 1 (6.16): alternately, or at random from a seed. The NDT law is the
// average of the two terminal velocities, v̂± = ±2πc/(μ ∓ S) (6.18)–(6.19):
//   ⟨v̂⟩_NDT = (2πc/μ²)·S/(1 − (S/μ)²)                                                 (6.17)
// From rest with Ω = +1 the time to reach 0.9 v̂₊ has the closed form (v̂ dv̂/dt̂ = k(a − b v̂),
// k = (2π)²/Γ, a = 2πc, b = μ − S):
//   T̂₀.₉ = (Γ/(2π)²)·(2πc/(μ − S)²)·(ln 10 − 0.9)
// (Γ = 6, c = 0.068, μ = 0.45: 0.74, 1.46, 4.05, 36.4 at S = 0.1–0.4; the thesis quotes 0.72, 1.4,
// 4.0, 35.) Dimensional velocities are v = v̂·A·f = v̂·v_vib/(2π).

#include <cstdint>
#include <vector>

namespace vibroheap {

struct RandomWalkSlice {
  double gamma = 6.0;         // Γ
  double efficiency = 0.068;  // c
  double friction = 0.45;     // μ
  double slope = 0.2;         // S = |∇h|
  bool random_omega = false;  // false: Ω alternates +1, −1, +1, ... from +1; true: seeded ±1
  std::uint64_t seed = 1;
  int steps_per_cycle = 400;  // samples of v̂ per cycle in random_walk_velocity's trace (the integration is adaptive)

  double terminal_plus() const;   // v̂₊ (6.18)
  double terminal_minus() const;  // v̂₋ (6.19)
  double ndt_mean() const;        // (6.17)
  double rise_time_closed_form() const;  // T̂₀.₉ from rest with Ω = +1
};

// Integrated with Boost.Odeint's Dormand–Prince 5(4) with error control (tolerance 1e-10 absolute
// and relative per step), every integration ending where Ω switches; the mean integrates v̂ with the
// state. bench/random_walk_bench compares it with the fixed-step RK4 it replaced.
//
// v̂(t̂) sampled steps_per_cycle times a cycle from rest at t̂ = 0 to t̂ = cycles (Ω switching at integer t̂).
std::vector<double> random_walk_velocity(const RandomWalkSlice& s, int cycles);
// Time for v̂ to reach 0.9 v̂₊ from rest with Ω = +1 held, by integrating (6.15).
double random_walk_rise_time(const RandomWalkSlice& s);
// ⟨v̂⟩ over cycles [transient, transient + cycles).
double random_walk_mean_velocity(const RandomWalkSlice& s, int transient, int cycles);

}  // namespace vibroheap
