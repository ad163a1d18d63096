#include "vibroheap/analysis/depth_profiles.hpp"

#include <cmath>

namespace vibroheap {

DepthProfiles::Mean DepthProfiles::mean(std::size_t position, double start, double end) const {
  const std::size_t nb = depth.size();
  Mean m{std::vector<double>(nb, 0.0), std::vector<double>(nb, 0.0), 0};
  std::vector<double> counts(2 * nb, 0.0);  // frames with a velocity, then with a packing fraction, per bin
  for (std::size_t f = 0; f < frames(); ++f) {
    if (!(times[f] > start && times[f] <= end)) continue;
    ++m.frames;
    for (std::size_t b = 0; b < nb; ++b) {
      const double v = velocity_at(f, position, b), phi = packing_at(f, position, b);
      if (std::isfinite(v)) {
        m.velocity[b] += v;
        counts[b] += 1;
      }
      if (std::isfinite(phi)) {
        m.packing_fraction[b] += phi;
        counts[nb + b] += 1;
      }
    }
  }
  for (std::size_t b = 0; b < nb; ++b) {
    m.velocity[b] = counts[b] > 0 ? m.velocity[b] / counts[b] : std::nan("");
    m.packing_fraction[b] = counts[nb + b] > 0 ? m.packing_fraction[b] / counts[nb + b] : std::nan("");
  }
  return m;
}

}  // namespace vibroheap
