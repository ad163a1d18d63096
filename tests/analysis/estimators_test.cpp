// Requirement (issue 4; research/continuum.md §4 checks 9–10): the flux estimator (A.7) returns the
// continuum solver's time-averaged face flux to round-off at cell faces in both geometries (and
// stays within its documented bound elsewhere); time bins, window slopes and τ(t) follow
// Appendix B; pattern matching (Appendix C) recovers a rigid shift to sub-sample precision, gives
// no motion for a changing trend over a static texture, stays within 10 % with grain-scale noise,
// and rejects low-correlation lags; v̄(S) from an NDT run collapses onto the law across positions.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "ndt.hpp"
#include "sinusoidal.hpp"
#include "vibroheap/analysis/profile_analysis.hpp"
#include "vibroheap/continuum/solver.hpp"

namespace vibroheap {
namespace {

struct Recorded {
  ProfileSequence seq;
  std::vector<std::vector<double>> transfer;  // face transfer at each frame
  std::vector<double> face_measure;
  double dr = 0;
};

Recorded relax(Geometry g, int cells, const std::vector<double>& frames) {
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, 9.8);
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  ContinuumSetup s;
  s.geometry = g;
  s.radius = 0.04;
  s.cells = cells;
  s.edge_height = 1e-3;
  s.rtol = 1e-7;
  ContinuumSolver solver(s, ndt, plate);
  Recorded rec;
  rec.dr = solver.dr();
  rec.seq.geometry = g;
  rec.seq.r = solver.centres();
  std::vector<double> h(static_cast<std::size_t>(cells));
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = 1e-3 + 9e-3 * (1 - std::pow(solver.centres()[i] / 0.04, 1.6));
  double t = 0;
  for (double tf : frames) {
    solver.advance(h, t, tf);
    rec.seq.add_frame(tf, h);
    rec.transfer.emplace_back(solver.face_transfer().begin(), solver.face_transfer().end());
  }
  for (int i = 0; i < cells; ++i) rec.face_measure.push_back(g == Geometry::kPlanar ? 1.0 : 2 * kPi * (i + 1) * solver.dr());
  return rec;
}

TEST(FluxEstimator, ReturnsTheSolversTimeAveragedFaceFluxToRoundOffAtFaces) {
  for (Geometry g : {Geometry::kPlanar, Geometry::kAxisymmetric}) {
    const Recorded rec = relax(g, 80, {0.0, 0.1, 0.3, 1.0, 2.5});
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k + 1 < rec.seq.frames(); ++k) {
      const double dt = rec.seq.times[k + 1] - rec.seq.times[k];
      for (std::size_t f = 0; f + 1 < rec.face_measure.size(); ++f) {
        const double face = double(f + 1) * rec.dr;
        const double solver_mean = (rec.transfer[k + 1][f] - rec.transfer[k][f]) / (rec.face_measure[f] * dt);
        worst = std::max(worst, std::abs(flux_estimate(rec.seq, k, k + 1, face) - solver_mean));
        scale = std::max(scale, std::abs(solver_mean));
      }
    }
    std::printf("%s: flux estimator vs solver face flux at faces: max difference %.1e of max |q| %.2e m²/s\n",
                geometry_name(g).c_str(), worst / scale, scale);
    EXPECT_LT(worst, 1e-11 * scale) << geometry_name(g);
  }
}

TEST(FluxEstimator, InsideACellTheErrorStaysWithinThePartialCellBound) {
  // The documented error: the partial cell counts with its average height, so the error is at most
  // the whole partial-cell term |Δh_j| ∫_{e_j}^{r′} r dr /(r′ Δt).
  const Recorded rec = relax(Geometry::kAxisymmetric, 80, {0.0, 0.5});
  const double dt = 0.5;
  for (std::size_t j = 2; j + 2 < rec.seq.r.size(); j += 7) {
    const double x = rec.seq.r[j], e = j * rec.dr;
    const double at_lower_face = (rec.transfer[1][j - 1] - rec.transfer[0][j - 1]) / (rec.face_measure[j - 1] * dt);
    const double at_upper_face = (rec.transfer[1][j] - rec.transfer[0][j]) / (rec.face_measure[j] * dt);
    const double interpolated = 0.5 * (at_lower_face + at_upper_face);
    const double dh = std::abs(rec.seq.frame(1)[j] - rec.seq.frame(0)[j]);
    const double bound = dh * 0.5 * (x * x - e * e) / (x * dt);
    EXPECT_LE(std::abs(flux_estimate(rec.seq, 0, 1, x) - interpolated), bound) << "r = " << x;
  }
}

