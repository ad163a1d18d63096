#pragma once
// Hertz–Mindlin contact (Tsuji, Tanaka & Ishida 1992; Di Renzo & Di Maio 2004): Hertz normal force,
// Mindlin's no-slip tangential stiffness, viscous damping set from a coefficient of restitution,
// Coulomb cap μ|f_n|. Same material for every grain.
#include <cmath>

#include "vibroheap/dem/contact_law.hpp"

namespace vibroheap::dem {

struct HertzMindlin {
  double effective_modulus;  // E* = E/(2(1−ν²)) [m g/d²]
  double effective_shear;    // G* = E/(4(2−ν)(1+ν)) [m g/d²]
  double damping_ratio;      // −β = −ln e/√(ln²e + π²) ≥ 0
  double friction;           // μ
  double impact_velocity;    // for the pre-run collision time [√(g d)]
  static constexpr bool kUsesEffectiveProperties = true;
  static constexpr double kDamping = 1.8257418583505538;  // 2√(5/6)

  static HertzMindlin from_material(double youngs_modulus, double poisson_ratio, double restitution,
                                    double friction, double impact_velocity) {
    const double ln_e = std::log(restitution);
    return {youngs_modulus / (2 * (1 - poisson_ratio * poisson_ratio)),
            youngs_modulus / (4 * (2 - poisson_ratio) * (1 + poisson_ratio)),
            restitution >= 1 ? 0.0 : -ln_e / std::sqrt(ln_e * ln_e + M_PI * M_PI), friction, impact_velocity};
  }

  template <int D>
  ContactForce<D> force(const ContactGeometry<D>& c, Vec<D>& u, double dt) const {
    const double root = std::sqrt(c.effective_radius * c.overlap);
    const double sn = 2 * effective_modulus * root;  // dF_n/dδ
    const double st = 8 * effective_shear * root;    // Mindlin tangential stiffness
    const double fn = (2.0 / 3.0) * sn * c.overlap -
                      kDamping * damping_ratio * std::sqrt(sn * c.effective_mass) * c.normal_velocity;
    const double gt = kDamping * damping_ratio * std::sqrt(st * c.effective_mass);
    u += dt * c.tangential_velocity;
    Vec<D> ft = -st * u - gt * c.tangential_velocity;
    const double cap = friction * std::fabs(fn);
    const double ft2 = norm2(ft);
    if (ft2 > cap * cap) {
      ft *= cap / std::sqrt(ft2);
      // The spring takes what the cap leaves after damping (LAMMPS granular's rule).
      u = st > 0 ? (-1.0 / st) * (ft + gt * c.tangential_velocity) : Vec<D>{};
    }
    return {fn, ft};
  }

  // Elastic Hertz impact at `impact_velocity`: t_c = 2 (δ_max/v) ∫₀¹ (1 − x^{5/2})^{−1/2} dx.
  double collision_time(double m_eff, double r_eff) const {
    const double v = impact_velocity;
    const double k = (4.0 / 3.0) * effective_modulus * std::sqrt(r_eff);
    const double delta_max = std::pow(5 * m_eff * v * v / (4 * k), 0.4);
    const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
    return 2 * delta_max / v * integral;
  }
  // The coefficient the damping was set from; a collision gives it to 1e-4 at any speed
  // (DemHertz.RestitutionIsTheRequestedValueAtEverySpeed).
  double restitution(double, double) const {
    if (damping_ratio == 0) return 1.0;
    const double b = damping_ratio;
    return std::exp(-M_PI * b / std::sqrt(1 - b * b));
  }
};

}  // namespace vibroheap::dem
