#pragma once
// Small pieces shared by the fitting models (fitting/ only).
#include <algorithm>
#include <cmath>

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
