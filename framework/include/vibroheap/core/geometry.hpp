#pragma once
// Heap geometry shared by the continuum solver, the profile analysis and (later) the DEM.
#include <string>

namespace vibroheap {
enum class Geometry { kPlanar, kAxisymmetric };  // h(x) of a 2D heap | h(r) of an axisymmetric heap
std::string geometry_name(Geometry g);            // "planar" | "axisymmetric"
}  // namespace vibroheap
