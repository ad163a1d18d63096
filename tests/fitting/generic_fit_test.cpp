// Requirement (issue 37): one fit for every law. A law written after the fitting code (a test
// plugin, not shipped: the Andrews–Bucknam-type flux K S/(1 − (S/S_c)²) with a depth factor
// 1 − e^{−h/h*}) is fitted from its own solver's profiles both ways with no fitting code — the curve
// of q at each point's (S, h), and the relaxation itself — with h* linked from the study's law;
// and the generic fit of a shipped law gives the hand-written model's numbers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <tuple>
#include <vector>

#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/continuum/steady_profile.hpp"
#include "vibroheap/continuum/transport_law.hpp"
#include "vibroheap/fitting/fitting_model.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"
#include "law_registration.hpp"  // transport_laws/: how a law plugin registers
#include "ndt.hpp"

namespace vibroheap {
namespace {

namespace fs = std::filesystem;

// q = K S/(1 − (S/S_c)²) · (1 − e^{−h/h*}): Roering's flux in a mobile layer of finite depth, written
// as docs/writing-plugins.md shows (a template on its parameters' scalar, with their names).
template <class P = double>
struct BasicDepthLimitedRoering {
  static constexpr bool kDepthWeighted = true;  // q depends on h, through depth_factor
  static constexpr std::array<std::string_view, 3> kParameters{"diffusivity", "critical_slope", "depth_scale"};
  template <class Q>
  using Rebind = BasicDepthLimitedRoering<Q>;
  P diffusivity, critical, depth_scale;
  template <class T>
  T depth_factor(const T& h) const {
    using std::exp;
    return 1.0 - exp(-h / T(depth_scale));
  }
  template <class T>
  T velocity(const T& slope, double) const {
    const T s = slope / T(critical);
    return T(diffusivity) * slope / (1.0 - s * s);
  }
  double critical_slope() const { return critical; }
};
using DepthLimitedRoering = BasicDepthLimitedRoering<double>;

// The same law written the older way, a plain struct without a parameter list: a fit can only build
// it from each trial and difference it numerically.
struct UnlistedDepthLimitedRoering {
  static constexpr bool kDepthWeighted = true;
  DepthLimitedRoering law;
  template <class T>
  T depth_factor(const T& h) const { return law.depth_factor(h); }
  template <class T>
  T velocity(const T& slope, double v) const { return law.velocity(slope, v); }
  double critical_slope() const { return law.critical_slope(); }
};

Schema test_law_schema() {
  Schema s;
  s.real("diffusivity", "mm^2/s", "K").defaults(50.0).greater_than(0);
  s.real("critical_slope", "1", "S_c").defaults(0.6).greater_than(0);
  s.real("depth_scale", "mm", "h*").defaults(1.0).greater_than(0);
  add_singular_margin(s);
  return s;
}

void register_test_law(Registry& registry) {
  add_transport_law<DepthLimitedRoering>(registry, PluginInfo{.name = "depth_limited_roering", .summary = "test law", .doc = "test law",
                                                              .source_file = __FILE__, .parameters = test_law_schema()});
  registry.add<TransportModel>(PluginInfo{.name = "unlisted_depth_limited_roering", .summary = "test law", .doc = "test law",
                                          .source_file = __FILE__, .parameters = test_law_schema()},
                               Factory<TransportModel>([](const ParameterSet& p, const PluginContext&) {
                                 const DepthLimitedRoering law{p.si("diffusivity"), p.real("critical_slope"), p.si("depth_scale")};
                                 return std::make_unique<TransportOperator<UnlistedDepthLimitedRoering>>(UnlistedDepthLimitedRoering{law},
                                                                                                          p.real("singular_margin"));
                               }));
}

const std::string kStudy = R"(type = "continuum_relaxation"
radius = 40.0
cell_size = 0.5
edge_height = 1.0
output_times = [0.0, 0.5, 1.0, 2.0]
frame_interval = 0.02
[excitation]
type = "sinusoidal"
ramp_time = 0.0
[initial]
type = "power_law"
peak_height = 10.0
exponent = 1.6
[analysis]
type = "profile_analysis"
positions = [5.0, 15.0, 25.0, 35.0]
slope_window = 4.0
surface_velocity = false
shear_band = false
)";

class GenericFit : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vibroheap_generic_fit_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  InputFile run(const Registry& registry, const std::string& extra) {
    RunOptions options;
    options.out_dir = dir_ / "run";
    options.quiet = true;
    options.plot = false;
    run_study(parse_study_text(kStudy + extra, (dir_ / "study.toml").string()), registry, options);
    return InputFile(dir_ / "run" / "run.h5");
  }
  fs::path dir_;
};

