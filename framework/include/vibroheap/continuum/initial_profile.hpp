#pragma once
// Initial heap shapes for the continuum solver (plugins of kind `initial_profile`).
#include "vibroheap/core/parameters.hpp"

namespace vibroheap {

// What a shape may depend on besides its own parameters.
struct ProfileFrame {
  double radius = 0.04;      // R [m]
  double edge_height = 1e-3; // h_R [m]
};

class InitialProfile {
 public:
  static constexpr PluginKind kKind = PluginKind::kInitialProfile;
  virtual ~InitialProfile() = default;
  // Height at distance r from the centre (planar: |x|). [m]
  virtual double height(double r, const ProfileFrame& frame) const = 0;
};

}  // namespace vibroheap
