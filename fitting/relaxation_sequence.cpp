// fitting_model relaxation_sequence — (c, μ, a) fitted directly to a measured sequence of profiles
// h(r, t) by running the continuum solver inside the cost (beyond the thesis; docs/fitting.md).
//
// The first profile is the initial condition; the residuals are h_model − h_data at every later
// frame and sample. Derivatives are central differences through the adaptive integrator, so the
// solver runs at a tight tolerance (rtol 1e-10 by default) and the differences use a relative step
// of 1e-4: the integrator's noise (~rtol/step) then stays far below the derivative
// (research/continuum.md §3.4: rtol 1e-8 with step 1e-4 gives 1e-7 relative error in ∂h/∂c).

#include <algorithm>
#include <cmath>

#include "model_helpers.hpp"
#include "ndt.hpp"
#include "ndt_shear_band.hpp"
#include "sequence_residuals.hpp"

namespace vibroheap {
namespace {

class RelaxationSequenceFit final : public FittingModel {
 public:
  explicit RelaxationSequenceFit(const ParameterSet& p) : options_(p) {}
  bool needs_profiles() const override { return true; }

  FitResult fit(const FitData& input) const override {
    const ProfileSequence& data = input.require_profiles("relaxation_sequence");
    auto fail = [](const std::string& message) {
      throw_located(Location{}, "relaxation_sequence: " + message, {}, ErrorCategory::kUsage);
    };
    if (data.frames() < 2) fail("needs at least two profiles (the first is the initial condition)");
    for (double x : data.h)
      if (!std::isfinite(x)) fail("the profiles contain a missing value (NaN)");
    // A heap that does not move says nothing about how fast it would: every parameter would be
    // left open, after minutes of solver runs. Say so before the first one.
    double change = 0, height = 0;
    for (std::size_t k = 1; k < data.frames(); ++k)
      for (std::size_t i = 0; i < data.r.size(); ++i) {
        change = std::max(change, std::abs(data.frame(k)[i] - data.frame(0)[i]));
        height = std::max(height, std::abs(data.frame(0)[i]));
      }
    if (!(change > 1e-9 * height))
      fail("the profiles do not change from the first frame to the last (largest |Δh| = " + value_str(Value{change}) +
           " m): they carry no information on c, μ or a; fit a sequence in which the heap relaxes");
    const bool shear_band = options_.text("law") == "ndt_shear_band";
    const double spacing = (data.r.back() - data.r.front()) / double(data.r.size() - 1);
    const double dr = options_.has("cell_size") ? options_.si("cell_size") : spacing;
    ContinuumSetup setup = continuum_grid(options_);
    setup.geometry = data.geometry;
    setup.cells = std::max(4, static_cast<int>(std::lround((data.r.back() + 0.5 * spacing) / dr)));
    setup.radius = setup.cells * dr;
    const fitting::SequenceResiduals model{data, setup, options_.si("vibration_velocity"), [shear_band](const double* p) {
      std::unique_ptr<TransportModel> law;
      if (shear_band) law = std::make_unique<TransportOperator<NdtShearBand>>(NdtShearBand{p[0], p[1], p[2]}, 1e-3);
      else law = std::make_unique<TransportOperator<Ndt>>(Ndt{p[0], p[1]}, 1e-3);
      return law;
    }};

    double block[3] = {options_.real("efficiency"), options_.real("friction"), options_.real("shear_band")};
    const bool free[3] = {options_.flag("fit_efficiency"), options_.flag("fit_friction"), shear_band && options_.flag("fit_shear_band")};
    std::vector<int> fixed;
    std::size_t n_free = 0;
    for (int k = 0; k < 3; ++k) {
      if (free[k]) ++n_free;
      else fixed.push_back(k);
    }
    const std::size_t m = (data.frames() - 1) * data.r.size();
    if (n_free == 0) fail("every parameter is fixed: nothing to fit");
    if (m <= n_free) fail("too few data values for the free parameters");
    // μ must stay above every slope of the data.
    double max_slope = 0;
    for (std::size_t k = 0; k < data.frames(); ++k)
      for (std::size_t i = 0; i + 1 < data.r.size(); ++i)
        max_slope = std::max(max_slope, std::abs(data.frame(k)[i + 1] - data.frame(k)[i]) / (data.r[i + 1] - data.r[i]));

    ceres::Problem problem;
    ceres::NumericDiffOptions diff;
    diff.relative_step_size = options_.real("relative_step");
    auto* cost = new ceres::DynamicNumericDiffCostFunction<fitting::SequenceResiduals, ceres::CENTRAL>(
        new fitting::SequenceResiduals(model), ceres::TAKE_OWNERSHIP, diff);
    cost->AddParameterBlock(3);
    cost->SetNumResiduals(static_cast<int>(m));
    problem.AddResidualBlock(cost, nullptr, block);
    if (!fixed.empty()) problem.SetManifold(block, new ceres::SubsetManifold(3, fixed));
    // Bounds from the schema's constraints; μ also stays above every slope of the data.
    const char* const names[3] = {"efficiency", "friction", "shear_band"};
    for (int k = 0; k < 3; ++k) {
      if (!free[k]) continue;
      const fitting::Parameter bounds = fitting::schema_parameter(options_, names[k]);
      problem.SetParameterLowerBound(block, k, k == 1 ? std::max(bounds.lower, max_slope * (1 + 1e-6)) : bounds.lower);
      if (std::isfinite(bounds.upper)) problem.SetParameterUpperBound(block, k, bounds.upper);
    }
    if (!free[1] && block[1] <= max_slope) {
      Diagnostics d;
      d.add(value_problem(options_, "friction", "the profiles reach slope " + value_str(Value{max_slope}) +
                                                    " >= the fixed friction: free it (fit_friction = true)", ErrorCategory::kPhysics));
      throw ConfigError(std::move(d));
    }
    ceres::Solver::Summary summary;
    fitting::run_solver("relaxation_sequence", problem, summary,
                        {.max_iterations = static_cast<int>(options_.integer("max_iterations")),
                         .max_seconds = options_.real("max_seconds"),
                         .progress = input.progress});

    FitResult r;
    r.model = "relaxation_sequence";
    r.names = {shear_band ? "surface_efficiency" : "efficiency", "friction", "shear_band"};
    r.units = {"1", "1", "1"};
    r.value.assign(block, block + 3);
    r.fixed = {!free[0], !free[1], !free[2]};
    r.x_name = "sample";
    r.y_name = "height";
    r.x_unit = "1";
    r.y_unit = "m";
    std::vector<double> fitted(m);
    model.predict(block, fitted.data());
    std::size_t at = 0;
    for (std::size_t k = 1; k < data.frames(); ++k)
      for (std::size_t i = 0; i < data.r.size(); ++i, ++at) {
        r.x.push_back(double(at));
        r.y.push_back(data.frame(k)[i]);
        r.fitted.push_back(fitted[at]);
        r.residuals.push_back(data.frame(k)[i] - fitted[at]);
      }
    r.curve_x = r.x;
    r.curve_y = r.fitted;
    fitting::finish(r, problem, block, summary, m, n_free);
    r.extras.emplace_back("solver_rtol", setup.rtol);
    return r;
  }

