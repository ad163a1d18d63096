#include "least_squares.hpp"

#include <Eigen/Dense>
#include <glog/logging.h>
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
    throw_located(Location{}, p.model + ": " + message, {}, ErrorCategory::kUsage);
  };
  if (p.x.empty()) fail("no data points to fit");
  if (free == 0) fail("every parameter is fixed: nothing to fit");
  if (p.x.size() <= free)
    fail(std::to_string(p.x.size()) + " data points for " + std::to_string(free) +
         " free parameters: a fit needs more points than parameters");
  for (double s : p.sigma)
    if (!(s > 0)) fail("every sigma must be > 0");
}

ceres::Solver::Options solver_options() {
  ceres::Solver::Options options;
  // With 1–3 parameters, the normal equations JᵀJ (N × N) are cheap and well conditioned enough; a
  // dense QR would copy the whole M × N Jacobian every iteration.
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-15;
  options.max_num_iterations = 500;
  options.logging_type = ceres::SILENT;
  return options;
}

namespace {

class SolverWatch final : public ceres::IterationCallback {
 public:
  explicit SolverWatch(Progress* progress) : progress_(progress) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    // Ceres is not exception-safe across its callbacks: stop it, and throw once it has returned.
    if (interrupt_requested()) return ceres::SOLVER_ABORT;
    if (progress_) progress_->update(it.iteration);  // the label says these are iterations
    return ceres::SOLVER_CONTINUE;
  }

 private:
  Progress* progress_;
};

}  // namespace

void run_solver(const std::string& model, ceres::Problem& problem, ceres::Solver::Summary& summary,
                const SolverBudget& budget) {
  // Ceres reports through glog on stderr ("Logging before InitGoogleLogging() ..."); vibroheap
  // reports a failed fit itself, with Ceres's reason in the message, so glog stays quiet.
  FLAGS_minloglevel = google::GLOG_FATAL;
  ceres::Solver::Options options = solver_options();
  options.max_num_iterations = budget.max_iterations;
  options.max_solver_time_in_seconds = budget.max_seconds;
  SolverWatch watch(budget.progress);
  options.callbacks.push_back(&watch);
  if (budget.progress) budget.progress->start("fit " + model + " (iterations, at most " + std::to_string(budget.max_iterations) + ")",
                                              budget.max_iterations);
  ceres::Solve(options, &problem, &summary);
  if (budget.progress) budget.progress->finish();
  throw_if_interrupted("fit " + model);
}

ceres::LossFunction* make_loss(const Problem& p) {
  if (p.loss == "huber") return new ceres::HuberLoss(p.loss_scale);
  if (p.loss == "soft_l1") return new ceres::SoftLOneLoss(p.loss_scale);
  if (p.loss == "cauchy") return new ceres::CauchyLoss(p.loss_scale);
  return nullptr;
}

namespace {
void check_converged(const std::string& model, const ceres::Solver::Summary& summary) {
  if (summary.termination_type == ceres::CONVERGENCE || summary.termination_type == ceres::USER_SUCCESS) return;
  throw Error(ErrorCategory::kRuntime,
              model + ": the fit did not converge (" + ceres::TerminationTypeToString(summary.termination_type) + " after " +
                  std::to_string(summary.iterations.size()) + " iterations: " + summary.message +
                  ")\n  the values it reached are no estimate; try start values closer to the data, fix a parameter, "
                  "or check that the data follow the law");
}
}  // namespace

