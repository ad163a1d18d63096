// netCDF (CF) elevation grids, read and written with the netCDF-C library (Debian's libnetcdf-dev).
#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "vibroheap/core/error.hpp"
#include "vibroheap/io/paths.hpp"
#include "vibroheap/terrain/raster.hpp"

namespace vibroheap {

namespace {

// Every netCDF call's status: an error names the file, the call and netCDF's reason.
void check(int status, const std::filesystem::path& path, const std::string& what, ErrorCategory category = ErrorCategory::kIo) {
  if (status != NC_NOERR) throw Error(category, "netCDF grid " + path.string() + ": " + what + ": " + nc_strerror(status));
}

struct File {
  int id = -1;
  ~File() {
    if (id >= 0) nc_close(id);
  }
};

std::string text_attribute(int file, int var, const char* name) {
  std::size_t length = 0;
  if (nc_inq_attlen(file, var, name, &length) != NC_NOERR) return "";
  std::string s(length, '\0');
  if (nc_get_att_text(file, var, name, s.data()) != NC_NOERR) return "";
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::vector<double> coordinate(int file, int dim, const std::filesystem::path& path) {
  char name[NC_MAX_NAME + 1];
  std::size_t length = 0;
  check(nc_inq_dim(file, dim, name, &length), path, "dimension");
  int var = -1;
  check(nc_inq_varid(file, name, &var), path, std::string("no coordinate variable '") + name + "'", ErrorCategory::kUsage);
  std::vector<double> values(length);
  check(nc_get_var_double(file, var, values.data()), path, std::string("reading '") + name + "'");
  return values;
}

}  // namespace

Raster read_netcdf(const std::filesystem::path& path, const std::string& wanted) {
  require_regular_file(path, "netCDF grid");
  File f;
  check(nc_open(path.c_str(), NC_NOWRITE, &f.id), path, "open");
  int count = 0;
  check(nc_inq_nvars(f.id, &count), path, "variables");
  int var = -1;
  std::vector<std::string> two_d;
  for (int v = 0; v < count; ++v) {
    char name[NC_MAX_NAME + 1];
    int dims = 0;
    check(nc_inq_varname(f.id, v, name), path, "variable name");
    check(nc_inq_varndims(f.id, v, &dims), path, "variable rank");
    if (dims == 2) two_d.push_back(name);
  }
  const std::string chosen = !wanted.empty() ? wanted
                             : two_d.size() == 1 ? two_d.front()
                                                 : std::string("topographic__elevation");
  if (nc_inq_varid(f.id, chosen.c_str(), &var) != NC_NOERR)
    throw Error(ErrorCategory::kUsage, "netCDF grid " + path.string() + ": no 2D variable '" + chosen + "'; its 2D variables: " +
                                           (two_d.empty() ? std::string("none") : join(two_d)) + " (name one with `variable`)");
  int dims[2];
  int rank = 0;
  check(nc_inq_varndims(f.id, var, &rank), path, "rank");
  if (rank != 2) throw Error(ErrorCategory::kUsage, "netCDF grid " + path.string() + ": '" + chosen + "' is not 2D (y, x)");
  check(nc_inq_vardimid(f.id, var, dims), path, "dimensions");
  std::vector<double> y = coordinate(f.id, dims[0], path), x = coordinate(f.id, dims[1], path);
  if (x.size() < 2 || y.size() < 2) throw Error(ErrorCategory::kUsage, "netCDF grid " + path.string() + ": fewer than 2 × 2 cells");
  if (x.size() * y.size() > std::size_t(1) << 34) throw Error(ErrorCategory::kUsage, "netCDF grid " + path.string() + ": too many cells");
  auto uniform = [&](const std::vector<double>& c, const char* axis) {
    const double d = c[1] - c[0];
    for (std::size_t k = 1; k < c.size(); ++k)
      if (!(std::abs((c[k] - c[k - 1]) - d) <= 1e-9 * std::abs(d)))
        throw Error(ErrorCategory::kUsage, "netCDF grid " + path.string() + ": the " + axis + " coordinates are not evenly spaced (at " +
                                               std::to_string(k) + ")");
    return d;
  };
  const double dx = uniform(x, "x"), dy_signed = uniform(y, "y");
  if (!(dx > 0)) throw Error(ErrorCategory::kUsage, "netCDF grid " + path.string() + ": x must increase");
  Raster r;
  r.nx = int(x.size());
  r.ny = int(y.size());
  r.dx = dx;
  r.dy = std::abs(dy_signed);
  std::vector<double> values(x.size() * y.size());
  check(nc_get_var_double(f.id, var, values.data()), path, "reading '" + chosen + "'");
  double fill = NC_FILL_DOUBLE;
  const bool has_fill = nc_get_att_double(f.id, var, "_FillValue", &fill) == NC_NOERR;
  r.nodata = has_fill ? fill : -9999;
  // Row 0 is the south: a grid stored north first (y decreasing) is turned over.
  const bool south_first = dy_signed > 0;
  r.z.resize(values.size());
  r.valid.resize(values.size());
  for (std::size_t j = 0; j < y.size(); ++j)
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double v = values[j * x.size() + i];
      const std::size_t row = south_first ? j : y.size() - 1 - j;
      r.z[row * x.size() + i] = v;
      r.valid[row * x.size() + i] = std::isfinite(v) && !(has_fill && v == fill);
    }
  if (!south_first) std::reverse(y.begin(), y.end());
  r.x0 = x.front();
  r.y0 = y.front();
  r.centre_registered = true;
  r.x_centres = x;
  r.y_centres = y;
  r.unit = text_attribute(f.id, var, "units");
  if (r.unit.empty()) r.unit = "m";
  const std::string mapping = text_attribute(f.id, var, "grid_mapping");
  int crs = -1;
  if (!mapping.empty() && nc_inq_varid(f.id, mapping.c_str(), &crs) == NC_NOERR) r.projection = text_attribute(f.id, crs, "crs_wkt");
  return r;
}

void write_netcdf(const std::filesystem::path& path, const Raster& r, const std::string& variable) {
  const std::size_t n = std::size_t(r.nx) * std::size_t(r.ny);
  if (r.z.size() != n || (!r.valid.empty() && r.valid.size() != n))
    throw Error(ErrorCategory::kRuntime, "write_netcdf: the raster's fields do not have nx × ny cells");
  std::vector<double> x = r.x_centres, y = r.y_centres;
  if (x.size() != std::size_t(r.nx)) {
    x.resize(std::size_t(r.nx));
    for (int i = 0; i < r.nx; ++i) x[std::size_t(i)] = r.corner_x() + (i + 0.5) * r.dx;
  }
  if (y.size() != std::size_t(r.ny)) {
    y.resize(std::size_t(r.ny));
    for (int j = 0; j < r.ny; ++j) y[std::size_t(j)] = r.corner_y() + (j + 0.5) * r.dy;
  }
  // Written beside the target and renamed, as every vibroheap output: an interrupted write leaves no grid.
  const std::filesystem::path partial = path.string() + ".partial";
  {
    File f;
    check(nc_create(partial.c_str(), NC_CLOBBER | NC_NETCDF4, &f.id), path, "create");
    int dim_y, dim_x, var_x, var_y, var_z;
    check(nc_def_dim(f.id, "y", y.size(), &dim_y), path, "define y");
    check(nc_def_dim(f.id, "x", x.size(), &dim_x), path, "define x");
    check(nc_def_var(f.id, "x", NC_DOUBLE, 1, &dim_x, &var_x), path, "define x");
    check(nc_def_var(f.id, "y", NC_DOUBLE, 1, &dim_y, &var_y), path, "define y");
    const int dims[2] = {dim_y, dim_x};
    check(nc_def_var(f.id, variable.c_str(), NC_DOUBLE, 2, dims, &var_z), path, "define " + variable);
    auto text = [&](int var, const char* name, const std::string& value) {
      check(nc_put_att_text(f.id, var, name, value.size(), value.c_str()), path, std::string("attribute ") + name);
    };
    text(NC_GLOBAL, "Conventions", "CF-1.8");
    text(NC_GLOBAL, "source", "vibroheap");
    text(var_x, "axis", "X");
    text(var_y, "axis", "Y");
    text(var_x, "long_name", "x coordinate of the cell centres");
    text(var_y, "long_name", "y coordinate of the cell centres");
    text(var_z, "units", r.unit);
    text(var_z, "long_name", variable);
    check(nc_put_att_double(f.id, var_z, "_FillValue", NC_DOUBLE, 1, &r.nodata), path, "_FillValue");
    if (!r.projection.empty()) {
      int crs = -1;
      check(nc_def_var(f.id, "crs", NC_INT, 0, nullptr, &crs), path, "define crs");
      text(crs, "crs_wkt", r.projection);
      text(var_z, "grid_mapping", "crs");
    }
    check(nc_enddef(f.id), path, "end of definitions");
    check(nc_put_var_double(f.id, var_x, x.data()), path, "write x");
    check(nc_put_var_double(f.id, var_y, y.data()), path, "write y");
    std::vector<double> z(r.z);
    for (std::size_t c = 0; c < n; ++c)
      if (!r.valid.empty() && !r.valid[c]) z[c] = r.nodata;
    check(nc_put_var_double(f.id, var_z, z.data()), path, "write " + variable);
    check(nc_close(f.id), path, "close");
    f.id = -1;
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) throw Error(ErrorCategory::kIo, "netCDF grid " + path.string() + ": " + ec.message());
}

}  // namespace vibroheap
