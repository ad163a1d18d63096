#pragma once
// The unit vocabulary of parameter schemas (docs/architecture.md, "Units"). Every schema unit is
// one of these; a unit with an SI factor is converted by ParameterSet::si(), never by a plugin.
// The DEM's own units (d, √(d/g), m g d, ...) are relative to the study's largest grain and have
// no fixed SI factor: their values are read as they are, with ParameterSet::real().

#include <optional>
#include <string>
#include <vector>

namespace vibroheap {

struct Unit {
  std::string name;               // as schemas and CSV headers write it: "mm", "mm^2/s", "sqrt(d/g)"
  std::optional<double> si;       // value in SI = value × si; none for the DEM's relative units
  std::string si_name;            // the SI unit ("m", "m^2/s"); for DEM units: the same name
  std::string meaning;            // for `describe --json` and docs/plugins.md
};

const std::vector<Unit>& unit_table();
const Unit* find_unit(const std::string& name);  // nullptr for a unit outside the vocabulary
std::vector<std::string> unit_names();

}  // namespace vibroheap
