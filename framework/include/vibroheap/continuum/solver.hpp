#pragma once
// The continuum solver for the heap height h(r, t):  ∂h/∂t = −∇·q  (thesis (3.13), (6.6)).
//
// Finite volumes on cells [r_{i−½}, r_{i+½}] of width dr, centres r_i = (i + ½)dr:
//   w_i dh_i/dt = a_{i−½} q_{i−½} − a_{i+½} q_{i+½}   (+ the influx in cell 0)
// with cell measure w_i = dr (planar, per unit width) or 2π r_i dr (axisymmetric) and face
// measure a_f = 1 or 2π r_f. The face at the centre has a = 0 in axisymmetric geometry and q = 0 by
// symmetry in planar geometry, so there is no special case at r = 0. Volume changes only through
// the boundaries, to round-off (each stage ends with an explicit evaluation y = b + dt·d·f(y), so
// Newton's residual never leaks into the mass budget).
//
// Edge r = R: "outflow" — the thin outflow layer of §3.4, h(R) = h_R on the edge face through a
// mirrored ghost h_ghost = 2h_R − h_{N−1} (the face value is exactly h_R; grains leaving are
// counted); "wall" — q(R) = 0. Centre: optional influx (planar: q_in per unit width; axisymmetric:
// a volume rate Q_in at r = 0), the steady heap flow of §6.2.
//
// Time: "implicit" — TR-BDF2 (γ = 2 − √2; L-stable, second order, one-step) with full Newton on the
// analytic tridiagonal Jacobian and the Hosea–Shampine error estimate filtered by (I − dγ/2·J)⁻¹;
// steps adapt to rtol/atol and land exactly on output times. "explicit" — the thesis's reference
// scheme, forward Euler with central differences at a fixed dt (1e-5 s), which refuses to continue
// (physics error) when dt exceeds the stability bound 1/max|J_ii| instead of producing nonsense.
// No transport while Γ(t) < Γ_c (3.7); steps are cut at the crossings.

#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "vibroheap/continuum/transport_law.hpp"
#include "vibroheap/core/geometry.hpp"
#include "vibroheap/excitation/excitation.hpp"

namespace vibroheap {

enum class EdgeCondition { kOutflow, kWall };
enum class TimeScheme { kImplicit, kExplicit };

struct ContinuumSetup {
  Geometry geometry = Geometry::kAxisymmetric;
  double radius = 0.04;        // R [m]
  int cells = 80;              // N; dr = R/N
  EdgeCondition edge = EdgeCondition::kOutflow;
  double edge_height = 1e-3;   // h_R [m]
  double influx = 0.0;         // planar [m²/s], axisymmetric [m³/s]
  double gamma_c = 1.0;        // Γ_c: no transport below it
  TimeScheme scheme = TimeScheme::kImplicit;
  double rtol = 1e-5;
  double atol = 1e-9;          // [m]
  double explicit_dt = 1e-5;   // [s]
  double max_step = std::numeric_limits<double>::infinity();  // [s]
  double first_step = 1e-6;    // [s]
};

struct ContinuumStats {
  long steps = 0, rejected = 0, rhs_evaluations = 0, jacobian_evaluations = 0, newton_iterations = 0;
  long continued_faces = 0;    // face evaluations that used the singular continuation
  double max_slope_ratio = 0;  // largest S/S_c met
  double last_step = 0;        // [s]
};

class ContinuumSolver {
 public:
  ContinuumSolver(ContinuumSetup setup, const TransportModel& law, const Excitation& excitation);

  const ContinuumSetup& setup() const { return setup_; }
  double dr() const { return dr_; }
  const std::vector<double>& centres() const { return centres_; }
  // Volume per unit width (planar, m²) or total volume (axisymmetric, m³).
  double volume(std::span<const double> h) const;
  // Volume that entered minus volume that left through the boundaries so far.
  double net_boundary_volume() const { return net_boundary_volume_; }
  // Volume that has crossed face i (r_{i+½}) towards +r so far, a_f ∫q_f dt, integrated with the
  // stage weights of the time scheme; the profile-analysis flux estimator is checked against it.
  std::span<const double> face_transfer() const { return face_transfer_; }
  const ContinuumStats& stats() const { return stats_; }

