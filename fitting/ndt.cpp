// fitting_model ndt — c (and optionally μ) of the NDT law (3.8) from v̄(S) (thesis §3.3.1, §5.1.1)
#include "ndt.hpp"  // transport_laws/ndt.hpp: the law itself

#include "model_helpers.hpp"

namespace vibroheap {
namespace {

struct NdtCurve {
  double v_vib;
  template <class T>
  T operator()(const T* p, double slope) const {
    return Ndt::mean_velocity(T(slope), p[0], p[1], v_vib);
  }
};

class NdtFit final : public FittingModel {
 public:
  explicit NdtFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    const DataTable& data = input.require_table("ndt");
    using namespace fitting;
    Problem pr = make_problem("ndt", data, options_.text("x"), options_.text("y"), options_);
    const double v = options_.si("vibration_velocity"), mu = options_.real("friction");
    const bool fix_mu = options_.flag("fix_friction");
    pr.parameters = {schema_parameter(options_, "efficiency"), schema_parameter(options_, "friction", fix_mu)};
    // With μ fixed, rows at or beyond it have no finite NDT velocity: an error, or left out and counted.
    std::size_t steep = 0;
    if (fix_mu && options_.text("steep") == "drop") {
      Problem kept = pr;
      kept.x.clear();
      kept.y.clear();
      kept.sigma.clear();
      for (std::size_t i = 0; i < pr.x.size(); ++i) {
        if (pr.x[i] >= mu) {
          ++steep;
          continue;
        }
        kept.x.push_back(pr.x[i]);
        kept.y.push_back(pr.y[i]);
        if (!pr.sigma.empty()) kept.sigma.push_back(pr.sigma[i]);
      }
      pr = std::move(kept);
    }
    check_problem(pr, options_);
    bound_critical_slope(pr, 1, options_, "friction", "μ", "fix_friction");
    // c starts from the data, a free μ from their curvature (which must be there to determine it).
    std::optional<double> mu_start = mu;
    if (!fix_mu)
      mu_start = critical_slope_from_curvature(pr, "μ", [&](double a) {
        return "the law's linear limit v̄ = (c v_vib/μ²)·S, with c/μ² = " + value_str(Value{a / v}) + ", not c and μ apart";
      }, "fix μ (fix_friction = true with friction = tan θ_c, as the thesis does in §3.3.1), or fit data that reach slopes closer to μ");
    if (mu_start) {
      pr.parameters[1].initial = *mu_start;
      pr.parameters[0].initial = linear_start(pr, [&](double s) { return Ndt::mean_velocity(s, 1.0, *mu_start, v); });
    }
    FitResult r = solve<2>(pr, NdtCurve{v});
    r.extras.emplace_back("vibration_velocity_m_per_s", v);
    if (steep) r.extras.emplace_back("rows_at_or_above_friction_left_out", double(steep));
    return r;
  }

 private:
  ParameterSet options_;
};

}  // namespace

using fitting::kStandardVibrationVelocity;

VIBROHEAP_PLUGIN(fitting_model, ndt) {
  Schema s;
  s.real("efficiency", "1", "c (the thesis's 0.068; the fit starts from the data)").defaults(0.068).greater_than(0);
  s.real("friction", "1", "μ: the fixed value (tan θ_c = 0.45 for material 1); free, the fit starts from the data's curvature").defaults(0.45).greater_than(0);
  s.flag("fix_friction", "keep μ fixed (as the thesis does with μ = tan θ_c) or fit it with c").defaults(true);
  s.real("vibration_velocity", "mm/s", "v_vib = A·2πf of the data (A = 0.04 mm, f = 200 Hz: 50.27); follows the study's excitation, typed only for data without one (a lab CSV)").defaults(kStandardVibrationVelocity).greater_than(0).follow("vibration_velocity", true);
  s.choice("steep", {"error", "drop"}, "with μ fixed, rows whose slope reaches μ (where the law diverges): an error, or "
                                      "left out and counted (a DEM heap's first bins may be steeper than the thesis's μ = 0.29)")
      .defaults(std::string("error"));
  s.text("x", "data column of slopes").defaults(std::string("slope"));
  s.text("y", "data column of depth-averaged velocities [m/s]").defaults(std::string("mean_velocity"));
  fitting::add_common_options(s);
  fitting::add_fitting_model<NdtFit>(
      registry, PluginInfo{.name = "ndt",
                           .summary = "fit c (and μ) of the NDT law (3.8) to v̄(S)",
                           .doc = "v̄ = (c v_vib/μ²)·S/(1 − (S/μ)²) fitted to (slope, mean_velocity). μ fixed (= tan θ_c, §3.3.1)\n"
                                  "or free with c (the DEM, §5.1.1: μ = 0.29, c = 0.053 in 2D); μ is bounded above every slope\n"
                                  "in the data. c and μ are strongly correlated (c enters as c/μ²): read the correlation.",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
