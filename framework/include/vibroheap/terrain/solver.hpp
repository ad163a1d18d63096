#pragma once
// The terrain solver: the transport laws on a 2D (x, y) raster (issue 40, docs/terrain.md).
//
// Surface z = b + h over a bedrock b with a mobile layer h >= 0 (the laws' depth factor D(h)); flux
// q = −D(h_f)·V(S)·∇z/S on every face of the raster, S = |∇z| (the normal difference across the
// face and the mean of the two cells' central differences along it), so a law is the same plugin
// the axisymmetric solver uses (TransportModel::slope_factors / depth_factors: V, dV/dS, D, dD/dh
// with the same singular continuation above S* = (1 − δ)S_c, counted). Finite volumes:
//   dz_c/dt = (q_{west} − q_{east})/dx + (q_{south} − q_{north})/dy,
// so volume changes only through the boundaries, to round-off (every stage ends with an explicit
// evaluation y = b + c·f(y), as in continuum/solver.hpp).
//
// Boundaries per edge: closed (no flux), fixed (a ghost cell beyond the edge held at the initial
// surface continued one cell outward: a hillside above it goes on feeding the edge at its own
// slope), open (a ghost continuing the current surface's slope: material leaves at the local slope). Cells outside `active` (nodata) take part in nothing: faces to them are closed.
//
// Time: TR-BDF2 with Newton on the exact sparse Jacobian (9-point stencil), each linear system by
// Eigen's BiCGSTAB with a diagonal (Jacobi) preconditioner; steps adapt to rtol/atol (the
// Hosea–Shampine estimate) and land on output times. At S = 0 the direction ∇z/S is regularised as
// S = √(|∇z|² + ε²), ε = 1e-12: q is exactly continuous there and V(S)/S → V'(0).
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "vibroheap/continuum/transport_law.hpp"
#include "vibroheap/excitation/excitation.hpp"

namespace vibroheap {

enum class TerrainEdge { kClosed, kFixed, kOpen };

struct TerrainSetup {
  int nx = 0, ny = 0;                // cells along x and y
  double dx = 1e-3, dy = 1e-3;       // [m]
  // west (x = 0), east, south (y = 0), north
  std::array<TerrainEdge, 4> edges = {TerrainEdge::kClosed, TerrainEdge::kClosed, TerrainEdge::kClosed, TerrainEdge::kClosed};
  double gamma_c = 0.0;              // Γ_c: no transport where the local Γ is below it
  double rtol = 1e-5;
  double atol = 1e-9;                // [m]
  double first_step = 1e-6;          // [s]
  double max_step = std::numeric_limits<double>::infinity();  // [s]
  double linear_tolerance = 1e-10;   // BiCGSTAB's relative residual
};

struct TerrainStats {
  long steps = 0, rejected = 0, newton_iterations = 0, linear_iterations = 0, rhs_evaluations = 0;
  // At the accepted states (each step's start and end; Newton's trial iterates not counted):
  long continued_faces = 0;    // faces on the singular continuation (S > S*), summed over those states
  double max_slope_ratio = 0;  // largest S/S_c
};

class TerrainSolver {
 public:
  // `bedrock` and `active` (1 = a cell of the terrain, 0 = nodata) have nx·ny entries, x fastest
  // (cell (i, j) at j·nx + i); `amplitude` scales the excitation's v_vib and Γ per cell (1 for
  // uniform shaking, a decay with distance from a seismic source), empty for 1 everywhere. The
  // fixed edges' ghosts take their elevations from `initial`.
  TerrainSolver(TerrainSetup setup, const TransportModel& law, const Excitation& excitation, std::vector<double> bedrock,
                std::vector<std::uint8_t> active, std::vector<double> amplitude, std::span<const double> initial);
  ~TerrainSolver();
  TerrainSolver(const TerrainSolver&) = delete;
  TerrainSolver& operator=(const TerrainSolver&) = delete;

  const TerrainSetup& setup() const { return setup_; }
  // Rock uplift relative to the base level the fixed edges hold [m/s per cell]: bedrock and
  // surface rise together (dz/dt = −∇·q + U, the layer unchanged by it), the hillslope steady
  // state of Roering et al. (1999) when the edges are fixed. volume() then grows by Σ U·dx·dy.
  void set_uplift(std::vector<double> rate);
  // Σ (z − b)·dx·dy over the active cells. [m³]
  double volume(std::span<const double> z) const;
  // Volume in minus volume out through the fixed and open edges so far. [m³]
  double net_boundary_volume() const { return net_boundary_volume_; }
  const TerrainStats& stats() const { return stats_; }
  // Advances (t, z) to t_end exactly.
  void advance(std::vector<double>& z, double& t, double t_end);
  // dz/dt at (t, z), and with `jacobian` the sparse ∂f/∂z; returns the boundary volume rate
  // (in − out) [m³/s]. Public for tests.
  double rhs(double t, std::span<const double> z, std::span<double> dzdt, bool jacobian);
  // ∂f_row/∂z_col of the last rhs(…, true) (zero where the stencil has no entry), for tests.
  double jacobian_entry(std::size_t row, std::size_t col) const;

 private:
  struct Faces;
  struct Linear;
  bool solve_stage(double t, double c, std::span<const double> b, std::span<double> y, std::span<double> f_out, double& rate);
  double error_norm(std::span<const double> e, std::span<const double> y0, std::span<const double> y1) const;
  bool transporting(double t) const;

  TerrainSetup setup_;
  const TransportModel& law_;
  const Excitation& excitation_;
  std::vector<double> bedrock_, amplitude_, uplift_;
  std::vector<std::uint8_t> active_;
  std::unique_ptr<Faces> faces_;
  std::unique_ptr<Linear> linear_;
  std::vector<double> f0_, fz_, f1_, z_, y_, b_, est_, f_iter_, delta_;
  double net_boundary_volume_ = 0, dt_ = 0;
  FaceStats last_face_stats_;  // of the last rhs()
  bool uniform_shaking_ = true;  // every cell's amplitude 1: the law's factors in one call per evaluation
  TerrainStats stats_;
};

}  // namespace vibroheap
