#pragma once
// Small pieces shared by the fitting models (fitting/ only).
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>

#include "least_squares.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap::fitting {

// v_vib = A·2πf of the thesis's standard condition, A = 0.04 mm, f = 200 Hz. [mm/s]
inline constexpr double kStandardVibrationVelocity = 0.04 * 2 * 3.14159265358979323846 * 200.0;

inline double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

// A law's critical slope (μ, S_c) as parameter `index`: fixed, every slope of the data must lie
// below it (else the law is infinite there: a physics error naming the value and the way out);
// free, it is bounded above the steepest slope and starts there if its start value is below.
inline void bound_critical_slope(Problem& p, std::size_t index, const ParameterSet& options, const std::string& key,
                                 const std::string& symbol, const std::string& free_flag) {
  Parameter& c = p.parameters[index];
  const double steepest = max_of(p.x);
  if (!c.fixed) {
    c.lower = steepest * (1 + 1e-6);
    c.initial = std::max(c.initial, 1.1 * steepest);
    return;
  }
  if (steepest >= c.initial) {
    Diagnostics d;
    d.add(value_problem(options, key,
                        "the data reach slope " + value_str(Value{steepest}) + " >= " + symbol + " = " + value_str(Value{c.initial}) +
                            " (fixed), where the law diverges; fit it (" + free_flag + " = false) or leave those points out",
                        ErrorCategory::kPhysics));
    throw ConfigError(std::move(d));
  }
}

// For models in which μ is a given constant, not a fitted parameter.
inline void require_below_fixed(const Problem& p, double critical, const ParameterSet& options, const std::string& key,
                                const std::string& symbol) {
  const double steepest = max_of(p.x);
  if (steepest < critical) return;
  Diagnostics d;
  d.add(value_problem(options, key,
                      "the data reach slope " + value_str(Value{steepest}) + " >= " + symbol + " = " + value_str(Value{critical}) +
                          ", where the law diverges; leave those points out or use a larger " + symbol,
                      ErrorCategory::kPhysics));
  throw ConfigError(std::move(d));
}

// The laws y = k·x/(1 − (x/x_c)²) (NDT (3.8), k = c v_vib/μ²; Roering (1.54), k = K_d) tend to their
// linear limit y = k·x as the critical slope x_c → ∞, so data tell x_c only by their upward
// curvature. Their expansion y = a·x + b·x³ + … (b = a/x_c²), fitted by linear least squares
// (weighted when the data have sigma), measures it: when b is not above its 1σ, an infinite x_c
// fits as well as any finite one, and a free fit of x_c wanders off towards it (no convergence, or
// a value whose 1σ exceeds it). That is refused (exit 4), naming `symbol`, with `only` (what the data
// do fix, given a) and `fix` (the way out); else x_c starts from √(a/b), above the steepest slope.
// Nothing is returned for data this cannot judge (slopes that do not vary, values beyond double
// range): the solver reports on those.
inline std::optional<double> critical_slope_from_curvature(const Problem& p, const std::string& symbol,
                                                           const std::function<std::string(double a)>& only,
                                                           const std::string& fix) {
  double sxx = 0, sx4 = 0, sx6 = 0, sxy = 0, sx3y = 0;
  auto weight = [&](std::size_t i) { return p.sigma.empty() ? 1.0 : 1.0 / (p.sigma[i] * p.sigma[i]); };
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const double w = weight(i), x = p.x[i], x2 = x * x, y = p.y[i];
    sxx += w * x2;
    sx4 += w * x2 * x2;
    sx6 += w * x2 * x2 * x2;
    sxy += w * x * y;
    sx3y += w * x2 * x * y;
  }
  const double det = sxx * sx6 - sx4 * sx4;
  const double a = (sx6 * sxy - sx4 * sx3y) / det, b = (sxx * sx3y - sx4 * sxy) / det;
  double squares = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const double x = p.x[i], r = p.y[i] - a * x - b * x * x * x;
    squares += weight(i) * r * r;
  }
  const double sigma_b = std::sqrt(squares / double(p.x.size() - 2) * sxx / det);
  // Slopes that do not vary, or values beyond double range, are the solver's to report.
  if (!(det > 0) || !std::isfinite(a) || !std::isfinite(b) || !std::isfinite(sigma_b)) return std::nullopt;
  const double steepest = max_of(p.x);
  if (!(b > sigma_b)) {
    throw Error(ErrorCategory::kRuntime,
                p.model + ": the data do not determine " + symbol + ": over slopes up to " + value_str(Value{steepest}) + ", " +
                    p.y_name + "(" + p.x_name + ") has no upward curvature beyond its noise (y = a x + b x³ by least squares: b = " +
                    value_str(Value{b}) + " ± " + value_str(Value{sigma_b}) + (p.y_unit == "1" ? "" : " " + p.y_unit) +
                    "), so they fix only " + only(a) + "\n  " + fix);
  }
  // Close to x_c the higher terms take over and a may come out negative: the curvature is there.
  return std::max(1.1 * steepest, a > 0 ? std::sqrt(a / b) : 0.0);
}

// Least-squares amplitude of y ≈ k·g(x): the start for laws linear in one parameter.
template <class G>
double linear_start(const Problem& p, G g) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const double gi = g(p.x[i]);
    num += p.y[i] * gi;
    den += gi * gi;
  }
  return den > 0 && num > 0 ? num / den : 1.0;
}

template <class Model>
void add_fitting_model(Registry& registry, PluginInfo info) {
  registry.add<FittingModel>(std::move(info), Factory<FittingModel>([](const ParameterSet& p, const PluginContext&) {
                               return std::make_unique<Model>(p);
                             }));
}

}  // namespace vibroheap::fitting
