// Requirement (issue 5): each algebraic fitting model recovers known parameters exactly (1e-8)
// from noiseless synthetic data; with Gaussian noise its ±2σ̂ intervals cover the truth in about
// 95 % of 200 seeded realisations; estimates and standard deviations agree with scipy's curve_fit
// (1e-6 and 1e-3 relative); and bad data (empty, NaN, slopes ≥ a fixed μ, fewer points than
// parameters) is a clear error.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/fitting/fitting_model.hpp"

namespace vibroheap {
namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

std::unique_ptr<FittingModel> model(const std::string& toml) {
  const StudyFile f = parse_study_text(toml, "fit.toml");
  Diagnostics d;
  const ParameterSet p = resolve_plugin(f.root, PluginKind::kFittingModel, "", registry(), d);
  if (!d.empty()) throw ConfigError(d);
  return registry().create<FittingModel>(p, 1);
}

FitResult fit(const std::string& toml, const DataTable& t) { return model(toml)->fit(FitData{&t}); }

const double kV = 0.04e-3 * 2 * M_PI * 200;  // v_vib of the default condition [m/s]

struct Case {
  std::string name, toml, x, y;
  std::vector<double> truth;  // in the model's parameter units
  std::function<double(double)> law;
  double x_lo, x_hi, noise;   // noise σ in y units
};

std::vector<Case> cases() {
  const double c = 0.068, mu = 0.45, c0 = 0.12, a = 3.6, kd = 1000.0, sc = 0.38, v0 = 12.0, hs = 1.5, ab = 2.2;
  auto ndt = [=](double S, double cc, double m) { return cc * kV / (m * m) * S / (1 - S * S / (m * m)); };
  auto chi = [](double S, double aa) { return aa * S * (1 - std::exp(-1 / (aa * S))); };
  return {
      {"ndt (μ fixed)", "type = \"ndt\"\n", "slope", "mean_velocity", {c, mu}, [=](double S) { return ndt(S, c, mu); },
       0.02, 0.4, 2e-4},
      {"ndt (c, μ free)", "type = \"ndt\"\nfix_friction = false\nfriction = 0.5\n", "slope", "mean_velocity", {c, mu},
       [=](double S) { return ndt(S, c, mu); }, 0.02, 0.4, 2e-4},
      {"ndt_surface", "type = \"ndt_surface\"\n", "slope", "surface_velocity", {c0}, [=](double S) { return ndt(S, c0, mu); },
       0.02, 0.4, 4e-4},
      {"ndt_shear_band", "type = \"ndt_shear_band\"\n", "slope", "mean_velocity", {a},
       [=](double S) { return chi(S, a) * ndt(S, c0, mu); }, 0.02, 0.4, 2e-4},
      {"roering1999", "type = \"roering1999\"\n", "slope", "flux", {kd, sc},
       [=](double S) { return kd * 1e-6 * S / (1 - S * S / (sc * sc)); }, 0.02, 0.33, 2e-5},
      {"exponential_profile", "type = \"exponential_profile\"\nheight = 10.0\n", "depth", "velocity", {v0, hs},
       [=](double z) { return v0 * 1e-3 * std::exp(-z / (hs * 1e-3)); }, 0.0, 5e-3, 2e-4},
      {"shear_band_ratio", "type = \"shear_band_ratio\"\n", "slope", "shear_band_ratio", {ab},
       [=](double S) { return ab * S; }, 0.02, 0.4, 0.03},
      {"linear", "type = \"linear\"\n", "x", "y", {0.01, 1.5}, [](double x) { return 0.01 + 1.5 * x; }, 0.0, 1.0, 0.01},
      {"saturating_exponential (fig 4.2)", "type = \"saturating_exponential\"\nplateau = 0.3\ndepth = 0.1\nrate = 3.0\n", "x", "y",
       {0.36, 0.15, 4.6}, [](double m) { return 0.36 - 0.15 * std::exp(-4.6 * m); }, 0.05, 1.0, 0.004},
      {"ndt_shear_band (c₀, a fixed)",
       "type = \"ndt_shear_band\"\nfix_shear_band = true\nfix_surface_efficiency = false\nshear_band = 3.6\nsurface_efficiency = 0.2\n",
       "slope", "mean_velocity", {a, c0}, [=](double S) { return chi(S, a) * ndt(S, c0, mu); }, 0.02, 0.4, 2e-4},
  };
}

DataTable synthetic(const Case& c, std::size_t n, double noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  DataTable t;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = c.x_lo + (c.x_hi - c.x_lo) * double(i) / double(n - 1);
    t.columns[c.x].push_back(x);
    t.columns[c.y].push_back(c.law(x) + noise * gauss(rng));
  }
  return t;
}

