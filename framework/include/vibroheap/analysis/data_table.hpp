#pragma once
// Named columns of equal length in SI units — what the profile analysis produces and what the
// fitting models consume, whether it comes from a study, a run file's /analysis or a CSV.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace vibroheap {

struct DataTable {
  std::map<std::string, std::vector<double>> columns;
  std::map<std::string, std::string> units;  // SI unit per column ("1", "m", "m/s", "m^2/s")
  // Throws ConfigError naming the columns there are when `name` is missing.
  const std::vector<double>& column(const std::string& name, const std::string& who) const;
};

// Every [position × bin] dataset of a run file's /analysis/<label> (slope, height, flux,
// mean_velocity, ...; the shear band's surface_velocity, thickness, ratio, ...) as a column,
// flattened row by row, with a `position` column.
DataTable read_analysis_table(const std::filesystem::path& file, const std::string& label);
// A CSV of named columns: optional '# units: name=unit, ...' (1, m, mm, um, m/s, mm/s, m^2/s,
// mm^2/s), a header of names, rows of numbers; converted to SI. Errors carry file:line:col.
DataTable read_table_csv(const std::filesystem::path& file);
// Either, by extension.
DataTable read_table(const std::filesystem::path& file, const std::string& label);

}  // namespace vibroheap
