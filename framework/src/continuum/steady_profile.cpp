#include "vibroheap/continuum/steady_profile.hpp"

#include <cmath>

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

}  // namespace vibroheap
