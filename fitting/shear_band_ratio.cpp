// fitting_model shear_band_ratio — a of h_s/h = a|∇h| (5.6), thesis §5.3.4
#include "model_helpers.hpp"

namespace vibroheap {
namespace {

struct RatioLine {
  template <class T>
  T operator()(const T* p, double slope) const {
    return p[0] * slope;
  }
};

class ShearBandRatioFit final : public FittingModel {
 public:
  explicit ShearBandRatioFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    const DataTable& data = input.require_table("shear_band_ratio");
    using namespace fitting;
    Problem pr = make_problem("shear_band_ratio", data, options_.text("x"), options_.text("y"), options_);
    pr.parameters = {schema_parameter(options_, "shear_band")};
    check_problem(pr, options_);
    if (!options_.has("shear_band")) pr.parameters[0].initial = linear_start(pr, [](double s) { return s; });
    return solve<1>(pr, RatioLine{});
  }

 private:
  ParameterSet options_;
};

}  // namespace

VIBROHEAP_PLUGIN(fitting_model, shear_band_ratio) {
  Schema s;
  s.text("x", "data column of slopes").defaults(std::string("slope"));
  s.text("y", "data column of h_s/h").defaults(std::string("shear_band_ratio"));
  s.real("shear_band", "1", "a: start value (unset: the least-squares slope of the data)").unset_by_default().greater_than(0);
  fitting::add_common_options(s);
  fitting::add_fitting_model<ShearBandRatioFit>(
      registry, PluginInfo{.name = "shear_band_ratio",
                           .summary = "fit a of h_s/h = a|∇h| (5.6)",
                           .doc = "h_s/h = a·S (thesis 5.6, fig 5.10: a = 2.2 in the 2D DEM), a line through the origin.",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
