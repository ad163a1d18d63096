// fitting_model ndt_shear_band — the χ-NDT law (6.1)–(6.2) fitted to v̄(S): a with c₀ fixed, as for the
// experiment (§6.1.2, where the internal profile is not accessible), or c₀ with a fixed to the value
// the DEM's depth profiles measured (5.6); μ fixed.
#include "ndt_shear_band.hpp"  // transport_laws/ndt_shear_band.hpp

#include "model_helpers.hpp"

namespace vibroheap {
namespace {

struct ShearBandCurve {
  double v_vib, mu;
  template <class T>
  T operator()(const T* p, double slope) const {
    return NdtShearBand::mean_velocity(T(slope), p[1], T(mu), p[0], v_vib);
  }
};

class NdtShearBandFit final : public FittingModel {
 public:
  explicit NdtShearBandFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    const DataTable& data = input.require_table("ndt_shear_band");
    using namespace fitting;
    Problem pr = make_problem("ndt_shear_band", data, options_.text("x"), options_.text("y"), options_);
    const double v = options_.si("vibration_velocity"), mu = options_.real("friction");
    pr.parameters = {schema_parameter(options_, "shear_band", options_.flag("fix_shear_band")),
                     schema_parameter(options_, "surface_efficiency", options_.flag("fix_surface_efficiency"))};
    if (pr.parameters[0].fixed && pr.parameters[1].fixed) {
      Diagnostics d;
      d.add(value_problem(options_, "fix_shear_band", "a and c₀ are both fixed: nothing is left to fit; free one of them",
                          ErrorCategory::kUsage));
      throw ConfigError(std::move(d));
    }
    check_problem(pr, options_);
    require_below_fixed(pr, mu, options_, "friction", "μ");
    if (!pr.parameters[1].fixed)  // v̄ is linear in c₀: start from the least-squares amplitude
      pr.parameters[1].initial = linear_start(pr, [&](double s) {
        return NdtShearBand::mean_velocity(s, 1.0, mu, pr.parameters[0].initial, v);
      });
    return solve<2>(pr, ShearBandCurve{v, mu});
  }

 private:
  ParameterSet options_;
};

}  // namespace

using fitting::kStandardVibrationVelocity;

VIBROHEAP_PLUGIN(fitting_model, ndt_shear_band) {
  Schema s;
  s.real("shear_band", "1", "a: start value (fig 6.1: 3.6)").defaults(3.6).greater_than(0);
  s.real("surface_efficiency", "1", "c₀: fixed value, or start value with fix_surface_efficiency = false (§3.3.3: 0.12)").defaults(0.12).greater_than(0);
  s.flag("fix_shear_band", "keep a fixed (to the a of (5.6) that the DEM's depth profiles measured) and fit c₀").defaults(false);
  s.flag("fix_surface_efficiency", "keep c₀ fixed and fit a (the thesis's fig 6.1 for laboratory data)").defaults(true);
  s.real("friction", "1", "μ, fixed (material 1: 0.45)").defaults(0.45).greater_than(0);
  s.real("vibration_velocity", "mm/s", "v_vib = A·2πf of the data; follows the study's excitation, typed only for data without one (a lab CSV)").defaults(kStandardVibrationVelocity).greater_than(0).follow("vibration_velocity", true);
  s.text("x", "data column of slopes").defaults(std::string("slope"));
  s.text("y", "data column of depth-averaged velocities [m/s]").defaults(std::string("mean_velocity"));
  fitting::add_common_options(s);
  fitting::add_fitting_model<NdtShearBandFit>(
      registry, PluginInfo{.name = "ndt_shear_band",
                           .summary = "fit a (or c₀) of the χ-NDT law (6.1)–(6.2) to v̄(S), μ fixed",
                           .doc = "v̄ = χ(S)(c₀ v_vib/μ²)·S/(1 − (S/μ)²), χ = aS(1 − e^{−1/(aS)}), fitted for a with μ and c₀ fixed\n"
                                  "(thesis §6.1.2, fig 6.1: μ = 0.45, c₀ = 0.12 → a = 3.6), or for c₀ with a fixed to the DEM's\n"
                                  "measured (5.6) (fix_shear_band = true, fix_surface_efficiency = false).",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