TEST_F(GenericFit, ALawWrittenAfterTheFittingCodeIsFittedBothWaysWithItsDepthScaleLinked) {
  Registry registry = make_registry();
  register_test_law(registry);
  const InputFile in = run(registry, R"(
[[laws]]
type = "depth_limited_roering"
diffusivity = 80.0
critical_slope = 0.45
depth_scale = 3.0
[[fits]]
type = "law"
free = "diffusivity, critical_slope"
data = "flux"
law = {type = "depth_limited_roering"}
[[fits]]
type = "law"
free = ["diffusivity", "critical_slope"]
data = "profiles"
law = {type = "depth_limited_roering"}
)");
  const std::string g = "/fits/h_depth_limited_roering/";
  const auto curve = in.read_reals(g + "law_depth_limited_roering/value"), relaxation = in.read_reals(g + "law_depth_limited_roering_1/value");
  ASSERT_EQ(curve.size(), 2u);
  // Curve: the analysis's flux estimates at each point's own (S, h) (windows and time bins).
  EXPECT_NEAR(curve[0] / 80.0, 1.0, 0.02) << "K from the curve";
  EXPECT_NEAR(curve[1] / 0.45, 1.0, 0.02) << "S_c from the curve";
  // Relaxation: the same solver with the trial law against the profiles.
  EXPECT_NEAR(relaxation[0] / 80.0, 1.0, 0.005) << "K from the relaxation";
  EXPECT_NEAR(relaxation[1] / 0.45, 1.0, 0.005) << "S_c from the relaxation";
  std::printf("curve: K = %.4g, S_c = %.4g; relaxation: K = %.6g, S_c = %.6g (truth 80, 0.45)\n", curve[0], curve[1], relaxation[0],
              relaxation[1]);
  // h* came from the study's law, not from defaults (1 mm) or a retyped value.
  const std::string summary = in.string_attribute(g + "law_depth_limited_roering", "solver_summary");
  EXPECT_NE(summary.find("law depth_limited_roering"), std::string::npos);
  EXPECT_NE(summary.find("derivatives: exact (Ceres Jets"), std::string::npos) << summary;
}

// A law without a parameter list is still fitted, by central differences of the law (or of the solver
// run) built from each trial, to the same numbers as the same law with exact derivatives; the report
// says which.
TEST_F(GenericFit, ALawWithoutAParameterListIsDifferencedToTheSameNumbers) {
  Registry registry = make_registry();
  register_test_law(registry);
  const InputFile in = run(registry, R"(
[[laws]]
type = "depth_limited_roering"
diffusivity = 80.0
critical_slope = 0.45
depth_scale = 3.0
[[fits]]
type = "law"
free = ["diffusivity", "critical_slope"]
data = "flux"
law = {type = "depth_limited_roering"}
[[fits]]
type = "law"
free = ["diffusivity", "critical_slope"]
data = "flux"
law = {type = "unlisted_depth_limited_roering", depth_scale = 3.0}
[[fits]]
type = "law"
free = ["diffusivity", "critical_slope"]
data = "profiles"
law = {type = "depth_limited_roering", diffusivity = 60.0, critical_slope = 0.5}
[[fits]]
type = "law"
free = ["diffusivity", "critical_slope"]
data = "profiles"
law = {type = "unlisted_depth_limited_roering", diffusivity = 60.0, critical_slope = 0.5, depth_scale = 3.0}
)");
  const std::string g = "/fits/h_depth_limited_roering/";
  // Curve (Jets against differences of the law), then relaxation (the solver's forward sensitivities
  // against differences of solver runs): the same estimates and 1σ.
  for (const auto& [exact_name, differenced_name, sigma_tolerance] :
       {std::tuple{"law_depth_limited_roering", "law_unlisted_depth_limited_roering", 1e-4},
        std::tuple{"law_depth_limited_roering_1", "law_unlisted_depth_limited_roering_1", 1e-3}}) {
    const auto exact = in.read_reals(g + exact_name + "/value"), differenced = in.read_reals(g + differenced_name + "/value");
    const auto exact_sigma = in.read_reals(g + exact_name + "/stddev"), differenced_sigma = in.read_reals(g + differenced_name + "/stddev");
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_NEAR(differenced[k] / exact[k], 1.0, 1e-6) << exact_name << " " << k;
      EXPECT_NEAR(differenced_sigma[k] / exact_sigma[k], 1.0, sigma_tolerance) << exact_name << " " << k;
    }
    EXPECT_NE(in.string_attribute(g + differenced_name, "solver_summary").find("derivatives: central differences"), std::string::npos);
  }
  EXPECT_NE(in.string_attribute(g + "law_depth_limited_roering_1", "solver_summary").find("forward sensitivities"), std::string::npos);
}

