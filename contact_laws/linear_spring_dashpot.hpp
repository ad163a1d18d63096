#pragma once
// The thesis's contact model (§4.1, (4.1)–(4.11)): a linear normal spring with a constant normal
// dashpot, a tangential spring on the integrated tangential displacement, Coulomb cap μ_m|f_n|.
#include <cmath>
#include <cstdio>
#include <string>

#include "vibroheap/dem/contact_law.hpp"

namespace vibroheap::dem {

struct LinearSpringDashpot {
  double normal_stiffness = 1e4;  // k^(n) [m g/d]
  double tangential_stiffness = 1e4 * 2.0 / 7.0;  // k^(t) [m g/d]
  double normal_damping = 10;     // η^(n) [m √(g/d)]
  double friction = 0.8;          // μ_m
  static constexpr bool kUsesEffectiveProperties = false;

  template <int D>
  ContactForce<D> force(const ContactGeometry<D>& c, Vec<D>& u, double dt) const {
    // (4.3): f_n = k δ − η v_n, no clipping of the slight pull at the end of a collision.
    const double fn = normal_stiffness * c.overlap - normal_damping * c.normal_velocity;
    // (4.5): integrate the tangential displacement while the contact sticks ...
    u += dt * c.tangential_velocity;
    Vec<D> ft = -tangential_stiffness * u;  // (4.4)
    // ... and hold |f_t| = μ_m|f_n| while it slips, the spring following the slip.
    const double cap = friction * std::fabs(fn);
    const double ft2 = norm2(ft);
    if (ft2 > cap * cap) {
      const double scale = (cap / ft2) * std::sqrt(ft2);  // root and divide side by side (contact_loop.hpp)
      ft *= scale;
      u *= scale;
    }
    return {fn, ft};
  }

  // Binary collision of effective mass m: δ̈ + (η/m)δ̇ + (k/m)δ = 0. With m_eff = m/2 this is
  // exactly (4.11) and (4.10) for two equal grains.
  double collision_time(double m_eff, double /*r_eff*/) const {
    const double w2 = normal_stiffness / m_eff - std::pow(normal_damping / (2 * m_eff), 2);
    return w2 > 0 ? M_PI / std::sqrt(w2) : INFINITY;
  }
  // t_col is real only below critical damping, η² < 4 k m*; at or above it the pair creeps apart
  // without a rebound (an overdamped oscillator).
  std::string collision_problem(double m_eff, double /*r_eff*/) const {
    const double critical = 4 * normal_stiffness * m_eff;
    if (normal_damping * normal_damping < critical && normal_stiffness > 0) return "";
    char text[320];
    std::snprintf(text, sizeof text,
                  "the contact is overdamped: η_n² = %.4g ≥ 4 k_n m* = %.4g (k_n = %.4g m g/d, η_n = %.4g m √(g/d), "
                  "m* = %.4g m), so t_col = π/√(k_n/m* − (η_n/2m*)²) is not real; raise normal_stiffness above %.4g "
                  "or lower normal_damping below %.4g",
                  normal_damping * normal_damping, critical, normal_stiffness, normal_damping, m_eff,
                  normal_damping * normal_damping / (4 * m_eff), std::sqrt(critical));
    return text;
  }
  // Every pair damped by the same η_n: LAMMPS granular's `damping velocity` (not gran/hooke/history,
  // whose damping scales with m*); no tangential damping.
  std::string lammps_pair_coeff(std::string& /*refusal*/) const {
    char text[256];
    std::snprintf(text, sizeof text, "hooke %.17g %.17g tangential linear_history %.17g 0 %.17g damping velocity", normal_stiffness,
                  normal_damping, tangential_stiffness, friction);
    return text;
  }
  double restitution(double m_eff, double r_eff) const {
    return std::exp(-normal_damping * collision_time(m_eff, r_eff) / (2 * m_eff));
  }
  // The η^(n) that gives restitution e to a pair of effective mass m_eff: (4.10)–(4.11) solved for
  // η. With x = η/(2 m_eff) and L = −ln e, e = exp(−x t_col) and t_col = π/√(k/m_eff − x²) give
  // x = L √((k/m_eff)/(π² + L²)); two d = 1 grains (m_eff = 1/2, table 4.1's k) need η = 10.02 for e = 0.8.
  static double damping_for_restitution(double normal_stiffness, double e, double m_eff) {
    const double L = -std::log(e);
    return 2 * m_eff * L * std::sqrt(normal_stiffness / m_eff / (M_PI * M_PI + L * L));
  }
};

}  // namespace vibroheap::dem