 private:
  ParameterSet options_;
};

}  // namespace

VIBROHEAP_PLUGIN(fitting_model, relaxation_sequence) {
  Schema s;
  s.choice("law", {"ndt", "ndt_shear_band"}, "the transport law whose parameters are fitted").defaults(std::string("ndt"));
  s.real("efficiency", "1", "c (ndt) or c₀ (ndt_shear_band): start or fixed value").defaults(0.068).greater_than(0);
  s.real("friction", "1", "μ: start or fixed value").defaults(0.45).greater_than(0);
  s.real("shear_band", "1", "a (ndt_shear_band): start or fixed value").defaults(3.6).greater_than(0);
  s.flag("fit_efficiency", "fit c (or c₀)").defaults(true);
  s.flag("fit_friction", "fit μ").defaults(true);
  s.flag("fit_shear_band", "fit a (ndt_shear_band only)").defaults(false);
  s.real("vibration_velocity", "mm/s", "v_vib = A·2πf of the experiment; follows the study's excitation, typed only for data without one (a lab CSV)").defaults(fitting::kStandardVibrationVelocity).greater_than(0).follow("vibration_velocity", true);
  // The model's grid follows the data (geometry, R, spacing); its edge and tolerances as every study's.
  add_continuum_grid(s, {.edge_height = 1.0, .rtol = 1e-10, .atol = 1e-11, .fluidisation_threshold = 0.0, .grid = false});
  s.real("cell_size", "mm", "grid of the model (unset: the data's sample spacing)").unset_by_default().greater_than(0);
  s.real("relative_step", "1", "relative step of the central differences").defaults(1e-4).greater_than(0);
  s.integer("max_iterations", "1", "Levenberg–Marquardt iterations at most (each runs the solver 1 + 2·N_free times); reaching it is a failed fit")
      .defaults(std::int64_t{50}).at_least(1);
  s.real("max_seconds", "s", "wall time the fit may take at most; reaching it is a failed fit (exit 4)").defaults(600.0).greater_than(0);
  fitting::add_fitting_model<RelaxationSequenceFit>(
      registry,
      PluginInfo{.name = "relaxation_sequence",
                 .summary = "fit (c, μ, a) to a whole profile sequence h(r, t) by running the continuum solver in the cost",
                 .doc = "Residuals h_model(r, t_k) − h_data(r, t_k) for every later frame, the model started from the first\n"
                        "frame with the chosen law; central differences through the implicit adaptive solver (rtol 1e-10,\n"
                        "relative step 1e-4). Geometry from the data; μ is bounded above every slope of the data.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)});
}

}  // namespace vibroheap