// ndt_steady_flow (the closed form (6.9)) is the law fit of steady global slopes for NDT: the
// generic steady flow of any law (SteadyLawFlow) gives its numbers; Roering's law is fitted to the
// same S(q) with no code of its own.
TEST(LawSteadySlope, NdtSteadyFlowIsTheLawFitOfSteadySlopes) {
  const Registry registry = make_registry();
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  DataTable table;
  std::mt19937_64 rng(62);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (double q = 1e-4; q <= 1.0001e-3; q += 1e-4) {
    table.columns["flux"].push_back(q);
    table.columns["slope"].push_back(SteadyLawFlow{ndt, q, 0.047, 0.5e-3}.global_slope(0.6) + noise(rng));
  }
  auto make = [&](const std::string& text) {
    Diagnostics d;
    const ParameterSet m = resolve_plugin(parse_study_text(text, "t").root, PluginKind::kFittingModel, "", registry, d);
    EXPECT_TRUE(d.empty());
    return registry.create<FittingModel>(m, 1);
  };
  const std::string where = "vibration_velocity = 47.0\nlength = 600.0\noutlet_height = 0.5\n";
  const FitResult closed = make("type = \"ndt_steady_flow\"\n" + where)->fit(FitData{&table});
  const FitResult generic =
      make("type = \"law\"\ndata = \"steady_slope\"\nfree = [\"efficiency\", \"friction\"]\nlaw = {type = \"ndt\"}\n" + where)->fit(FitData{&table});
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(generic.value[k] / closed.value[k], 1.0, 1e-6) << k;
    EXPECT_NEAR(generic.stddev[k] / closed.stddev[k], 1.0, 1e-3) << k;
  }
  EXPECT_NEAR(generic.value[0], 0.068, 3 * generic.stddev[0]);
  const FitResult roering =
      make("type = \"law\"\ndata = \"steady_slope\"\nfree = [\"diffusivity\", \"critical_slope\"]\nlaw = {type = \"roering1999\"}\n" + where)
          ->fit(FitData{&table});
  EXPECT_GT(fit_statistics(roering).aic, fit_statistics(generic).aic) << "NDT's own data prefer NDT";
}

