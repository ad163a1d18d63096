// fitting_model linear — y = a + b·x across runs or conditions: does a fitted quantity follow the
// one it should (a fitted c against the c a continuum run was given: b = 1, a = 0)?
#include "model_helpers.hpp"

namespace vibroheap {
namespace {

struct Line {
  template <class T>
  T operator()(const T* p, double x) const {
    return p[0] + p[1] * x;
  }
};

class LinearFit final : public FittingModel {
 public:
  explicit LinearFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    using namespace fitting;
    const DataTable& data = input.require_table("linear");
    Problem pr = make_problem("linear", data, options_.text("x"), options_.text("y"), options_);
    const std::string slope_unit = pr.y_unit == pr.x_unit ? "1" : pr.y_unit + "/(" + pr.x_unit + ")";
    pr.parameters = {{"intercept", pr.y_unit, 0.0, options_.flag("through_origin"), -INFINITY, INFINITY},
                     {"slope", slope_unit, 1.0, false, -INFINITY, INFINITY}};
    check_problem(pr, options_);
    // The closed-form least-squares line is the start; the solver adds σ weights and robust losses.
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < pr.x.size(); ++i) n += 1, sx += pr.x[i], sy += pr.y[i], sxx += pr.x[i] * pr.x[i], sxy += pr.x[i] * pr.y[i];
    const double den = n * sxx - sx * sx;
    if (pr.parameters[0].fixed) {
      pr.parameters[1].initial = sxx > 0 ? sxy / sxx : 1.0;
    } else if (den > 0) {
      pr.parameters[1].initial = (n * sxy - sx * sy) / den;
      pr.parameters[0].initial = (sy - pr.parameters[1].initial * sx) / n;
    }
    return solve<2>(pr, Line{});
  }

 private:
  ParameterSet options_;
};

}  // namespace

VIBROHEAP_PLUGIN(fitting_model, linear) {
  Schema s;
  s.text("x", "data column of the abscissa").defaults(std::string("x"));
  s.text("y", "data column of the ordinate (an optional 'sigma' column weights the points)").defaults(std::string("y"));
  s.flag("through_origin", "fix the intercept at 0 (y = b·x)").defaults(false);
  fitting::add_common_options(s);
  fitting::add_fitting_model<LinearFit>(
      registry, PluginInfo{.name = "linear",
                           .summary = "y = a + b·x: a result against a condition or against its true value",
                           .doc = "Straight line y = a + b·x fitted by least squares (weights 1/σ² from a 'sigma' column if given),\n"
                                  "with 1σ of a and b as every model reports them. In a sweep it tests recovery: a fitted c against\n"
                                  "the c the run was given has b = 1, a = 0.",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
