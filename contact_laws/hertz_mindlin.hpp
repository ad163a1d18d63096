#pragma once
// Hertz–Mindlin contact (Tsuji, Tanaka & Ishida 1992; Di Renzo & Di Maio 2004): Hertz normal force,
// Mindlin's no-slip tangential stiffness, viscous damping set from a coefficient of restitution,
// Coulomb cap μ|f_n|. Same material for every grain.
#include <cmath>
#include <cstdio>
#include <string>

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
      ft *= (cap / ft2) * std::sqrt(ft2);  // root and divide side by side (contact_loop.hpp)
      // The spring takes what the cap leaves after damping (LAMMPS granular's rule).
      u = st > 0 ? (-1.0 / st) * (ft + gt * c.tangential_velocity) : Vec<D>{};
    }
    return {fn, ft};
  }

  // LAMMPS granular `hertz/material E e ν tangential mindlin NULL x μ damping tsuji`: its normal
  // damping is α(e)√(m* (4/3)E*a) with Tsuji's polynomial α(e), ours 2√(5/6) β √(2E*a m*), so the
  // coefficient handed to LAMMPS is the e' with α(e') = √5 β (solved here to round-off); its
  // tangential damping is x times the normal one, ours √(S_t/S_n) = √(4G*/E*) times.
  std::string lammps_pair_coeff(std::string& refusal) const {
    const double q = effective_shear / effective_modulus, nu = (1 - 4 * q) / (1 - 2 * q);
    const double youngs = 2 * (1 - nu * nu) * effective_modulus;
    auto alpha = [](double e) {
      return 1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * std::pow(e, 3) + 27.467 * std::pow(e, 4) - 18.022 * std::pow(e, 5) +
             4.8218 * std::pow(e, 6);
    };
    const double target = std::sqrt(5.0) * damping_ratio;
    if (target < alpha(1.0)) {  // the fit does not reach 0 at e = 1 (α(1) = 3e-4)
      refusal = "its damping (restitution above about 0.9998) is below the least that LAMMPS's tsuji damping can express";
      return "";
    }
    double lo = 0, hi = 1;  // α falls from 1.27 at e = 0 to 3e-4 at e = 1
    for (int k = 0; k < 200; ++k) (alpha(0.5 * (lo + hi)) > target ? lo : hi) = 0.5 * (lo + hi);
    char text[320];
    std::snprintf(text, sizeof text, "hertz/material %.17g %.17g %.17g tangential mindlin NULL %.17g %.17g damping tsuji", youngs,
                  0.5 * (lo + hi), nu, std::sqrt(4 * q), friction);
    return text;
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
