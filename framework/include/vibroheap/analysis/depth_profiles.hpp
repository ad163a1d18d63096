#pragma once
// Depth profiles below the free surface (thesis §5.3): the outward velocity v_t(z′) and packing
// fraction φ(z′) at analysis positions, in bins of one grain diameter below the local surface
// z′ = h − z, one row per measured frame. A DEM study publishes them next to its surface
// profiles (RunContext::publish_depth_profiles); the shear-band stage (study/shear_band.hpp)
// averages them over the profile analysis's time bins and fits (5.5).
#include <cstddef>
#include <vector>

namespace vibroheap {

struct DepthProfiles {
  std::vector<double> positions;         // analysis positions r′ [m]
  std::vector<double> depth;             // bin centres z′ [m]
  double grain_diameter = 0;             // d [m]: the bins' width and the unit of the h > 5d rule
  std::vector<double> times;             // each frame's end [s]
  std::vector<double> velocity;          // [frame][position][depth] outward v_t [m/s]; NaN: no grain there
  std::vector<double> packing_fraction;  // same layout [1]; NaN: below the base

  std::size_t frames() const { return times.size(); }
  double velocity_at(std::size_t frame, std::size_t position, std::size_t bin) const {
    return velocity[(frame * positions.size() + position) * depth.size() + bin];
  }
  double packing_at(std::size_t frame, std::size_t position, std::size_t bin) const {
    return packing_fraction[(frame * positions.size() + position) * depth.size() + bin];
  }

  // Per depth bin, the mean over the frames with start < t <= end that have a value there (NaN
  // where none has); `frames` counts the frames in the interval.
  struct Mean {
    std::vector<double> velocity, packing_fraction;
    std::size_t frames = 0;
  };
  Mean mean(std::size_t position, double start, double end) const;
};

}  // namespace vibroheap
