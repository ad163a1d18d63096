#pragma once
// Steady NDT heap flow under a constant flux q per unit width (thesis §6.2, (6.7)–(6.9), App. E).
//
// In a planar channel fed at x = 0 and open at x = R (Roering et al.'s box), q is the same at
// every position, so h = q/v̄(S) (6.7) fixes the local slope; with K = c v_vib/μ² the inverse law is
//   S(h) = (μ²/2q)(√(K²h² + 4q²/μ²) − Kh),   S(0) = μ,
// and the distance from the outlet to the point of height h is
//   X(h) = G(h) − G(h_b),  G(h) = [K h²/2 + (h/2)√(K²h² + a²) + (a²/2K) asinh(Kh/a)]/(2q),  a = 2q/μ.
// With h_b = 0, r = R − X(h) is the thesis's (6.8)/(E.10): its logarithm is −asinh(Kh/a) because
// ln[(−h + √(B² + h²))/B] = −asinh(h/B), B = 2qμ/(c v_vib). The thesis imposes h(R) = 0 on the
// outlet; the research note's closed form (continuum.md §4 check 4) is the same with h(R) = h_b,
// which is what the time-dependent solver imposes on the edge face (mirrored ghost). Both are
// planar: in axisymmetric geometry a central source gives q ∝ 1/r, not a constant.

#include "vibroheap/continuum/transport_law.hpp"

namespace vibroheap {

struct SteadyNdtFlow {
  double flux = 1e-4;          // q [m²/s] per unit width
  double efficiency = 0.068;   // c
  double friction = 0.45;      // μ
  double vibration_velocity = 0.047;  // v_vib [m/s]
  double outlet_height = 0.0;  // h_b [m]

  double transport_coefficient() const { return efficiency * vibration_velocity / (friction * friction); }  // K
  double slope(double h) const;                     // S(h)
  double distance_from_outlet(double h) const;      // X(h) [m]
  double height(double distance_from_outlet) const; // X⁻¹ [m]
  // Thesis (E.10) verbatim, for h_b = 0: r = ξ(h) in a system of size R.
  double thesis_position(double h, double radius) const;
  // S = (h(0) − h(R))/R for a system of size R (fig 6.4(b)).
  double global_slope(double radius) const;
};

// The same steady planar flow for any transport law: q is the same at every position, so the local
// slope S(h) is where the law carries q at depth h, q(h, S) = q (Boost.Math's TOMS 748 on the law
// itself, without the solver's continuation beyond S*), and the height grows from the outlet as
// dh/dX = S(h) (Boost.Odeint's controlled Dormand–Prince 5(4), tolerance 1e-12). For NDT it is
// SteadyNdtFlow's closed form (SteadyProfile.AnyLawsSteadyFlowIsTheClosedForm); for a law
// that does not depend on h (Roering1999), S is one constant. Throws Error(kPhysics) where the law
// cannot carry q: a depth-weighted law without a critical slope at h = 0, or no slope carrying q.
struct SteadyLawFlow {
  const TransportModel& law;
  double flux = 1e-4;                 // q [m²/s] per unit width
  double vibration_velocity = 0.047;  // v_vib [m/s]
  double outlet_height = 0.0;         // h_b [m]

  double slope(double h) const;                     // S(h)
  double height(double distance_from_outlet) const; // h(X) [m]
  double global_slope(double length) const;         // (h(0) − h_b)/L for a channel of length L
};

}  // namespace vibroheap
