#pragma once
// The continuum grid as study keys, declared, checked and built in one place for every study and
// for the relaxation fit: geometry, radius R, cell_size dr (dividing R into whole cells), the edge
// condition and h_R, the solver's tolerances and the fluidisation threshold Γ_c.
#include <string>

#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/core/parameters.hpp"

namespace vibroheap {

struct ContinuumGridDefaults {
  std::string geometry = "axisymmetric";
  double radius = 40.0;       // mm
  double cell_size = 0.5;     // mm
  double edge_height = 1.0;   // mm
  double rtol = 1e-6;
  double atol = 1e-6;         // mm
  double fluidisation_threshold = 1.0;
  bool grid = true;           // false: geometry, radius and cell size come from elsewhere (the data)
};

void add_continuum_grid(Schema& s, const ContinuumGridDefaults& d = {});
// cell_size must divide radius into at least 4 whole cells (a rule for PluginInfo::check).
void check_continuum_grid(const ParameterSet& p, Diagnostics& out);
// The keys above as a ContinuumSetup (those the schema has; the rest keep ContinuumSetup's defaults).
ContinuumSetup continuum_grid(const ParameterSet& p);

}  // namespace vibroheap
