// Requirement (issue 3): each transport law's derivatives (∂q/∂h, ∂q/∂S through dual numbers) give
// the solver's analytic tridiagonal Jacobian; it must match central finite differences of the
// right-hand side, for every law, both geometries and both edge conditions, including faces on the
// singular continuation.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "linear_diffusion.hpp"
#include "ndt.hpp"
#include "ndt_shear_band.hpp"
#include "ndt_surface.hpp"
#include "roering1999.hpp"
#include "sanchez2007.hpp"
#include "sinusoidal.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {
namespace {

void expect_jacobian_matches_finite_differences(const TransportModel& law, const char* name) {
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, 9.8);
  for (Geometry g : {Geometry::kPlanar, Geometry::kAxisymmetric}) {
    for (EdgeCondition edge : {EdgeCondition::kOutflow, EdgeCondition::kWall}) {
      ContinuumSetup s;
      s.geometry = g;
      s.edge = edge;
      s.radius = 0.04;
      s.cells = 20;
      s.edge_height = 1e-3;
      s.influx = 1e-8;
      ContinuumSolver solver(s, law, plate);
      // A bumpy heap with slopes from 0 to beyond 0.45 (the singular continuation is exercised).
      std::vector<double> h(20);
      for (std::size_t i = 0; i < h.size(); ++i)
        h[i] = 1e-3 + 0.25 * (0.04 - solver.centres()[i]) + 4e-4 * std::sin(3.0 * double(i));
      std::vector<double> f(20), fp(20), fm(20);
      solver.rhs(0.1, h, f, true);
      const std::vector<double> lower(solver.jacobian_lower().begin(), solver.jacobian_lower().end());
      const std::vector<double> diag(solver.jacobian_diag().begin(), solver.jacobian_diag().end());
      const std::vector<double> upper(solver.jacobian_upper().begin(), solver.jacobian_upper().end());
      double scale = 0;
      for (double d : diag) scale = std::max(scale, std::abs(d));
      for (std::size_t j = 0; j < h.size(); ++j) {
        const double eps = 1e-9;
        std::vector<double> hp = h, hm = h;
        hp[j] += eps;
        hm[j] -= eps;
        solver.rhs(0.1, hp, fp, false);
        solver.rhs(0.1, hm, fm, false);
        for (std::size_t i = 0; i < h.size(); ++i) {
          const double fd = (fp[i] - fm[i]) / (2 * eps);
          const double analytic = i == j ? diag[i] : (i + 1 == j ? upper[i] : (j + 1 == i ? lower[i] : 0.0));
          EXPECT_NEAR(analytic, fd, 1e-5 * scale) << name << " " << geometry_name(g) << " J(" << i << "," << j << ")";
        }
      }
    }
  }
}

TEST(Jacobian, EveryLawMatchesFiniteDifferences) {
  expect_jacobian_matches_finite_differences(TransportOperator<Ndt>(Ndt{0.068, 0.45}, 1e-3), "ndt");
  expect_jacobian_matches_finite_differences(TransportOperator<NdtSurface>(NdtSurface{0.11, 0.45, 0.5}, 1e-3), "ndt_surface");
  expect_jacobian_matches_finite_differences(TransportOperator<NdtShearBand>(NdtShearBand{0.12, 0.45, 3.6}, 1e-3),
                                             "ndt_shear_band");
  expect_jacobian_matches_finite_differences(TransportOperator<Roering1999>(Roering1999{1e-3, 0.45}, 1e-3), "roering1999");
  expect_jacobian_matches_finite_differences(TransportOperator<LinearDiffusion>(LinearDiffusion{1e-3}, 0.0),
                                             "linear_diffusion");
  expect_jacobian_matches_finite_differences(TransportOperator<Sanchez2007>(Sanchez2007{0.01}, 0.0), "sanchez2007");
}

// A law added as a plugin alone (no header): built through the registry like a study builds it.
std::unique_ptr<TransportModel> law_from(const std::string& toml) {
  static const Registry registry = [] {
    Registry r;
    register_transport_laws(r);
    return r;
  }();
  const StudyFile f = parse_study_text(toml, "law.toml");
  Diagnostics d;
  const ParameterSet p = resolve_plugin(f.root, PluginKind::kTransportLaw, "laws.0", registry, d);
  if (!d.empty()) throw ConfigError(d);
  return registry.create<TransportModel>(p, 1);
}

TEST(TransportLaws, PowerLawCreepIsItsFormulaWithAnExactJacobian) {
  // q = K (h/h_ref)^m S^n: the plugin of docs/writing-plugins.md, with its own depth factor.
  const auto law = law_from("type = \"power_law_creep\"\ncoefficient = 50.0\nreference_depth = 2.0\n"
                            "depth_exponent = 2.0\nslope_exponent = 3.0\n");
  for (double h : {0.0, 1e-3, 4e-3})
    for (double S : {0.0, 0.1, 0.3})
      EXPECT_NEAR(law->flux(h, S, 0.05), 50e-6 * std::pow(h / 2e-3, 2.0) * std::pow(S, 3.0), 1e-18) << h << " " << S;
  EXPECT_TRUE(law->depth_weighted());
  EXPECT_TRUE(std::isinf(law->critical_slope()));
  expect_jacobian_matches_finite_differences(*law, "power_law_creep");
  expect_jacobian_matches_finite_differences(*law_from("type = \"power_law_creep\"\n"), "power_law_creep (m = n = 1)");
}

