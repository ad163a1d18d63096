#pragma once
// Fitting models (plugins of kind `fitting_model`, in fitting/): fit a law to a table of data —
// from the analysis pipeline, a run file's /analysis, or a CSV — and report estimates with 1σ
// uncertainties from the Jacobian covariance scaled by the residual variance, as scipy's
// curve_fit does by default. Ceres appears only in fitting/; this header is Ceres-free.

#include <map>
#include <string>
#include <vector>

#include "vibroheap/analysis/data_table.hpp"
#include "vibroheap/analysis/profile_sequence.hpp"
#include "vibroheap/core/parameters.hpp"

namespace vibroheap {

class OutputFile;
class Progress;


struct FitResult {
  std::string model;
  std::vector<std::string> names, units;  // parameters in the units of the model's schema
  std::vector<double> value, stddev;
  std::vector<bool> fixed;
  std::vector<double> covariance, correlation;  // row-major N × N (fixed parameters: zero rows)
  std::vector<double> x, y, fitted, residuals;  // the data used, in SI
  std::string x_name, y_name, x_unit, y_unit;
  std::vector<double> curve_x, curve_y;         // the fitted law on a fine grid, for figures
  double cost = 0;              // ½ Σ ρ(r²)
  double residual_variance = 0; // s² = 2·cost/(M − N_free)
  int iterations = 0;
  std::string termination, summary;
  std::vector<std::pair<std::string, double>> extras;  // model-specific numbers (e.g. NDT mean)

  std::string table() const;  // the short table printed after a fit
};

// How well a fit describes its data, for comparing models fitted to the same data (lmfit's
// report): M points, N free parameters, χ² = 2·cost (Σ r², r weighted by 1/σ where the data carry
// σ), χ²_ν = χ²/(M − N), and the information criteria of a Gaussian likelihood with its variance
// estimated from the residuals, AIC = M ln(χ²/M) + 2N and BIC = M ln(χ²/M) + N ln M (lmfit's
// definitions; their differences between models fitted to the same data are what matters).
// t95: the Student-t quantile (Boost.Math) with M − N degrees of freedom, so that value ± t95·σ is
// a 95 % interval — wider than ±1.96σ when the data are few.
struct FitStatistics {
  std::size_t points = 0, free = 0;
  double chi_square = 0, reduced_chi_square = 0, aic = 0, bic = 0, t95 = 0;
};
FitStatistics fit_statistics(const FitResult& r);

// What a fit may be given: a table (analysis results, a CSV) and/or the profile sequence itself.
struct FitData {
  const DataTable* table = nullptr;
  const ProfileSequence* profiles = nullptr;
  Progress* progress = nullptr;  // long fits (relaxation_sequence) report their iterations here
  const ParameterSet* law = nullptr;  // the transport law that made the profiles (a continuum run's), if any
  const DataTable& require_table(const std::string& model) const;
  const ProfileSequence& require_profiles(const std::string& model) const;
};

class FittingModel {
 public:
  static constexpr PluginKind kKind = PluginKind::kFittingModel;
  virtual ~FittingModel() = default;
  // Throws ConfigError (usage/physics) for bad data: empty, NaN, fewer points than parameters,
  // slopes beyond a fixed critical slope.
  virtual FitResult fit(const FitData& data) const = 0;
  // True for models fitted to profiles h(r, t) rather than to a table.
  virtual bool needs_profiles() const { return false; }
  // Every fitting model's `analyses`: the analyses of a study's [[fits]] entry is aimed at (by
  // label, h_ndt, or by the law whose profiles were analysed, ndt); unset, every analysis.
  static void add_kind_parameters(Schema& s);
  // Whether the [[fits]] entry `fit` is aimed at the analysis `label` of profiles made by `law` (or none).
  static bool aims_at(const ParameterSet& fit, const std::string& label, const ParameterSet* law);
};

// The one guard between a fit and its stored result: a non-finite value, cost, residual variance,
// free-parameter σ or fitted curve, or a correlation outside [−1, 1], throws Error(kRuntime)
// (exit 4) naming the model and the number. Every model's result passes it before it is written.
void check_fit_result(const FitResult& fit);

// /fits/<group>/{names, value, stddev, covariance, correlation, residuals, x, y, fitted, curve_x,
// curve_y} with units and the solver summary as attributes (checked by check_fit_result first).
void write_fit(OutputFile& out, const std::string& group, const FitResult& fit);


}  // namespace vibroheap
