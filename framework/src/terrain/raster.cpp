#include "vibroheap/terrain/raster.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

#include "vibroheap/core/error.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/io/paths.hpp"

namespace vibroheap {

namespace {

// One whitespace-separated word of the file with its line.
struct Reader {
  std::string text;
  std::string file;
  std::size_t at = 0;
  int line = 1;
  bool next(std::string_view& word) {
    while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) line += text[at++] == '\n';
    if (at >= text.size()) return false;
    const std::size_t start = at;
    while (at < text.size() && !std::isspace(static_cast<unsigned char>(text[at]))) ++at;
    word = std::string_view(text).substr(start, at - start);
    return true;
  }
  double number(std::string_view word, const std::string& what) const {
    double v = 0;
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
    if (ec != std::errc() || end != word.data() + word.size() || !std::isfinite(v))
      throw_located(Location{file, line, 0}, what + ": expected a finite number, got '" + std::string(word.substr(0, 40)) + "'");
    return v;
  }
};

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// %.17g: every double written is read back to the same bits.
std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

Raster read_esri_ascii(const std::filesystem::path& path) {
  require_regular_file(path, "ESRI ASCII grid");
  Reader in{read_text_file(path, "ESRI ASCII grid", std::size_t(8) << 30).value_or(""), path.string()};
  Raster r;
  // The header: key value lines in any order, until the first number that is no key.
  std::map<std::string, double> header;
  std::string_view word;
  std::optional<std::string_view> first_value;
  while (in.next(word)) {
    const std::string key = lower(word);
    static const char* const kKeys[] = {"ncols", "nrows", "xllcorner", "yllcorner", "xllcenter", "yllcenter", "cellsize",
                                        "dx", "dy", "nodata_value"};
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      first_value = word;
      break;
    }
    if (header.count(key)) throw_located(Location{in.file, in.line, 0}, "ESRI grid header: '" + key + "' twice");
    std::string_view value;
    if (!in.next(value)) throw_located(Location{in.file, in.line, 0}, "ESRI grid header: '" + key + "' has no value");
    header[key] = in.number(value, key);
  }
  const Location top{in.file, 1, 0};
  for (const char* key : {"ncols", "nrows"})
    if (!header.count(key)) throw_located(top, std::string("ESRI grid header: no '") + key + "'", {"an ESRI ASCII grid starts with ncols, nrows, xllcorner, yllcorner, cellsize"});
  if (!header.count("cellsize") && !(header.count("dx") && header.count("dy")))
    throw_located(top, "ESRI grid header: no 'cellsize' (or 'dx' and 'dy')");
  const double cols = header["ncols"], rows = header["nrows"];
  if (cols != std::floor(cols) || rows != std::floor(rows) || cols < 1 || rows < 1 || cols > 1e6 || rows > 1e6)
    throw_located(top, "ESRI grid header: ncols and nrows must be whole numbers from 1 to 10⁶ (got " + exact(cols) + ", " + exact(rows) + ")");
  r.nx = int(cols);
  r.ny = int(rows);
  if (auto problem = memory_problem(9.0 * cols * rows, "an elevation grid of " + exact(cols) + " × " + exact(rows) + " cells"); !problem.empty())
    throw_located(top, "ESRI grid: " + problem);
  r.dx = header.count("cellsize") ? header["cellsize"] : header["dx"];
  r.dy = header.count("cellsize") ? header["cellsize"] : header["dy"];
  if (!(r.dx > 0) || !(r.dy > 0)) throw_located(top, "ESRI grid header: the cell size must be > 0");
  r.centre_registered = header.count("xllcenter") > 0;
  if (r.centre_registered != (header.count("yllcenter") > 0) || (!r.centre_registered && !(header.count("xllcorner") && header.count("yllcorner"))))
    throw_located(top, "ESRI grid header: give xllcorner and yllcorner, or xllcenter and yllcenter");
  r.x0 = r.centre_registered ? header["xllcenter"] : header["xllcorner"];
  r.y0 = r.centre_registered ? header["yllcenter"] : header["yllcorner"];
  r.nodata = header.count("nodata_value") ? header["nodata_value"] : -9999;
  const std::size_t n = std::size_t(r.nx) * std::size_t(r.ny);
  r.z.assign(n, 0.0);
  r.valid.assign(n, 1);
  // The values: north row first, as the file lists them; row 0 of the raster is the south.
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0 || !first_value) {
      std::string_view value;
      if (!in.next(value))
        throw_located(Location{in.file, in.line, 0}, "ESRI grid: " + std::to_string(k) + " values for " + std::to_string(r.nx) + " × " +
                                                        std::to_string(r.ny) + " cells");
      first_value = value;
    }
    const double v = in.number(*first_value, "ESRI grid value " + std::to_string(k + 1));
    const std::size_t row_from_top = k / std::size_t(r.nx), col = k % std::size_t(r.nx);
    const std::size_t cell = (std::size_t(r.ny) - 1 - row_from_top) * std::size_t(r.nx) + col;
    r.z[cell] = v;
    r.valid[cell] = v != r.nodata;
  }
  if (in.next(word)) throw_located(Location{in.file, in.line, 0}, "ESRI grid: more values than " + std::to_string(r.nx) + " × " +
                                                                       std::to_string(r.ny) + " cells");
  std::filesystem::path prj = path;
  prj.replace_extension(".prj");
  if (std::filesystem::is_regular_file(prj)) r.projection = read_text_file(prj, "projection file", 1 << 20).value_or("");
  return r;
}

void write_esri_ascii(const std::filesystem::path& path, const Raster& r) {
  if (r.z.size() != std::size_t(r.nx) * std::size_t(r.ny) || (!r.valid.empty() && r.valid.size() != r.z.size()))
    throw Error(ErrorCategory::kRuntime, "write_esri_ascii: the raster's fields do not have nx × ny cells");
  std::string s = "ncols " + std::to_string(r.nx) + "\nnrows " + std::to_string(r.ny) + "\n";
  if (r.centre_registered) s += "xllcenter " + exact(r.x0) + "\nyllcenter " + exact(r.y0) + "\n";
  else s += "xllcorner " + exact(r.x0) + "\nyllcorner " + exact(r.y0) + "\n";
  if (r.dx == r.dy) s += "cellsize " + exact(r.dx) + "\n";
  else s += "dx " + exact(r.dx) + "\ndy " + exact(r.dy) + "\n";
  s += "NODATA_value " + exact(r.nodata) + "\n";
  for (int row = r.ny - 1; row >= 0; --row) {
    for (int col = 0; col < r.nx; ++col) {
      const std::size_t cell = std::size_t(row) * std::size_t(r.nx) + std::size_t(col);
      s += (col ? " " : "") + exact(r.valid.empty() || r.valid[cell] ? r.z[cell] : r.nodata);
    }
    s += "\n";
  }
  write_file_atomically(path, s);
  if (!r.projection.empty()) {
    std::filesystem::path prj = path;
    prj.replace_extension(".prj");
    write_file_atomically(prj, r.projection);
  }
}

}  // namespace vibroheap
