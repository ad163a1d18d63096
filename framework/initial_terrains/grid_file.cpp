// grid_file — a terrain read from an ESRI ASCII grid (a survey, a DEM of a landscape, the output of
// another model), its mobile layer a uniform depth below the surface.
#include "vibroheap/core/registry.hpp"
#include "vibroheap/core/units.hpp"
#include "vibroheap/terrain/initial_terrain.hpp"

namespace vibroheap {
namespace {

class GridFile final : public InitialTerrain {
 public:
  GridFile(std::string file, double scale, double layer) : file_(std::move(file)), scale_(scale), layer_(layer) {}
  TerrainState make() const override {
    TerrainState s{read_esri_ascii(file_), {}};
    Raster& r = s.surface;
    // The grid's numbers (elevations and georeference alike) in the file's unit; the solver's in m.
    for (double& z : r.z) z *= scale_;
    r.x0 *= scale_;
    r.y0 *= scale_;
    r.dx *= scale_;
    r.dy *= scale_;
    s.bedrock.resize(r.z.size());
    for (std::size_t c = 0; c < r.z.size(); ++c) s.bedrock[c] = r.z[c] - layer_;
    return s;
  }

 private:
  std::string file_;
  double scale_, layer_;
};

}  // namespace

VIBROHEAP_PLUGIN(initial_terrain, grid_file) {
  Schema s;
  s.text("file", "an ESRI ASCII grid (.asc; its .prj beside it is kept; relative to the study file): elevations, NODATA cells masked");
  s.choice("unit", {"m", "mm"}, "the unit of the grid's elevations and cell size").defaults(std::string("m"));
  s.real("layer", "mm", "thickness of the mobile layer below the surface (the bedrock is the surface lowered by it)").defaults(10.0).greater_than(0);
  registry.add<InitialTerrain>(
      PluginInfo{.name = "grid_file",
                 .summary = "a terrain from an ESRI ASCII grid, with a mobile layer of uniform depth",
                 .doc = "z from the file (row 0 the file's last line: the south), b = z − layer; nodata cells take no part.\n"
                        "docs/terrain.md, \"Elevation grids\".",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<InitialTerrain>([](const ParameterSet& p, const PluginContext&) {
        return std::make_unique<GridFile>(study_relative_path(p, "file"), p.text("unit") == "mm" ? 1e-3 : 1.0, p.si("layer"));
      }));
}

}  // namespace vibroheap
