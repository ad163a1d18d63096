// fitting_model exponential_profile — v_t0 and h_s of v_t(z') = v_t0 e^{−z'/h_s} (5.5), thesis §5.3.1
#include "model_helpers.hpp"

namespace vibroheap {
namespace {

// v_t0 and h_s are solved for in their schema units; the curve takes SI through the units' factors.
struct ExponentialCurve {
  double velocity_si, length_si;
  template <class T>
  T operator()(const T* p, double depth) const {
    using std::exp;
    return p[0] * velocity_si * exp(-depth / (p[1] * length_si));
  }
};

class ExponentialProfileFit final : public FittingModel {
 public:
  explicit ExponentialProfileFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    const DataTable& data = input.require_table("exponential_profile");
    using namespace fitting;
    const double h = options_.si("height"), d = options_.si("grain_diameter");
    if (h <= 5 * d) {
      Diagnostics diag;
      diag.add(value_problem(options_, "height",
                             "the thesis fits only profiles thicker than 5 grain diameters (h > 5d = " + value_str(Value{5 * d * 1e3}) +
                                 " mm): thinner ones cannot tell an exponential from a linear profile",
                             ErrorCategory::kPhysics));
      throw ConfigError(std::move(diag));
    }
    Problem all = make_problem("exponential_profile", data, options_.text("x"), options_.text("y"), options_);
    // Only the upper half of the layer, z' <= h/2: near the bottom the grains are trapped (§5.3.1).
    Problem pr = all;
    pr.x.clear();
    pr.y.clear();
    pr.sigma.clear();
    for (std::size_t i = 0; i < all.x.size(); ++i)
      if (all.x[i] <= 0.5 * h) {
        pr.x.push_back(all.x[i]);
        pr.y.push_back(all.y[i]);
        if (!all.sigma.empty()) pr.sigma.push_back(all.sigma[i]);
      }
    pr.parameters = {schema_parameter(options_, "surface_velocity"), schema_parameter(options_, "shear_band_thickness")};
    const ExponentialCurve curve{*unit_si_factor(pr.parameters[0].unit), *unit_si_factor(pr.parameters[1].unit)};
    check_problem(pr, options_);
    // Start from the log-linear fit of the positive points.
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < pr.x.size(); ++i)
      if (pr.y[i] > 0) {
        const double ly = std::log(pr.y[i]);
        n += 1;
        sx += pr.x[i];
        sy += ly;
        sxx += pr.x[i] * pr.x[i];
        sxy += pr.x[i] * ly;
      }
    const double slope = n > 1 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : -1.0 / h;
    if (!options_.has("surface_velocity"))
      pr.parameters[0].initial = (n > 1 ? std::exp((sy - slope * sx) / n) : max_of(pr.y)) / curve.velocity_si;
    if (!options_.has("shear_band_thickness")) pr.parameters[1].initial = (slope < 0 ? -1.0 / slope : h) / curve.length_si;
    FitResult r = solve<2>(pr, curve);
    r.extras.emplace_back("points_below_half_depth_left_out", double(all.x.size() - pr.x.size()));
    return r;
  }

 private:
  ParameterSet options_;
};

}  // namespace

VIBROHEAP_PLUGIN(fitting_model, exponential_profile) {
  Schema s;
  s.real("height", "mm", "h: local height of the heap where the profile was measured");
  s.real("grain_diameter", "mm", "d: the largest grain diameter (thesis: 0.5 mm)").defaults(0.5).greater_than(0);
  s.real("surface_velocity", "mm/s", "v_t0: start value (unset: from a log-linear fit of the positive points)")
      .unset_by_default().greater_than(0);
  s.real("shear_band_thickness", "mm", "h_s: start value (unset: from the same log-linear fit)").unset_by_default().greater_than(0);
  s.text("x", "data column of depths below the surface z' [m]").defaults(std::string("depth"));
  s.text("y", "data column of velocities [m/s]").defaults(std::string("velocity"));
  fitting::add_common_options(s);
  fitting::add_fitting_model<ExponentialProfileFit>(
      registry, PluginInfo{.name = "exponential_profile",
                           .summary = "fit v_t0 and h_s of the velocity profile v_t(z') = v_t0 e^{−z'/h_s} (5.5)",
                           .doc = "v_t(z') = v_t0·exp(−z'/h_s) (thesis 5.5) fitted on the upper half z' <= h/2 of profiles thicker than\n"
                                  "5 d (§5.3.1); h_s is the shear-band thickness, h_s/h = aS (5.6).",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
