// Requirement (issue 5; thesis §6.3): the energy-balance random walk (6.15) reaches 0.9 v̂₊ at the
// closed-form time (and so at the thesis's 0.72, 1.4, 4.0, 35 for S = 0.1–0.4, Γ = 6), its mean
// follows the NDT mean (6.17) up to a Γ-dependent inertia factor at small slopes and departs from
// it at large slopes (fig 6.6(b)); random_walk, relaxation_sequence and aggregate recover known
// values, and relaxation_sequence's uncertainties cover the truth on a seeded set.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "ndt.hpp"
#include "sinusoidal.hpp"
#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/continuum/random_walk.hpp"
#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/fitting/fitting_model.hpp"

namespace vibroheap {
namespace {

std::unique_ptr<FittingModel> model(const std::string& toml) {
  static const Registry registry = make_registry();
  const StudyFile f = parse_study_text(toml, "fit.toml");
  Diagnostics d;
  const ParameterSet p = resolve_plugin(f.root, PluginKind::kFittingModel, "", registry, d);
  if (!d.empty()) throw ConfigError(d);
  return registry.create<FittingModel>(p, 1);
}

TEST(RandomWalk, RiseTimeFollowsTheClosedFormAndTheThesis) {
  const double thesis[] = {0.72, 1.4, 4.0, 35.0};
  for (int k = 0; k < 4; ++k) {
    RandomWalkSlice s{.gamma = 6.0, .efficiency = 0.068, .friction = 0.45, .slope = 0.1 * (k + 1)};
    const double closed = s.rise_time_closed_form(), numeric = random_walk_rise_time(s);
    std::printf("S = %.1f: T(0.9 v+) closed form %.4f, integrated %.4f, thesis %.2f\n", s.slope, closed, numeric, thesis[k]);
    EXPECT_NEAR(numeric / closed, 1.0, 1e-4);
    // The thesis quotes two significant digits read from its integration: within 6 %.
    EXPECT_NEAR(closed / thesis[k], 1.0, 0.06);
  }
}

TEST(RandomWalk, MeanFollowsNdtAtSmallSlopesUpToInertiaAndDepartsAtLargeSlopes) {
  auto ratio = [](double gamma, double slope) {
    RandomWalkSlice s{.gamma = gamma, .slope = slope};
    return random_walk_mean_velocity(s, 50, 400) / s.ndt_mean();
  };
  // Small slopes: one Γ-dependent factor (the slice's inertia within a cycle), the same at every S.
  for (double gamma : {2.0, 6.0}) {
    const double base = ratio(gamma, 0.02);
    EXPECT_NEAR(ratio(gamma, 0.05) / base, 1.0, 0.02) << gamma;
    EXPECT_NEAR(ratio(gamma, 0.1) / base, 1.0, 0.03) << gamma;
    EXPECT_LT(ratio(gamma, 0.4), 0.6 * base) << "large slopes fall far below the NDT mean (fig 6.6(b))";
  }
  // The factor tends to 1 when the slice responds within a cycle (small Γ).
  EXPECT_GT(ratio(0.2, 0.05), 0.98);
  std::printf("⟨v̂⟩/NDT at Γ = 6: %.3f (S = 0.02), %.3f (S = 0.2), %.3f (S = 0.4); at Γ = 0.2: %.3f\n", ratio(6, 0.02),
              ratio(6, 0.2), ratio(6, 0.4), ratio(0.2, 0.05));
  // With little inertia v̂ swings between the terminal velocities (6.18)–(6.19).
  RandomWalkSlice fast{.gamma = 0.2, .slope = 0.2};
  const std::vector<double> v = random_walk_velocity(fast, 40);
  const auto last = v.end() - 2 * fast.steps_per_cycle;
  EXPECT_NEAR(*std::max_element(last, v.end()) / fast.terminal_plus(), 1.0, 0.01);
  EXPECT_NEAR(*std::min_element(last, v.end()) / fast.terminal_minus(), 1.0, 0.01);
}

TEST(RandomWalk, SeededRandomOmegaIsReproducibleAndLiesBetweenTheAlternatingMeanAndNdt) {
  RandomWalkSlice a{.slope = 0.2, .random_omega = true, .seed = 3}, b = a;
  EXPECT_EQ(random_walk_velocity(a, 50), random_walk_velocity(b, 50));
  a.seed = 4;
  EXPECT_NE(random_walk_velocity(a, 50), random_walk_velocity(b, 50));
  // Runs of equal Ω let the slice get closer to its terminal velocities than strict alternation,
  // so the random mean lies between the alternating mean and the NDT mean ("almost consistent
  // with the NDT model even if Ω is random", §6.3).
  for (double slope : {0.1, 0.2}) {
    RandomWalkSlice random{.slope = slope, .random_omega = true, .seed = 3}, alternating{.slope = slope};
    const double r = random_walk_mean_velocity(random, 50, 20000), alt = random_walk_mean_velocity(alternating, 50, 400);
    std::printf("S = %.1f: ⟨v̂⟩/NDT alternating %.3f, random %.3f\n", slope, alt / alternating.ndt_mean(), r / random.ndt_mean());
    EXPECT_GT(r, alt);
    EXPECT_LT(r, random.ndt_mean());
  }
}

TEST(RandomWalkFit, RecoversEfficiencyFromItsOwnMeanVelocities) {
  const double v_vib = 0.04 * 2 * M_PI * 200.0 * 1e-3;
  DataTable t;
  for (int i = 0; i < 12; ++i) {
    RandomWalkSlice s{.gamma = 6.0, .efficiency = 0.068, .friction = 0.45, .slope = 0.03 * (i + 1), .steps_per_cycle = 200};
    t.columns["slope"].push_back(s.slope);
    t.columns["mean_velocity"].push_back(random_walk_mean_velocity(s, 20, 100) * v_vib / (2 * M_PI));
  }
  const FitResult r = model("type = \"random_walk\"\nefficiency = 0.05\n")->fit(FitData{&t});
  EXPECT_NEAR(r.value[0] / 0.068, 1.0, 1e-8);
}

// Profiles of the fig 3.7 heap on a coarse grid (dr = 1 mm) at t = 0, 0.25, 0.5, 1 s.
ProfileSequence relaxing_heap(double c, double mu, double noise, std::uint64_t seed) {
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, kLabGravity);
  const TransportOperator<Ndt> ndt(Ndt{c, mu}, 1e-3);
  ContinuumSetup s;
  s.cells = 40;
  s.radius = 0.04;
  s.edge_height = 1e-3;
  s.rtol = 1e-10;
  s.atol = 1e-14;
  s.gamma_c = 0.0;
  ContinuumSolver solver(s, ndt, plate);
  ProfileSequence seq{.geometry = Geometry::kAxisymmetric, .r = solver.centres(), .times = {}, .h = {}};
  std::vector<double> h(40);
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = 1e-3 + 9e-3 * (1 - std::pow(solver.centres()[i] / 0.04, 1.6));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise);
  double t = 0;
  for (double tf : {0.0, 0.25, 0.5, 1.0}) {
    solver.advance(h, t, tf);
    std::vector<double> noisy = h;
    if (tf > 0 && noise > 0)
      for (double& x : noisy) x += gauss(rng);
    seq.add_frame(tf, noisy);
  }
  return seq;
}

