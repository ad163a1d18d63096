// The energy-balance random walk (6.15) as vibroheap integrates it (Boost.Odeint, Dormand–Prince
// 5(4) with error control, tolerance 1e-10) against the fixed-step RK4 it replaced (400 steps a
// cycle, the mean by the trapezoid rule), both to the same numbers: the study's means over 200
// cycles and rise times, their values and the wall time of each (best of 7).
//   build/bench/random_walk_bench
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "vibroheap/continuum/random_walk.hpp"

using namespace vibroheap;

namespace {

// The reference scheme: RK4 in Ê with a fixed step, Ω = ±1 alternating per cycle.
struct Rk4Walk {
  const RandomWalkSlice& s;
  int steps = 400;
  static double velocity(double e) { return std::copysign(std::sqrt(2 * std::abs(e)), e); }
  double rate(double e, double omega) const {
    const double two_pi = 2 * M_PI, v = velocity(e), sign = v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
    return two_pi * two_pi / s.gamma * (omega * two_pi * s.efficiency - (s.friction - s.slope * sign) * v);
  }
  double step(double e, double omega, double h) const {
    const double k1 = rate(e, omega), k2 = rate(e + 0.5 * h * k1, omega), k3 = rate(e + 0.5 * h * k2, omega), k4 = rate(e + h * k3, omega);
    return e + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  double mean(int transient, int cycles) const {
    const double h = 1.0 / steps;
    double e = 0, sum = 0;
    for (long n = 0; n < transient + cycles; ++n)
      for (int k = 0; k < steps; ++k) {
        const double v0 = velocity(e);
        e = step(e, n % 2 == 0 ? 1.0 : -1.0, h);
        if (n >= transient) sum += 0.5 * (v0 + velocity(e)) * h;
      }
    return sum / cycles;
  }
  double rise_time() const {
    const double target = 0.9 * s.terminal_plus(), h = 1.0 / steps;
    double e = 0, t = 0;
    for (long k = 0; k < 1000L * steps; ++k, t += h) {
      const double next = step(e, 1.0, h);
      if (velocity(next) >= target) return t + h * (target - velocity(e)) / (velocity(next) - velocity(e));
      e = next;
    }
    return INFINITY;
  }
};

template <class Work>
double best_of_7(const Work& work) {
  double best = 1e300;
  for (int k = 0; k < 7; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    work();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int main() {
  std::vector<RandomWalkSlice> means, rises;
  for (double g : {2.0, 4.0, 6.0, 10.0}) means.push_back({.gamma = g, .slope = 0.2});
  for (double S : {0.1, 0.2, 0.3, 0.4}) means.push_back({.gamma = 6.0, .slope = S}), rises.push_back({.gamma = 6.0, .slope = S});
  std::printf("%-28s %12s %12s %12s\n", "", "Odeint", "RK4 (400)", "RK4 (6400)");
  for (const auto& s : means)
    std::printf("mean, Γ = %4.0f, S = %.1f        %12.7f %12.7f %12.7f\n", s.gamma, s.slope, random_walk_mean_velocity(s, 20, 200),
                Rk4Walk{s}.mean(20, 200), Rk4Walk{s, 6400}.mean(20, 200));
  for (const auto& s : rises)
    std::printf("rise time, S = %.1f             %12.7f %12.7f %12.7f   closed form %.7f\n", s.slope, random_walk_rise_time(s),
                Rk4Walk{s}.rise_time(), Rk4Walk{s, 6400}.rise_time(), s.rise_time_closed_form());
  double sink = 0;
  const double odeint = best_of_7([&] {
    for (const auto& s : means) sink += random_walk_mean_velocity(s, 20, 200);
    for (const auto& s : rises) sink += random_walk_rise_time(s);
  });
  const double rk4 = best_of_7([&] {
    for (const auto& s : means) sink += Rk4Walk{s}.mean(20, 200);
    for (const auto& s : rises) sink += Rk4Walk{s}.rise_time();
  });
  std::printf("wall time of all of them (best of 7): Odeint %.2f ms, RK4 (400 steps a cycle) %.2f ms, ratio %.2f  [%g]\n", odeint * 1e3,
              rk4 * 1e3, rk4 / odeint, sink);
  return 0;
}
