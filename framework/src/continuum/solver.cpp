#include "vibroheap/continuum/solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "vibroheap/core/error.hpp"

namespace vibroheap {

namespace {
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

// TR-BDF2 constants (Bank et al. 1985; Hosea & Shampine 1996).
const double kGamma = 2.0 - std::sqrt(2.0);
const double kD = kGamma / 2;                                   // both stages: y − d·dt·f(y) = b
const double kA = 1.0 / (kGamma * (2.0 - kGamma));              // BDF2 stage: b = a·z − (a − 1)·y_n
const double kErr = (-3 * kGamma * kGamma + 4 * kGamma - 2) / (12 * (2 - kGamma));  // LTE constant
constexpr int kMaxNewton = 8;
}  // namespace


void solve_tridiagonal(std::span<const double> lower, std::span<const double> diag, std::span<const double> upper,
                       std::span<double> rhs, std::span<double> work) {
  const std::size_t n = rhs.size();
  double denom = diag[0];
  rhs[0] /= denom;
  for (std::size_t i = 1; i < n; ++i) {
    work[i] = upper[i - 1] / denom;
    denom = diag[i] - lower[i] * work[i];
    rhs[i] = (rhs[i] - lower[i] * rhs[i - 1]) / denom;
  }
  for (std::size_t i = n - 1; i-- > 0;) rhs[i] -= work[i + 1] * rhs[i + 1];
}

ContinuumSolver::ContinuumSolver(ContinuumSetup setup, const TransportModel& law, const Excitation& excitation)
    : setup_(setup), law_(law), excitation_(excitation), n_(setup.cells), dr_(setup.radius / setup.cells) {
  if (n_ < 2) throw Error(ErrorCategory::kUsage, "the continuum grid needs at least 2 cells");
  // 30 arrays of one double per cell (the operator, Newton and the TR-BDF2 stages).
  if (auto problem = memory_problem(30.0 * 8 * double(n_), "a continuum grid of " + std::to_string(n_) + " cells"); !problem.empty())
    throw Error(ErrorCategory::kUsage, "the continuum grid " + problem + "\n  use a coarser cell_size or a smaller radius");
  const auto n = static_cast<std::size_t>(n_);
  centres_.resize(n);
  cell_measure_.resize(n);
  face_measure_.resize(n);  // face i is r_{i+½}; the centre face has measure 0 (or q = 0)
  for (std::size_t i = 0; i < n; ++i) {
    centres_[i] = (double(i) + 0.5) * dr_;
    const double r_face = double(i + 1) * dr_;
    if (setup_.geometry == Geometry::kAxisymmetric) {
      cell_measure_[i] = 2 * kPi * centres_[i] * dr_;  // exact annulus area: π(r_{i+½}² − r_{i−½}²)
      face_measure_[i] = 2 * kPi * r_face;
    } else {
      cell_measure_[i] = dr_;
      face_measure_[i] = 1.0;
    }
  }
  for (auto* v : {&left_, &right_, &q_, &dql_, &dqr_, &lower_, &diag_, &upper_, &m_lower_, &m_diag_, &m_upper_,
                  &delta_, &work_, &f_iter_, &f0_, &fz_, &f1_, &z_, &y_, &b_, &est_, &face_rate0_, &face_rate_z_,
                  &face_rate1_, &face_transfer_})
    v->assign(n, 0.0);
  dt_ = setup_.first_step;
}

double ContinuumSolver::volume(std::span<const double> h) const {
  double v = 0;
  for (int i = 0; i < n_; ++i) v += cell_measure_[i] * h[i];
  return v;
}

bool ContinuumSolver::transporting(double t) const { return excitation_.gamma(t) >= setup_.gamma_c; }

double ContinuumSolver::next_threshold_crossing(double t0, double t1) const {
  const bool s0 = transporting(t0);
  constexpr int kSamples = 8;
  double prev = t0;
  for (int k = 1; k <= kSamples; ++k) {
    const double tk = t0 + (t1 - t0) * k / kSamples;
    if (transporting(tk) != s0) {
      double lo = prev, hi = tk;  // state(lo) = s0, state(hi) != s0
      for (int it = 0; it < 80 && hi - lo > 1e-15 * std::max(1.0, std::abs(hi)); ++it) {
        const double mid = 0.5 * (lo + hi);
        (transporting(mid) == s0 ? lo : hi) = mid;
      }
      return hi;
    }
    prev = tk;
  }
  return t1;
}

double ContinuumSolver::rhs(double t, std::span<const double> h, std::span<double> dhdt, bool with_jacobian) {
  ++stats_.rhs_evaluations;
  const std::size_t n = static_cast<std::size_t>(n_);
  if (!active_) {
    std::fill(dhdt.begin(), dhdt.end(), 0.0);
    if (with_jacobian) {
      std::fill(lower_.begin(), lower_.end(), 0.0);
      std::fill(diag_.begin(), diag_.end(), 0.0);
      std::fill(upper_.begin(), upper_.end(), 0.0);
    }
    return 0.0;
  }
  const double v_vib = excitation_.vibration_velocity(t);
  face_states(h);
  std::span<double> dql = with_jacobian ? std::span<double>(dql_) : std::span<double>();
  std::span<double> dqr = with_jacobian ? std::span<double>(dqr_) : std::span<double>();
  const FaceStats fs = law_.fluxes(left_, right_, dr_, v_vib, q_, dql, dqr);
  stats_.continued_faces += fs.continued_faces;
  stats_.max_slope_ratio = std::max(stats_.max_slope_ratio, fs.max_slope_ratio);
  if (setup_.edge == EdgeCondition::kWall) {
    q_[n - 1] = 0.0;
    if (with_jacobian) dql_[n - 1] = dqr_[n - 1] = 0.0;
  }
  // Volume rate of each cell from the two faces that bound it; face n−1 is the edge.
  double inflow_prev = setup_.influx;  // through the centre face
  for (std::size_t i = 0; i < n; ++i) {
    const double outflow = face_measure_[i] * q_[i];
    dhdt[i] = (inflow_prev - outflow) / cell_measure_[i];
    inflow_prev = outflow;
  }
  if (with_jacobian) {
    ++stats_.jacobian_evaluations;
    std::fill(lower_.begin(), lower_.end(), 0.0);
    std::fill(diag_.begin(), diag_.end(), 0.0);
    std::fill(upper_.begin(), upper_.end(), 0.0);
    for (std::size_t f = 0; f + 1 < n; ++f) {
      const double a = face_measure_[f];
      diag_[f] -= a * dql_[f] / cell_measure_[f];
      upper_[f] -= a * dqr_[f] / cell_measure_[f];
      lower_[f + 1] += a * dql_[f] / cell_measure_[f + 1];
      diag_[f + 1] += a * dqr_[f] / cell_measure_[f + 1];
    }
    diag_[n - 1] -= face_measure_[n - 1] * (dql_[n - 1] - dqr_[n - 1]) / cell_measure_[n - 1];
  }
  return setup_.influx - face_measure_[n - 1] * q_[n - 1];
}

void ContinuumSolver::face_states(std::span<const double> h) {
  const std::size_t n = static_cast<std::size_t>(n_);
  for (std::size_t f = 0; f + 1 < n; ++f) {
    left_[f] = h[f];
    right_[f] = h[f + 1];
  }
  left_[n - 1] = h[n - 1];
  right_[n - 1] = 2 * setup_.edge_height - h[n - 1];  // mirrored ghost: the face value is h_R
}

void ContinuumSolver::parameter_rhs(double t, std::span<const double> h) {
  const std::size_t n = static_cast<std::size_t>(n_), K = parameters_.size();
  face_states(h);
  law_.face_flux_parameter_derivatives(parameters_, left_, right_, dr_, excitation_.vibration_velocity(t), dqdp_);
  if (setup_.edge == EdgeCondition::kWall) std::fill(dqdp_.end() - long(K), dqdp_.end(), 0.0);
  // f_i = (a_{i−½} q_{i−½} − a_{i+½} q_{i+½})/w_i; the centre face's influx does not depend on p.
  for (std::size_t k = 0; k < K; ++k)
    for (std::size_t i = 0; i < n; ++i) {
      const double in = i > 0 ? face_measure_[i - 1] * dqdp_[(i - 1) * K + k] : 0.0;
      dfdp_[k * n + i] = (in - face_measure_[i] * dqdp_[i * K + k]) / cell_measure_[i];
    }
}

void ContinuumSolver::propagate_sensitivities(double t, double dt, std::span<const double> h0) {
  const std::size_t n = static_cast<std::size_t>(n_), K = parameters_.size();
  std::vector<double>& s = *sensitivity_;
  const double c = kD * dt;
  auto times_jacobian = [&](std::span<const double> x, std::size_t i) {  // (J x)_i, J tridiagonal from the last rhs()
    return diag_[i] * x[i] + (i > 0 ? lower_[i] * x[i - 1] : 0.0) + (i + 1 < n ? upper_[i] * x[i + 1] : 0.0);
  };
  // Stage 1, z = h0 + c(f(h0) + f(z)): (I − cJ(z)) s_z = s0 + c(J(h0) s0 + f_p(h0)) + c f_p(z).
  rhs(t, h0, s_scratch_, true);
  parameter_rhs(t, h0);
  for (std::size_t k = 0; k < K; ++k) {
    const std::span<const double> s0(s.data() + k * n, n);
    for (std::size_t i = 0; i < n; ++i) s_z_[k * n + i] = s0[i] + c * (times_jacobian(s0, i) + dfdp_[k * n + i]);
  }
  const double t_z = t + kGamma * dt;
  rhs(t_z, z_, s_scratch_, true);
  parameter_rhs(t_z, z_);
  for (std::size_t i = 0; i < n; ++i) {
    m_lower_[i] = -c * lower_[i];
    m_diag_[i] = 1.0 - c * diag_[i];
    m_upper_[i] = -c * upper_[i];
  }
  for (std::size_t k = 0; k < K; ++k) {
    const std::span<double> sz(s_z_.data() + k * n, n);
    for (std::size_t i = 0; i < n; ++i) sz[i] += c * dfdp_[k * n + i];
    solve_tridiagonal(m_lower_, m_diag_, m_upper_, sz, work_);
  }
  // Stage 2, y = kA z − (kA − 1) h0 + c f(y): (I − cJ(y)) s_y = kA s_z − (kA − 1) s0 + c f_p(y).
  rhs(t + dt, y_, s_scratch_, true);
  parameter_rhs(t + dt, y_);
  for (std::size_t i = 0; i < n; ++i) {
    m_lower_[i] = -c * lower_[i];
    m_diag_[i] = 1.0 - c * diag_[i];
    m_upper_[i] = -c * upper_[i];
  }
  for (std::size_t k = 0; k < K; ++k) {
    const std::span<double> sy(s.data() + k * n, n);
    for (std::size_t i = 0; i < n; ++i) sy[i] = kA * s_z_[k * n + i] - (kA - 1) * sy[i] + c * dfdp_[k * n + i];
    solve_tridiagonal(m_lower_, m_diag_, m_upper_, sy, work_);
  }
}

void ContinuumSolver::advance_with_sensitivities(std::vector<double>& h, std::vector<double>& sensitivity,
                                                 std::span<const double> parameters, double& t, double t_end) {
  const std::size_t n = static_cast<std::size_t>(n_), K = parameters.size();
  if (setup_.scheme != TimeScheme::kImplicit || sensitivity.size() != K * n)
    throw Error(ErrorCategory::kRuntime, "continuum solver: sensitivities need the implicit scheme and " + std::to_string(K) + " columns of " +
                                             std::to_string(n) + " cells");
  sensitivity_ = &sensitivity;
  parameters_ = parameters;
  dqdp_.assign(n * K, 0.0);
  dfdp_.assign(n * K, 0.0);
  s_z_.assign(n * K, 0.0);
  s_scratch_.assign(n, 0.0);
  try {
    advance(h, t, t_end);
  } catch (...) {
    sensitivity_ = nullptr;
    throw;
  }
  sensitivity_ = nullptr;
}

void ContinuumSolver::store_face_rates(std::vector<double>& rates) const {
  for (int i = 0; i < n_; ++i) rates[i] = active_ ? face_measure_[i] * q_[i] : 0.0;
}

double ContinuumSolver::error_norm(std::span<const double> e, std::span<const double> y0,
                                   std::span<const double> y1) const {
  double worst = 0;
  for (int i = 0; i < n_; ++i) {
    const double scale = setup_.atol + setup_.rtol * std::max(std::abs(y0[i]), std::abs(y1[i]));
    worst = std::max(worst, std::abs(e[i]) / scale);
  }
  return worst;
}

bool ContinuumSolver::solve_stage(double t, double c, std::span<const double> b, std::span<double> y,
                                  std::span<double> f_out, double& boundary_rate) {
  const std::size_t n = static_cast<std::size_t>(n_);
  for (int it = 0; it < kMaxNewton; ++it) {
    ++stats_.newton_iterations;
    rhs(t, y, f_iter_, true);
    // Newton on G(y) = y − c·f(y) − b with G' = I − c·J (tridiagonal).
    for (std::size_t i = 0; i < n; ++i) {
      delta_[i] = -(y[i] - c * f_iter_[i] - b[i]);
      m_lower_[i] = -c * lower_[i];
      m_diag_[i] = 1.0 - c * diag_[i];
      m_upper_[i] = -c * upper_[i];
    }
    solve_tridiagonal(m_lower_, m_diag_, m_upper_, delta_, work_);
    double change = 0;
    for (std::size_t i = 0; i < n; ++i) {
      y[i] += delta_[i];
      if (!std::isfinite(y[i])) return false;
      change = std::max(change, std::abs(delta_[i]) / (setup_.atol + setup_.rtol * std::abs(y[i])));
    }
    if (change <= 1e-2) {
      // The explicit evaluation makes the volume budget exact whatever Newton's residual.
      boundary_rate = rhs(t, y, f_out, false);
      for (std::size_t i = 0; i < n; ++i) y[i] = b[i] + c * f_out[i];
      return true;
    }
  }
  return false;
}

void ContinuumSolver::step_implicit(std::vector<double>& h, double& t, double t_end, const StepObserver& on_step) {
  const std::size_t n = static_cast<std::size_t>(n_);
  double dt = std::min({dt_, t_end - t, setup_.max_step});
  const double crossing = next_threshold_crossing(t, t + dt);
  bool landing = dt == t_end - t;
  if (crossing < t + dt) {
    dt = crossing - t;
    landing = false;
  }
  active_ = transporting(t);
  if (!active_) {  // nothing moves until the next crossing or the end
    t = landing ? t_end : t + dt;
    ++stats_.steps;
    if (on_step) on_step(t, h);
    return;
  }
  double previous_err = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < 100; ++attempt) {
    const double c = kD * dt;
    const double rate0 = rhs(t, h, f0_, false);
    store_face_rates(face_rate0_);
    double rate_z = 0, rate_1 = 0;
    // Stage 1: trapezoidal rule to t + γ·dt.
    for (std::size_t i = 0; i < n; ++i) {
      b_[i] = h[i] + c * f0_[i];
      z_[i] = h[i] + kGamma * dt * f0_[i];
    }
    bool ok = solve_stage(t + kGamma * dt, c, b_, z_, fz_, rate_z);
    if (ok) {
      store_face_rates(face_rate_z_);
      // Stage 2: BDF2 through t, t + γ·dt, t + dt.
      for (std::size_t i = 0; i < n; ++i) {
        b_[i] = kA * z_[i] - (kA - 1) * h[i];
        y_[i] = h[i] + (z_[i] - h[i]) / kGamma;
      }
      ok = solve_stage(t + dt, c, b_, y_, f1_, rate_1);
      if (ok) store_face_rates(face_rate1_);
    }
    double err = 0;
    if (ok) {
      // Local error ≈ C·dt³·(third derivative) from the three stage slopes, filtered by
      // (I − c·J)⁻¹ so that stiff components do not inflate it (Hosea & Shampine 1996).
      for (std::size_t i = 0; i < n; ++i)
        est_[i] = 2 * kErr * dt * (f0_[i] / kGamma - fz_[i] / (kGamma * (1 - kGamma)) + f1_[i] / (1 - kGamma));
      solve_tridiagonal(m_lower_, m_diag_, m_upper_, est_, work_);
      err = error_norm(est_, h, y_);
      for (std::size_t i = 0; i < n; ++i)
        if (y_[i] < -10 * setup_.atol) err = std::max(err, 2.0);  // a negative height: retry smaller
      if (!std::isfinite(err)) ok = false;
    }
    if (!ok) {
      ++stats_.rejected;
      dt *= 0.25;
      landing = false;
      if (dt < 1e-14 * std::max(1.0, std::abs(t)))
        throw Error(ErrorCategory::kRuntime, "continuum solver: Newton iteration fails for every step size at t = " +
                                                 num(t) + " s");
      continue;
    }
    const double factor = err > 0 ? std::clamp(0.9 * std::pow(err, -1.0 / 3.0), 0.2, 4.0) : 4.0;
    if (err > 1.0) {
      ++stats_.rejected;
      // The estimate falls as dt³ only once dt resolves the stiffest mode; a rejection that barely
      // lowered it means dt is still far above 1/|λ| there (the trapezoidal stage rings: f_z ≈ −f₀),
      // so shrink much faster than the asymptotic rule would.
      dt *= err > 0.5 * previous_err ? 0.1 : factor;
      previous_err = err;
      landing = false;
      continue;
    }
    // Accepted. The volume budget follows the two stages exactly (see solver.hpp).
    net_boundary_volume_ += kA * c * (rate0 + rate_z) + c * rate_1;
    for (std::size_t i = 0; i < n; ++i)
      face_transfer_[i] += kA * c * (face_rate0_[i] + face_rate_z_[i]) + c * face_rate1_[i];
    if (sensitivity_) propagate_sensitivities(t, dt, h);
    std::copy(y_.begin(), y_.end(), h.begin());
    t = landing ? t_end : t + dt;
    ++stats_.steps;
    stats_.last_step = dt;
    // A step shortened only to land on an output time does not shrink the next one.
    dt_ = landing ? std::max(dt_, dt * factor) : dt * factor;
    if (on_step) on_step(t, h);
    return;
  }
  throw Error(ErrorCategory::kRuntime, "continuum solver: too many rejected steps at t = " + num(t) + " s");
}

