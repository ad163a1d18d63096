// The grid of the synthetic terrains (crater_on_slope, cone, ridge): its size, spacing and layer.
#include <cmath>

#include "vibroheap/core/error.hpp"
#include "vibroheap/terrain/initial_terrain.hpp"

namespace vibroheap {

void add_terrain_grid(Schema& s, double width_mm, double length_mm, double cell_mm, double layer_mm) {
  s.real("width", "mm", "extent along x").defaults(width_mm).greater_than(0);
  s.real("length", "mm", "extent along y").defaults(length_mm).greater_than(0);
  s.real("cell_size", "mm", "dx = dy: must divide width and length into whole cells").defaults(cell_mm).greater_than(0);
  s.real("layer", "mm", "thickness of the mobile layer over the bedrock where the surface is undisturbed").defaults(layer_mm).greater_than(0);
}

namespace {
[[noreturn]] void refuse(const ParameterSet& p, const std::string& key, const std::string& message) {
  Diagnostics d;
  d.add(value_problem(p, key, message));
  throw ConfigError(d);
}
}  // namespace

Raster terrain_grid(const ParameterSet& p) {
  Raster r;
  const double nx = p.si("width") / p.si("cell_size"), ny = p.si("length") / p.si("cell_size");
  for (const auto& [key, n] : {std::pair{"width", nx}, std::pair{"length", ny}})
    if (std::abs(n - std::round(n)) > 1e-9 * n || n < 2 || n > 1e5)
      refuse(p, "cell_size", std::string("must divide ") + key + " into 2 to 10⁵ whole cells (" + key + " = " + p.shown(key) + ")");
  r.nx = int(std::lround(nx));
  r.ny = int(std::lround(ny));
  r.dx = r.dy = p.si("cell_size");
  if (auto problem = memory_problem(450.0 * double(r.nx) * double(r.ny), "a terrain of " + std::to_string(r.nx) + " × " +
                                                                                std::to_string(r.ny) + " cells");
      !problem.empty())
    refuse(p, "cell_size", problem + "; use coarser cells");
  r.z.assign(std::size_t(r.nx) * std::size_t(r.ny), 0.0);
  r.valid.assign(r.z.size(), 1);
  return r;
}

}  // namespace vibroheap
