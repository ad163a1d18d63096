// Requirement (issue 15): the shear-band stage of §5.3 — the (5.5) fit recovers v_t0 and h_s within
// 1 % from a noisy exponential profile whose bottom layer is trapped; it fits only the upper half
// of layers thicker than 5 d and counts the rest as "no estimate"; and from synthetic depth
// profiles built with a, c₀ and μ the whole stage (time-bin averaging, (5.5), (5.6), (3.10), χ-NDT)
// gives back a and c₀, and reports c₀/c and 1/χ(μ).
#include "vibroheap/study/shear_band.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "vibroheap/app/plugins.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

constexpr double kD = 0.5e-3;  // d [m]

std::vector<double> bin_centres(std::size_t bins) {
  std::vector<double> z(bins);
  for (std::size_t b = 0; b < bins; ++b) z[b] = (static_cast<double>(b) + 0.5) * kD;
  return z;
}

TEST(ShearBand, ExponentialFitRecoversTheProfileDespiteNoiseAndATrappedBottom) {
  const double v0 = 12e-3, hs = 2e-3, h = 20 * kD;  // a 10 mm layer, h_s = 4 d
  const std::vector<double> z = bin_centres(40);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.005 * v0);
  std::vector<double> v(z.size());
  for (std::size_t b = 0; b < z.size(); ++b) {
    // Below h/2 the grains are trapped (v ≈ 0, not the exponential's tail); below h there are none.
    v[b] = z[b] <= 0.5 * h ? v0 * std::exp(-z[b] / hs) + noise(rng) : z[b] <= h ? 0.02 * noise(rng) : std::nan("");
  }
  const ExponentialProfileEstimate e = fit_exponential_profile(z, v, h, kD, registry());
  ASSERT_TRUE(e.no_estimate.empty()) << e.no_estimate;
  EXPECT_EQ(e.points, 10);  // z′ = 0.25 … 4.75 mm: the upper half only
  EXPECT_NEAR(e.surface_velocity, v0, 0.01 * v0);
  EXPECT_NEAR(e.thickness, hs, 0.01 * hs);
  EXPECT_GT(e.surface_velocity_sigma, 0);
  EXPECT_LT(e.surface_velocity_sigma, 0.01 * v0);
  // The trapped layer pulls a fit of the whole layer away from the truth: the rule matters.
  std::vector<double> whole = v;
  const ExponentialProfileEstimate all = fit_exponential_profile(z, whole, 4 * h, kD, registry());
  EXPECT_GT(std::fabs(all.thickness - hs), 0.05 * hs) << "the trapped bottom should bias a fit over the whole layer";
}

TEST(ShearBand, ThinLayersAndSparseProfilesGiveNoEstimate) {
  const std::vector<double> z = bin_centres(40);
  std::vector<double> v(z.size());
  for (std::size_t b = 0; b < z.size(); ++b) v[b] = 5e-3 * std::exp(-z[b] / 1e-3);
  const ExponentialProfileEstimate thin = fit_exponential_profile(z, v, 4.9 * kD, kD, registry());
  EXPECT_EQ(thin.no_estimate, "layer thinner than 5 d");
  EXPECT_TRUE(std::isnan(thin.surface_velocity));
  EXPECT_TRUE(std::isnan(thin.thickness));
  std::vector<double> sparse(z.size(), std::nan(""));
  sparse[0] = v[0];
  sparse[1] = v[1];
  sparse[5] = v[5];  // below h/2 of a 6 d layer: not counted
  const ExponentialProfileEstimate few = fit_exponential_profile(z, sparse, 6 * kD, kD, registry());
  EXPECT_EQ(few.no_estimate, "fewer than 3 depth bins with grains in the upper half");
  EXPECT_EQ(few.points, 2);
}

double summary_value(const std::vector<SummaryEntry>& summary, const std::string& name) {
  for (const SummaryEntry& e : summary)
    if (e.name == name) return e.value;
  ADD_FAILURE() << "no summary entry " << name;
  return std::nan("");
}

