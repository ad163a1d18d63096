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

// Slopes at or beyond a fixed critical slope make the law infinite there: a physics error.
inline void require_below(const Problem& p, double critical, const std::string& what, const ParameterSet& options,
                          const std::string& key) {
  const double s = max_of(p.x);
  if (s >= critical) {
    Diagnostics d;
    d.add(value_problem(options, key,
                        "the data reach slope " + value_str(Value{s}) + " >= " + what + ": the law diverges there; free " + what +
                            " or leave those points out",
                        ErrorCategory::kPhysics));
    throw ConfigError(std::move(d));
  }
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
