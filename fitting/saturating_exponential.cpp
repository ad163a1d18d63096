// fitting_model saturating_exponential — y = A − B·exp(−C·x), the thesis's fit of the angle of
// repose against the grains' friction coefficient (fig 4.2: tan θ_c = A − B exp(−C μ_m),
// A = 0.36, B = 0.15, C = 4.6 in 2D).
#include "model_helpers.hpp"

namespace vibroheap {
namespace {

struct Saturating {
  template <class T>
  T operator()(const T* p, double x) const {
    using std::exp;
    return p[0] - p[1] * exp(-p[2] * x);
  }
};

class SaturatingExponentialFit final : public FittingModel {
 public:
  explicit SaturatingExponentialFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    using namespace fitting;
    const DataTable& data = input.require_table("saturating_exponential");
    Problem pr = make_problem("saturating_exponential", data, options_.text("x"), options_.text("y"), options_);
    const std::string rate_unit = pr.x_unit == "1" ? "1" : "1/(" + pr.x_unit + ")";
    pr.parameters = {{"plateau", pr.y_unit, options_.real("plateau"), false, -INFINITY, INFINITY},
                     {"depth", pr.y_unit, options_.real("depth"), false, -INFINITY, INFINITY},
                     schema_parameter(options_, "rate")};
    pr.parameters[2].unit = rate_unit;  // 1/x: the schema cannot know the data's unit
    check_problem(pr, options_);
    if (pr.x.size() < 4) {
      Diagnostics d;
      d.add(value_problem(options_, "x", "a saturating exponential has 3 parameters and needs at least 4 points, got " +
                                             std::to_string(pr.x.size())));
      throw ConfigError(std::move(d));
    }
    return solve<3>(pr, Saturating{});
  }

 private:
  ParameterSet options_;
};

}  // namespace

VIBROHEAP_PLUGIN(fitting_model, saturating_exponential) {
  Schema s;
  s.text("x", "data column of the abscissa (fig 4.2: μ_m)").defaults(std::string("x"));
  s.text("y", "data column of the ordinate (fig 4.2: tan θ_c; an optional 'sigma' column weights the points)").defaults(std::string("y"));
  s.real("plateau", "1", "start value of A, the value y approaches for large x (thesis fig 4.2: 0.36)").defaults(0.36);
  s.real("depth", "1", "start value of B = A − y(0) (thesis fig 4.2: 0.15)").defaults(0.15);
  s.real("rate", "1", "start value of C, the inverse x-scale of the approach (thesis fig 4.2: 4.6)").defaults(4.6).greater_than(0);
  fitting::add_common_options(s);
  fitting::add_fitting_model<SaturatingExponentialFit>(
      registry, PluginInfo{.name = "saturating_exponential",
                           .summary = "y = A − B exp(−C x): tan θ_c against μ_m (fig 4.2)",
                           .doc = "y = A − B·exp(−C·x) with C >= 0 fitted by least squares, 1σ as every model. The thesis fits the\n"
                                  "2D angle of repose against the grains' friction this way: A = 0.36, B = 0.15, C = 4.6 (fig 4.2).",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
