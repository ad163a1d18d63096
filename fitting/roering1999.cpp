// fitting_model roering1999 — K_d and S_c of Roering's law (1.54) from q(S) (fig 1.11, fig 6.4)
#include "roering1999.hpp"  // transport_laws/roering1999.hpp

#include "model_helpers.hpp"

namespace vibroheap {
namespace {

// K_d is solved for in its schema unit (mm²/s); the law takes SI through the unit's factor.
struct RoeringCurve {
  double diffusivity_si;
  template <class T>
  T operator()(const T* p, double slope) const {
    return Roering1999::flux(T(slope), p[0] * diffusivity_si, p[1]);
  }
};

class RoeringFit final : public FittingModel {
 public:
  explicit RoeringFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    const DataTable& data = input.require_table("roering1999");
    using namespace fitting;
    Problem pr = make_problem("roering1999", data, options_.text("x"), options_.text("y"), options_);
    const bool fix_sc = options_.flag("fix_critical_slope");
    pr.parameters = {schema_parameter(options_, "diffusivity"),
                     schema_parameter(options_, "critical_slope", fix_sc)};
    check_problem(pr, options_);
    bound_critical_slope(pr, 1, options_, "critical_slope", "S_c", "fix_critical_slope");
    const RoeringCurve curve{*unit_si_factor(pr.parameters[0].unit)};
    if (!fix_sc)
      if (const auto start = critical_slope_from_curvature(pr, "S_c", [&](double a) {
            return "the linear limit q = K_d·S (linear diffusion), with K_d = " + value_str(Value{a / curve.diffusivity_si}) +
                   " mm^2/s, not S_c";
          }, "fix S_c (fix_critical_slope = true), or fit data that reach slopes closer to S_c"))
        pr.parameters[1].initial = *start;
    const double sc = pr.parameters[1].initial;
    pr.parameters[0].initial = linear_start(pr, [&](double s) { return Roering1999::flux(s, curve.diffusivity_si, sc); });
    return solve<2>(pr, curve);
  }

 private:
  ParameterSet options_;
};

}  // namespace

VIBROHEAP_PLUGIN(fitting_model, roering1999) {
  Schema s;
  s.real("diffusivity", "mm^2/s", "K_d (fig 6.4: 1.0e3 mm²/s; the fit starts from the data)").defaults(1.0e3).greater_than(0);
  s.real("critical_slope", "1", "S_c: the fixed value (fig 6.4: 0.38); free, the fit starts from the data's curvature").defaults(0.38).greater_than(0);
  s.flag("fix_critical_slope", "keep S_c fixed").defaults(false);
  s.text("x", "data column of (global or local) slopes").defaults(std::string("slope"));
  s.text("y", "data column of fluxes [m²/s]").defaults(std::string("flux"));
  fitting::add_common_options(s);
  fitting::add_fitting_model<RoeringFit>(
      registry, PluginInfo{.name = "roering1999",
                           .summary = "fit K_d and S_c of Roering et al. 1999 (1.54) to q(S)",
                           .doc = "q = K_d·S/(1 − (S/S_c)²) fitted to (slope, flux) (thesis 1.54; fig 1.11: K_d = 0.77 g cm⁻¹ s⁻¹,\n"
                                  "S_c = 0.56 for Roering et al. 2001; fig 6.4: K_d = 1.0×10³ mm²/s, S_c = 0.38 for NDT steady flows).\n"
                                  "S_c is bounded above every slope in the data.",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
