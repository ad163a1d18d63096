#include "vibroheap/terrain/solver.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "vibroheap/core/error.hpp"
#include "vibroheap/core/units.hpp"

namespace vibroheap {

namespace {

// TR-BDF2 constants (Bank et al. 1985; Hosea & Shampine 1996), as continuum/solver.cpp.
const double kGamma = 2.0 - std::sqrt(2.0);
const double kD = kGamma / 2;
const double kA = 1.0 / (kGamma * (2.0 - kGamma));
const double kErr = (-3 * kGamma * kGamma + 4 * kGamma - 2) / (12 * (2 - kGamma));
constexpr int kMaxNewton = 8;
constexpr double kEpsilon = 1e-12;  // S = √(|∇z|² + ε²)
constexpr int kStencil = 8;          // cells a face's flux depends on, at most

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

}  // namespace

// Every face of the raster as the cells its flux depends on: gn = a0 + Σ a_k z_k (the normal
// difference), gt = Σ b_k z_k (the transverse one), h_f = w0 + Σ w_k z_k (the mobile layer).
struct TerrainSolver::Faces {
  std::vector<int> lo, hi;      // the cells on the −x/−y and +x/+y side; −1 outside the grid
  std::vector<double> inv_d;    // 1/dx or 1/dy: q/d is the face's share of a cell's dz/dt
  std::vector<double> a0, w0, amplitude, uplift;  // uplift: the face's bedrock rise rate (its cells' mean)
  std::vector<int> count;       // stencil entries per face
  std::vector<int> cell;        // [face·kStencil + k]
  std::vector<double> a, b, w;  // [face·kStencil + k]
  std::vector<long> pos_lo, pos_hi;  // where ∂q/∂z_k lands in the Jacobian's values (−1: no such row)
  // Per evaluation: S, h_f, V, dV, D, dD, q, ∂q/∂z_k.
  std::vector<double> slope, depth, v, dv, d, dd, q, dq, gn, gt;

  std::size_t size() const { return lo.size(); }

