#pragma once
// The XDMF companion of a terrain run (run.xdmf beside run.h5): each law's surfaces as a temporal
// collection of 2D rectilinear grids that ParaView opens, z and the change referenced in the run
// file (nothing copied). Cell centres are the grid's nodes.
#include <string>
#include <vector>

namespace vibroheap {

struct TerrainXdmfSeries {
  std::string group;          // "/terrain/ndt": holds x [nx], y [ny], z [frames, ny, nx], bedrock [ny, nx]
  std::vector<double> times;  // [s], one per frame
  int nx = 0, ny = 0;
};

std::string terrain_xdmf(const std::string& h5_name, const std::vector<TerrainXdmfSeries>& series);

}  // namespace vibroheap