// The free parameters of a case are those that are not marked (fixed) in its fit.
TEST(Fitting, NoiselessDataRecoversTheTruthTo1e8) {
  for (const Case& c : cases()) {
    const FitResult r = fit(c.toml, synthetic(c, 40, 0.0, 1));
    for (std::size_t k = 0; k < c.truth.size(); ++k)
      EXPECT_NEAR(r.value[k] / c.truth[k], 1.0, 1e-8) << c.name << " " << r.names[k];
  }
}

TEST(Fitting, TwoSigmaIntervalsCoverTheTruthInAbout95PercentOf200Realisations) {
  for (const Case& c : cases()) {
    const auto fit_model = model(c.toml);
    int inside = 0, total = 0;
    for (std::uint64_t seed = 0; seed < 200; ++seed) {
      const DataTable t = synthetic(c, 40, c.noise, 1000 + seed);
      const FitResult r = fit_model->fit(FitData{&t});
      for (std::size_t k = 0; k < c.truth.size(); ++k) {
        if (r.fixed[k]) continue;
        ++total;
        inside += std::abs(r.value[k] - c.truth[k]) <= 2 * r.stddev[k];
      }
    }
    const double coverage = double(inside) / total;
    std::printf("%-22s ±2σ̂ coverage over 200 realisations: %.3f\n", c.name.c_str(), coverage);
    // 95 % nominal (94.9 % for a t-distribution with 38 degrees of freedom); ±3 binomial σ.
    EXPECT_GT(coverage, 0.90) << c.name;
    EXPECT_LT(coverage, 0.99) << c.name;
  }
}

TEST(Fitting, AgreesWithScipyCurveFit) {
  const auto dir = std::filesystem::temp_directory_path() / ("vibroheap_fit_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  struct Peer {
    std::size_t case_index;
    std::string python_model, p0;
  };
  const std::vector<Peer> peers{
      {1, "lambda S, c, mu: c * V / mu**2 * S / (1 - (S / mu)**2)", "[0.068, 0.5]"},
      {4, "lambda S, kd, sc: kd * 1e-6 * S / (1 - (S / sc)**2)", "[1000.0, 0.4]"},
      {5, "lambda z, v0, hs: v0 * 1e-3 * np.exp(-z / (hs * 1e-3))", "[10.0, 1.0]"},
      {3, "lambda S, a: a * S * (1 - np.exp(-1 / (a * S))) * 0.12 * V / 0.45**2 * S / (1 - (S / 0.45)**2)", "[3.0]"},
      {7, "lambda x, a, b: a + b * x", "[0.0, 1.0]"},
      {8, "lambda m, A, B, C: A - B * np.exp(-C * m)", "[0.3, 0.1, 3.0]"}};
  const auto all = cases();
  for (const Peer& peer : peers) {
    const Case& c = all[peer.case_index];
    const DataTable t = synthetic(c, 60, c.noise, 77);
    std::ofstream csv(dir / "data.csv");
    csv.precision(17);
    for (std::size_t i = 0; i < t.columns.at(c.x).size(); ++i) csv << t.columns.at(c.x)[i] << "," << t.columns.at(c.y)[i] << "\n";
    csv.close();
    std::ofstream py(dir / "peer.py");
    py.precision(17);
    py << "import numpy as np\nfrom scipy.optimize import curve_fit\n"
       << "V = " << kV << "\n"
       << "d = np.loadtxt('" << (dir / "data.csv").string() << "', delimiter=',')\n"
       << "f = " << peer.python_model << "\n"
       << "p, C = curve_fit(f, d[:, 0], d[:, 1], p0=" << peer.p0 << ", xtol=1e-15, ftol=1e-15, gtol=1e-15, maxfev=100000)\n"
       << "print(' '.join('%.17g' % x for x in list(p) + list(np.sqrt(np.diag(C)))))\n";
    py.close();
    const std::string cmd = std::string(VIBROHEAP_TEST_PYTHON) + " '" + (dir / "peer.py").string() + "' > '" +
                            (dir / "out.txt").string() + "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << std::ifstream(dir / "out.txt").rdbuf();
    std::ifstream out(dir / "out.txt");
    std::vector<double> scipy;
    for (double v; out >> v;) scipy.push_back(v);
    const FitResult r = fit(c.toml, t);
    std::vector<std::size_t> free;
    for (std::size_t k = 0; k < r.fixed.size(); ++k)
      if (!r.fixed[k]) free.push_back(k);
    ASSERT_EQ(scipy.size(), 2 * free.size()) << c.name;
    for (std::size_t j = 0; j < free.size(); ++j) {
      EXPECT_NEAR(r.value[free[j]] / scipy[j], 1.0, 1e-6) << c.name << " " << r.names[free[j]];
      EXPECT_NEAR(r.stddev[free[j]] / scipy[free.size() + j], 1.0, 1e-3) << c.name << " σ of " << r.names[free[j]];
    }
    std::printf("%-22s vs scipy: value rel. diff %.1e, σ rel. diff %.1e\n", c.name.c_str(),
                std::abs(r.value[free[0]] / scipy[0] - 1), std::abs(r.stddev[free[0]] / scipy[free.size()] - 1));
  }
  std::filesystem::remove_all(dir);
}

