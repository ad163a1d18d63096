#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <limits>

#include "vibroheap/core/error.hpp"
#include "vibroheap/fitting/fitting_model.hpp"
#include "vibroheap/io/output_file.hpp"

namespace vibroheap {

const DataTable& FitData::require_table(const std::string& model) const {
  if (table) return *table;
  throw Error(ErrorCategory::kUsage, model + " fits a table of values (an analysis, or a CSV of named columns), and none was given");
}

const ProfileSequence& FitData::require_profiles(const std::string& model) const {
  if (profiles) return *profiles;
  throw Error(ErrorCategory::kUsage, model + " fits a sequence of profiles h(r, t) (a run file's /profiles, or a profile CSV), "
                                             "and none was given");
}


void FittingModel::add_kind_parameters(Schema& s) {
  if (s.find("analyses")) return;
  s.text("analyses", "in a study: the analyses this fit is aimed at, by label (\"h_ndt\") or by the law whose profiles were "
                     "analysed (\"ndt\"), e.g. [\"h_ndt\", \"roering1999\"]; unset: every analysis").unset_by_default().names_list();
}

bool FittingModel::aims_at(const ParameterSet& fit, const std::string& label, const ParameterSet* law) {
  if (!fit.has("analyses")) return true;
  for (const auto& name : split_names(fit.text("analyses")))
    if (name == label || (law && name == law->type())) return true;
  return false;
}

FitStatistics fit_statistics(const FitResult& r) {
  FitStatistics s;
  s.points = r.residuals.size();
  for (bool f : r.fixed) s.free += !f;
  s.chi_square = 2 * r.cost;
  const double m = double(s.points), n = double(s.free);
  if (s.points > s.free) {
    s.reduced_chi_square = s.chi_square / (m - n);
    s.t95 = boost::math::quantile(boost::math::students_t(m - n), 0.975);
  }
  // A perfect fit (χ² = 0) has no finite criterion; the smallest positive χ² stands for it.
  const double per_point = std::max(s.chi_square, std::numeric_limits<double>::min()) / std::max(m, 1.0);
  s.aic = m * std::log(per_point) + 2 * n;
  s.bic = m * std::log(per_point) + n * std::log(std::max(m, 1.0));
  return s;
}

std::string FitResult::table() const {
  char line[256];
  std::string s;
  std::snprintf(line, sizeof line, "%s: %zu points, %s after %d iterations, residual s = %.4g %s\n", model.c_str(),
                x.size(), termination.c_str(), iterations, std::sqrt(residual_variance), y_unit.c_str());
  s += line;
  std::snprintf(line, sizeof line, "  %-22s %14s %14s  %s\n", "parameter", "value", "1σ", "unit");
  s += line;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (fixed[i]) std::snprintf(line, sizeof line, "  %-22s %14.6g %14s  %s\n", names[i].c_str(), value[i], "(fixed)", units[i].c_str());
    else std::snprintf(line, sizeof line, "  %-22s %14.6g %14.3g  %s\n", names[i].c_str(), value[i], stddev[i], units[i].c_str());
    s += line;
  }
  const std::size_t n = names.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (!fixed[i] && !fixed[j]) {
        std::snprintf(line, sizeof line, "  correlation(%s, %s) = %.4f\n", names[i].c_str(), names[j].c_str(),
                      correlation[i * n + j]);
        s += line;
      }
  for (const auto& [name, v] : extras) {
    std::snprintf(line, sizeof line, "  %s = %.6g\n", name.c_str(), v);
    s += line;
  }
  const FitStatistics q = fit_statistics(*this);
  std::snprintf(line, sizeof line, "  χ² = %.4g, χ²_ν = %.4g, AIC = %.5g, BIC = %.5g (%zu points, %zu free); 95 %% = ±%.4gσ (Student t)\n",
                q.chi_square, q.reduced_chi_square, q.aic, q.bic, q.points, q.free, q.t95);
  s += line;
  return s;
}