TEST(ShearBand, TheStageRecoversAAndC0FromSyntheticDepthProfiles) {
  const double a = 2.2, c0 = 0.12, mu = 0.29, v_vib = 0.04e-3 * 2 * M_PI * 200;
  auto surface = [&](double S) { return c0 * v_vib / (mu * mu) * S / (1 - (S / mu) * (S / mu)); };  // (3.10)
  auto chi = [&](double S) { return a * S * (1 - std::exp(-1 / (a * S))); };                         // (6.2)
  const std::vector<double> positions{10e-3, 20e-3, 30e-3}, starts{0.0, 0.1, 0.24, 0.44, 0.72, 1.12};
  const std::vector<double> lengths{0.1, 0.14, 0.2, 0.28, 0.4, 0.56};
  const std::size_t np = positions.size(), nb = starts.size(), nz = 40;
  DataTable table;
  DepthProfiles depth{positions, bin_centres(nz), kD, {}, {}, {}};
  // Two frames per time bin; every bin at every position gets its own slope and height.
  std::vector<std::vector<double>> v0(np, std::vector<double>(nb)), hs = v0;
  for (std::size_t p = 0; p < np; ++p)
    for (std::size_t k = 0; k < nb; ++k) {
      const double S = 0.27 - 0.035 * static_cast<double>(k) - 0.02 * static_cast<double>(p);
      const double h = (p == 2 && k == nb - 1) ? 4 * kD : (18.0 - 5.0 * static_cast<double>(p)) * kD;  // one thin layer
      v0[p][k] = surface(S);
      hs[p][k] = a * S * h;  // (5.6)
      table.columns["slope"].push_back(S);
      table.columns["height"].push_back(h);
      table.columns["mean_velocity"].push_back(chi(S) * surface(S));  // (6.1)
      table.columns["position"].push_back(positions[p]);
      table.columns["bin_start"].push_back(starts[k]);
      table.columns["bin_length"].push_back(lengths[k]);
    }
  for (std::size_t k = 0; k < nb; ++k)
    for (double fraction : {0.4, 0.9}) {
      depth.times.push_back(starts[k] + fraction * lengths[k]);
      for (std::size_t p = 0; p < np; ++p)
        for (std::size_t b = 0; b < nz; ++b) {
          // The two frames straddle the bin's profile, so only their mean is the exponential.
          const double wobble = fraction < 0.5 ? 1.05 : 0.95;
          depth.velocity.push_back(wobble * v0[p][k] * std::exp(-depth.depth[b] / hs[p][k]));
          depth.packing_fraction.push_back(0.8);
        }
    }
  const std::vector<DerivedValue> derived{{"vibration_velocity", Value{v_vib * 1e3}, "mm/s", "the test"}};
  const auto file = std::filesystem::temp_directory_path() / ("vibroheap_shear_band_" + std::to_string(::getpid()) + ".h5");
  std::vector<Figure> figures;
  std::vector<SummaryEntry> summary;
  {
    OutputFile out(file);
    run_shear_band(table, depth, ShearBandOptions{mu}, derived, registry(), out, figures, summary);
    out.commit();
  }
  EXPECT_NEAR(summary_value(summary, "fits/shear_band/shear_band_ratio/shear_band"), a, 1e-6 * a);
  EXPECT_NEAR(summary_value(summary, "fits/shear_band/ndt_surface/surface_efficiency"), c0, 1e-6 * c0);
  EXPECT_NEAR(summary_value(summary, "fits/shear_band/ndt_shear_band/surface_efficiency"), c0, 1e-6 * c0);
  const double c = summary_value(summary, "fits/shear_band/ndt/efficiency");
  EXPECT_NEAR(summary_value(summary, "shear_band/c0_over_c"), c0 / c, 1e-9);
  const double am = a * mu;
  EXPECT_NEAR(summary_value(summary, "shear_band/inverse_chi_at_friction"), 1 / (am * (1 - std::exp(-1 / am))), 1e-6);
  const InputFile in(file);
  double estimates = -1, thin = -1;
  for (const auto& [name, value] : in.numeric_attributes("/analysis/shear_band")) {
    if (name == "estimates") estimates = value;
    if (name == "no_estimate_thin_layer") thin = value;
  }
  EXPECT_EQ(estimates, double(np * nb - 1));
  EXPECT_EQ(thin, 1.0);
  EXPECT_FALSE(figures.empty());
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace vibroheap
