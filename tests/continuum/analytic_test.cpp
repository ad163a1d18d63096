// Requirement (issue 3; research/continuum.md §4 checks 1–3, 7, 8): the continuum solver reproduces
// analytic solutions — porous-medium Barenblatt profiles in the small-slope NDT limit (first-order
// convergence, both geometries), the χ-NDT doubly nonlinear self-similar solution, Bessel/cosine
// mode decay rates in the linear limit — conserves volume to round-off at every step, keeps h >= 0,
// and obeys the exact time–c scaling h(r, t; λc) = h(r, λt; c).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "linear_diffusion.hpp"
#include "ndt.hpp"
#include "ndt_shear_band.hpp"
#include "sanchez2007.hpp"
#include "seismic_decay.hpp"
#include "sinusoidal.hpp"
#include "vibroheap/continuum/solver.hpp"

namespace vibroheap {
namespace {

// A plate vibrating with a constant v_vib far above Γ_c from t = 0 (no ramp).
Sinusoidal steady_plate(double v_vib) { return Sinusoidal(v_vib / (2 * kPi * 200.0), 200.0, 0.0, 9.8); }

ContinuumSetup setup(Geometry g, int cells, double radius = 1.0) {
  ContinuumSetup s;
  s.geometry = g;
  s.cells = cells;
  s.radius = radius;
  s.edge = EdgeCondition::kWall;
  s.rtol = 1e-8;
  s.atol = 1e-12;
  s.first_step = 1e-8;
  return s;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// Porous-medium Barenblatt–Pattle solution of ∂h/∂t = U∇²(h²) (research note §4 check 1).
struct Barenblatt {
  Geometry geometry;
  double U, mass;  // planar: M over the whole line; axisymmetric: V
  double front(double t) const {
    return geometry == Geometry::kPlanar ? std::cbrt(9 * mass * U * t) : std::pow(32 * U * mass * t / kPi, 0.25);
  }
  double time_of_front(double L) const {
    return geometry == Geometry::kPlanar ? L * L * L / (9 * mass * U) : kPi * std::pow(L, 4) / (32 * U * mass);
  }
  double height(double r, double t) const {
    const double L = front(t), x = r / L;
    if (x >= 1) return 0;
    return geometry == Geometry::kPlanar ? 3 * mass / (4 * L) * (1 - x * x) : 2 * mass / (kPi * L * L) * (1 - x * x);
  }
};

// Relative max error of a Barenblatt run from front 0.3 R to 0.6 R on N cells.
double barenblatt_error(Geometry g, int cells, const TransportModel& law, double U, double v_vib) {
  const Barenblatt exact{g, U, 1e-2};
  const Sinusoidal plate = steady_plate(v_vib);
  ContinuumSolver solver(setup(g, cells), law, plate);
  const double t0 = exact.time_of_front(0.3), t1 = exact.time_of_front(0.6);
  std::vector<double> h(static_cast<std::size_t>(cells)), want(h.size());
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = exact.height(solver.centres()[i], t0);
  const double volume0 = solver.volume(h);
  double t = t0, min_h = 0, worst_budget = 0;
  solver.advance(h, t, t1, [&](double, std::span<const double> hh) {
    for (double x : hh) min_h = std::min(min_h, x);
    worst_budget = std::max(worst_budget, std::abs(solver.volume(hh) - volume0 - solver.net_boundary_volume()));
  });
  for (std::size_t i = 0; i < h.size(); ++i) want[i] = exact.height(solver.centres()[i], t1);
  EXPECT_GE(min_h, -10 * solver.setup().atol) << "heights went negative";
  EXPECT_LT(worst_budget, 1e-13 * volume0) << "volume not conserved to round-off";
  return max_abs_diff(h, want) / exact.height(0, t1);
}

TEST(Barenblatt, PorousMediumLimitConvergesAtFirstOrderInBothGeometries) {
  const double U = 0.05;
  const TransportOperator<Sanchez2007> sanchez(Sanchez2007{U}, 0.0);
  for (Geometry g : {Geometry::kPlanar, Geometry::kAxisymmetric}) {
    const double e1 = barenblatt_error(g, 100, sanchez, U, 0.05);
    const double e2 = barenblatt_error(g, 200, sanchez, U, 0.05);
    const double e3 = barenblatt_error(g, 400, sanchez, U, 0.05);
    std::printf("%s Barenblatt: relative max error %.2e / %.2e / %.2e at N = 100/200/400\n",
                geometry_name(g).c_str(), e1, e2, e3);
    EXPECT_LT(e1, 5e-3);
    // First order in the max norm (the front has a kink): the error halves with dr, ±30 %.
    EXPECT_NEAR(e1 / e2, 2.0, 0.6);
    EXPECT_NEAR(e2 / e3, 2.0, 0.6);
  }
}

TEST(Barenblatt, SmallSlopeNdtIsThePorousMediumEquationWithUEqualsCvOver2MuSquared) {
  // μ = 20 makes (S/μ)² < 1e-5 on these profiles: NDT reduces to U∇²(h²) with U = c v/(2μ²).
  const double c = 0.068, mu = 20.0, v = 0.05, U = c * v / (2 * mu * mu);
  const TransportOperator<Ndt> ndt(Ndt{c, mu}, 1e-3);
  for (Geometry g : {Geometry::kPlanar, Geometry::kAxisymmetric}) {
    const double e = barenblatt_error(g, 200, ndt, U, v);
    EXPECT_LT(e, 3e-3) << geometry_name(g);
  }
}

// Doubly nonlinear self-similar solution of ∂h/∂t = ∇·(K a h|∇h|∇h) (research note §4 check 2):
// h = τ^{−dβ}[C − (2/3)√β ξ^{3/2}]₊, ξ = r τ^{−β}, τ = K a t, β = 1/(2d + 3).
TEST(ChiNdt, SmallSlopeLimitMatchesTheDoublyNonlinearSelfSimilarSolution) {
  const double c0 = 0.12, mu = 20.0, a = 0.05, v = 0.05, K = c0 * v / (mu * mu), C = 0.02;
  const TransportOperator<NdtShearBand> law(NdtShearBand{c0, mu, a}, 1e-3);
  const Sinusoidal plate = steady_plate(v);
  for (Geometry g : {Geometry::kPlanar, Geometry::kAxisymmetric}) {
    const int d = g == Geometry::kPlanar ? 1 : 2;
    const double beta = 1.0 / (2 * d + 3);
    const double xi_front = std::pow(3 * C / (2 * std::sqrt(beta)), 2.0 / 3.0);
    auto exact = [&](double r, double t) {
      const double tau = K * a * t, xi = r * std::pow(tau, -beta);
      return std::pow(tau, -d * beta) * std::max(0.0, C - 2.0 / 3.0 * std::sqrt(beta) * std::pow(xi, 1.5));
    };
    auto time_of_front = [&](double L) { return std::pow(L / xi_front, 1 / beta) / (K * a); };
    std::vector<double> errors;
    for (int cells : {100, 400}) {
      ContinuumSolver solver(setup(g, cells), law, plate);
      const double t0 = time_of_front(0.3), t1 = time_of_front(0.6);
      std::vector<double> h(static_cast<std::size_t>(cells)), want(h.size());
      for (std::size_t i = 0; i < h.size(); ++i) h[i] = exact(solver.centres()[i], t0);
      double t = t0;
      solver.advance(h, t, t1);
      for (std::size_t i = 0; i < h.size(); ++i) want[i] = exact(solver.centres()[i], t1);
      errors.push_back(max_abs_diff(h, want) / exact(0, t1));
    }
    std::printf("%s χ-NDT self-similar: relative max error %.2e / %.2e at N = 100/400\n", geometry_name(g).c_str(),
                errors[0], errors[1]);
    EXPECT_LT(errors[0], 5e-3);
    EXPECT_LT(errors[1], errors[0] / 2.5);  // converging (the note measured 6e-4 → 1.4e-4)
  }
}

// Linear limit: modes decay at D j²/R² (research note §4 check 3).
double measured_decay_rate(const TransportModel& law, Geometry g, EdgeCondition edge, double h0, double eps,
                           double j, double v_vib, double t_end) {
  ContinuumSetup s = setup(g, 200);
  s.edge = edge;
  s.edge_height = h0;
  const Sinusoidal plate = steady_plate(v_vib);
  ContinuumSolver solver(s, law, plate);
  auto mode = [&](double r) { return g == Geometry::kPlanar ? std::cos(j * r) : std::cyl_bessel_j(0.0, j * r); };
  auto amplitude = [&](const std::vector<double>& h) {  // projection on the mode with the cell measure
    double num = 0, den = 0;
    for (std::size_t i = 0; i < h.size(); ++i) {
      const double r = solver.centres()[i], w = g == Geometry::kPlanar ? 1.0 : r, m = mode(r);
      num += w * (h[i] - h0) * m;
      den += w * m * m;
    }
    return num / den;
  };
  std::vector<double> h(200);
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = h0 + eps * mode(solver.centres()[i]);
  double t = 0;
  solver.advance(h, t, 0.2 * t_end);
  const double a1 = amplitude(h);
  solver.advance(h, t, t_end);
  const double a2 = amplitude(h);
  return -std::log(a2 / a1) / (0.8 * t_end);
}

TEST(LinearLimit, ModeDecayRatesWithin1e3) {
  const double K = 1e-3;  // m²/s
  const TransportOperator<LinearDiffusion> linear(LinearDiffusion{K}, 0.0);
  struct Case {
    Geometry g;
    EdgeCondition edge;
    double j;
    const char* what;
  };
  const Case cases[] = {{Geometry::kAxisymmetric, EdgeCondition::kOutflow, 2.404825557695773, "J0, h(R) fixed"},
                        {Geometry::kAxisymmetric, EdgeCondition::kWall, 3.831705970207512, "J0, zero flux"},
                        {Geometry::kAxisymmetric, EdgeCondition::kOutflow, 5.520078110286311, "J0 second mode"},
                        {Geometry::kPlanar, EdgeCondition::kOutflow, kPi / 2, "cos, h(R) fixed"},
                        {Geometry::kPlanar, EdgeCondition::kWall, kPi, "cos, zero flux"}};
  for (const Case& c : cases) {
    const double expected = K * c.j * c.j;  // R = 1 m
    const double rate = measured_decay_rate(linear, c.g, c.edge, 0.01, 1e-4, c.j, 0.05, 1.0 / expected);
    std::printf("linear diffusion, %s: decay rate %.6g vs %.6g (rel. %.1e)\n", c.what, rate, expected,
                rate / expected - 1);
    EXPECT_NEAR(rate / expected, 1.0, 1e-3) << c.what;
  }
  // NDT linearised about a flat layer h₀: D₀ = c v h₀/μ².
  const double c = 0.068, mu = 0.45, v = 0.05, h0 = 0.005, D0 = c * v * h0 / (mu * mu);
  const TransportOperator<Ndt> ndt(Ndt{c, mu}, 1e-3);
  const double j = 2.404825557695773, expected = D0 * j * j;
  const double rate = measured_decay_rate(ndt, Geometry::kAxisymmetric, EdgeCondition::kOutflow, h0, 1e-4 * h0, j, v,
                                          1.0 / expected);
  std::printf("NDT about a flat layer: decay rate %.6g vs %.6g (rel. %.1e)\n", rate, expected, rate / expected - 1);
  EXPECT_NEAR(rate / expected, 1.0, 1e-3);
}

// The fig 3.7 heap, shared by the next tests.
std::vector<double> fig37_heap(const ContinuumSolver& solver) {
  std::vector<double> h(solver.centres().size());
  for (std::size_t i = 0; i < h.size(); ++i)
    h[i] = 1e-3 + 9e-3 * (1 - std::pow(solver.centres()[i] / 0.04, 1.6));
  return h;
}

ContinuumSetup fig37_setup() {
  ContinuumSetup s;
  s.radius = 0.04;
  s.cells = 80;
  s.edge_height = 1e-3;
  s.rtol = 1e-9;
  s.atol = 1e-13;
  return s;
}

TEST(Conservation, VolumeBudgetHoldsToRoundOffAtEveryStep) {
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, 9.8);
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  const TransportOperator<NdtShearBand> chi(NdtShearBand{0.12, 0.45, 3.6}, 1e-3);
  for (const TransportModel* law : {static_cast<const TransportModel*>(&ndt), static_cast<const TransportModel*>(&chi)}) {
    for (Geometry g : {Geometry::kPlanar, Geometry::kAxisymmetric}) {
      for (double influx : {0.0, 1e-7}) {
        ContinuumSetup s = fig37_setup();
        s.geometry = g;
        s.rtol = 1e-5;
        s.influx = influx;
        ContinuumSolver solver(s, *law, plate);
        std::vector<double> h = fig37_heap(solver);
        const double v0 = solver.volume(h);
        double t = 0, worst = 0;
        long steps = 0;
        solver.advance(h, t, 2.0, [&](double, std::span<const double> hh) {
          worst = std::max(worst, std::abs(solver.volume(hh) - v0 - solver.net_boundary_volume()) / v0);
          ++steps;
        });
        EXPECT_GT(steps, 10);
        EXPECT_LT(worst, 1e-14) << geometry_name(g) << " influx " << influx;
        EXPECT_LT(solver.volume(h), v0 + influx * 2.0) << "material must leave over the edge";
      }
    }
  }
}

TEST(Symmetry, TimeEfficiencyScalingIsExact) {
  // h(r, t; λc) = h(r, λt; c): c only sets the clock (research note §4 check 7).
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, 9.8);
  const double lambda = 2.5;
  const TransportOperator<Ndt> slow(Ndt{0.068, 0.45}, 1e-3), fast(Ndt{0.068 * lambda, 0.45}, 1e-3);
  ContinuumSolver a(fig37_setup(), slow, plate), b(fig37_setup(), fast, plate);
  std::vector<double> ha = fig37_heap(a), hb = fig37_heap(b);
  double ta = 0, tb = 0;
  a.advance(ha, ta, lambda * 0.8);
  b.advance(hb, tb, 0.8);
  const double diff = max_abs_diff(ha, hb);
  std::printf("time-c scaling: max |h(t; 2.5c) - h(2.5t; c)| = %.2e m\n", diff);
  EXPECT_LT(diff, 1e-8);  // rtol 1e-9 on heights of ~5 mm
}

TEST(TimeDependentVibration, DecayingShakingEqualsSteadyShakingOnTheIntegratedClock) {
  // With v_vib(t) = v₀e^{−t/T}, NDT's h(t) equals the constant-v₀ solution at τ = T(1 − e^{−t/T}).
  const double v0 = 0.05, f = 200.0, Q = 2 * kPi * f * 1.5;  // T_seis = 1.5 s
  const SeismicDecay decaying(v0, f, Q, 9.8);
  const Sinusoidal steady = steady_plate(v0);
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  ContinuumSetup s = fig37_setup();
  s.gamma_c = 0.0;
  ContinuumSolver a(s, ndt, decaying), b(s, ndt, steady);
  std::vector<double> ha = fig37_heap(a), hb = fig37_heap(b);
  const double t_end = 2.0, T = decaying.decay_time();
  double ta = 0, tb = 0;
  a.advance(ha, ta, t_end);
  b.advance(hb, tb, T * (1 - std::exp(-t_end / T)));
  EXPECT_LT(max_abs_diff(ha, hb), 2e-8);
}

TEST(Threshold, NoTransportBelowGammaC) {
  // Γ(t) = Γ₀ e^{−t/T}: with Γ₀ = 6.4 and Γ_c = 2, transport stops at t* = T ln(Γ₀/Γ_c).
  const double f = 200.0, T = 0.5, Q = 2 * kPi * f * T, v0 = 0.0503;
  const SeismicDecay decaying(v0, f, Q, 9.8);
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  ContinuumSetup s = fig37_setup();
  s.gamma_c = 2.0;
  s.rtol = 1e-6;
  ContinuumSolver solver(s, ndt, decaying);
  const double t_star = T * std::log(decaying.gamma(0.0) / 2.0);
  std::vector<double> h = fig37_heap(solver);
  double t = 0;
  solver.advance(h, t, t_star + 0.01);
  const std::vector<double> after_threshold = h;
  solver.advance(h, t, 3.0);
  EXPECT_EQ(h, after_threshold) << "the heap moved after Γ fell below Γ_c";
  EXPECT_GT(max_abs_diff(after_threshold, fig37_heap(solver)), 1e-4) << "the heap should relax while Γ > Γ_c";
}

}  // namespace
}  // namespace vibroheap