TEST(RelaxationSequenceFit, RecoversCAndMuWithoutNoise) {
  const ProfileSequence seq = relaxing_heap(0.068, 0.45, 0.0, 1);
  const FitResult r = model("type = \"relaxation_sequence\"\nefficiency = 0.05\nfriction = 0.5\n")->fit(FitData{nullptr, &seq});
  std::printf("relaxation_sequence noiseless: c = %.10f, μ = %.10f (%d iterations)\n", r.value[0], r.value[1], r.iterations);
  EXPECT_NEAR(r.value[0] / 0.068, 1.0, 1e-8);
  EXPECT_NEAR(r.value[1] / 0.45, 1.0, 1e-8);
}

TEST(RelaxationSequenceFit, TwoSigmaIntervalsCoverTheTruthOnASeededSet) {
  const auto fit = model("type = \"relaxation_sequence\"\n");
  int inside = 0, total = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const ProfileSequence seq = relaxing_heap(0.068, 0.45, 20e-6, 500 + seed);  // 20 µm laser noise
    const FitResult r = fit->fit(FitData{nullptr, &seq});
    inside += std::abs(r.value[0] - 0.068) <= 2 * r.stddev[0];
    inside += std::abs(r.value[1] - 0.45) <= 2 * r.stddev[1];
    total += 2;
    if (seed == 0)
      std::printf("relaxation_sequence with 20 µm noise: c = %.5f ± %.5f, μ = %.4f ± %.4f, corr %.3f\n", r.value[0], r.stddev[0],
                  r.value[1], r.stddev[1], r.correlation[1]);
  }
  std::printf("relaxation_sequence ±2σ̂ coverage: %d of %d\n", inside, total);
  EXPECT_GE(inside, 34);  // 95 % of 40 is 38; binomial 3σ below it is 34
}

TEST(Aggregate, MeanAndSpreadAcrossRuns) {
  DataTable t;
  t.columns["efficiency"] = {0.06, 0.07, 0.08};
  t.columns["stddev"] = {0.01, 0.01, 0.02};
  const FitResult r = model("type = \"aggregate\"\n")->fit(FitData{&t});
  EXPECT_NEAR(r.value[0], 0.07, 1e-15);
  EXPECT_NEAR(r.stddev[0], 0.01, 1e-15);
  double weighted = 0;
  for (const auto& [name, v] : r.extras)
    if (name == "inverse_variance_weighted_mean") weighted = v;
  EXPECT_NEAR(weighted, (0.06 * 1e4 + 0.07 * 1e4 + 0.08 * 2500) / (1e4 + 1e4 + 2500), 1e-15);
  DataTable one;
  one.columns["efficiency"] = {0.06};
  EXPECT_THROW(model("type = \"aggregate\"\n")->fit(FitData{&one}), ConfigError);
}

}  // namespace
}  // namespace vibroheap
