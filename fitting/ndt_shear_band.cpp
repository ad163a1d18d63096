// fitting_model ndt_shear_band — a of the χ-NDT law (6.1)–(6.2) from v̄(S), μ and c₀ fixed (§6.1.2)
#include "ndt_shear_band.hpp"  // transport_laws/ndt_shear_band.hpp

#include "model_helpers.hpp"

namespace vibroheap {
namespace {

struct ShearBandCurve {
  double v_vib, mu, c0;
  template <class T>
  T operator()(const T* p, double slope) const {
    return NdtShearBand::mean_velocity(T(slope), T(c0), T(mu), p[0], v_vib);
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
    pr.parameters = {schema_parameter(options_, "shear_band")};
    check_problem(pr, options_);
    require_below_fixed(pr, mu, options_, "friction", "μ");
    return solve<1>(pr, ShearBandCurve{v, mu, options_.real("surface_efficiency")});
  }

 private:
  ParameterSet options_;
};

}  // namespace

using fitting::kStandardVibrationVelocity;

VIBROHEAP_PLUGIN(fitting_model, ndt_shear_band) {
  Schema s;
  s.real("shear_band", "1", "a: start value (fig 6.1: 3.6)").defaults(3.6).greater_than(0);
  s.real("surface_efficiency", "1", "c₀, fixed (§3.3.3: 0.12)").defaults(0.12).greater_than(0);
  s.real("friction", "1", "μ, fixed (material 1: 0.45)").defaults(0.45).greater_than(0);
  s.real("vibration_velocity", "mm/s", "v_vib = A·2πf of the data; follows the study's excitation, typed only for data without one (a lab CSV)").defaults(kStandardVibrationVelocity).greater_than(0).follow("vibration_velocity", true);
  s.text("x", "data column of slopes").defaults(std::string("slope"));
  s.text("y", "data column of depth-averaged velocities [m/s]").defaults(std::string("mean_velocity"));
  fitting::add_common_options(s);
  fitting::add_fitting_model<NdtShearBandFit>(
      registry, PluginInfo{.name = "ndt_shear_band",
                           .summary = "fit a of the χ-NDT law (6.1)–(6.2) to v̄(S), μ and c₀ fixed",
                           .doc = "v̄ = χ(S)(c₀ v_vib/μ²)·S/(1 − (S/μ)²), χ = aS(1 − e^{−1/(aS)}), fitted for a with μ and c₀ fixed\n"
                                  "(thesis §6.1.2, fig 6.1: μ = 0.45, c₀ = 0.12 → a = 3.6).",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