std::string error_of(const std::string& toml, const DataTable& t, ErrorCategory* category = nullptr) {
  try {
    fit(toml, t);
  } catch (const ConfigError& e) {
    if (category) *category = e.category();
    return e.what();
  }
  return "(no error)";
}

// Requirement (issue 37, item 4): every fit reports χ², χ²_ν, AIC, BIC and a Student-t 95 %
// interval; checked against scipy on the same residuals (lmfit's definitions of AIC and BIC).
TEST(Fitting, ModelComparisonStatisticsAgreeWithScipy) {
  const auto all = cases();
  const Case& c = all[7];  // the linear model
  for (const std::size_t points : {std::size_t{6}, std::size_t{60}}) {
    const DataTable t = synthetic(c, points, c.noise, 5);
    const FitResult r = fit(c.toml, t);
    const FitStatistics q = fit_statistics(r);
    double rss = 0;
    for (double e : r.residuals) rss += e * e;
    EXPECT_EQ(q.points, points);
    EXPECT_EQ(q.free, 2u);
    EXPECT_NEAR(q.chi_square / rss, 1.0, 1e-9);
    EXPECT_NEAR(q.reduced_chi_square, rss / double(points - 2), 1e-9 * rss);
    const std::string cmd = std::string(VIBROHEAP_TEST_PYTHON) + " -c \"from scipy.stats import t; print('%.17g' % t.ppf(0.975, " +
                            std::to_string(points - 2) + "))\"";
    std::FILE* pipe = ::popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    double t95 = 0;
    ASSERT_EQ(std::fscanf(pipe, "%lf", &t95), 1);
    ::pclose(pipe);
    EXPECT_NEAR(q.t95, t95, 1e-8 * t95) << points << " points";  // Boost.Math and scipy's cephes agree to ~1e-9
    const double m = double(points);
    EXPECT_NEAR(q.aic, m * std::log(rss / m) + 4, 1e-9 * std::abs(q.aic));
    EXPECT_NEAR(q.bic, m * std::log(rss / m) + 2 * std::log(m), 1e-9 * std::abs(q.bic));
  }
  EXPECT_NEAR(fit_statistics(fit(c.toml, synthetic(c, 12, c.noise, 5))).t95, 2.228138852, 1e-9);  // 10 dof, the tables' value
}

