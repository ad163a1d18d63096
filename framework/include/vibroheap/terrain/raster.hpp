#pragma once
// Elevation grids in and out (issue 40, docs/terrain.md): ESRI ASCII grids (`.asc`, the format
// landlab's read_esri_ascii and GIS tools exchange), read and written so that a grid read, written
// and read again is the same grid to the bit.
//
// A Raster holds nx × ny cells, x fastest and row 0 the southernmost (the file's last row), with
// the lower-left corner (x0, y0) and the spacing; cells without data are `valid` = 0 (the file's
// NODATA_value). Georeference the file carries travels with it: the corner, the spacing, a `.prj`
// projection file beside an ESRI grid (kept as text), and the unit of its numbers.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace vibroheap {

struct Raster {
  int nx = 0, ny = 0;                // columns, rows
  double x0 = 0, y0 = 0;             // lower-left corner of the lower-left cell (its centre, if centre_registered)
  double dx = 1, dy = 1;             // spacing (an ESRI grid: cellsize, or dx and dy)
  std::vector<double> z;             // nx·ny values, x fastest, row 0 south
  std::vector<std::uint8_t> valid;   // 1 where z is data
  double nodata = -9999;             // the value written for cells without data
  bool centre_registered = false;    // the header gave xllcenter/yllcenter: (x0, y0) is that cell's centre, as written
  double corner_x() const { return centre_registered ? x0 - 0.5 * dx : x0; }
  double corner_y() const { return centre_registered ? y0 - 0.5 * dy : y0; }
  std::string projection;            // the .prj beside the file (WKT), a netCDF grid's crs_wkt; "" if none
  std::string unit = "m";            // the unit of z as the file says it (netCDF `units`)
  // A netCDF grid's own coordinate variables (cell centres), kept so that writing them back is exact.
  std::vector<double> x_centres, y_centres;
  std::size_t cells() const { return z.size(); }
};

// Throws Error: kIo for a file that cannot be read or written, kUsage (file:line) for a malformed
// header, a value that is no number, too few or too many values, or a grid larger than memory.
Raster read_esri_ascii(const std::filesystem::path& path);
void write_esri_ascii(const std::filesystem::path& path, const Raster& raster);

// netCDF grids with CF conventions, as landlab writes them: coordinate variables x(x) and y(y) of
// the cell centres (uniform spacing; y increasing or decreasing, row 0 is always the south), a
// 2D elevation variable (y, x) — `variable`, or the only 2D one, or `topographic__elevation` —
// its `units` and `_FillValue` (nodata), and a grid_mapping's `crs_wkt` as the projection.
Raster read_netcdf(const std::filesystem::path& path, const std::string& variable = "");
void write_netcdf(const std::filesystem::path& path, const Raster& raster, const std::string& variable = "topographic__elevation");

}  // namespace vibroheap