// Every registered law lists its parameters by their schema names, and its exact parameter
// derivatives (Jets through its formula) agree with central differences of its own fluxes.
TEST(LawParameterDerivatives, EveryRegisteredLawsJetsAgreeWithDifferences) {
  Registry registry = make_registry();
  register_test_law(registry);
  for (const PluginInfo* info : registry.list(PluginKind::kTransportLaw)) {
    if (info->name == "unlisted_depth_limited_roering") continue;
    Diagnostics d;
    const ParameterSet p = resolve_plugin(parse_study_text("type = \"" + info->name + "\"\n", "t").root, PluginKind::kTransportLaw, "",
                                          registry, d);
    ASSERT_TRUE(d.empty()) << info->name;
    const auto law = registry.create<TransportModel>(p, 1);
    const auto names = law->parameter_names();
    std::vector<std::string> schema;
    for (const ParameterSpec& spec : info->parameters.specs())
      if (spec.type == ParamType::kReal && spec.name != "singular_margin") schema.push_back(spec.name);
    ASSERT_EQ(std::vector<std::string>(names.begin(), names.end()), schema) << info->name << ": kParameters are the schema's numbers, in order";
    std::vector<double> values;
    for (const auto& n : names) values.push_back(p.si(std::string(n)));
    const std::vector<double> h{0.5e-3, 2e-3, 8e-3}, slope{0.05, 0.2, 0.3};
    const double v = 0.05;
    std::vector<double> q(3), dq(3 * names.size()), plain(3), own(3);
    law->point_fluxes_at(values, h, slope, v, q, dq);
    law->point_fluxes_at(values, h, slope, v, plain, {});
    law->point_fluxes(h, slope, v, own);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(q[i], own[i]) << info->name;
      EXPECT_DOUBLE_EQ(plain[i], own[i]) << info->name;
    }
    for (std::size_t k = 0; k < names.size(); ++k) {
      const double step = 1e-6 * std::abs(values[k]);
      std::vector<double> up = values, down = values, q_up(3), q_down(3);
      up[k] += step;
      down[k] -= step;
      law->point_fluxes_at(up, h, slope, v, q_up, {});
      law->point_fluxes_at(down, h, slope, v, q_down, {});
      for (std::size_t i = 0; i < 3; ++i) {
        const double numeric = (q_up[i] - q_down[i]) / (2 * step);
        EXPECT_NEAR(dq[i * names.size() + k], numeric, 1e-6 * std::abs(numeric) + 1e-300) << info->name << " ∂q/∂" << names[k] << " at " << i;
      }
    }
  }
}

TEST_F(GenericFit, ATypedValueThatContradictsTheStudysLawIsRefused) {
  Registry registry = make_registry();
  register_test_law(registry);
  try {
    run(registry, R"(
[[laws]]
type = "depth_limited_roering"
depth_scale = 3.0
[[fits]]
type = "law"
free = "diffusivity"
data = "flux"
law = {type = "depth_limited_roering", depth_scale = 2.0}
)");
    FAIL() << "a contradicting depth_scale was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("contradicts the law that made these profiles"), std::string::npos) << e.what();
  }
}

TEST_F(GenericFit, TheGenericFitOfAShippedLawGivesTheHandWrittenModelsNumbers) {
  const Registry registry = make_registry();
  const InputFile in = run(registry, R"(
[[laws]]
type = "ndt"
[[fits]]
type = "ndt"
fix_friction = false
[[fits]]
type = "law"
free = "efficiency, friction"
law = {type = "ndt"}
)");
  const auto model = in.read_reals("/fits/h_ndt/ndt/value"), generic = in.read_reals("/fits/h_ndt/law_ndt/value");
  const auto model_sigma = in.read_reals("/fits/h_ndt/ndt/stddev"), generic_sigma = in.read_reals("/fits/h_ndt/law_ndt/stddev");
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(generic[k] / model[k], 1.0, 1e-6) << k;  // the printed precision is 6 digits
    EXPECT_NEAR(generic_sigma[k] / model_sigma[k], 1.0, 1e-3) << k;
  }
}

// The hand-written models that are the same thing as a law fit give the same numbers through it
// (docs/fitting.md, "The generic law fit": which models are presets and why they stay).
TEST_F(GenericFit, Roering1999AndNdtShearBandFitsAreTheirLawsFits) {
  const Registry registry = make_registry();
  const InputFile in = run(registry, R"(
[[laws]]
type = "roering1999"
diffusivity = 80.0
critical_slope = 0.45
[[laws]]
type = "ndt_shear_band"
[[fits]]
type = "roering1999"
analyses = "roering1999"
[[fits]]
type = "law"
analyses = "roering1999"
free = "diffusivity, critical_slope"
law = {type = "roering1999"}
[[fits]]
type = "ndt_shear_band"
analyses = "ndt_shear_band"
[[fits]]
type = "law"
analyses = "ndt_shear_band"
free = "shear_band"
law = {type = "ndt_shear_band"}
)");
  for (const auto& [group, model, generic] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"/fits/h_roering1999/", "roering1999", "law_roering1999"}, {"/fits/h_ndt_shear_band/", "ndt_shear_band", "law_ndt_shear_band"}}) {
    const auto a = in.read_reals(group + model + "/value"), b = in.read_reals(group + generic + "/value");
    const auto fixed = in.read_reals(group + model + "/fixed");
    std::vector<double> free_values;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (fixed[k] == 0) free_values.push_back(a[k]);
    ASSERT_EQ(free_values.size(), b.size()) << model;
    for (std::size_t k = 0; k < b.size(); ++k) EXPECT_NEAR(b[k] / free_values[k], 1.0, 1e-6) << model << " parameter " << k;
  }
}