  struct Builder {
    Faces& f;
    int entries = 0;
    std::size_t face = 0;
    void add(int c, double a, double b, double w) {
      // The same cell twice (a one-sided difference) adds up.
      for (int k = 0; k < entries; ++k)
        if (f.cell[face * kStencil + k] == c) {
          f.a[face * kStencil + k] += a;
          f.b[face * kStencil + k] += b;
          f.w[face * kStencil + k] += w;
          return;
        }
      f.cell[face * kStencil + entries] = c;
      f.a[face * kStencil + entries] = a;
      f.b[face * kStencil + entries] = b;
      f.w[face * kStencil + entries] = w;
      ++entries;
    }
  };
};

// Jacobi-preconditioned BiCGSTAB. Eigen's IncompleteLUT was tried first: it orders by AMD, whose
// Eigen instantiation Debian's static Ceres library also carries, and in the linked `vibroheap` the
// two clashed (heap corruption freeing the preconditioner, found with AddressSanitizer), while the
// same solver alone ran clean; the diagonal preconditioner has no such shared code.
struct TerrainSolver::Linear {
  Eigen::SparseMatrix<double, Eigen::RowMajor> jacobian, newton;
  std::vector<long> diagonal;  // position of (c, c)
  Eigen::BiCGSTAB<Eigen::SparseMatrix<double, Eigen::RowMajor>, Eigen::DiagonalPreconditioner<double>> solver;
};

TerrainSolver::TerrainSolver(TerrainSetup setup, const TransportModel& law, const Excitation& excitation, std::vector<double> bedrock,
                             std::vector<std::uint8_t> active, std::vector<double> amplitude, std::span<const double> initial)
    : setup_(setup), law_(law), excitation_(excitation), bedrock_(std::move(bedrock)), amplitude_(std::move(amplitude)),
      active_(std::move(active)), faces_(std::make_unique<Faces>()), linear_(std::make_unique<Linear>()) {
  const int nx = setup_.nx, ny = setup_.ny;
  if (nx < 2 || ny < 1) throw Error(ErrorCategory::kUsage, "the terrain grid needs at least 2 × 1 cells");
  const std::size_t n = std::size_t(nx) * std::size_t(ny);
  if (auto problem = memory_problem(400.0 * double(n), "a terrain grid of " + std::to_string(nx) + " × " + std::to_string(ny) + " cells");
      !problem.empty())
    throw Error(ErrorCategory::kUsage, "the terrain grid " + problem + "\n  use coarser cells or a smaller area");
  if (bedrock_.size() != n || active_.size() != n || initial.size() != n || (!amplitude_.empty() && amplitude_.size() != n))
    throw Error(ErrorCategory::kRuntime, "terrain solver: fields of " + std::to_string(n) + " cells expected");
  uniform_shaking_ = std::all_of(amplitude_.begin(), amplitude_.end(), [](double a) { return a == 1.0; });
  if (amplitude_.empty()) amplitude_.assign(n, 1.0);
  auto index = [nx](int i, int j) { return j * nx + i; };
  auto on = [&](int i, int j) { return i >= 0 && i < nx && j >= 0 && j < ny && active_[std::size_t(index(i, j))]; };

  Faces& F = *faces_;
  // A face between cells p (−side) and m (+side) along axis `x_axis`, or a boundary face.
  auto add_face = [&](int pi, int pj, int mi, int mj, bool x_axis) {
    const bool p_on = on(pi, pj), m_on = on(mi, mj);
    if (!p_on && !m_on) return;
    const double spacing = x_axis ? setup_.dx : setup_.dy, cross = x_axis ? setup_.dy : setup_.dx;
    const int inside_p = pi >= 0 && pi < nx && pj >= 0 && pj < ny, inside_m = mi >= 0 && mi < nx && mj >= 0 && mj < ny;
    TerrainEdge edge = TerrainEdge::kClosed;
    if (!inside_p) edge = setup_.edges[x_axis ? 0 : 2];
    if (!inside_m) edge = setup_.edges[x_axis ? 1 : 3];
    if (inside_p && inside_m && !(p_on && m_on)) return;  // a face to nodata: closed
    if ((!inside_p || !inside_m) && edge == TerrainEdge::kClosed) return;
    const std::size_t face = F.size();
    F.lo.push_back(inside_p ? index(pi, pj) : -1);
    F.hi.push_back(inside_m ? index(mi, mj) : -1);
    F.inv_d.push_back(1.0 / spacing);
    F.count.push_back(0);
    F.cell.resize((face + 1) * kStencil, -1);
    F.a.resize((face + 1) * kStencil, 0.0);
    F.b.resize((face + 1) * kStencil, 0.0);
    F.w.resize((face + 1) * kStencil, 0.0);
    Faces::Builder add{F, 0, face};
    double a0 = 0, w0 = 0;
    // The transverse derivative at an active cell: central where both neighbours are there.
    auto transverse = [&](int i, int j, double weight) {
      const int ui = x_axis ? i : i + 1, uj = x_axis ? j + 1 : j, di = x_axis ? i : i - 1, dj = x_axis ? j - 1 : j;
      const bool up = on(ui, uj), down = on(di, dj);
      if (up && down) {
        add.add(index(ui, uj), 0, weight / (2 * cross), 0);
        add.add(index(di, dj), 0, -weight / (2 * cross), 0);
      } else if (up) {
        add.add(index(ui, uj), 0, weight / cross, 0);
        add.add(index(i, j), 0, -weight / cross, 0);
      } else if (down) {
        add.add(index(i, j), 0, weight / cross, 0);
        add.add(index(di, dj), 0, -weight / cross, 0);
      }
    };
    if (inside_p && inside_m) {
      const int p = index(pi, pj), m = index(mi, mj);
      add.add(p, -1.0 / spacing, 0, 0.5);
      add.add(m, 1.0 / spacing, 0, 0.5);
      w0 = -0.5 * (bedrock_[std::size_t(p)] + bedrock_[std::size_t(m)]);
      transverse(pi, pj, 0.5);
      transverse(mi, mj, 0.5);
      F.amplitude.push_back(0.5 * (amplitude_[std::size_t(p)] + amplitude_[std::size_t(m)]));
    } else {
      // A boundary face: the inner cell c and, for an open edge, the next one inward.
      const int ci = inside_p ? pi : mi, cj = inside_p ? pj : mj, c = index(ci, cj);
      const double sign = inside_p ? -1.0 : 1.0;  // −1: the ghost is on the + side (east/north); +1: on the − side
      const int ii = x_axis ? ci - (inside_p ? 1 : -1) : ci, ij = x_axis ? cj : cj - (inside_p ? 1 : -1);  // the next inward
      if (edge == TerrainEdge::kFixed) {
        // The ghost keeps the initial surface continued one cell beyond the edge (2 z_c⁰ − z_inner⁰):
        // a hillside above the edge goes on feeding it at its own slope. gn = ±(z_c − z_ghost)/d.
        const double ghost = on(ii, ij) ? 2 * initial[std::size_t(c)] - initial[std::size_t(index(ii, ij))] : initial[std::size_t(c)];
        add.add(c, sign / spacing, 0, 1.0);
        a0 = -sign * ghost / spacing;
      } else {
        // open: ghost = 2 z_c − z_inner, so gn is the slope between the edge cell and the next inward
        if (on(ii, ij)) {
          add.add(c, -sign / spacing, 0, 1.0);
          add.add(index(ii, ij), sign / spacing, 0, 0);
        } else {
          add.add(c, 0, 0, 1.0);
        }
      }
      w0 = -bedrock_[std::size_t(c)];
      transverse(ci, cj, 1.0);
      F.amplitude.push_back(amplitude_[std::size_t(c)]);
    }
    F.count[face] = add.entries;
    F.a0.push_back(a0);
    F.w0.push_back(w0);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = -1; i < nx; ++i) add_face(i, j, i + 1, j, true);
  for (int j = -1; j < ny; ++j)
    for (int i = 0; i < nx; ++i) add_face(i, j, i, j + 1, false);

  // The Jacobian's pattern: every face's stencil in the rows of its two cells, and the diagonal.
  std::vector<Eigen::Triplet<double>> pattern;
  for (std::size_t c = 0; c < n; ++c) pattern.emplace_back(int(c), int(c), 0.0);
  for (std::size_t f = 0; f < F.size(); ++f)
    for (int k = 0; k < F.count[f]; ++k)
      for (int row : {F.lo[f], F.hi[f]})
        if (row >= 0) pattern.emplace_back(row, F.cell[f * kStencil + std::size_t(k)], 0.0);
  Linear& L = *linear_;
  L.jacobian.resize(long(n), long(n));
  L.jacobian.setFromTriplets(pattern.begin(), pattern.end());
  L.jacobian.makeCompressed();
  L.newton = L.jacobian;
  auto position = [&](int row, int col) -> long {
    const int* cols = L.jacobian.innerIndexPtr();
    const auto begin = L.jacobian.outerIndexPtr()[row], end = L.jacobian.outerIndexPtr()[row + 1];
    return long(std::lower_bound(cols + begin, cols + end, col) - cols);
  };
  L.diagonal.resize(n);
  for (std::size_t c = 0; c < n; ++c) L.diagonal[c] = position(int(c), int(c));
  F.pos_lo.assign(F.size() * kStencil, -1);
  F.pos_hi.assign(F.size() * kStencil, -1);
  for (std::size_t f = 0; f < F.size(); ++f)
    for (int k = 0; k < F.count[f]; ++k) {
      const int col = F.cell[f * kStencil + std::size_t(k)];
      if (F.lo[f] >= 0) F.pos_lo[f * kStencil + std::size_t(k)] = position(F.lo[f], col);
      if (F.hi[f] >= 0) F.pos_hi[f * kStencil + std::size_t(k)] = position(F.hi[f], col);
    }
  for (auto* v : {&F.slope, &F.depth, &F.v, &F.dv, &F.d, &F.dd, &F.q, &F.gn, &F.gt}) v->assign(F.size(), 0.0);
  F.dq.assign(F.size() * kStencil, 0.0);
  for (auto* v : {&f0_, &fz_, &f1_, &z_, &y_, &b_, &est_, &f_iter_, &delta_}) v->assign(n, 0.0);
  L.solver.setTolerance(setup_.linear_tolerance);
  dt_ = setup_.first_step;
}

TerrainSolver::~TerrainSolver() = default;

void TerrainSolver::set_uplift(std::vector<double> rate) {
  if (rate.size() != bedrock_.size()) throw Error(ErrorCategory::kRuntime, "terrain solver: an uplift rate per cell expected");
  uplift_ = std::move(rate);
  Faces& F = *faces_;
  F.uplift.assign(F.size(), 0.0);
  for (std::size_t f = 0; f < F.size(); ++f) {
    const int lo = F.lo[f], hi = F.hi[f];
    F.uplift[f] = lo >= 0 && hi >= 0 ? 0.5 * (uplift_[std::size_t(lo)] + uplift_[std::size_t(hi)]) : uplift_[std::size_t(lo >= 0 ? lo : hi)];
  }
}

double TerrainSolver::volume(std::span<const double> z) const {
  double v = 0;
  for (std::size_t c = 0; c < z.size(); ++c)
    if (active_[c]) v += z[c] - bedrock_[c];
  return v * setup_.dx * setup_.dy;
}

bool TerrainSolver::transporting(double t) const {
  const double g = excitation_.gamma(t);
  return std::any_of(faces_->amplitude.begin(), faces_->amplitude.end(), [&](double a) { return g * a >= setup_.gamma_c; });
}

double TerrainSolver::rhs(double t, std::span<const double> z, std::span<double> dzdt, bool jacobian) {
  ++stats_.rhs_evaluations;
  Faces& F = *faces_;
  const std::size_t nf = F.size();
  const double v_vib = excitation_.vibration_velocity(t), gamma = excitation_.gamma(t);
  // Pass 1: each face's gradients, slope and layer; then the law's two factors in one call each
  // (one call per face where the shaking varies across the grid).
#pragma omp parallel for schedule(static)
  for (std::size_t f = 0; f < nf; ++f) {
    double gn = F.a0[f], gt = 0, h = F.w0[f] - (F.uplift.empty() ? 0.0 : F.uplift[f] * t);  // the bedrock has risen by U·t
    for (int k = 0; k < F.count[f]; ++k) {
      const std::size_t e = f * kStencil + std::size_t(k);
      const double zk = z[std::size_t(F.cell[e])];
      gn += F.a[e] * zk;
      gt += F.b[e] * zk;
      h += F.w[e] * zk;
    }
    F.gn[f] = gn;
    F.gt[f] = gt;
    F.slope[f] = std::sqrt(gn * gn + gt * gt + kEpsilon * kEpsilon);
    F.depth[f] = std::max(h, 0.0);
  }
  FaceStats stats;
  if (uniform_shaking_) {
    stats = law_.slope_factors(F.slope, v_vib, F.v, F.dv);
  } else {
    for (std::size_t f = 0; f < nf; ++f) {
      const FaceStats one = law_.slope_factors({&F.slope[f], 1}, v_vib * F.amplitude[f], {&F.v[f], 1}, {&F.dv[f], 1});
      stats.continued_faces += one.continued_faces;
      stats.max_slope_ratio = std::max(stats.max_slope_ratio, one.max_slope_ratio);
    }
  }
  last_face_stats_ = stats;
  law_.depth_factors(F.depth, F.d, F.dd);
  // Pass 2: q = −D(h_f)·V(S)·gn/S, and ∂q/∂z_k.
#pragma omp parallel for schedule(static)
  for (std::size_t f = 0; f < nf; ++f) {
    const bool moves = gamma * F.amplitude[f] >= setup_.gamma_c;
    const double S = F.slope[f], gn = F.gn[f], gt = F.gt[f];
    const double D = F.d[f], V = F.v[f], direction = gn / S;
    F.q[f] = moves ? -D * V * direction : 0.0;
    if (!jacobian) continue;
    const bool layer = F.depth[f] > 0;
    for (int k = 0; k < F.count[f]; ++k) {
      const std::size_t e = f * kStencil + std::size_t(k);
      if (!moves) {
        F.dq[e] = 0;
        continue;
      }
      const double dS = (gn * F.a[e] + gt * F.b[e]) / S;
      F.dq[e] = -((layer ? F.dd[f] * F.w[e] : 0.0) * V * direction + D * F.dv[f] * dS * direction +
                  D * V * (F.a[e] / S - gn * dS / (S * S)));
    }
  }
  // Cells gather their faces (serially: two faces write each cell).
  std::fill(dzdt.begin(), dzdt.end(), 0.0);
  double boundary_rate = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const double share = F.q[f] * F.inv_d[f];
    if (F.lo[f] >= 0) dzdt[std::size_t(F.lo[f])] -= share;
    if (F.hi[f] >= 0) dzdt[std::size_t(F.hi[f])] += share;
    // Through a boundary face: volume q·(face length) leaves (+ side ghost) or enters (− side).
    if (F.lo[f] < 0 || F.hi[f] < 0)
      boundary_rate += (F.lo[f] < 0 ? 1.0 : -1.0) * F.q[f] * setup_.dx * setup_.dy * F.inv_d[f];
  }
  if (!uplift_.empty())
    for (std::size_t c = 0; c < dzdt.size(); ++c)
      if (active_[c]) dzdt[c] += uplift_[c];
  if (jacobian) {
    Linear& L = *linear_;
    double* values = L.jacobian.valuePtr();
    std::fill(values, values + L.jacobian.nonZeros(), 0.0);
    for (std::size_t f = 0; f < nf; ++f)
      for (int k = 0; k < F.count[f]; ++k) {
        const std::size_t e = f * kStencil + std::size_t(k);
        if (F.pos_lo[e] >= 0) values[F.pos_lo[e]] -= F.dq[e] * F.inv_d[f];
        if (F.pos_hi[e] >= 0) values[F.pos_hi[e]] += F.dq[e] * F.inv_d[f];
      }
  }
  return boundary_rate;
}

