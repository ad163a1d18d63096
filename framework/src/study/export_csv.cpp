// `vibroheap export csv RUN.h5 GROUP --out FILE.csv`: one group of a run file as a CSV of named
// columns in SI with a `# units:` line (the format `vibroheap fit` and read_table_csv read back),
// for people who live in spreadsheets. docs/python.md has the h5py reading path.
#include <cmath>
#include <map>

#include "vibroheap/analysis/data_table.hpp"
#include "vibroheap/core/error.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {

namespace {

struct Table {
  std::vector<std::string> names, units;
  std::vector<std::vector<std::string>> rows;
};

std::string number(double x) { return exact_number_str(x); }

std::string unit_of(const InputFile& in, const std::string& dataset) {
  try {
    return in.string_attribute(dataset, "unit");
  } catch (const Error&) {
    return "?";
  }
}

Table fit_table(const InputFile& in, const std::string& g) {
  Table t{{"parameter", "value", "stddev", "unit", "fixed"}, {"text", "see unit", "see unit", "text", "1"}, {}};
  const auto names = in.read_strings(g + "/names"), units = in.read_strings(g + "/units");
  const auto value = in.read_reals(g + "/value"), sigma = in.read_reals(g + "/stddev"), fixed = in.read_reals(g + "/fixed");
  for (std::size_t i = 0; i < names.size() && i < value.size(); ++i)
    t.rows.push_back({names[i], number(value[i]), number(sigma[i]), i < units.size() ? units[i] : "", number(fixed[i])});
  return t;
}

Table profiles_table(const InputFile& in, const std::string& g) {
  Table t{{"time", "r", "h"}, {unit_of(in, g + "/time"), unit_of(in, g + "/r"), unit_of(in, g + "/value")}, {}};
  const auto time = in.read_reals(g + "/time"), r = in.read_reals(g + "/r");
  std::vector<std::size_t> shape;
  const auto h = in.read_reals(g + "/value", &shape);
  if (shape.size() != 2 || shape[0] != time.size() || shape[1] != r.size())
    throw Error(ErrorCategory::kIo, g + "/value is not a [time, r] table");
  for (std::size_t i = 0; i < time.size(); ++i)
    for (std::size_t j = 0; j < r.size(); ++j) t.rows.push_back({number(time[i]), number(r[j]), number(h[i * r.size() + j])});
  return t;
}

// An H5MD time series: time and value (a vector value becomes value_0, value_1, ...).
Table series_table(const InputFile& in, const std::string& g) {
  const auto time = in.read_reals(g + "/time");
  std::vector<std::size_t> shape;
  const auto value = in.read_reals(g + "/value", &shape);
  const std::size_t width = time.empty() ? 0 : value.size() / time.size();
  Table t{{"time"}, {unit_of(in, g + "/time")}, {}};
  const std::string unit = unit_of(in, g + "/value");
  for (std::size_t k = 0; k < width; ++k) {
    t.names.push_back(width == 1 ? "value" : "value_" + std::to_string(k));
    t.units.push_back(unit);
  }
  for (std::size_t i = 0; i < time.size(); ++i) {
    std::vector<std::string> row{number(time[i])};
    for (std::size_t k = 0; k < width; ++k) row.push_back(number(value[i * width + k]));
    t.rows.push_back(std::move(row));
  }
  return t;
}

// Every 1-D dataset of one length, side by side (/analysis/<label> is flattened by position first).
Table columns_table(const std::map<std::string, std::vector<double>>& columns, const std::map<std::string, std::string>& units,
                    const std::string& g) {
  Table t;
  std::size_t n = 0;
  for (const auto& [name, v] : columns) n = std::max(n, v.size());
  for (const auto& [name, v] : columns) {
    if (v.size() != n) continue;
    t.names.push_back(name);
    t.units.push_back(units.count(name) ? units.at(name) : "?");
  }
  if (t.names.empty()) throw Error(ErrorCategory::kUsage, g + " holds no datasets of one length to write as columns");
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::string> row;
    for (const auto& name : t.names) row.push_back(number(columns.at(name)[i]));
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace

std::size_t export_csv(const std::filesystem::path& file, const std::string& group, const std::filesystem::path& out) {
  const InputFile in(file);
  if (!in.is_group(group)) {
    std::vector<std::string> there;
    for (const char* top : {"/profiles", "/analysis", "/fits", "/observables", "/heap", "/results"})
      if (in.exists(top)) there.push_back(top);
    throw Error(ErrorCategory::kUsage, "'" + file.string() + "' has no group '" + group + "'\n  top-level groups here: " + join(there) +
                                           "; e.g. /profiles/h, /analysis/h, /fits/h/ndt, /observables/base_force");
  }
  Table t;
  if (in.exists(group + "/names") && in.exists(group + "/stddev")) {
    t = fit_table(in, group);
  } else if (in.exists(group + "/r") && in.exists(group + "/value") && in.exists(group + "/time")) {
    t = profiles_table(in, group);
  } else if (in.exists(group + "/time") && in.exists(group + "/value")) {
    t = series_table(in, group);
  } else if (group.rfind("/analysis/", 0) == 0 && in.exists(group + "/slope")) {
    const DataTable d = read_analysis_table(file, group.substr(10));
    t = columns_table(d.columns, d.units, group);
  } else {
    std::map<std::string, std::vector<double>> columns;
    std::map<std::string, std::string> units;
    for (const std::string& name : in.members(group)) {
      const std::string path = group + "/" + name;
      if (in.is_group(path)) continue;
      std::vector<std::size_t> shape;
      try {
        auto v = in.read_reals(path, &shape);
        if (shape.size() != 1) continue;
        columns[name] = std::move(v);
        units[name] = unit_of(in, path);
      } catch (const Error&) {
        // a dataset of strings: not a column of numbers
      }
    }
    t = columns_table(columns, units, group);
  }
  std::string text = "# vibroheap export of " + file.string() + ":" + group + "\n# units: ";
  for (std::size_t i = 0; i < t.names.size(); ++i) text += (i ? ", " : "") + t.names[i] + "=" + t.units[i];
  text += "\n" + join(t.names, ",") + "\n";
  for (const auto& row : t.rows) text += join(row, ",") + "\n";
  write_file_atomically(out, text);
  return t.rows.size();
}

}  // namespace vibroheap