void finish(FitResult& r, ceres::Problem& problem, double* block, const ceres::Solver::Summary& summary, std::size_t m,
            std::size_t n_free) {
  check_converged(r.model, summary);
  const std::size_t n = r.value.size();
  r.cost = summary.final_cost;
  r.iterations = static_cast<int>(summary.iterations.size());
  r.termination = ceres::TerminationTypeToString(summary.termination_type);
  r.summary = summary.BriefReport();
  r.residual_variance = 2 * summary.final_cost / double(m - n_free);
  r.covariance.assign(n * n, 0.0);
  r.correlation.assign(n * n, 0.0);
  r.stddev.assign(n, 0.0);
  // (JᵀJ)⁻¹ over the free parameters from Ceres's Jacobian at the solution (the loss applied, as
  // scipy's least_squares does). scipy curve_fit's pseudo-inverse drops singular values of J below
  // eps·max(M, N)·s_max (research/continuum.md §5); vibroheap refuses the fit instead when any
  // singular value is below that or below 1e-8·s_max (correlation ±1 to 1e-8): the data do not
  // tell those parameters apart, and a σ from that direction (0 or 1e7) would be no uncertainty.
  ceres::CRSMatrix jacobian;
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = {block};
  problem.Evaluate(evaluate, nullptr, nullptr, nullptr, &jacobian);
  std::vector<int> free;
  for (std::size_t k = 0; k < n; ++k)
    if (!r.fixed[k]) free.push_back(static_cast<int>(k));
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(long(free.size()), long(free.size()));
  // With fixed parameters Ceres returns the Jacobian in the SubsetManifold's tangent space: one
  // column per free parameter, in order. (Reading its columns as parameter indices lost the
  // free ones after a fixed one: χ-NDT with a fixed and c₀ free was refused as rank-deficient.)
  std::vector<int> column_to_free(n, -1);
  if (jacobian.num_cols == static_cast<int>(free.size())) {
    for (std::size_t j = 0; j < free.size(); ++j) column_to_free[j] = int(j);
  } else {
    for (std::size_t j = 0; j < free.size(); ++j) column_to_free[free[j]] = int(j);
  }
  for (int row = 0; row < jacobian.num_rows; ++row) {
    for (int a = jacobian.rows[row]; a < jacobian.rows[row + 1]; ++a) {
      const int fa = column_to_free[jacobian.cols[a]];
      if (fa < 0) continue;
      for (int b = jacobian.rows[row]; b < jacobian.rows[row + 1]; ++b) {
        const int fb = column_to_free[jacobian.cols[b]];
        if (fb >= 0) jtj(fa, fb) += jacobian.values[a] * jacobian.values[b];
      }
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(jtj);
  const Eigen::VectorXd lambda = eigen.eigenvalues();  // the squared singular values of J
  const double s_max = std::sqrt(std::max(lambda.maxCoeff(), 0.0));
  const double cut = std::max(std::numeric_limits<double>::epsilon() * double(std::max(m, free.size())), 1e-8) * s_max;
  Eigen::VectorXd inverse = Eigen::VectorXd::Zero(lambda.size());
  bool deficient = false;
  for (long i = 0; i < lambda.size(); ++i) {
    if (std::sqrt(std::max(lambda(i), 0.0)) > cut) inverse(i) = 1.0 / lambda(i);
    else deficient = true;
  }
  const Eigen::MatrixXd cov = eigen.eigenvectors() * inverse.asDiagonal() * eigen.eigenvectors().transpose();
  if (deficient) {
    // The parameters along the directions J does not see are the ones the data leave open.
    std::vector<std::string> open;
    for (std::size_t a = 0; a < free.size(); ++a) {
      double weight = 0;
      for (long i = 0; i < lambda.size(); ++i)
        if (inverse(i) == 0) weight = std::max(weight, std::abs(eigen.eigenvectors()(long(a), i)));
      if (weight > 0.1) open.push_back(r.names[free[a]]);
    }
    throw Error(ErrorCategory::kRuntime,
                r.model + ": the data do not determine " + join(open) +
                    " (the residuals do not change with " + (open.size() == 1 ? "it" : "them") +
                    ": rank-deficient Jacobian), so there is no estimate or 1σ for " + (open.size() == 1 ? "it" : "them") +
                    "\n  fix " + (open.size() == 1 ? "it" : "one of them") + " in the model's table, or fit data that vary in " +
                    r.x_name);
  }
  for (std::size_t a = 0; a < free.size(); ++a)
    for (std::size_t b = 0; b < free.size(); ++b) r.covariance[free[a] * n + free[b]] = cov(long(a), long(b));
  for (auto& v : r.covariance) v *= r.residual_variance;
  for (std::size_t i = 0; i < n; ++i) r.stddev[i] = std::sqrt(std::max(0.0, r.covariance[i * n + i]));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (r.stddev[i] > 0 && r.stddev[j] > 0) r.correlation[i * n + j] = r.covariance[i * n + j] / (r.stddev[i] * r.stddev[j]);
  check_fit_result(r);
}


}  // namespace vibroheap::fitting
