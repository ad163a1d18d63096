// fitting_model ndt_surface — c₀ of the surface-velocity NDT law (3.10) from v_t0(S) (thesis §3.3.3)
#include "ndt_surface.hpp"  // transport_laws/ndt_surface.hpp

#include "model_helpers.hpp"

namespace vibroheap {
namespace {

struct SurfaceCurve {
  double v_vib, mu;
  template <class T>
  T operator()(const T* p, double slope) const {
    return NdtSurface::surface_velocity(T(slope), p[0], T(mu), v_vib);
  }
};

class NdtSurfaceFit final : public FittingModel {
 public:
  explicit NdtSurfaceFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    const DataTable& data = input.require_table("ndt_surface");
    using namespace fitting;
    Problem pr = make_problem("ndt_surface", data, options_.text("x"), options_.text("y"), options_);
    const double v = options_.si("vibration_velocity"), mu = options_.real("friction");
    pr.parameters = {schema_parameter(options_, "surface_efficiency")};
    check_problem(pr, options_);
    require_below_fixed(pr, mu, options_, "friction", "μ");
    pr.parameters[0].initial = linear_start(pr, [&](double s) { return NdtSurface::surface_velocity(s, 1.0, mu, v); });
    return solve<1>(pr, SurfaceCurve{v, mu});
  }

 private:
  ParameterSet options_;
};

}  // namespace

using fitting::kStandardVibrationVelocity;

VIBROHEAP_PLUGIN(fitting_model, ndt_surface) {
  Schema s;
  s.real("surface_efficiency", "1", "c₀: start value (the thesis's 0.11)").defaults(0.11).greater_than(0);
  s.real("friction", "1", "μ, fixed (material 1: 0.45; DEM 2D: 0.29)").defaults(0.45).greater_than(0);
  s.real("vibration_velocity", "mm/s", "v_vib = A·2πf of the data; follows the study's excitation, typed only for data without one (a lab CSV)").defaults(kStandardVibrationVelocity).greater_than(0).follow("vibration_velocity", true);
  s.text("x", "data column of slopes").defaults(std::string("slope"));
  s.text("y", "data column of surface velocities [m/s]").defaults(std::string("surface_velocity"));
  fitting::add_common_options(s);
  fitting::add_fitting_model<NdtSurfaceFit>(
      registry, PluginInfo{.name = "ndt_surface",
                           .summary = "fit c₀ of the surface-velocity NDT law (3.10) to v_t0(S), μ fixed",
                           .doc = "v_t0 = (c₀ v_vib/μ²)·S/(1 − (S/μ)²) fitted to (slope, surface_velocity) with μ fixed (thesis\n"
                                  "3.10, fig 3.5: c₀ = 0.12; DEM fig 5.8: c₀ = 0.12 with μ = 0.29).",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
