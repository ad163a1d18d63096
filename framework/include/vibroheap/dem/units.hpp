#pragma once
// The DEM works in the thesis's dimensionless units (§4.1): the largest grain has diameter d = 1
// and mass m = 1, gravity g = 1, and time is measured in √(d/g). DemUnits gives the lab values
// these stand for (thesis: d = 0.5 mm, m = 2.5e-4 g, g = 9800 mm/s²) and converts to SI.
#include <cmath>

namespace vibroheap::dem {

struct DemUnits {
  double length = 0.5e-3;  // d [m]
  double mass = 2.5e-7;    // m [kg]
  double gravity = 9.8;    // g [m/s²]

  double time() const { return std::sqrt(length / gravity); }         // √(d/g) [s]
  double velocity() const { return std::sqrt(length * gravity); }     // √(g d) [m/s]
  double force() const { return mass * gravity; }                     // m g [N]
  double energy() const { return mass * gravity * length; }           // m g d [J]
  double power() const { return energy() / time(); }                  // [W]
};

}  // namespace vibroheap::dem
