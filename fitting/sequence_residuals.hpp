#pragma once
// The relaxation form of a fit (relaxation_sequence, and law with data = "profiles"): the continuum
// solver run with a trial law from the first profile of a sequence, at constant v_vib, and its
// profiles at the data's later frames and positions compared with the data's. Include only from
// fitting/*.cpp (a Ceres DynamicNumericDiffCostFunction functor).
#include <algorithm>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "sinusoidal.hpp"
#include "vibroheap/analysis/profile_sequence.hpp"
#include "vibroheap/continuum/setup.hpp"
#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/continuum/transport_law.hpp"
#include "vibroheap/core/error.hpp"

namespace vibroheap::fitting {

inline double interpolate(const std::vector<double>& r, std::span<const double> h, double x) {
  if (x <= r.front()) return h.front();
  if (x >= r.back()) return h.back();
  const std::size_t j = static_cast<std::size_t>(std::upper_bound(r.begin(), r.end(), x) - r.begin());
  const double w = (x - r[j - 1]) / (r[j] - r[j - 1]);
  return (1 - w) * h[j - 1] + w * h[j];
}

// The plate of a fit: constant shaking at v_vib (Γ_c = 0 in the fit's grid, so transport never stops).
inline Sinusoidal constant_shaking(double v_vib) { return Sinusoidal(v_vib / (2 * kPi * 200.0), 200.0, 0.0, kLabGravity); }

struct SequenceResiduals {
  const ProfileSequence& data;
  ContinuumSetup setup;
  double v_vib;
  // The law for trial parameters p; null where they make none (Ceres then shortens the step).
  std::function<std::unique_ptr<TransportModel>(const double* p)> make_law;

  // The model's profiles at the data's later frames and positions.
  bool predict(const double* p, double* out) const {
    const std::unique_ptr<TransportModel> law = make_law(p);
    if (!law) return false;
    const Sinusoidal plate = constant_shaking(v_vib);
    ContinuumSolver solver(setup, *law, plate);
    std::vector<double> h(solver.centres().size());
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = interpolate(data.r, data.frame(0), solver.centres()[i]);
    double t = data.times.front();
    try {
      for (std::size_t k = 1; k < data.frames(); ++k) {
        solver.advance(h, t, data.times[k]);
        for (std::size_t i = 0; i < data.r.size(); ++i) *out++ = interpolate(solver.centres(), h, data.r[i]);
      }
    } catch (const Error&) {
      return false;  // Ceres treats the point as infeasible and shortens the step
    }
    return true;
  }
  bool operator()(double const* const* p, double* residuals) const {
    if (!predict(p[0], residuals)) return false;
    std::size_t at = 0;
    for (std::size_t k = 1; k < data.frames(); ++k)
      for (std::size_t i = 0; i < data.r.size(); ++i, ++at) residuals[at] -= data.frame(k)[i];
    return true;
  }
};

}  // namespace vibroheap::fitting
