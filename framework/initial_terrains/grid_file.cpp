// grid_file — a terrain read from an ESRI ASCII grid (a survey, a DEM of a landscape, the output of
// another model), its mobile layer a uniform depth below the surface.
#include <filesystem>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/core/units.hpp"
#include "vibroheap/terrain/initial_terrain.hpp"

namespace vibroheap {
namespace {

class GridFile final : public InitialTerrain {
 public:
  GridFile(std::string file, std::string variable, double scale, double layer)
      : file_(std::move(file)), variable_(std::move(variable)), scale_(scale), layer_(layer) {}
  TerrainState make() const override {
    const bool netcdf = std::filesystem::path(file_).extension() == ".nc";
    TerrainState s{netcdf ? read_netcdf(file_, variable_) : read_esri_ascii(file_), {}};
    Raster& r = s.surface;
    // The grid's numbers (elevations and georeference alike) in the file's unit; the solver's in m.
    for (double& z : r.z) z *= scale_;
    for (double* v : {&r.x0, &r.y0, &r.dx, &r.dy}) *v *= scale_;
    for (auto* c : {&r.x_centres, &r.y_centres})
      for (double& v : *c) v *= scale_;
    s.bedrock.resize(r.z.size());
    for (std::size_t c = 0; c < r.z.size(); ++c) s.bedrock[c] = r.z[c] - layer_;
    return s;
  }

 private:
  std::string file_, variable_;
  double scale_, layer_;
};

}  // namespace

VIBROHEAP_PLUGIN(initial_terrain, grid_file) {
  Schema s;
  s.text("file", "an ESRI ASCII grid (.asc; its .prj beside it is kept) or a netCDF grid (.nc, CF: x, y, an elevation variable); "
                 "relative to the study file; nodata cells masked");
  s.text("variable", "netCDF: the elevation variable (unset: the only 2D one, or topographic__elevation)").unset_by_default();
  s.choice("unit", {"m", "mm"}, "the unit of the grid's elevations and cell size").defaults(std::string("m"));
  s.real("layer", "mm", "thickness of the mobile layer below the surface (the bedrock is the surface lowered by it)").defaults(10.0).greater_than(0);
  registry.add<InitialTerrain>(
      PluginInfo{.name = "grid_file",
                 .summary = "a terrain from an ESRI ASCII or netCDF (CF) grid, with a mobile layer of uniform depth",
                 .doc = "z from the file (row 0 the file's last line: the south), b = z − layer; nodata cells take no part.\n"
                        "docs/terrain.md, \"Elevation grids\".",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<InitialTerrain>([](const ParameterSet& p, const PluginContext&) {
        return std::make_unique<GridFile>(study_relative_path(p, "file"), p.has("variable") ? p.text("variable") : "", p.text("unit") == "mm" ? 1e-3 : 1.0, p.si("layer"));
      }));
}

}  // namespace vibroheap