TEST(TimeBins, LogBinsFollowAppendixBSnappedToFrames) {
  std::vector<double> frames;
  for (int k = 0; k <= 250; ++k) frames.push_back(0.02 * k);  // 5 s at the profiler's 50 Hz
  const auto bins = log_time_bins(frames, 0.0, 0.1, std::sqrt(2.0));
  ASSERT_GE(bins.size(), 8u);
  double edge = 0, dt = 0.1;
  for (std::size_t b = 0; b < bins.size(); ++b, dt *= std::sqrt(2.0)) {
    EXPECT_NEAR(frames[bins[b].first], edge, 0.0100001) << b;  // within half a frame
    edge += dt;
    if (b + 1 < bins.size()) {
      EXPECT_EQ(bins[b].second, bins[b + 1].first);
    }
  }
  const auto given = edge_time_bins(frames, {0.0, 0.5, 1.0, 1.0, 3.0});
  ASSERT_EQ(given.size(), 3u);  // the empty [1, 1] bin is dropped
  EXPECT_EQ(given[1], (std::pair<std::size_t, std::size_t>{25, 50}));
}

TEST(WindowFit, SlopeOfALineAndOfASymmetricParabolaAreExact) {
  std::vector<double> r, line, parabola;
  for (int i = 0; i < 100; ++i) {
    r.push_back(0.25e-3 + 0.5e-3 * i);
    line.push_back(0.01 - 0.3 * r.back());
    parabola.push_back(0.01 - 4.0 * r.back() * r.back());
  }
  const WindowFit a = window_fit(r, line, 15e-3 + 0.25e-3, 10e-3);
  EXPECT_NEAR(a.slope, -0.3, 1e-12);
  EXPECT_NEAR(a.height, 0.01 - 0.3 * 15.25e-3, 1e-14);
  EXPECT_EQ(a.samples, 21);
  // On a window symmetric about its centre, the least-squares slope of a parabola is its derivative.
  const WindowFit b = window_fit(r, parabola, 15.25e-3, 10e-3);
  EXPECT_NEAR(b.slope, -8.0 * 15.25e-3, 1e-12);
}

TEST(RelaxationTime, ExponentialDecayGivesItsTimeConstant) {
  ProfileSequence seq{.geometry = Geometry::kAxisymmetric, .r = {0.5e-3, 1.5e-3, 2.5e-3}, .times = {}, .h = {}};
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k, f = std::exp(-t / 0.8);
    const std::vector<double> h{3e-3 * f, 2e-3 * f, 1e-3 * f};
    seq.add_frame(t, h);
  }
  const auto tau = relaxation_time(seq);
  // Central differences of e^{−t/T} over ±h give exactly τ = T·(h/T)/sinh(h/T), O(h²) from T.
  const double x = 0.01 / 0.8, expected = 0.8 * x / std::sinh(x);
  for (std::size_t k = 1; k + 1 < tau.size(); ++k) EXPECT_NEAR(tau[k], expected, 1e-11) << k;
  EXPECT_NEAR(expected, 0.8, 0.8 * x * x / 6 * 1.001);
  EXPECT_NEAR(characteristic_height(seq)[0], (3e-3 + 2e-3 + 1e-3) / 3, 1e-15);
}

