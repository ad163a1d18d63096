#include "vibroheap/analysis/data_table.hpp"
#include "vibroheap/io/paths.hpp"
#include "vibroheap/core/units.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "vibroheap/core/error.hpp"
#include "vibroheap/io/output_file.hpp"

namespace vibroheap {

namespace {
[[noreturn]] void fail(const std::string& file, int line, int column, const std::string& message,
                       std::vector<std::string> notes = {}, ErrorCategory category = ErrorCategory::kUsage) {
  throw_located(Location{file, line, column}, message, std::move(notes), category);
}
std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}
std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(trim(cell));
  return out;
}
}  // namespace

const std::vector<double>& DataTable::column(const std::string& name, const std::string& who) const {
  if (auto it = columns.find(name); it != columns.end()) return it->second;
  std::vector<std::string> names;
  for (const auto& [n, v] : columns) names.push_back(n);
  std::string msg = who + ": the data has no column '" + name + "'";
  if (auto hint = did_you_mean(name, names); !hint.empty()) msg += "; " + hint;
  throw_located(Location{}, msg, {"columns: " + join(names)}, ErrorCategory::kUsage);
}

DataTable read_analysis_table(const std::filesystem::path& file, const std::string& label) {
  const InputFile in(file);
  const std::string g = "/analysis/" + label;
  if (!in.exists(g + "/slope"))
    throw Error(ErrorCategory::kUsage, "'" + file.string() + "' has no " + g +
                                           ": run the profile analysis first (an [analysis] table, or `vibroheap analyze`)");
  DataTable t;
  const std::vector<double> positions = in.read_reals(g + "/positions");
  std::vector<std::size_t> slope_shape;
  in.read_reals(g + "/slope", &slope_shape);
  // Every [position × bin] dataset of the group is a column (the profile analysis's, the
  // shear-band stage's), flattened row by row as the fits read them.
  for (const std::string& name : in.members(g)) {
    if (in.is_group(g + "/" + name)) continue;
    std::vector<std::size_t> shape;
    std::vector<double> values = in.read_reals(g + "/" + name, &shape);
    if (shape != slope_shape) continue;
    t.columns[name] = std::move(values);
    t.units[name] = in.string_attribute(g + "/" + name, "unit");
  }
  const std::size_t bins = slope_shape.size() == 2 ? slope_shape[1] : 0;
  for (double x : positions) t.columns["position"].insert(t.columns["position"].end(), bins, x);
  t.units["position"] = "m";
  return t;
}

DataTable read_table_csv(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) require_regular_file(path, "data file");
  std::ifstream in(path);
  if (!in) fail(file, 0, 0, "cannot open data file", {}, ErrorCategory::kIo);
  DataTable t;
  std::map<std::string, double> scale;
  std::vector<std::string> names;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    text = trim(text);
    if (text.empty()) continue;
    if (text[0] == '#') {
      const std::string body = trim(text.substr(1));
      if (body.rfind("units:", 0) != 0) continue;
      std::stringstream ss(body.substr(6));
      for (std::string item; std::getline(ss, item, ',');) {
        item = trim(item);
        const auto eq = item.find('=');
        const std::string name = trim(item.substr(0, eq)), unit = eq == std::string::npos ? "" : trim(item.substr(eq + 1));
        const Unit* u = find_unit(unit);  // any unit of the vocabulary with an SI factor
        if (!u || !u->si) {
          std::vector<std::string> valid;
          for (const Unit& known : unit_table())
            if (known.si) valid.push_back(known.name);
          std::string msg = "unknown unit '" + unit + "' for " + name + "; valid: " + join(valid);
          if (auto hint = did_you_mean(unit, valid); !hint.empty()) msg += "; " + hint;
          fail(file, line, int(text.find(item)) + 1, msg);
        }
        scale[name] = *u->si;
        t.units[name] = u->si_name;
      }
      continue;
    }
    const std::vector<std::string> cells = split(text);
    if (names.empty()) {
      names = cells;
      for (const auto& n : names) {
        if (n.empty()) fail(file, line, 1, "empty column name in the header");
        t.columns[n];
        if (!scale.count(n)) scale[n] = 1.0, t.units[n] = "1";
      }
      continue;
    }
    if (cells.size() != names.size())
      fail(file, line, 1, (cells.size() < names.size() ? "missing column: expected " : "extra column: expected ") +
                              std::to_string(names.size()) + " values, got " + std::to_string(cells.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      char* end = nullptr;
      errno = 0;
      const double x = std::strtod(cells[c].c_str(), &end);
      if (cells[c].empty() || *end != '\0' || errno == ERANGE)
        fail(file, line, 1, "bad number '" + cells[c] + "' in column '" + names[c] + "'");
      t.columns[names[c]].push_back(x * scale[names[c]]);  // nan stays nan: the fit decides (missing = ...)
    }
  }
  if (names.empty()) fail(file, 0, 0, "no header line naming the columns");
  return t;
}

DataTable read_table(const std::filesystem::path& file, const std::string& label) {
  return file.extension() == ".csv" ? read_table_csv(file) : read_analysis_table(file, label);
}

}  // namespace vibroheap
