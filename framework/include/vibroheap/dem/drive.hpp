#pragma once
// Moves the DEM base with an excitation plugin (SI) in DEM units.
#include "vibroheap/dem/simulation.hpp"
#include "vibroheap/dem/units.hpp"
#include "vibroheap/excitation/excitation.hpp"

namespace vibroheap::dem {

// DEM time t ↦ excitation time t_zero + t·√(d/g); position in d, velocity in √(g d).
// `excitation` must outlive the returned drive.
inline BaseDrive excitation_drive(const Excitation& excitation, DemUnits units, double t_zero) {
  return [&excitation, units, t_zero](double t) {
    const BaseMotion m = excitation.motion(t_zero + t * units.time());
    return BaseState{m.position / units.length, m.velocity / units.velocity()};
  };
}

}  // namespace vibroheap::dem
