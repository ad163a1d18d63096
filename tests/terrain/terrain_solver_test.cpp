// Requirement (issue 40): the transport laws on a 2D (x, y) raster. The terrain solver's Jacobian
// is exact (central differences of its right-hand side); volume is conserved to round-off with
// closed edges; linear diffusion of a Gaussian is the analytic spreading Gaussian; an axisymmetric
// NDT heap on the raster is the axisymmetric solver's h(r, t); slopes beyond the law's critical
// slope relax without NaN, the continuation counted; fixed and open edges let material out.
#include <gtest/gtest.h>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

#include "linear_diffusion.hpp"
#include "ndt.hpp"
#include "roering1999.hpp"
#include "sinusoidal.hpp"
#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/terrain/solver.hpp"

namespace vibroheap {
namespace {

const Sinusoidal kPlate(0.04e-3, 200.0, 0.0, 9.8);  // v_vib = 50.3 mm/s, Γ = 6.4

struct Grid {
  TerrainSetup setup;
  std::vector<double> x, y;  // cell centres
  Grid(int nx, int ny, double dx, double dy, double x0 = 0, double y0 = 0) {
    setup.nx = nx;
    setup.ny = ny;
    setup.dx = dx;
    setup.dy = dy;
    for (int i = 0; i < nx; ++i) x.push_back(x0 + (i + 0.5) * dx);
    for (int j = 0; j < ny; ++j) y.push_back(y0 + (j + 0.5) * dy);
  }
  std::size_t cells() const { return x.size() * y.size(); }
  template <class F>
  std::vector<double> field(F f) const {
    std::vector<double> out;
    for (double yj : y)
      for (double xi : x) out.push_back(f(xi, yj));
    return out;
  }
};

TEST(TerrainSolver, JacobianMatchesCentralDifferencesOfTheRightHandSide) {
  Grid g(7, 6, 1e-3, 1.5e-3);
  g.setup.edges = {TerrainEdge::kFixed, TerrainEdge::kOpen, TerrainEdge::kClosed, TerrainEdge::kOpen};
  // A rough surface over a sloping bedrock with a hole of nodata, under NDT near its critical slope.
  const auto bedrock = g.field([](double x, double y) { return 0.1 * x + 0.05 * y; });
  std::vector<double> z = g.field([](double x, double y) { return 0.1 * x + 0.05 * y + 2e-3 + 1e-3 * std::sin(1e3 * x) * std::cos(7e2 * y); });
  std::vector<std::uint8_t> active(g.cells(), 1);
  active[3 * 7 + 3] = 0;
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  TerrainSolver solver(g.setup, ndt, kPlate, bedrock, active, {}, z);
  std::vector<double> f(z.size()), up(z.size()), down(z.size());
  solver.rhs(0.0, z, f, true);
  double worst = 0, scale = 0;
  for (std::size_t col = 0; col < z.size(); ++col) {
    if (!active[col]) continue;
    const double step = 1e-9;
    std::vector<double> zu = z, zd = z;
    zu[col] += step;
    zd[col] -= step;
    solver.rhs(0.0, zu, up, false);
    solver.rhs(0.0, zd, down, false);
    solver.rhs(0.0, z, f, true);
    for (std::size_t row = 0; row < z.size(); ++row) {
      const double numeric = (up[row] - down[row]) / (2 * step);
      scale = std::max(scale, std::abs(numeric));
      worst = std::max(worst, std::abs(solver.jacobian_entry(row, col) - numeric));
    }
  }
  EXPECT_GT(scale, 0);
  EXPECT_LT(worst, 1e-6 * scale) << "largest difference " << worst << " of " << scale;
}

TEST(TerrainSolver, ClosedEdgesConserveVolumeToRoundOff) {
  Grid g(24, 20, 1e-3, 1e-3);
  const auto bedrock = g.field([](double, double) { return 0.0; });
  std::vector<double> z = g.field([](double x, double y) { return std::max(0.5e-3, 8e-3 - 0.4 * std::hypot(x - 12e-3, y - 10e-3)); });
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  TerrainSolver solver(g.setup, ndt, kPlate, bedrock, std::vector<std::uint8_t>(g.cells(), 1), {}, z);
  const double before = solver.volume(z);
  double t = 0;
  solver.advance(z, t, 0.5);
  EXPECT_NEAR(solver.volume(z) / before, 1.0, 1e-13);
  EXPECT_EQ(solver.net_boundary_volume(), 0.0);
  EXPECT_GT(solver.stats().steps, 5);
  for (double v : z) EXPECT_TRUE(std::isfinite(v));
}

TEST(TerrainSolver, LinearDiffusionOfAGaussianIsTheSpreadingGaussian) {
  // ∂z/∂t = K∇²z: a Gaussian of width σ₀ has width √(σ₀² + 2Kt) and keeps its volume.
  const double K = 1e-4, sigma0 = 4e-3, t_end = 0.05, L = 60e-3;
  Grid g(60, 60, L / 60, L / 60, -L / 2, -L / 2);
  const double amplitude = 5e-3;
  auto gaussian = [&](double x, double y, double t) {
    const double s2 = sigma0 * sigma0 + 2 * K * t;
    return amplitude * sigma0 * sigma0 / s2 * std::exp(-(x * x + y * y) / (2 * s2));
  };
  const auto bedrock = g.field([](double, double) { return 0.0; });
  std::vector<double> z = g.field([&](double x, double y) { return gaussian(x, y, 0); });
  const TransportOperator<LinearDiffusion> linear(LinearDiffusion{K}, 0.0);
  g.setup.rtol = 1e-7;
  g.setup.atol = 1e-12;
  TerrainSolver solver(g.setup, linear, kPlate, bedrock, std::vector<std::uint8_t>(g.cells(), 1), {}, z);
  double t = 0;
  solver.advance(z, t, t_end);
  const auto exact = g.field([&](double x, double y) { return gaussian(x, y, t_end); });
  double worst = 0;
  for (std::size_t c = 0; c < z.size(); ++c) worst = std::max(worst, std::abs(z[c] - exact[c]));
  std::printf("Gaussian, 60 × 60 cells of 1 mm: max |z − exact| = %.3g of %.3g\n", worst, exact[30 * 60 + 30]);
  EXPECT_LT(worst, 5e-3 * amplitude);  // second-order space error at σ₀/dx = 4
}

TEST(TerrainSolver, AnAxisymmetricHeapOnTheRasterIsTheAxisymmetricSolversHeap) {
  // The default study's heap (R = 40 mm, power law, NDT) in one quadrant: closed symmetry edges at
  // x = 0 and y = 0, and h(r) compared with the axisymmetric solver on the same spacing.
  const double R = 40e-3, dr = 1e-3, peak = 10e-3, h_edge = 1e-3;
  auto initial = [&](double r) { return r >= R ? h_edge : h_edge + (peak - h_edge) * (1 - std::pow(r / R, 1.6)); };
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  ContinuumSetup axis;
  axis.radius = 56e-3;
  axis.cells = 56;
  axis.edge = EdgeCondition::kWall;
  axis.rtol = 1e-7;
  axis.atol = 1e-11;
  ContinuumSolver reference(axis, ndt, kPlate);
  std::vector<double> h(reference.centres().size());
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = initial(reference.centres()[i]);
  Grid g(56, 56, dr, dr);
  g.setup.rtol = 1e-7;
  g.setup.atol = 1e-11;
  const auto bedrock = g.field([](double, double) { return 0.0; });
  std::vector<double> z = g.field([&](double x, double y) { return initial(std::hypot(x, y)); });
  TerrainSolver solver(g.setup, ndt, kPlate, bedrock, std::vector<std::uint8_t>(g.cells(), 1), {}, z);
  double t = 0, t_ref = 0;
  solver.advance(z, t, 0.5);
  reference.advance(h, t_ref, 0.5);
  // Along the diagonal and the axes, inside R: the raster's h at radius r against h(r).
  double worst = 0;
  for (int j = 0; j < 56; ++j)
    for (int i = 0; i < 56; ++i) {
      const double r = std::hypot(g.x[std::size_t(i)], g.y[std::size_t(j)]);
      if (r > 0.8 * R) continue;
      const double k = r / dr - 0.5;
      const std::size_t k0 = std::size_t(std::max(0.0, std::floor(k)));
      const double w = std::clamp(k - double(k0), 0.0, 1.0);
      const double expected = (1 - w) * h[k0] + w * h[k0 + 1];
      worst = std::max(worst, std::abs(z[std::size_t(j * 56 + i)] - expected) / h[0]);
    }
  std::printf("heap on the raster vs the axisymmetric solver at 0.5 s: max |Δh|/h(0) = %.3g (h(0) %.4g mm)\n", worst, h[0] * 1e3);
  EXPECT_LT(worst, 5e-3);
}

// Roering et al.'s (1999) steady hillslope: uniform uplift U against a base level held at the
// fixed edge, a crest at the closed one. At steady state q(x) = U x, so the slope solves
// K S/(1 − (S/S_c)²) = U x and z(x) = ∫ₓ S; the raster's steady ridge converges to it at second
// order (the finite volumes integrate S by the midpoint rule).
TEST(TerrainSolver, RoeringsSteadyRidgeConvergesAtSecondOrder) {
  const double K = 1e-4, Sc = 0.6, L = 0.05, U = 1e-4 * 0.48 / (1 - 0.64) / L;  // S reaches 0.8 S_c at the base
  const TransportOperator<Roering1999> roering(Roering1999{K, Sc}, 1e-3);
  auto slope = [&](double x) {  // the root of (U x/S_c²) S² + K S − U x = 0
    if (x <= 0) return 0.0;
    const double a = U * x / (Sc * Sc);
    return 2 * U * x / (K + std::sqrt(K * K + 4 * a * U * x));
  };
  std::vector<double> errors;
  for (int nx : {25, 50, 100}) {
    Grid g(nx, 1, L / nx, L / nx);
    g.setup.edges = {TerrainEdge::kClosed, TerrainEdge::kFixed, TerrainEdge::kClosed, TerrainEdge::kClosed};
    g.setup.rtol = 1e-9;
    g.setup.atol = 1e-13;
    const auto bedrock = g.field([](double, double) { return -1.0; });
    std::vector<double> z(g.cells(), 0.0);
    TerrainSolver solver(g.setup, roering, kPlate, bedrock, std::vector<std::uint8_t>(g.cells(), 1), {}, z);
    solver.set_uplift(std::vector<double>(g.cells(), U));
    double t = 0;
    solver.advance(z, t, 2000.0);  // many times L²/K: steady
    // The base level: the fixed edge's ghost, at x = L + dx/2, stays at z = 0.
    const double base = L + 0.5 * g.setup.dx;
    double worst = 0, crest = 0;
    for (int i = 0; i < nx; ++i) {
      const double x = g.x[std::size_t(i)];
      const double exact = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(slope, x, base, 15, 1e-14);
      crest = std::max(crest, exact);
      worst = std::max(worst, std::abs(z[std::size_t(i)] - exact));
    }
    errors.push_back(worst / crest);
    std::printf("Roering's steady ridge, %d cells: max |z − z_exact|/z(0) = %.3g\n", nx, worst / crest);
  }
  EXPECT_LT(errors.back(), 1e-3);
  EXPECT_NEAR(errors[0] / errors[1], 4.0, 0.8) << "second order";
  EXPECT_NEAR(errors[1] / errors[2], 4.0, 0.8) << "second order";
}

TEST(TerrainSolver, SlopesBeyondTheCriticalSlopeRelaxWithoutNaNAndAreCounted) {
  Grid g(30, 10, 1e-3, 1e-3);
  g.setup.edges = {TerrainEdge::kClosed, TerrainEdge::kOpen, TerrainEdge::kClosed, TerrainEdge::kClosed};
  // Roering's flux does not depend on the layer (D = 1): a bedrock far below, so the layer never
  // runs out, and a ramp at 1.2 S_c of its law (S_c = 0.45): 0.54.
  const auto bedrock = g.field([](double, double) { return -1.0; });
  std::vector<double> z = g.field([](double x, double) { return 1e-3 + 0.54 * (30e-3 - x); });
  const TransportOperator<Roering1999> roering(Roering1999{1e-4, 0.45}, 1e-3);
  TerrainSolver solver(g.setup, roering, kPlate, bedrock, std::vector<std::uint8_t>(g.cells(), 1), {}, z);
  const double before = solver.volume(z);
  double t = 0;
  solver.advance(z, t, 0.2);
  for (double v : z) ASSERT_TRUE(std::isfinite(v));
  EXPECT_GT(solver.stats().continued_faces, 0);
  EXPECT_NEAR(solver.stats().max_slope_ratio, 1.2, 0.01);
  // What left through the open edge is what the terrain lost.
  EXPECT_NEAR(solver.volume(z) - before, solver.net_boundary_volume(), 1e-12 * before);
  EXPECT_LT(solver.net_boundary_volume(), 0.0);
}

}  // namespace
}  // namespace vibroheap