void ContinuumSolver::step_explicit(std::vector<double>& h, double& t, double t_end, const StepObserver& on_step) {
  const std::size_t n = static_cast<std::size_t>(n_);
  const double dt = std::min(setup_.explicit_dt, t_end - t);
  active_ = transporting(t);
  // The thesis's scheme has no step control; check its stability bound regularly and refuse to go on.
  const bool check = stats_.steps % 64 == 0;
  const double rate = rhs(t, h, f0_, check);
  if (check) {
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(diag_[i]));
    if (worst > 0 && dt > 1.0 / worst)
      throw Error(ErrorCategory::kPhysics,
                  "explicit scheme: time_step = " + num(setup_.explicit_dt) +
                      " s exceeds the stability bound 1/max|J_ii| = " + num(1.0 / worst) + " s at t = " +
                      num(t) + " s (slopes near the law's critical slope make the problem stiff); use "
                      "scheme = \"implicit\" or a time_step below the bound");
  }
  for (std::size_t i = 0; i < n; ++i) {
    h[i] += dt * f0_[i];
    face_transfer_[i] += dt * (active_ ? face_measure_[i] * q_[i] : 0.0);
  }
  net_boundary_volume_ += dt * rate;
  t = (dt == t_end - t) ? t_end : t + dt;
  ++stats_.steps;
  stats_.last_step = dt;
  if (on_step) on_step(t, h);
}

void ContinuumSolver::advance(std::vector<double>& h, double& t, double t_end, const StepObserver& on_step) {
  if (h.size() != static_cast<std::size_t>(n_))
    throw Error(ErrorCategory::kRuntime, "continuum solver: profile has " + std::to_string(h.size()) + " cells, grid " +
                                             std::to_string(n_));
  while (t < t_end) {
    if (setup_.scheme == TimeScheme::kExplicit) step_explicit(h, t, t_end, on_step);
    else step_implicit(h, t, t_end, on_step);
  }
}

}  // namespace vibroheap
