#include "vibroheap/continuum/steady_profile.hpp"

#include <array>
#include <boost/math/tools/toms748_solve.hpp>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "vibroheap/core/error.hpp"

namespace vibroheap {

namespace {
double primitive(const SteadyNdtFlow& f, double h) {  // G(h)
  const double K = f.transport_coefficient(), a = 2 * f.flux / f.friction;
  return (K * h * h / 2 + h / 2 * std::sqrt(K * K * h * h + a * a) + a * a / (2 * K) * std::asinh(K * h / a)) /
         (2 * f.flux);
}
}  // namespace

double SteadyNdtFlow::slope(double h) const {
  const double K = transport_coefficient(), mu = friction;
  const double root = std::sqrt(K * K * h * h + 4 * flux * flux / (mu * mu));
  // (root − Kh) loses digits for Kh ≫ q/μ; the conjugate form does not.
  return (mu * mu / (2 * flux)) * (4 * flux * flux / (mu * mu)) / (root + K * h);
}

double SteadyNdtFlow::distance_from_outlet(double h) const { return primitive(*this, h) - primitive(*this, outlet_height); }

double SteadyNdtFlow::height(double distance) const {
  // X(h) is increasing and convex in h with X' = 1/S(h) ∈ [1/μ, ∞): Newton from below converges.
  double h = outlet_height + friction * distance;  // the steepest possible profile bounds h from above
  double lo = outlet_height, hi = h;
  for (int it = 0; it < 100; ++it) {
    const double g = distance_from_outlet(h) - distance;
    if (std::abs(g) <= 1e-15 * std::max(distance, 1e-12)) break;
    (g > 0 ? hi : lo) = h;
    double next = h - g * slope(h);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    h = next;
  }
  return h;
}

double SteadyNdtFlow::thesis_position(double h, double radius) const {
  const double cv = efficiency * vibration_velocity, q = flux, mu = friction;
  const double b = 2 * q * mu / cv;
  const double root = std::sqrt(b * b + h * h);
  return radius - cv / (4 * q * mu * mu) * h * (h + root) + q / cv * std::log(cv / (2 * q * mu) * (-h + root));
}

double SteadyNdtFlow::global_slope(double radius) const { return (height(radius) - outlet_height) / radius; }

double SteadyLawFlow::slope(double h) const {
  const double depth[1] = {std::max(h, 0.0)};
  auto excess = [&](double s) {  // q(h, S) − q, increasing in S
    const double slope_at[1] = {s};
    double q[1];
    law.point_fluxes(depth, slope_at, vibration_velocity, q);
    return std::isfinite(q[0]) ? q[0] - flux : std::numeric_limits<double>::infinity();
  };
  const double s_c = law.critical_slope();
  if (excess(0.0) >= 0) return 0.0;
  double hi = std::isfinite(s_c) ? s_c * (1 - 1e-15) : 1.0;
  if (std::isfinite(s_c)) {
    if (!(excess(hi) > 0)) return s_c;  // no depth left to carry q below S_c (h = 0 of a depth-weighted law): S → S_c
  } else {
    for (int k = 0; !(excess(hi) > 0); ++k, hi *= 2)
      if (k == 200)
        throw Error(ErrorCategory::kPhysics, "steady flow: no slope carries q = " + std::to_string(flux) + " m^2/s at depth " +
                                                 std::to_string(h) + " m under this law (it has no critical slope); give the outlet a depth");
  }
  std::uintmax_t iterations = 200;
  const auto root = boost::math::tools::toms748_solve(excess, 0.0, hi, boost::math::tools::eps_tolerance<double>(50), iterations);
  return 0.5 * (root.first + root.second);
}

double SteadyLawFlow::height(double distance) const {
  namespace odeint = boost::numeric::odeint;
  using State = std::array<double, 1>;
  State h{outlet_height};
  auto rhs = [this](const State& y, State& dydx, double) { dydx[0] = slope(y[0]); };
  odeint::integrate_adaptive(odeint::make_controlled(1e-12, 1e-12, odeint::runge_kutta_dopri5<State>()), rhs, h, 0.0, distance,
                             distance / 100);
  return h[0];
}

double SteadyLawFlow::global_slope(double length) const { return (height(length) - outlet_height) / length; }

}  // namespace vibroheap