TEST_F(GenericFit, RelaxationSequenceIsTheLawFitOfTheProfiles) {
  const Registry registry = make_registry();
  const InputFile in = run(registry, R"(
[[laws]]
type = "ndt"
[[fits]]
type = "relaxation_sequence"
efficiency = 0.05
friction = 0.5
[[fits]]
type = "law"
free = "efficiency, friction"
data = "profiles"
law = {type = "ndt", efficiency = 0.05, friction = 0.5}
)");
  const auto a = in.read_reals("/fits/h_ndt/relaxation_sequence/value"), b = in.read_reals("/fits/h_ndt/law_ndt/value");
  for (std::size_t k = 0; k < 2; ++k) EXPECT_NEAR(b[k] / a[k], 1.0, 1e-6) << k;
  EXPECT_NEAR(b[0] / 0.068, 1.0, 1e-4);
  EXPECT_NEAR(b[1] / 0.45, 1.0, 1e-4);
}

// The relaxation form runs for every registered law (the list comes from the registry): each law
// relaxes a heap with its defaults, and its first parameter, started 30 % off, comes back.
TEST_F(GenericFit, TheRelaxationFormFitsEveryRegisteredLaw) {
  const Registry registry = make_registry();
  for (const PluginInfo* info : registry.list(PluginKind::kTransportLaw)) {
    std::string first;
    for (const ParameterSpec& spec : info->parameters.specs())
      if (spec.type == ParamType::kReal && spec.name != "singular_margin" && spec.default_value) {
        first = spec.name;
        break;
      }
    ASSERT_FALSE(first.empty()) << info->name;
    const double truth = std::get<double>(*info->parameters.find(first)->default_value);
    char start[64];
    std::snprintf(start, sizeof start, "%.17g", 1.3 * truth);
    RunOptions options;
    options.out_dir = dir_ / info->name;
    options.quiet = true;
    options.plot = false;
    const std::string text = "type = \"continuum_relaxation\"\ncell_size = 2.0\noutput_times = [0.0, 0.25, 0.5]\nframe_interval = 0.05\n"
                             "[excitation]\ntype = \"sinusoidal\"\nramp_time = 0.0\n[[laws]]\ntype = \"" + info->name + "\"\n"
                             "[analysis]\ntype = \"profile_analysis\"\npositions = [10.0, 20.0, 30.0]\nslope_window = 6.0\n"
                             "surface_velocity = false\nshear_band = false\n"
                             "[[fits]]\ntype = \"law\"\ndata = \"profiles\"\nfree = \"" + first + "\"\n"
                             "law = {type = \"" + info->name + "\", " + first + " = " + start + "}\n";
    try {
      run_study(parse_study_text(text, (dir_ / "study.toml").string()), registry, options);
    } catch (const std::exception& e) {
      ADD_FAILURE() << info->name << ": " << e.what();
      continue;
    }
    const InputFile in(dir_ / info->name / "run.h5");
    const auto value = in.read_reals("/fits/h_" + info->name + "/law_" + info->name + "/value");
    EXPECT_NEAR(value[0] / truth, 1.0, 1e-3) << info->name << " " << first;
  }
}

TEST_F(GenericFit, AFreeNameThatIsNoParameterOfTheLawIsRefusedWithTheValidNames) {
  const Registry registry = make_registry();
  try {
    run(registry, "[[laws]]\ntype = \"ndt\"\n[[fits]]\ntype = \"law\"\nfree = \"eficiency\"\nlaw = {type = \"ndt\"}\n");
    FAIL() << "an unknown free parameter was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'eficiency' is not a number parameter of the transport law 'ndt'; did you mean 'efficiency'?"), std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace vibroheap
