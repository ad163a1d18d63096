#include "least_squares.hpp"

#include <Eigen/Dense>
#include <cstdio>

namespace vibroheap::fitting {

void add_common_options(Schema& s) {
  s.choice("missing", {"error", "drop"}, "rows whose x or y is NaN (no estimate): an error, or left out and counted")
      .defaults(std::string("error"));
  s.choice("loss", {"linear", "huber", "soft_l1", "cauchy"}, "robust loss ρ (as scipy's least_squares)").defaults(std::string("linear"));
  s.real("loss_scale", "1", "f_scale of the robust loss, in units of the (weighted) residual").defaults(1.0).greater_than(0);
}

Problem make_problem(const std::string& model, const DataTable& data, const std::string& x_name, const std::string& y_name,
                     const ParameterSet& options) {
  Problem p;
  p.model = model;
  p.x_name = x_name;
  p.y_name = y_name;
  const auto& x = data.column(x_name, model), &y = data.column(y_name, model);
  const std::vector<double>* sigma = data.columns.count("sigma") ? &data.columns.at("sigma") : nullptr;
  p.x_unit = data.units.count(x_name) ? data.units.at(x_name) : "1";
  p.y_unit = data.units.count(y_name) ? data.units.at(y_name) : "1";
  const bool drop = options.text("missing") == "drop";
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || (sigma && !std::isfinite((*sigma)[i]))) {
      if (!drop) {
        Diagnostics d;
        d.add(Diagnostic{Location{}, model + ": row " + std::to_string(i) + " has no value (" + x_name + " = " +
                                         std::to_string(x[i]) + ", " + y_name + " = " + std::to_string(y[i]) + ")",
                         {"set missing = \"drop\" to leave such rows out (they are counted in the result)"},
                         ErrorCategory::kUsage});
        throw ConfigError(std::move(d));
      }
      ++p.dropped_rows;
      continue;
    }
    p.x.push_back(x[i]);
    p.y.push_back(y[i]);
    if (sigma) p.sigma.push_back((*sigma)[i]);
  }
  p.loss = options.text("loss");
  p.loss_scale = options.real("loss_scale");
  return p;
}

void check_problem(const Problem& p, const ParameterSet&) {
  std::size_t free = 0;
  for (const auto& q : p.parameters) free += !q.fixed;
  auto fail = [&](const std::string& message) {
    Diagnostics d;
    d.add(Diagnostic{Location{}, p.model + ": " + message, {}, ErrorCategory::kUsage});
    throw ConfigError(std::move(d));
  };
  if (p.x.empty()) fail("no data points to fit");
  if (free == 0) fail("every parameter is fixed: nothing to fit");
  if (p.x.size() <= free)
    fail(std::to_string(p.x.size()) + " data points for " + std::to_string(free) +
         " free parameters: a fit needs more points than parameters");
  for (double s : p.sigma)
    if (!(s > 0)) fail("every sigma must be > 0");
}

ceres::LossFunction* make_loss(const Problem& p) {
  if (p.loss == "huber") return new ceres::HuberLoss(p.loss_scale);
  if (p.loss == "soft_l1") return new ceres::SoftLOneLoss(p.loss_scale);
  if (p.loss == "cauchy") return new ceres::CauchyLoss(p.loss_scale);
  return nullptr;
}

void finish(FitResult& r, ceres::Problem& problem, double* block, const ceres::Solver::Summary& summary, std::size_t m,
            std::size_t n_free) {
  const std::size_t n = r.value.size();
  r.cost = summary.final_cost;
  r.iterations = static_cast<int>(summary.iterations.size());
  r.termination = ceres::TerminationTypeToString(summary.termination_type);
  r.summary = summary.BriefReport();
  r.residual_variance = 2 * summary.final_cost / double(m - n_free);
  r.covariance.assign(n * n, 0.0);
  r.correlation.assign(n * n, 0.0);
  r.stddev.assign(n, 0.0);
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> blocks{{block, block}};
  if (!covariance.Compute(blocks, &problem) || !covariance.GetCovarianceBlock(block, block, r.covariance.data())) {
    r.termination += " (covariance not computable: the parameters are not all determined by the data)";
    for (auto& v : r.stddev) v = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  for (auto& v : r.covariance) v *= r.residual_variance;
  for (std::size_t i = 0; i < n; ++i) r.stddev[i] = std::sqrt(std::max(0.0, r.covariance[i * n + i]));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (r.stddev[i] > 0 && r.stddev[j] > 0) r.correlation[i * n + j] = r.covariance[i * n + j] / (r.stddev[i] * r.stddev[j]);
}

}  // namespace vibroheap::fitting
