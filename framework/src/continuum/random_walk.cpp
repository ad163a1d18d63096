#include "vibroheap/continuum/random_walk.hpp"

#include <array>
#include <boost/math/tools/toms748_solve.hpp>
#include <boost/numeric/odeint.hpp>
#include <cmath>

namespace vibroheap {

namespace {
constexpr double kTwoPi = 6.283185307179586;
// Absolute and relative error per step of the integration (Ê and v̂ are of order 1).
constexpr double kTolerance = 1e-10;

double velocity_of(double energy) { return std::copysign(std::sqrt(2 * std::abs(energy)), energy); }

// dÊ/dt̂ of (6.15).
double rate(const RandomWalkSlice& s, double energy, double omega) {
  const double v = velocity_of(energy);
  const double sign = v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
  return kTwoPi * kTwoPi / s.gamma * (omega * kTwoPi * s.efficiency - (s.friction - s.slope * sign) * v);
}

// (6.15) with the running integral of v̂ (for the mean) as a second component: Boost.Odeint's
// Dormand–Prince 5(4) with step-size control, every integration ending exactly where Ω switches
// (the right-hand side jumps there), to the stated tolerance.
using State = std::array<double, 2>;  // Ê, ∫v̂ dt̂
struct Rhs {
  const RandomWalkSlice& s;
  double omega;
  void operator()(const State& x, State& dxdt, double) const {
    dxdt[0] = rate(s, x[0], omega);
    dxdt[1] = velocity_of(x[0]);
  }
};
auto stepper() {
  namespace odeint = boost::numeric::odeint;
  return odeint::make_controlled(kTolerance, kTolerance, odeint::runge_kutta_dopri5<State>());
}
constexpr double kFirstStep = 1e-3;  // the controller's first try; it adapts from there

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
  State x{0.0, 0.0};
  std::vector<double> times(static_cast<std::size_t>(s.steps_per_cycle) + 1);
  for (long n = 0; n < cycles; ++n) {
    // Samples at n + k/steps_per_cycle, k = 1 … steps_per_cycle; the integration ends at n + 1.
    for (std::size_t k = 0; k < times.size(); ++k) times[k] = double(n) + double(k) / s.steps_per_cycle;
    times.back() = double(n + 1);
    boost::numeric::odeint::integrate_times(stepper(), Rhs{s, omega(s, n)}, x, times.begin(), times.end(), kFirstStep,
                                            [&](const State& state, double t) {
                                              if (t > double(n)) v.push_back(velocity_of(state[0]));
                                            });
  }
  return v;
}

double random_walk_rise_time(const RandomWalkSlice& s) {
  const double target = 0.9 * s.terminal_plus();
  const Rhs rhs{s, 1.0};
  auto control = stepper();
  State x{0.0, 0.0};
  double t = 0, dt = kFirstStep;
  while (t < 1000.0) {
    const State before = x;
    const double t_before = t;
    if (control.try_step(rhs, x, t, dt) != boost::numeric::odeint::success) continue;  // dt shrunk: try again
    if (velocity_of(x[0]) < target) continue;
    // The crossing within the last step, by Boost.Math's TOMS 748 on integrations from its start.
    auto excess = [&](double at) {
      State y = before;
      if (at > t_before) boost::numeric::odeint::integrate_adaptive(stepper(), rhs, y, t_before, at, (at - t_before) / 4);
      return velocity_of(y[0]) - target;
    };
    std::uintmax_t evaluations = 60;
    const auto bracket = boost::math::tools::toms748_solve(excess, t_before, t, [](double a, double b) { return std::abs(b - a) < 1e-12; },
                                                           evaluations);
    return 0.5 * (bracket.first + bracket.second);
  }
  return INFINITY;
}

double random_walk_mean_velocity(const RandomWalkSlice& s, int transient, int cycles) {
  State x{0.0, 0.0};
  double before = 0;
  for (long n = 0; n < transient + cycles; ++n) {
    if (n == transient) before = x[1];
    boost::numeric::odeint::integrate_adaptive(stepper(), Rhs{s, omega(s, n)}, x, double(n), double(n + 1), kFirstStep);
  }
  return (x[1] - before) / cycles;
}

}  // namespace vibroheap
