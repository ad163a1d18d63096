#include "vibroheap/continuum/setup.hpp"

#include <cmath>

namespace vibroheap {

void add_continuum_grid(Schema& s, const ContinuumGridDefaults& d) {
  if (d.grid) {
    s.choice("geometry", {"axisymmetric", "planar"}, "axisymmetric heap h(r) (3D) or planar heap h(x) (2D)")
        .defaults(d.geometry);
    s.real("radius", "mm", "R: plate radius (planar: half-width)").defaults(d.radius).greater_than(0);
    s.real("cell_size", "mm", "dr: grid spacing (thesis: 0.5 mm); must divide radius into whole cells").defaults(d.cell_size).greater_than(0);
  }
  s.choice("edge", {"outflow", "wall"}, "edge r = R: thin outflow layer h(R) = h_R (§3.4), or a wall (q = 0)")
      .defaults(std::string("outflow"));
  s.real("edge_height", "mm", "h_R: thickness of the layer flowing out over the edge (a few grain diameters)").defaults(d.edge_height).at_least(0);
  s.real("rtol", "1", "relative tolerance of the implicit scheme").defaults(d.rtol).greater_than(0).less_than(1);
  s.real("atol", "mm", "absolute tolerance of the implicit scheme").defaults(d.atol).greater_than(0);
  s.real("fluidisation_threshold", "1", "Γ_c: no transport while Γ(t) < Γ_c (3.7)").defaults(d.fluidisation_threshold).at_least(0);
}

void check_continuum_grid(const ParameterSet& p, Diagnostics& out) {
  if (!p.has("radius") || !p.has("cell_size")) return;
  const double cells = p.si("radius") / p.si("cell_size");
  if (std::abs(cells - std::round(cells)) > 1e-9 * cells || cells < 4)
    out.add(value_problem(p, "cell_size", "must divide radius = " + p.shown("radius") + " into at least 4 whole cells"));
}

ContinuumSetup continuum_grid(const ParameterSet& p) {
  ContinuumSetup s;
  if (p.has("geometry")) s.geometry = p.text("geometry") == "planar" ? Geometry::kPlanar : Geometry::kAxisymmetric;
  if (p.has("radius") && p.has("cell_size")) {
    s.radius = p.si("radius");
    s.cells = static_cast<int>(std::lround(p.si("radius") / p.si("cell_size")));
  }
  s.edge = p.text("edge") == "wall" ? EdgeCondition::kWall : EdgeCondition::kOutflow;
  s.edge_height = p.si("edge_height");
  s.rtol = p.real("rtol");
  s.atol = p.si("atol");
  s.gamma_c = p.real("fluidisation_threshold");
  return s;
}

}  // namespace vibroheap
