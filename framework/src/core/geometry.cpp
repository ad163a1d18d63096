#include "vibroheap/core/geometry.hpp"

namespace vibroheap {
std::string geometry_name(Geometry g) { return g == Geometry::kPlanar ? "planar" : "axisymmetric"; }
}  // namespace vibroheap
