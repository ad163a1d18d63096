// Requirement (issue 3; thesis §6.2, App. E): with an influx the time-dependent solver converges to
// the analytic steady profile ξ(h) with second-order convergence in dr; the closed form equals the
// thesis's (E.10); and slopes at or beyond the law's singular slope are handled stably — a cone at
// the angle of repose relaxes without blowing up, while the explicit reference scheme refuses.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "linear_diffusion.hpp"
#include "ndt.hpp"
#include "roering1999.hpp"
#include "sanchez2007.hpp"
#include "sinusoidal.hpp"
#include "vibroheap/core/error.hpp"
#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/continuum/steady_profile.hpp"

namespace vibroheap {
namespace {

TEST(SteadyProfile, ClosedFormEqualsThesisE10AndInvertsTheLaw) {
  // §6.2: q = 100 mm²/s, v_vib = 47 mm/s, c = 0.068, μ = 0.45, R = 600 mm.
  const SteadyNdtFlow flow{1e-4, 0.068, 0.45, 0.047, 0.0};
  for (double h : {1e-4, 1e-3, 0.01, 0.05, 0.1, 0.2}) {
    EXPECT_NEAR(flow.thesis_position(h, 0.6), 0.6 - flow.distance_from_outlet(h), 1e-12) << h;
    // h = q/v̄(S(h)) (6.7): the slope inverts the law.
    const double S = flow.slope(h), K = flow.transport_coefficient();
    EXPECT_NEAR(h * K * S / (1 - S * S / (0.45 * 0.45)), 1e-4, 1e-16) << h;
    EXPECT_NEAR(flow.height(flow.distance_from_outlet(h)), h, 1e-13) << h;
  }
  EXPECT_NEAR(flow.slope(0.0), 0.45, 1e-15);  // the thin outlet layer runs at S = μ
  const double S = flow.global_slope(0.6);
  std::printf("§6.2 steady NDT flow: h(0) = %.4g mm, global slope S = %.4f\n", flow.height(0.6) * 1e3, S);
  EXPECT_GT(S, 0.0);
  EXPECT_LT(S, 0.45);
}

// Runs the planar heap fed with q at x = 0 to its steady state and returns the max deviation from
// the closed form, with h(R) = h_b on the edge face.
double steady_state_error(int cells) {
  const double q = 1e-4, c = 0.068, mu = 0.45, v = 0.047, R = 0.6, h_b = 0.005;
  const SteadyNdtFlow flow{q, c, mu, v, h_b};
  const Sinusoidal plate(v / (2 * kPi * 200.0), 200.0, 0.0, 9.8);
  const TransportOperator<Ndt> ndt(Ndt{c, mu}, 1e-3);
  ContinuumSetup s;
  s.geometry = Geometry::kPlanar;
  s.radius = R;
  s.cells = cells;
  s.edge = EdgeCondition::kOutflow;
  s.edge_height = h_b;
  s.influx = q;
  s.rtol = 1e-9;
  s.atol = 1e-12;
  ContinuumSolver solver(s, ndt, plate);
  std::vector<double> h(static_cast<std::size_t>(cells));
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = h_b + 0.2 * (R - solver.centres()[i]);  // start off steady
  double t = 0;
  solver.advance(h, t, 2e4);  // many diffusion times R²/(K h)
  double worst = 0;
  for (std::size_t i = 0; i < h.size(); ++i)
    worst = std::max(worst, std::abs(h[i] - flow.height(R - solver.centres()[i])));
  // Steady: what comes in leaves.
  std::vector<double> dhdt(h.size());
  const double net = solver.rhs(t, h, dhdt, false);
  EXPECT_LT(std::abs(net), 1e-8 * q) << "inflow and outflow should balance at steady state";
  return worst;
}

// The steady flow of any law (SteadyLawFlow: the law inverted by TOMS 748, dh/dX = S(h) by Odeint)
// is the closed form where there is one: NDT's (6.9) with and without an outlet layer, Roering's
// constant slope (the root of K_d S/(1 − (S/S_c)²) = q), linear diffusion's q/K.
TEST(SteadyProfile, AnyLawsSteadyFlowIsTheClosedForm) {
  const double v = 0.047, R = 0.6;
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  for (double h_b : {0.0, 0.5e-3})
    for (double q : {1e-5, 1e-4, 1e-3}) {
      const double closed = SteadyNdtFlow{q, 0.068, 0.45, v, h_b}.global_slope(R);
      const SteadyLawFlow any{ndt, q, v, h_b};
      EXPECT_NEAR(any.global_slope(R) / closed, 1.0, 1e-9) << "q = " << q << ", h_b = " << h_b;
      const double closed_slope = SteadyNdtFlow{q, 0.068, 0.45, v, h_b}.slope(2e-3);
      EXPECT_NEAR(any.slope(2e-3) / closed_slope, 1.0, 1e-13);
    }
  const TransportOperator<Roering1999> roering(Roering1999{1e-3, 0.38}, 1e-3);
  for (double q : {1e-4, 1e-3, 1e-2}) {
    const double a = q / (0.38 * 0.38), s = (-1e-3 + std::sqrt(1e-6 + 4 * a * q)) / (2 * a);  // (q/S_c²)S² + K S − q = 0
    const SteadyLawFlow flow{roering, q, v, 0.5e-3};
    EXPECT_NEAR(flow.global_slope(R) / s, 1.0, 1e-12) << q;
  }
  const TransportOperator<LinearDiffusion> linear(LinearDiffusion{2e-3}, 0.0);
  const SteadyLawFlow diffusive{linear, 1e-3, v, 0.0};
  EXPECT_NEAR(diffusive.global_slope(R), 0.5, 1e-12);
  // A depth-weighted law without a critical slope cannot carry q in no depth at all.
  const TransportOperator<Sanchez2007> sanchez(Sanchez2007{0.01}, 0.0);
  EXPECT_THROW(SteadyLawFlow(sanchez, 1e-4, v, 0.0).global_slope(R), Error);
  EXPECT_GT(SteadyLawFlow(sanchez, 1e-4, v, 1e-3).global_slope(R), 0.0);
}

TEST(SteadyProfile, TimeDependentSolverConvergesToXiAtSecondOrder) {
  const double e1 = steady_state_error(75), e2 = steady_state_error(150), e3 = steady_state_error(300);
  std::printf("steady state vs ξ(h): max error %.3e / %.3e / %.3e m at dr = 8/4/2 mm (ratios %.2f, %.2f)\n", e1, e2, e3,
              e1 / e2, e2 / e3);
  EXPECT_LT(e2, 1e-3);
  EXPECT_NEAR(e1 / e2, 4.0, 1.0);
  EXPECT_NEAR(e2 / e3, 4.0, 1.0);
}

std::vector<double> cone(const ContinuumSolver& solver, double slope) {
  std::vector<double> h(solver.centres().size());
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = 1e-3 + slope * (0.04 - solver.centres()[i]);
  return h;
}

TEST(Singular, ConeAtAndBeyondTheAngleOfReposeRelaxesStably) {
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, 9.8);
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  const TransportOperator<Roering1999> roering(Roering1999{1e-3, 0.45}, 1e-3);
  for (const TransportModel* law : {static_cast<const TransportModel*>(&ndt), static_cast<const TransportModel*>(&roering)}) {
    for (double slope : {0.45, 0.6}) {  // S₀ = μ (= S_c) and steeper
      ContinuumSetup s;
      s.radius = 0.04;
      s.cells = 80;
      s.edge_height = 1e-3;
      s.rtol = 1e-5;
      ContinuumSolver solver(s, *law, plate);
      std::vector<double> h = cone(solver, slope);
      const double v0 = solver.volume(h);
      double t = 0, worst_budget = 0, min_h = 1;
      solver.advance(h, t, 1.0, [&](double, std::span<const double> hh) {
        worst_budget = std::max(worst_budget, std::abs(solver.volume(hh) - v0 - solver.net_boundary_volume()) / v0);
        for (double x : hh) min_h = std::min(min_h, x);
      });
      double max_slope = 0;
      for (std::size_t i = 0; i + 1 < h.size(); ++i) max_slope = std::max(max_slope, std::abs(h[i + 1] - h[i]) / solver.dr());
      for (double x : h) ASSERT_TRUE(std::isfinite(x));
      EXPECT_GT(solver.stats().continued_faces, 0) << "the continuation above S* must have been used";
      EXPECT_LT(max_slope, 0.45) << "after 1 s the interior slopes are below the critical slope";
      EXPECT_LT(worst_budget, 1e-13);
      EXPECT_GE(min_h, 0.0);
      EXPECT_LT(solver.volume(h), v0);
      std::printf("cone S0 = %.2f: %ld steps, %ld rejected, %ld continued faces, max slope after 1 s %.3f\n", slope,
                  solver.stats().steps, solver.stats().rejected, solver.stats().continued_faces, max_slope);
    }
  }
}

TEST(Singular, ExplicitReferenceSchemeRefusesAnUnstableStepInsteadOfProducingNonsense) {
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, 9.8);
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  ContinuumSetup s;
  s.radius = 0.04;
  s.cells = 80;
  s.scheme = TimeScheme::kExplicit;
  s.explicit_dt = 1e-5;
  ContinuumSolver solver(s, ndt, plate);
  std::vector<double> h = cone(solver, 0.45);
  double t = 0;
  try {
    solver.advance(h, t, 0.1);
    FAIL() << "the explicit scheme ran a cone at S = μ with dt = 1e-5 s";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kPhysics);
    EXPECT_NE(std::string(e.what()).find("exceeds the stability bound"), std::string::npos) << e.what();
  }
}