double TerrainSolver::jacobian_entry(std::size_t row, std::size_t col) const { return linear_->jacobian.coeff(long(row), long(col)); }

double TerrainSolver::error_norm(std::span<const double> e, std::span<const double> y0, std::span<const double> y1) const {
  double worst = 0;
  for (std::size_t c = 0; c < e.size(); ++c) {
    if (!active_[c]) continue;
    const double scale = setup_.atol + setup_.rtol * std::max(std::abs(y0[c]), std::abs(y1[c]));
    worst = std::max(worst, std::abs(e[c]) / scale);
  }
  return worst;
}

bool TerrainSolver::solve_stage(double t, double c, std::span<const double> b, std::span<double> y, std::span<double> f_out,
                                double& rate) {
  Linear& L = *linear_;
  const std::size_t n = y.size();
  for (int it = 0; it < kMaxNewton; ++it) {
    ++stats_.newton_iterations;
    rhs(t, y, f_iter_, true);
    // Newton on G(y) = y − c·f(y) − b, G' = I − c·J.
    double* m = L.newton.valuePtr();
    const double* j = L.jacobian.valuePtr();
    for (long k = 0; k < L.jacobian.nonZeros(); ++k) m[k] = -c * j[k];
    for (std::size_t r = 0; r < n; ++r) m[L.diagonal[r]] += 1.0;
    Eigen::Map<Eigen::VectorXd> residual(delta_.data(), long(n));
    for (std::size_t r = 0; r < n; ++r) delta_[r] = -(y[r] - c * f_iter_[r] - b[r]);
    L.solver.compute(L.newton);
    if (L.solver.info() != Eigen::Success) return false;
    const Eigen::VectorXd step = L.solver.solve(residual);
    stats_.linear_iterations += L.solver.iterations();
    if (L.solver.info() != Eigen::Success) return false;
    double change = 0;
    for (std::size_t r = 0; r < n; ++r) {
      y[r] += step[long(r)];
      if (!std::isfinite(y[r])) return false;
      if (active_[r]) change = std::max(change, std::abs(step[long(r)]) / (setup_.atol + setup_.rtol * std::abs(y[r])));
    }
    if (change <= 1e-2) {
      // The explicit evaluation makes the volume budget exact whatever Newton's residual.
      rate = rhs(t, y, f_out, false);
      for (std::size_t r = 0; r < n; ++r) y[r] = b[r] + c * f_out[r];
      return true;
    }
  }
  return false;
}

