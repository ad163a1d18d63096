#include "vibroheap/continuum/random_walk.hpp"

#include <cmath>

namespace vibroheap {

namespace {
constexpr double kTwoPi = 6.283185307179586;

double velocity_of(double energy) { return std::copysign(std::sqrt(2 * std::abs(energy)), energy); }

// dÊ/dt̂ of (6.15).
double rate(const RandomWalkSlice& s, double energy, double omega) {
  const double v = velocity_of(energy);
  const double sign = v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
  return kTwoPi * kTwoPi / s.gamma * (omega * kTwoPi * s.efficiency - (s.friction - s.slope * sign) * v);
}

double rk4(const RandomWalkSlice& s, double e, double omega, double h) {
  const double k1 = rate(s, e, omega), k2 = rate(s, e + 0.5 * h * k1, omega), k3 = rate(s, e + 0.5 * h * k2, omega),
               k4 = rate(s, e + h * k3, omega);
  return e + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// Ω of cycle n: alternating from +1, or splitmix64 bits of the seed and n.
double omega(const RandomWalkSlice& s, long n) {
  if (!s.random_omega) return n % 2 == 0 ? 1.0 : -1.0;
  std::uint64_t z = s.seed + 0x9e3779b97f4a7c15ull * std::uint64_t(n + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return ((z ^ (z >> 31)) >> 63) ? 1.0 : -1.0;
}
}  // namespace

double RandomWalkSlice::terminal_plus() const { return kTwoPi * efficiency / (friction - slope); }
double RandomWalkSlice::terminal_minus() const { return -kTwoPi * efficiency / (friction + slope); }
double RandomWalkSlice::ndt_mean() const {
  const double r = slope / friction;
  return kTwoPi * efficiency / (friction * friction) * slope / (1 - r * r);
}
double RandomWalkSlice::rise_time_closed_form() const {
  const double b = friction - slope;
  return gamma / (kTwoPi * kTwoPi) * kTwoPi * efficiency / (b * b) * (std::log(10.0) - 0.9);
}

std::vector<double> random_walk_velocity(const RandomWalkSlice& s, int cycles) {
  std::vector<double> v{0.0};
  const double h = 1.0 / s.steps_per_cycle;
  double e = 0;
  for (long n = 0; n < cycles; ++n) {
    const double w = omega(s, n);
    for (int k = 0; k < s.steps_per_cycle; ++k) {
      e = rk4(s, e, w, h);
      v.push_back(velocity_of(e));
    }
  }
  return v;
}

double random_walk_rise_time(const RandomWalkSlice& s) {
  const double target = 0.9 * s.terminal_plus();
  const double h = 1.0 / s.steps_per_cycle;
  double e = 0, t = 0;
  for (long k = 0; k < 1000L * s.steps_per_cycle; ++k) {
    const double next = rk4(s, e, 1.0, h);
    if (velocity_of(next) >= target) {
      // Linear interpolation in v̂ within the last step.
      const double v0 = velocity_of(e), v1 = velocity_of(next);
      return t + h * (target - v0) / (v1 - v0);
    }
    e = next;
    t += h;
  }
  return INFINITY;
}

double random_walk_mean_velocity(const RandomWalkSlice& s, int transient, int cycles) {
  const double h = 1.0 / s.steps_per_cycle;
  double e = 0, sum = 0;
  for (long n = 0; n < transient + cycles; ++n) {
    const double w = omega(s, n);
    for (int k = 0; k < s.steps_per_cycle; ++k) {
      // Trapezoidal average of v̂ over the step.
      const double v0 = velocity_of(e);
      e = rk4(s, e, w, h);
      if (n >= transient) sum += 0.5 * (v0 + velocity_of(e)) * h;
    }
  }
  return sum / cycles;
}

}  // namespace vibroheap
