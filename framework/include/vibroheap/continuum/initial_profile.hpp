#pragma once
// Initial heap shapes for the continuum solver (plugins of kind `initial_profile`).
#include <cmath>

#include "vibroheap/core/parameters.hpp"

namespace vibroheap {

// What a shape may depend on besides its own parameters.
struct ProfileFrame {
  double radius = 0.04;      // R [m]
  double edge_height = 1e-3; // h_R [m]
};

// A crater (thesis §6.4): a parabolic bowl of depth H and radius D/2 below the level, and a
// Gaussian rim of height `rim` and 1/e half-width w at r = D/2; the height relative to the level.
// initial_profile/crater and initial_terrain/crater_on_slope share it. [m]
inline double crater_relief(double r, double radius, double depth, double rim, double rim_width) {
  const double x = std::abs(r) / radius, u = (std::abs(r) - radius) / rim_width;
  return -(x < 1 ? depth * (1 - x * x) : 0.0) + rim * std::exp(-u * u);
}

class InitialProfile {
 public:
  static constexpr PluginKind kKind = PluginKind::kInitialProfile;
  virtual ~InitialProfile() = default;
  // Height at distance r from the centre (planar: |x|). [m]
  virtual double height(double r, const ProfileFrame& frame) const = 0;
};

}  // namespace vibroheap
