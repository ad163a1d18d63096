// fitting_model ndt_steady_flow — c and μ of the NDT law from the global slope of steady heap flows,
// S(q) = (h(0) − h(R))/R of the steady profile (6.8)–(6.9) (thesis §6.2, fig 6.4(b)).
#include "model_helpers.hpp"
#include "vibroheap/continuum/steady_profile.hpp"

namespace vibroheap {
namespace {

struct SteadySlope {
  double v_vib, length, outlet;
  double operator()(const double* p, double flux) const {
    return SteadyNdtFlow{flux, p[0], p[1], v_vib, outlet}.global_slope(length);
  }
};

class NdtSteadyFlowFit final : public FittingModel {
 public:
  explicit NdtSteadyFlowFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    using namespace fitting;
    const DataTable& data = input.require_table("ndt_steady_flow");
    Problem pr = make_problem("ndt_steady_flow", data, options_.text("x"), options_.text("y"), options_);
    pr.parameters = {schema_parameter(options_, "efficiency"), schema_parameter(options_, "friction", options_.flag("fix_friction"))};
    check_problem(pr, options_);
    // Every global slope is below μ (the outlet layer runs at μ, the rest is gentler).
    const double smax = *std::max_element(pr.y.begin(), pr.y.end());
    if (!pr.parameters[1].fixed) pr.parameters[1].lower = smax * (1 + 1e-6);
    return solve<2, SteadySlope, Derivatives::kCentralDifferences>(
        pr, SteadySlope{options_.si("vibration_velocity"), options_.si("length"),
                        options_.si("outlet_height")});
  }

 private:
  ParameterSet options_;
};

}  // namespace

VIBROHEAP_PLUGIN(fitting_model, ndt_steady_flow) {
  Schema s;
  s.real("efficiency", "1", "c: start value").defaults(0.068).greater_than(0);
  s.real("friction", "1", "μ: start (or fixed) value").defaults(0.45).greater_than(0);
  s.flag("fix_friction", "keep μ fixed").defaults(false);
  s.real("vibration_velocity", "mm/s", "v_vib of the flows (§6.2: 47 mm/s); follows the study's excitation, typed only for data without one (a lab CSV)").defaults(47.0).greater_than(0).follow("vibration_velocity", true);
  s.real("length", "mm", "R: distance from the feed to the outlet (§6.2: 600 mm)").defaults(600.0).greater_than(0);
  s.real("outlet_height", "mm", "h(R) (the thesis: 0)").defaults(0.0).at_least(0);
  s.text("x", "data column of fluxes [m²/s]").defaults(std::string("flux"));
  s.text("y", "data column of global slopes").defaults(std::string("slope"));
  fitting::add_common_options(s);
  fitting::add_fitting_model<NdtSteadyFlowFit>(
      registry, PluginInfo{.name = "ndt_steady_flow",
                           .summary = "fit c and μ of the NDT law to the global slope S(q) of steady heap flows (6.9)",
                           .doc = "S(q) = (h(0) − h(R))/R of the steady NDT profile r = ξ(h) (thesis 6.8–6.9, E.10) fitted to\n"
                                  "(flux, slope) pairs; derivatives by central differences through the closed form.",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