// A textured surface: a heap's slope with grain-scale bumps (wavelengths 0.6–2 mm), frozen in the
// grains, which move outward at `speed`; the trend may change in time independently.
ProfileSequence textured(double speed, bool texture_moves, double noise, std::uint64_t seed, bool shuffle = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0, 2 * kPi), wavelength(0.6e-3, 2e-3);
  std::normal_distribution<double> gauss(0, 1);
  std::vector<std::pair<double, double>> modes;
  for (int m = 0; m < 12; ++m) modes.emplace_back(2 * kPi / wavelength(rng), phase(rng));
  ProfileSequence seq{.geometry = Geometry::kAxisymmetric, .r = {}, .times = {}, .h = {}};
  for (int i = 0; i < 400; ++i) seq.r.push_back(0.1e-3 * i);
  for (int k = 0; k <= 30; ++k) {
    const double t = 0.02 * k;
    std::vector<double> h;
    for (double r : seq.r) {
      const double x = r - (texture_moves ? speed * t : 0.0);
      double bumps = 0;
      for (const auto& [kk, ph] : modes) bumps += 0.05e-3 * std::sin(kk * x + (shuffle ? phase(rng) : ph));
      const double trend = 0.012 - 0.25 * r - 1e-3 * t + 0.02 * t * r;  // lowering and flattening
      h.push_back(trend + bumps + noise * gauss(rng));
    }
    seq.add_frame(t, h);
  }
  return seq;
}

TEST(PatternMatching, RigidShiftIsRecoveredToSubSamplePrecision) {
  SurfaceVelocityOptions o;
  o.lag_offset = 0.04;
  for (double speed : {2e-3, 5e-3, 12.3e-3}) {
    const SurfaceVelocity v = surface_velocity(textured(speed, true, 0.0, 3), 0, 20e-3, o);
    ASSERT_EQ(v.lags_used, 6) << speed;
    // Sub-sample error: a tenth of the grid spacing over the shortest lag (0.06 s).
    EXPECT_NEAR(v.velocity, speed, 0.1 * 0.1e-3 / 0.06) << speed;
    EXPECT_GT(v.correlation, 0.9);
  }
}

TEST(PatternMatching, ChangingTrendOverStaticTextureGivesNoMotion) {
  SurfaceVelocityOptions o;
  o.lag_offset = 0.04;
  const SurfaceVelocity v = surface_velocity(textured(0.0, false, 0.0, 4), 0, 20e-3, o);
  ASSERT_GT(v.lags_used, 0);
  EXPECT_NEAR(v.velocity, 0.0, 0.1 * 0.1e-3 / 0.06);
}

TEST(PatternMatching, PureLinearTrendHasNothingToTrack) {
  ProfileSequence seq{.geometry = Geometry::kPlanar, .r = {}, .times = {}, .h = {}};
  for (int i = 0; i < 200; ++i) seq.r.push_back(0.1e-3 * i);
  for (int k = 0; k <= 30; ++k) {
    std::vector<double> h;
    for (double r : seq.r) h.push_back(0.01 - 0.3 * (r - 0.005 * 0.02 * k));
    seq.add_frame(0.02 * k, h);
  }
  const SurfaceVelocity v = surface_velocity(seq, 0, 10e-3, SurfaceVelocityOptions{});
  EXPECT_TRUE(std::isnan(v.velocity));
  EXPECT_EQ(v.lags_used, 0);
}

TEST(PatternMatching, GrainScaleNoiseKeepsTheEstimateWithinTenPercent) {
  SurfaceVelocityOptions o;
  o.lag_offset = 0.04;
  int trials = 0;
  double worst = 0;
  for (std::uint64_t seed = 10; seed < 30; ++seed, ++trials) {
    // σ = 20 µm, independent per sample and frame, against texture modes of 50 µm amplitude.
    const SurfaceVelocity v = surface_velocity(textured(5e-3, true, 20e-6, seed), 0, 20e-3, o);
    ASSERT_GT(v.lags_used, 0) << seed;
    worst = std::max(worst, std::abs(v.velocity / 5e-3 - 1));
  }
  std::printf("pattern matching with 20 µm noise: worst relative error over %d profiles %.3f\n", trials, worst);
  EXPECT_LT(worst, 0.10);
}

TEST(PatternMatching, LowCorrelationLagsAreRejected) {
  // Every frame has a fresh texture: nothing persists from one frame to the next. Unrelated
  // windows still reach the thesis's 0.4 at one of ~100 shifts now and then, so this is a rate:
  // over 20 textures (120 lags) few lags pass, and none with the f_cc of a real match (> 0.9).
  SurfaceVelocityOptions o;
  o.lag_offset = 0.04;
  int accepted = 0, estimates = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const SurfaceVelocity v = surface_velocity(textured(5e-3, true, 0.0, seed, /*shuffle=*/true), 0, 20e-3, o);
    accepted += v.lags_used;
    estimates += v.lags_used > 0;
    if (v.lags_used > 0) EXPECT_LT(v.correlation, 0.6) << seed;
    else EXPECT_TRUE(std::isnan(v.velocity));
  }
  std::printf("unrelated textures: %d of 120 lags accepted, %d of 20 windows with an estimate\n", accepted, estimates);
  EXPECT_LE(accepted, 12);
}