TEST(Fitting, BadDataIsAClearError) {
  DataTable empty;
  empty.columns["slope"];
  empty.columns["mean_velocity"];
  EXPECT_EQ(error_of("type = \"ndt\"\n", empty), "error: ndt: no data points to fit\n");

  DataTable with_nan = synthetic(cases()[0], 10, 0.0, 1);
  with_nan.columns["mean_velocity"][3] = std::nan("");
  EXPECT_EQ(error_of("type = \"ndt\"\n", with_nan).substr(0, 38), "error: ndt: row 3 has no value (slope ");
  EXPECT_NE(error_of("type = \"ndt\"\n", with_nan).find("set missing = \"drop\""), std::string::npos);
  const FitResult dropped = fit("type = \"ndt\"\nmissing = \"drop\"\n", with_nan);
  EXPECT_EQ(dropped.x.size(), 9u);

  DataTable steep = synthetic(cases()[0], 10, 0.0, 1);
  steep.columns["slope"].back() = 0.47;
  ErrorCategory category = ErrorCategory::kUsage;
  EXPECT_EQ(error_of("type = \"ndt\"\nfriction = 0.45\n", steep, &category),
            "error: fit.toml:2:12: friction = 0.45: the data reach slope 0.47 >= μ = 0.45 (fixed), where the law "
            "diverges; fit it (fix_friction = false) or leave those points out\n");
  EXPECT_EQ(category, ErrorCategory::kPhysics);
  // steep = "drop" leaves such rows out, counts them, and fits the rest exactly.
  const FitResult kept = fit("type = \"ndt\"\nfriction = 0.45\nsteep = \"drop\"\n", steep);
  EXPECT_EQ(kept.x.size(), 9u);
  EXPECT_NEAR(kept.value[0] / 0.068, 1.0, 1e-8);
  bool counted = false;
  for (const auto& [name, value] : kept.extras) counted = counted || (name == "rows_at_or_above_friction_left_out" && value == 1);
  EXPECT_TRUE(counted);

  DataTable two = synthetic(cases()[0], 2, 0.0, 1);
  EXPECT_EQ(error_of("type = \"ndt\"\nfix_friction = false\n", two),
            "error: ndt: 2 data points for 2 free parameters: a fit needs more points than parameters\n");

  DataTable wrong;
  wrong.columns["slope"] = {0.1};
  EXPECT_EQ(error_of("type = \"ndt\"\n", wrong),
            "error: ndt: the data has no column 'mean_velocity'\n  columns: slope\n");
}

// A free critical slope (NDT's μ, Roering's S_c) is known only from the data's upward curvature:
// on slopes far below it the laws are their linear limit, and μ = ∞ fits as well as any value.
// Was: no convergence after 500 iterations, or exit 0 with c = 10.9 ± 337, μ = 3.4 ± 53 (short DEM
// runs). Now a runtime error (exit 4) that names what the data do fix and the way out; curved data
// fit as before (the cases above).
TEST(Fitting, AFreeCriticalSlopeNeedsCurvedData) {
  auto runtime_error_of = [](const std::string& toml, const DataTable& t) {
    try {
      fit(toml, t);
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::kRuntime) << e.what();
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const double k = 0.9;  // c/μ² of the data: v̄ = k v_vib S
  const Case straight{"straight", "", "slope", "mean_velocity", {}, [=](double S) { return k * kV * S; }, 0.02, 0.2, 2e-4};
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const std::string e = runtime_error_of("type = \"ndt\"\nfix_friction = false\n", synthetic(straight, 20, straight.noise, seed));
    EXPECT_EQ(e.rfind("ndt: the data do not determine μ: over slopes up to 0.2, mean_velocity(slope) has no upward curvature", 0), 0u) << e;
    EXPECT_NE(e.find("fix μ (fix_friction = true with friction = tan θ_c"), std::string::npos) << e;
    // With μ fixed the same data are an ordinary fit of c.
    EXPECT_NO_THROW(fit("type = \"ndt\"\nfriction = 0.45\n", synthetic(straight, 20, straight.noise, seed)));
  }
  const Case diffusive{"diffusive", "", "slope", "flux", {}, [](double S) { return 1e-3 * S; }, 0.02, 0.2, 1e-6};
  const std::string e = runtime_error_of("type = \"roering1999\"\n", synthetic(diffusive, 20, diffusive.noise, 3));
  EXPECT_EQ(e.rfind("roering1999: the data do not determine S_c", 0), 0u) << e;
  const std::string said = "the linear limit q = K_d·S (linear diffusion), with K_d = ";
  ASSERT_NE(e.find(said), std::string::npos) << e;
  EXPECT_NEAR(std::stod(e.substr(e.find(said) + said.size())), 1000.0, 10.0) << e;  // the data's 1000 mm²/s
  EXPECT_NE(e.find("fix S_c (fix_critical_slope = true)"), std::string::npos) << e;
}

TEST(Fitting, RobustLossResistsAnOutlier) {
  const Case c = cases()[0];
  DataTable t = synthetic(c, 40, c.noise, 5);
  t.columns["mean_velocity"][20] *= 5;  // one wild point
  const double plain = fit(c.toml, t).value[0];
  const double robust = fit(c.toml + "loss = \"huber\"\nloss_scale = 4e-4\n", t).value[0];
  EXPECT_LT(std::abs(robust / 0.068 - 1), std::abs(plain / 0.068 - 1) / 3);
}

}  // namespace
}  // namespace vibroheap