TEST(TransportLaws, FluxesMatchTheirEquations) {
  const double v = 0.0503, S = 0.2, h = 0.005;
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  EXPECT_NEAR(ndt.flux(h, S, v), h * 0.068 * v / (0.45 * 0.45) * S / (1 - (S / 0.45) * (S / 0.45)), 1e-18);
  const double a = 3.6, chi = a * S * (1 - std::exp(-1 / (a * S)));
  const TransportOperator<NdtShearBand> band(NdtShearBand{0.12, 0.45, a}, 1e-3);
  EXPECT_NEAR(band.flux(h, S, v), chi * h * 0.12 * v / (0.45 * 0.45) * S / (1 - (S / 0.45) * (S / 0.45)), 1e-18);
  const TransportOperator<Roering1999> roering(Roering1999{1e-3, 0.38}, 1e-3);
  EXPECT_NEAR(roering.flux(h, S, v), 1e-3 * S / (1 - (S / 0.38) * (S / 0.38)), 1e-18);
  EXPECT_NEAR(roering.flux(2 * h, S, v), roering.flux(h, S, v), 1e-18) << "Roering's flux does not depend on h";
  const TransportOperator<Sanchez2007> sanchez(Sanchez2007{0.01}, 0.0);
  EXPECT_NEAR(sanchez.flux(h, S, v), 2 * 0.01 * h * S, 1e-18);
  // Above S* the continuation is linear and C¹ at S*.
  const double s_star = (1 - 1e-3) * 0.45;
  EXPECT_NEAR(ndt.velocity(s_star * (1 + 1e-12), v), ndt.velocity(s_star, v), 1e-9 * ndt.velocity(s_star, v));
  EXPECT_TRUE(std::isfinite(ndt.flux(h, 0.9, v)));
  EXPECT_GT(ndt.flux(h, 0.9, v), ndt.flux(h, 0.45, v));
}

// The solver's forward sensitivities ∂h/∂p (advance_with_sensitivities, the fits' exact relaxation
// Jacobian) against central differences of whole solver runs at tight tolerances: NDT on a heap and
// on a cone steeper than μ (faces on the continuation, whose S* moves with μ), Roering on a planar
// heap against a wall.
template <class Law>
void expect_sensitivities_match_differences(std::array<double, Law::kParameters.size()> p, ContinuumSetup setup,
                                            double (*initial)(double), const char* name) {
  constexpr std::size_t K = Law::kParameters.size();
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, 9.8);
  setup.rtol = 1e-11;
  setup.atol = 1e-13;
  auto run = [&](const std::array<double, K>& q, std::vector<double>* sensitivity) {
    const TransportOperator<Law> law(rebind_law<Law>(q.data()), 1e-3);
    ContinuumSolver solver(setup, law, plate);
    std::vector<double> h(solver.centres().size());
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = initial(solver.centres()[i]);
    double t = 0;
    if (sensitivity) {
      sensitivity->assign(K * h.size(), 0.0);
      solver.advance_with_sensitivities(h, *sensitivity, q, t, 0.3);
    } else {
      solver.advance(h, t, 0.3);
    }
    return h;
  };
  std::vector<double> sensitivity;
  const std::vector<double> h = run(p, &sensitivity);
  const std::size_t n = h.size();
  for (std::size_t k = 0; k < K; ++k) {
    const double step = 1e-5 * p[k];
    auto up = p, down = p;
    up[k] += step;
    down[k] -= step;
    const std::vector<double> h_up = run(up, nullptr), h_down = run(down, nullptr);
    double scale = 0, worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double numeric = (h_up[i] - h_down[i]) / (2 * step);
      scale = std::max(scale, std::abs(numeric));
      worst = std::max(worst, std::abs(sensitivity[k * n + i] - numeric));
    }
    std::printf("%s ∂h/∂%s: largest difference %.2e of %.2e\n", name, std::string(Law::kParameters[k]).c_str(), worst, scale);
    EXPECT_GT(scale, 0) << name << " ∂h/∂" << Law::kParameters[k];
    EXPECT_LT(worst, 1e-6 * scale) << name << " ∂h/∂" << Law::kParameters[k] << ": largest difference " << worst << " of " << scale;
  }
}

TEST(SolverSensitivities, MatchCentralDifferencesOfWholeRuns) {
  ContinuumSetup heap;
  heap.radius = 0.04;
  heap.cells = 40;
  heap.edge_height = 1e-3;
  expect_sensitivities_match_differences<Ndt>({0.068, 0.45}, heap, [](double r) { return 1e-3 + 9e-3 * (1 - std::pow(r / 0.04, 1.6)); },
                                              "ndt, heap");
  expect_sensitivities_match_differences<Ndt>({0.068, 0.45}, heap, [](double r) { return std::max(1e-3, 15e-3 - 0.5 * r); },
                                              "ndt, cone at S = 0.5 > μ");
  ContinuumSetup box = heap;
  box.geometry = Geometry::kPlanar;
  box.edge = EdgeCondition::kWall;
  expect_sensitivities_match_differences<Roering1999>({1e-4, 0.45}, box, [](double x) { return 2e-3 + 8e-3 * std::exp(-x / 0.01); },
                                                      "roering1999, planar, wall");
}

}  // namespace
}  // namespace vibroheap