  // Advances (t, h) to t_end exactly. `on_step` (optional) sees every accepted step.
  using StepObserver = std::function<void(double t, std::span<const double> h)>;
  void advance(std::vector<double>& h, double& t, double t_end, const StepObserver& on_step = {});
  // The same, carrying the forward sensitivities s_k = ∂h/∂p_k of the law's parameters along: the
  // derivative of the implicit scheme's own steps with their accepted sizes held fixed (the
  // discrete sensitivity of the computed solution, as CVODES's staggered direct method takes it),
  // for a fit through the solver. `parameters` are the values the solver's law was built with (SI,
  // in its parameter_names() order: K of them); `sensitivity` holds K columns of N cells, column k
  // at [k·N, (k + 1)·N). Implicit scheme only.
  void advance_with_sensitivities(std::vector<double>& h, std::vector<double>& sensitivity, std::span<const double> parameters,
                                  double& t, double t_end);

  // dh/dt at (t, h), and optionally the tridiagonal Jacobian (lower, diag, upper; lower[0] and
  // upper[N−1] unused). Returns the boundary volume rate (in − out). Public for tests.
  double rhs(double t, std::span<const double> h, std::span<double> dhdt, bool with_jacobian);
  std::span<const double> jacobian_lower() const { return lower_; }
  std::span<const double> jacobian_diag() const { return diag_; }
  std::span<const double> jacobian_upper() const { return upper_; }

 private:
  bool transporting(double t) const;
  double next_threshold_crossing(double t0, double t1) const;  // t1 if none
  void step_explicit(std::vector<double>& h, double& t, double t_end, const StepObserver& on_step);
  void step_implicit(std::vector<double>& h, double& t, double t_end, const StepObserver& on_step);
  // Newton for y − c·f(t, y) = b; leaves f(t, y) of the final explicit evaluation in f_out and
  // I − c·J of the last iteration in m_lower_/m_diag_/m_upper_. Returns false when it fails.
  bool solve_stage(double t, double c, std::span<const double> b, std::span<double> y, std::span<double> f_out,
                   double& boundary_rate);
  void store_face_rates(std::vector<double>& rates) const;  // a_f q_f of the last rhs() call
  void face_states(std::span<const double> h);  // left_/right_ of every face (the edge's mirrored ghost)
  // ∂f/∂p at (t, h): K columns of N into dfdp_.
  void parameter_rhs(double t, std::span<const double> h);
  // One accepted TR-BDF2 step's sensitivities, from h0 (the step's start) through z_ to y_.
  void propagate_sensitivities(double t, double dt, std::span<const double> h0);
  double error_norm(std::span<const double> e, std::span<const double> y0, std::span<const double> y1) const;

  ContinuumSetup setup_;
  const TransportModel& law_;
  const Excitation& excitation_;
  int n_;
  double dr_;
  std::vector<double> centres_, cell_measure_, face_measure_;
  // Workspaces, allocated once: face states and fluxes, the Jacobian, Newton's matrix, stages.
  std::vector<double> left_, right_, q_, dql_, dqr_, lower_, diag_, upper_;
  std::vector<double> m_lower_, m_diag_, m_upper_, delta_, work_, f_iter_;
  std::vector<double> f0_, fz_, f1_, z_, y_, b_, est_;
  std::vector<double> face_rate0_, face_rate_z_, face_rate1_, face_transfer_;  // a_f q_f per stage
  // Forward sensitivities (advance_with_sensitivities): the columns, the law's parameters and
  // scratch (∂q_f/∂p, ∂f/∂p, a stage's right-hand sides).
  std::vector<double>* sensitivity_ = nullptr;
  std::span<const double> parameters_;
  std::vector<double> dqdp_, dfdp_, s_z_, s_scratch_;
  bool active_ = true;  // transport on during the current step
  double net_boundary_volume_ = 0;
  double dt_ = 0;
  ContinuumStats stats_;
};

// Solves the tridiagonal system (lower, diag, upper)·x = rhs in place of rhs (Thomas algorithm;
// the matrices here are diagonally dominant). `work` has the size of rhs.
void solve_tridiagonal(std::span<const double> lower, std::span<const double> diag, std::span<const double> upper,
                       std::span<double> rhs, std::span<double> work);

}  // namespace vibroheap
