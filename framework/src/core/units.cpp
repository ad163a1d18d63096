#include "vibroheap/core/units.hpp"

namespace vibroheap {

const std::vector<Unit>& unit_table() {
  static const std::vector<Unit> kUnits = {
      {"1", 1.0, "1", "dimensionless"},
      {"m", 1.0, "m", "metre"},
      {"mm", 1e-3, "m", "millimetre (lab lengths)"},
      {"um", 1e-6, "m", "micrometre"},
      {"s", 1.0, "s", "second"},
      {"ms", 1e-3, "s", "millisecond"},
      {"min", 60.0, "s", "minute (wall-clock intervals)"},
      {"Hz", 1.0, "Hz", "hertz"},
      {"m/s", 1.0, "m/s", "metre per second"},
      {"mm/s", 1e-3, "m/s", "millimetre per second (v_vib, grain velocities)"},
      {"m/s^2", 1.0, "m/s^2", "metre per second squared (g)"},
      {"mm/s^2", 1e-3, "m/s^2", "millimetre per second squared"},
      {"m^2/s", 1.0, "m^2/s", "square metre per second (flux per unit width, diffusivity)"},
      {"mm^2/s", 1e-6, "m^2/s", "square millimetre per second (flux per unit width, K_d)"},
      {"mm^3/s", 1e-9, "m^3/s", "cubic millimetre per second (volume flux)"},
      {"rad", 1.0, "rad", "radian"},
      {"deg", 3.14159265358979323846 / 180, "rad", "degree (slope angles)"},
      {"kg", 1.0, "kg", "kilogram"},
      {"mg", 1e-6, "kg", "milligram (grain masses)"},
      {"kg/m^3", 1.0, "kg/m^3", "kilogram per cubic metre (density)"},
      {"m^3/(kg*s^2)", 1.0, "m^3/(kg*s^2)", "the unit of the gravitational constant G"},
      // The DEM's units (thesis §4.1): lengths in d (the largest grain's diameter), masses in m (its
      // mass), accelerations in g; the study's grain_diameter and grain_mass turn them into SI.
      {"d", std::nullopt, "d", "DEM length: the diameter of the largest grain"},
      {"sqrt(d/g)", std::nullopt, "sqrt(d/g)", "DEM time"},
      {"sqrt(g d)", std::nullopt, "sqrt(g d)", "DEM velocity"},
      {"m g d", std::nullopt, "m g d", "DEM energy"},
      {"m g/d", std::nullopt, "m g/d", "DEM spring constant"},
      {"m g/d^2", std::nullopt, "m g/d^2", "DEM pressure (elastic modulus)"},
      {"m sqrt(g/d)", std::nullopt, "m sqrt(g/d)", "DEM viscous constant"},
  };
  return kUnits;
}

const Unit* find_unit(const std::string& name) {
  for (const Unit& u : unit_table())
    if (u.name == name) return &u;
  return nullptr;
}

std::vector<std::string> unit_names() {
  std::vector<std::string> names;
  for (const Unit& u : unit_table()) names.push_back(u.name);
  return names;
}

}  // namespace vibroheap
