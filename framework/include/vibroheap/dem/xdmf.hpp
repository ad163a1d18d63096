#pragma once
// An XDMF2 description of the particle snapshots of a run file, so ParaView (Xdmf reader) shows
// them as a time series of points with velocity, angular velocity, radius and id.
#include <filesystem>
#include <string>
#include <vector>

namespace vibroheap::dem {

struct SnapshotLayout {
  int dimension = 2;
  std::size_t max_grains = 0;          // second axis of /particles/grains/*/value
  std::vector<double> times;           // [s]
  std::vector<std::size_t> counts;     // grains present in each frame (rows [0, count))
  std::string h5_name = "run.h5";      // relative to the XDMF file
};

std::string xdmf_text(const SnapshotLayout& layout);

}  // namespace vibroheap::dem
