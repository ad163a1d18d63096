// fitting_model aggregate — a parameter over runs or conditions: mean ± σ (thesis (3.9), fig 3.4:
// c = 0.068 ± 0.014 over materials and vibration conditions).
#include <cmath>

#include "model_helpers.hpp"

namespace vibroheap {
namespace {

class Aggregate final : public FittingModel {
 public:
  explicit Aggregate(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    const DataTable& data = input.require_table("aggregate");
    const std::string& name = options_.text("column");
    const std::vector<double>& values = data.column(name, "aggregate");
    const std::vector<double>* sigma = data.columns.count("stddev") ? &data.columns.at("stddev") : nullptr;
    std::vector<double> x, w;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) {
        throw_located(Location{}, "aggregate: row " + std::to_string(i) + " of '" + name + "' has no value", {}, ErrorCategory::kUsage);
      }
      x.push_back(values[i]);
      if (sigma && !(std::isfinite((*sigma)[i]) && (*sigma)[i] > 0))
        throw_located(Location{}, "aggregate: row " + std::to_string(i) + " has stddev = " + std::to_string((*sigma)[i]) +
                                      "; a weight 1/σ² needs every σ finite and > 0",
                      {"leave the 'stddev' column out for the unweighted mean"}, ErrorCategory::kUsage);
      if (sigma) w.push_back(1.0 / ((*sigma)[i] * (*sigma)[i]));
    }
    if (x.size() < 2) {
      throw_located(Location{}, "aggregate: " + std::to_string(x.size()) + " value(s) of '" + name +
                                       "': a spread needs at least 2", {}, ErrorCategory::kUsage);
    }
    double mean = 0;
    for (double v : x) mean += v;
    mean /= double(x.size());
    double var = 0;
    for (double v : x) var += (v - mean) * (v - mean);
    const double sd = std::sqrt(var / double(x.size() - 1));  // 1σ of the population, as in (3.9)
    FitResult r;
    r.model = "aggregate";
    r.names = {name};
    r.units = {data.units.count(name) ? data.units.at(name) : "1"};
    r.value = {mean};
    r.stddev = {sd};
    r.fixed = {false};
    r.covariance = {sd * sd};
    r.correlation = {1.0};
    r.x_name = "run";
    r.y_name = name;
    r.x_unit = "1";
    r.y_unit = r.units[0];
    for (std::size_t i = 0; i < x.size(); ++i) {
      r.x.push_back(double(i));
      r.y.push_back(x[i]);
      r.fitted.push_back(mean);
      r.residuals.push_back(x[i] - mean);
    }
    r.curve_x = {0.0, double(x.size() - 1)};
    r.curve_y = {mean, mean};
    r.residual_variance = sd * sd;
    r.termination = "closed form";
    r.summary = "mean and sample standard deviation of " + std::to_string(x.size()) + " values";
    r.extras.emplace_back("standard_error_of_mean", sd / std::sqrt(double(x.size())));
    r.extras.emplace_back("count", double(x.size()));
    if (sigma) {
      double sw = 0, swx = 0;
      for (std::size_t i = 0; i < x.size(); ++i) sw += w[i], swx += w[i] * x[i];
      r.extras.emplace_back("inverse_variance_weighted_mean", swx / sw);
      r.extras.emplace_back("inverse_variance_weighted_stddev", 1 / std::sqrt(sw));
    }
    return r;
  }

 private:
  ParameterSet options_;
};

}  // namespace

VIBROHEAP_PLUGIN(fitting_model, aggregate) {
  Schema s;
  s.text("column", "the column of per-run estimates (an optional 'stddev' column adds the weighted mean)")
      .defaults(std::string("efficiency"));
  fitting::add_fitting_model<Aggregate>(
      registry, PluginInfo{.name = "aggregate",
                           .summary = "a parameter across runs or conditions: mean ± σ (3.9)",
                           .doc = "Mean and sample standard deviation (1σ of the spread, as c = 0.068 ± 0.014 in (3.9) and fig 3.4)\n"
                                  "of per-run estimates, the standard error of the mean, and, given a 'stddev' column, the\n"
                                  "inverse-variance weighted mean and its 1σ.",
                           .source_file = __FILE__,
                           .parameters = std::move(s)});
}

}  // namespace vibroheap