void check_fit_result(const FitResult& r) {
  auto fail = [&](const std::string& what) {
    throw Error(ErrorCategory::kRuntime, r.model + ": " + what + "\n  the fit produced no usable estimate; nothing was stored for it");
  };
  if (!std::isfinite(r.cost)) fail("the cost at the end of the fit is " + std::to_string(r.cost));
  if (!std::isfinite(r.residual_variance)) fail("the residual variance is " + std::to_string(r.residual_variance));
  const std::size_t n = r.names.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(r.value[i])) fail(r.names[i] + " = " + std::to_string(r.value[i]) + " is not finite");
    if (r.fixed[i]) continue;
    if (!std::isfinite(r.stddev[i]) || r.stddev[i] < 0) fail("1σ of " + r.names[i] + " = " + std::to_string(r.stddev[i]));
    for (std::size_t j = 0; j < n; ++j) {
      const double c = r.correlation.empty() ? 0 : r.correlation[i * n + j];
      if (!r.fixed[j] && !(std::abs(c) <= 1 + 1e-9))
        fail("correlation(" + r.names[i] + ", " + r.names[j] + ") = " + std::to_string(c) + " lies outside [-1, 1]");
    }
  }
  for (std::size_t i = 0; i < r.fitted.size(); ++i)
    if (!std::isfinite(r.fitted[i])) fail("the fitted law is not finite at " + r.x_name + " = " + std::to_string(r.x[i]));
}

void write_fit(OutputFile& out, const std::string& group, const FitResult& r) {
  check_fit_result(r);
  const std::size_t n = r.names.size();
  out.write_strings(group + "/names", r.names);
  out.write_strings(group + "/units", r.units);
  out.write(group + "/value", std::span<const double>(r.value), "see units");
  out.write(group + "/stddev", std::span<const double>(r.stddev), "see units");
  out.write(group + "/covariance", std::span<const double>(r.covariance), "see units", {n, n});
  out.write(group + "/correlation", std::span<const double>(r.correlation), "1", {n, n});
  std::vector<std::int64_t> fixed;
  for (bool f : r.fixed) fixed.push_back(f);
  out.write(group + "/fixed", std::span<const std::int64_t>(fixed), "1");
  out.write(group + "/x", std::span<const double>(r.x), r.x_unit);
  out.write(group + "/y", std::span<const double>(r.y), r.y_unit);
  out.write(group + "/fitted", std::span<const double>(r.fitted), r.y_unit);
  out.write(group + "/residuals", std::span<const double>(r.residuals), r.y_unit);
  out.write(group + "/curve_x", std::span<const double>(r.curve_x), r.x_unit);
  out.write(group + "/curve_y", std::span<const double>(r.curve_y), r.y_unit);
  out.set_attribute(group, "model", r.model);
  out.set_attribute(group, "x", r.x_name);
  out.set_attribute(group, "y", r.y_name);
  out.set_attribute(group, "cost", r.cost);
  out.set_attribute(group, "residual_variance", r.residual_variance);
  out.set_attribute(group, "iterations", std::int64_t{r.iterations});
  out.set_attribute(group, "termination", r.termination);
  out.set_attribute(group, "solver_summary", r.summary);
  out.set_attribute(group, "uncertainty",
                    std::string("1 sigma: (J^T J)^-1 scaled by s^2 = 2 cost/(M - N_free), as scipy curve_fit (absolute_sigma=False)"));
  // Model comparison (FitStatistics) and 95 % intervals value ± t95·σ (Student t, M − N dof).
  const FitStatistics q = fit_statistics(r);
  out.set_attribute(group, "points", static_cast<std::int64_t>(q.points));
  out.set_attribute(group, "free_parameters", static_cast<std::int64_t>(q.free));
  out.set_attribute(group, "chi_square", q.chi_square);
  out.set_attribute(group, "reduced_chi_square", q.reduced_chi_square);
  out.set_attribute(group, "aic", q.aic);
  out.set_attribute(group, "bic", q.bic);
  out.set_attribute(group, "t95", q.t95);
  std::vector<double> half_width(n);
  for (std::size_t i = 0; i < n; ++i) half_width[i] = r.fixed[i] ? 0.0 : q.t95 * r.stddev[i];
  out.write(group + "/interval95", std::span<const double>(half_width), "see units");
  for (const auto& [name, v] : r.extras) out.set_attribute(group, name, v);
}

}  // namespace vibroheap