TEST(PatternMatching, SmoothProfilesWithoutTextureGiveNoEstimate) {
  // Issue 13: identical smooth frames gave v_t0 = −26 mm/s with a "correlation" of 1.94. A smooth
  // profile matches itself at every shift; with no texture there is nothing to follow.
  ProfileSequence seq{.geometry = Geometry::kAxisymmetric, .r = {}, .times = {}, .h = {}};
  for (int i = 0; i < 400; ++i) seq.r.push_back(0.1e-3 * i);
  for (int k = 0; k <= 30; ++k) {
    std::vector<double> h;
    for (double r : seq.r) h.push_back(0.012 * (1 - std::pow(r / 0.04, 1.6)));  // fig 3.7's shape, frozen
    seq.add_frame(0.02 * k, h);
  }
  SurfaceVelocityOptions o;
  for (double position : {5e-3, 15e-3, 25e-3, 35e-3}) {
    o.lag_offset = default_lag_offset(position);
    const SurfaceVelocity v = surface_velocity(seq, 0, position, o);
    EXPECT_EQ(v.lags_used, 0) << position;
    EXPECT_TRUE(std::isnan(v.velocity)) << position;
  }
}

TEST(PatternMatching, CorrelationStaysWithinPlusMinusOneWhenTheTextureGrows) {
  // (C.3) normalises by the first window alone, so a texture whose amplitude grows from frame to
  // frame would "correlate" above 1; vibroheap's f_cc is normalised by both windows.
  ProfileSequence grown = textured(5e-3, true, 0.0, 6);
  for (std::size_t k = 0; k < grown.frames(); ++k)
    for (std::size_t i = 0; i < grown.r.size(); ++i) {
      const double trend = 0.012 - 0.25 * grown.r[i];
      grown.h[k * grown.r.size() + i] = trend + (1 + 0.5 * double(k)) * (grown.h[k * grown.r.size() + i] - trend);
    }
  SurfaceVelocityOptions o;
  o.lag_offset = 0.04;
  const SurfaceVelocity v = surface_velocity(grown, 0, 20e-3, o);
  ASSERT_GT(v.lags_used, 0);
  EXPECT_LE(v.correlation, 1.0);
  EXPECT_GE(v.correlation, -1.0);
}

TEST(Collapse, NdtMeanVelocityCollapsesOntoTheLawAcrossPositions) {
  // The thesis's central observation (fig 3.3): v̄(S) from all positions lies on one curve. The
  // estimator's error here comes from averaging over a bin and over the ±5 mm slope window.
  std::vector<double> frames;
  for (int k = 0; k <= 250; ++k) frames.push_back(0.02 * k);
  const Recorded rec = relax(Geometry::kAxisymmetric, 80, frames);
  ProfileAnalysisOptions o;
  o.surface_velocity = false;
  const ProfileAnalysisResult r = analyze_profiles(rec.seq, o);
  const double v_vib = 0.04e-3 * 2 * kPi * 200.0, K = 0.068 * v_vib / (0.45 * 0.45);
  double worst = 0;
  int points = 0;
  for (std::size_t i = 0; i < r.slope.size(); ++i) {
    const double S = r.slope[i], law = K * S / (1 - S * S / (0.45 * 0.45));
    if (!(S > 0.02)) continue;  // at the centre the slope, and v̄, vanish
    worst = std::max(worst, std::abs(r.mean_velocity[i] / law - 1));
    ++points;
  }
  std::printf("v̄(S) collapse: %d (position, bin) points, worst deviation from the NDT curve %.3f\n", points, worst);
  EXPECT_GT(points, 20);
  EXPECT_LT(worst, 0.05);
}

}  // namespace
}  // namespace vibroheap
