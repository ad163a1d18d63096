#pragma once
// The one least-squares engine of the fitting models (Ceres; include only from fitting/*.cpp).
//
// Residuals r_i = (y_i − f(p; x_i))/σ_i, one Ceres residual block per point, Levenberg–Marquardt
// with tight tolerances, bounds from the schema and the data, optional robust loss (Huber,
// soft-L1, Cauchy: ρ scaled as scipy's f_scale). Uncertainties: Ceres's covariance (JᵀJ)⁻¹
// (DENSE_SVD) times s² = 2·cost/(M − N_free) — what scipy.optimize.curve_fit reports with
// absolute_sigma=False; Ceres itself does not scale (research/continuum.md §5).

#include <ceres/ceres.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "vibroheap/core/error.hpp"
#include "vibroheap/core/progress.hpp"
#include "vibroheap/core/parameters.hpp"
#include "vibroheap/fitting/fitting_model.hpp"

namespace vibroheap::fitting {

struct Parameter {
  std::string name, unit;
  double initial = 1.0;  // in the schema's unit
  bool fixed = false;
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

// A fitted parameter as its model's schema declares it: the start (or fixed) value as written, in
// the schema's unit, and the schema's constraint as the solver's bounds — an open bound (x > 0)
// becomes the next double beyond it. The data may tighten a bound further (bound_critical_slope).
// `start` serves a parameter the schema leaves unset (the model then starts from the data).
inline Parameter schema_parameter(const ParameterSet& options, const std::string& name, bool fixed = false,
                                  double start = std::numeric_limits<double>::quiet_NaN()) {
  const Range r = options.range(name);
  const double inf = std::numeric_limits<double>::infinity();
  return {name, options.unit(name).empty() ? "1" : options.unit(name), options.has(name) ? options.as_written(name) : start, fixed,
          r.lo_open ? std::nextafter(r.lo, inf) : r.lo, r.hi_open ? std::nextafter(r.hi, -inf) : r.hi};
}

struct Problem {
  std::string model;
  std::string x_name, y_name, x_unit, y_unit;
  std::vector<double> x, y, sigma;  // sigma empty: unit weights
  std::vector<Parameter> parameters;
  std::string loss = "linear";
  double loss_scale = 1.0;
  int dropped_rows = 0;
};

// The shared options of every algebraic fitting model: data selection and the robust loss.
void add_common_options(Schema& s);
// Reads columns x_name, y_name (and optional "sigma") from the table, applying `missing`.
Problem make_problem(const std::string& model, const DataTable& data, const std::string& x_name, const std::string& y_name,
                     const ParameterSet& options);
// Throws ConfigError naming the value when the problem cannot be fitted.
void check_problem(const Problem& p, const ParameterSet& options);
ceres::LossFunction* make_loss(const Problem& p);
// Solver options shared by every fit: Levenberg–Marquardt with tight tolerances.
ceres::Solver::Options solver_options();

// What one fit may spend; a fit that reaches a limit did not converge and fails (exit 4).
struct SolverBudget {
  int max_iterations = 500;
  double max_seconds = 1e6;
  Progress* progress = nullptr;  // long fits (a solver in the cost) report iterations on it
};
// The one call of ceres::Solve: stops between iterations on SIGINT/SIGTERM and then throws the
// interruption, so every fit can be interrupted like every run.
void run_solver(const std::string& model, ceres::Problem& problem, ceres::Solver::Summary& summary,
                const SolverBudget& budget = {});
// Fills covariance/correlation/stddev/summary fields after Solve, and refuses what is no result:
// a fit that did not converge, a non-finite value, cost or σ, or a parameter the data do not
// determine (a rank-deficient Jacobian) all throw Error(kRuntime) naming the parameter (exit 4).
void finish(FitResult& r, ceres::Problem& problem, double* block, const ceres::Solver::Summary& summary, std::size_t m,
            std::size_t n_free);

// A run of consecutive points in one residual block (used with the plain squared loss): little
// per-block overhead, and the Jets of a block stay small enough to live in the cache.
template <int N, class Model>
struct BatchResidual {
  const Model& model;
  const double* x;
  const double* y;
  std::vector<double> inv_sigma;
  template <class T>
  bool operator()(const T* p, T* residual) const {
    for (std::size_t i = 0; i < inv_sigma.size(); ++i) residual[i] = (T(y[i]) - model(p, x[i])) * inv_sigma[i];
    return true;
  }
};
inline constexpr std::size_t kBatch = 256;

template <int N, class Model>
struct PointResidual {
  const Model& model;
  double x, y, inv_sigma;
  template <class T>
  bool operator()(const T* p, T* residual) const {
    residual[0] = (T(y) - model(p, x)) * inv_sigma;
    return true;
  }
};

enum class Derivatives { kAutomatic, kCentralDifferences };

// Model: `template <class T> T operator()(const T* p, double x) const`, p in schema units (with
// kCentralDifferences, a plain `double operator()(const double* p, double x) const` suffices:
// models that integrate an ODE per point).
template <int N, class Model, Derivatives kDerivatives = Derivatives::kAutomatic>
FitResult solve(const Problem& p, const Model& model) {
  if (p.parameters.size() != N) throw Error(ErrorCategory::kRuntime, "internal: parameter count mismatch in " + p.model);
  double block[N];
  std::vector<int> fixed;
  std::size_t n_free = 0;
  for (int k = 0; k < N; ++k) {
    block[k] = p.parameters[k].initial;
    if (p.parameters[k].fixed) fixed.push_back(k);
    else ++n_free;
  }
  ceres::Problem problem;
  ceres::LossFunction* loss = make_loss(p);  // owned by the problem (TAKE_OWNERSHIP), shared by blocks
  if (!loss) {
    // Plain least squares: blocks of kBatch consecutive points.
    for (std::size_t first = 0; first < p.x.size(); first += kBatch) {
      const std::size_t count = std::min(kBatch, p.x.size() - first);
      std::vector<double> inv_sigma(count, 1.0);
      for (std::size_t i = 0; i < count && !p.sigma.empty(); ++i) inv_sigma[i] = 1.0 / p.sigma[first + i];
      auto* residual = new BatchResidual<N, Model>{model, p.x.data() + first, p.y.data() + first, std::move(inv_sigma)};
      const int m = static_cast<int>(count);
      ceres::CostFunction* cost = nullptr;
      if constexpr (kDerivatives == Derivatives::kAutomatic)
        cost = new ceres::AutoDiffCostFunction<BatchResidual<N, Model>, ceres::DYNAMIC, N>(residual, m);
      else
        cost = new ceres::NumericDiffCostFunction<BatchResidual<N, Model>, ceres::CENTRAL, ceres::DYNAMIC, N>(
            residual, ceres::TAKE_OWNERSHIP, m);
      problem.AddResidualBlock(cost, nullptr, block);
    }
  } else {
    // A robust loss acts on each point's residual: one block per point.
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      auto* residual = new PointResidual<N, Model>{model, p.x[i], p.y[i], p.sigma.empty() ? 1.0 : 1.0 / p.sigma[i]};
      ceres::CostFunction* cost = nullptr;
      if constexpr (kDerivatives == Derivatives::kAutomatic)
        cost = new ceres::AutoDiffCostFunction<PointResidual<N, Model>, 1, N>(residual);
      else
        cost = new ceres::NumericDiffCostFunction<PointResidual<N, Model>, ceres::CENTRAL, 1, N>(residual);
      problem.AddResidualBlock(cost, loss, block);
    }
  }
  if (!fixed.empty()) problem.SetManifold(block, new ceres::SubsetManifold(N, fixed));
  for (int k = 0; k < N; ++k) {
    if (p.parameters[k].fixed) continue;
    if (std::isfinite(p.parameters[k].lower)) problem.SetParameterLowerBound(block, k, p.parameters[k].lower);
    if (std::isfinite(p.parameters[k].upper)) problem.SetParameterUpperBound(block, k, p.parameters[k].upper);
  }
  ceres::Solver::Summary summary;
  run_solver(p.model, problem, summary);

  FitResult r;
  r.model = p.model;
  r.x = p.x;
  r.y = p.y;
  r.x_name = p.x_name;
  r.y_name = p.y_name;
  r.x_unit = p.x_unit;
  r.y_unit = p.y_unit;
  for (int k = 0; k < N; ++k) {
    r.names.push_back(p.parameters[k].name);
    r.units.push_back(p.parameters[k].unit);
    r.value.push_back(block[k]);
    r.fixed.push_back(p.parameters[k].fixed);
  }
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    r.fitted.push_back(model(block, p.x[i]));
    r.residuals.push_back(p.y[i] - r.fitted.back());
  }
  finish(r, problem, block, summary, p.x.size(), n_free);
  if (p.dropped_rows) r.extras.emplace_back("rows_without_data_left_out", p.dropped_rows);
  // The law on a fine grid over the data's x range, for the figure.
  double lo = p.x.front(), hi = p.x.front();
  for (double v : p.x) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  for (int i = 0; i <= 200; ++i) {
    const double x = lo + (hi - lo) * i / 200.0;
    r.curve_x.push_back(x);
    r.curve_y.push_back(model(block, x));
  }
  return r;
}

}  // namespace vibroheap::fitting