TEST(ExplicitReference, AgreesWithTheImplicitSchemeOnTheFig37Case) {
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, 9.8);
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  ContinuumSetup s;
  s.radius = 0.04;
  s.cells = 80;
  s.edge_height = 1e-3;
  ContinuumSetup e = s;
  e.scheme = TimeScheme::kExplicit;
  s.rtol = 1e-6;
  ContinuumSolver implicit(s, ndt, plate), explicit_(e, ndt, plate);
  std::vector<double> hi(80), he(80);
  for (std::size_t i = 0; i < 80; ++i) hi[i] = he[i] = 1e-3 + 9e-3 * (1 - std::pow(implicit.centres()[i] / 0.04, 1.6));
  double ti = 0, te = 0;
  implicit.advance(hi, ti, 0.5);
  explicit_.advance(he, te, 0.5);
  double worst = 0;
  for (std::size_t i = 0; i < 80; ++i) worst = std::max(worst, std::abs(hi[i] - he[i]));
  std::printf("fig 3.7 case to 0.5 s: implicit %ld steps, explicit %ld steps, max difference %.2e m\n",
              implicit.stats().steps, explicit_.stats().steps, worst);
  EXPECT_LT(worst, 1e-5 * 1e-2);  // 1e-5 of h(0) = 10 mm
}

}  // namespace
}  // namespace vibroheap