void TerrainSolver::advance(std::vector<double>& z, double& t, double t_end) {
  const std::size_t n = z.size();
  if (n != bedrock_.size()) throw Error(ErrorCategory::kRuntime, "terrain solver: the surface has " + std::to_string(n) + " cells");
  while (t < t_end) {
    double dt = std::min({dt_, t_end - t, setup_.max_step});
    bool landing = dt == t_end - t;
    const bool moving = transporting(t);
    if (!moving) {  // nothing moves this step
      t = landing ? t_end : t + dt;
      ++stats_.steps;
      continue;
    }
    double previous_err = std::numeric_limits<double>::infinity();
    bool accepted = false;
    for (int attempt = 0; attempt < 100 && !accepted; ++attempt) {
      const double c = kD * dt;
      const double rate0 = rhs(t, z, f0_, false);
      const FaceStats at_start = last_face_stats_;
      double rate_z = 0, rate_1 = 0;
      for (std::size_t r = 0; r < n; ++r) {
        b_[r] = z[r] + c * f0_[r];
        z_[r] = z[r] + kGamma * dt * f0_[r];
      }
      bool ok = solve_stage(t + kGamma * dt, c, b_, z_, fz_, rate_z);
      if (ok) {
        for (std::size_t r = 0; r < n; ++r) {
          b_[r] = kA * z_[r] - (kA - 1) * z[r];
          y_[r] = z[r] + (z_[r] - z[r]) / kGamma;
        }
        ok = solve_stage(t + dt, c, b_, y_, f1_, rate_1);
      }
      double err = 0;
      if (ok) {
        for (std::size_t r = 0; r < n; ++r)
          est_[r] = 2 * kErr * dt * (f0_[r] / kGamma - fz_[r] / (kGamma * (1 - kGamma)) + f1_[r] / (1 - kGamma));
        // Filtered by (I − cJ)⁻¹ (the last stage's matrix), so that stiff components do not inflate it.
        const Eigen::VectorXd filtered = linear_->solver.solve(Eigen::Map<const Eigen::VectorXd>(est_.data(), long(n)));
        for (std::size_t r = 0; r < n; ++r) est_[r] = filtered[long(r)];
        err = error_norm(est_, z, y_);
        for (std::size_t r = 0; r < n; ++r)
          if (active_[r] && y_[r] - bedrock_[r] < -10 * setup_.atol) err = std::max(err, 2.0);  // below the bedrock: retry smaller
        if (!std::isfinite(err)) ok = false;
      }
      if (!ok) {
        ++stats_.rejected;
        dt *= 0.25;
        landing = false;
        if (dt < 1e-14 * std::max(1.0, std::abs(t)))
          throw Error(ErrorCategory::kRuntime, "terrain solver: Newton fails for every step size at t = " + num(t) + " s");
        continue;
      }
      const double factor = err > 0 ? std::clamp(0.9 * std::pow(err, -1.0 / 3.0), 0.2, 4.0) : 4.0;
      if (err > 1.0) {
        ++stats_.rejected;
        dt *= err > 0.5 * previous_err ? 0.1 : factor;
        previous_err = err;
        landing = false;
        continue;
      }
      net_boundary_volume_ += kA * c * (rate0 + rate_z) + c * rate_1;
      // The faces of the accepted states (the step's start and end), not Newton's trial iterates.
      for (const FaceStats& s : {at_start, last_face_stats_}) {
        stats_.continued_faces += s.continued_faces;
        stats_.max_slope_ratio = std::max(stats_.max_slope_ratio, s.max_slope_ratio);
      }
      std::copy(y_.begin(), y_.end(), z.begin());
      t = landing ? t_end : t + dt;
      ++stats_.steps;
      dt_ = landing ? std::max(dt_, dt * factor) : dt * factor;
      accepted = true;
    }
    if (!accepted) throw Error(ErrorCategory::kRuntime, "terrain solver: too many rejected steps at t = " + num(t) + " s");
  }
}

}  // namespace vibroheap
