// fitting_model law — any registered transport law, any of its parameters, fitted without code of
// its own (docs/fitting.md, "The generic law fit").
//
// The law comes as a [fits.law] table (its type and fixed parameters, as in a study's [[laws]]);
// `free` names the parameters to fit, every other keeps the law's value. Start values, bounds and
// units are the law's schema's. Two data forms:
//   - curve: the flux q or the mean velocity v̄ = q/h of the analysis at each point's own inputs
//     (|∇h| and h), so a law with a depth factor D(h) fits as it flows;
//   - profiles: the relaxation itself, the continuum solver run with the trial law from the first
//     profile and compared with every later one (PDE-constrained, as relaxation_sequence).
// Derivatives: for the curve, exact (Ceres Jets through the law's own formula, templated on its
// parameters' scalar); through the solver, its forward sensitivities (the same Jets on every face);
// for a law without a parameter list, and for steady flows, central differences. The report says
// which.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "model_helpers.hpp"
#include "sequence_residuals.hpp"
#include "vibroheap/continuum/steady_profile.hpp"

namespace vibroheap {
namespace {

// The law with the trial values of its free parameters (as written, in the schema's units); null
// where its factory refuses them (a central difference stepping past an open bound).
std::unique_ptr<TransportModel> trial_law(const Registry& registry, ParameterSet law, const std::vector<std::string>& free,
                                          const double* p) {
  for (std::size_t k = 0; k < free.size(); ++k) law.set(free[k], Value{p[k]}, law.where(free[k]), law.unit(free[k]), law.range(free[k]));
  try {
    return registry.create<TransportModel>(law, 1);
  } catch (const std::exception&) {
    return nullptr;
  }
}

// Where the free parameters sit in the law's own parameter list (TransportModel::parameter_names),
// for its exact derivatives; empty `position` for a law without a list (or one that does not list
// a free name): then the law is built from each trial and differenced.
struct ParameterMap {
  std::vector<double> parameters{};     // every parameter of the law (SI), in parameter_names() order
  std::vector<std::size_t> position{};  // free k → its place in `parameters`
  std::vector<double> si_factor{};      // free k: SI per schema unit

  static ParameterMap of(const TransportModel& model, const ParameterSet& law, const std::vector<std::string>& free) {
    ParameterMap map;
    const auto names = model.parameter_names();
    for (const auto& n : names) map.parameters.push_back(law.si(std::string(n)));
    for (const auto& f : free) {
      const auto at = std::find(names.begin(), names.end(), f);
      if (at == names.end()) return {};
      map.position.push_back(static_cast<std::size_t>(at - names.begin()));
      map.si_factor.push_back(unit_si_factor(law.unit(f)).value_or(1.0));
    }
    return map;
  }
  bool exact() const { return !position.empty(); }
  // Every parameter (SI) with the free ones at p (as written).
  void trial(const double* p, std::vector<double>& out) const {
    out = parameters;
    for (std::size_t k = 0; k < position.size(); ++k) out[position[k]] = p[k] * si_factor[k];
  }
};

// The curve form: y_i = q(h_i, S_i) or q(h_i, S_i)/h_i. A law with a parameter list (every shipped
// law, and any written as docs/writing-plugins.md shows) is evaluated with its exact parameter
// derivatives in one call (Jets through its formula, TransportModel::point_fluxes_at); any other is
// built anew from each trial and differenced.
struct CurveModel {
  const Registry& registry;
  const ParameterSet& law;
  const std::vector<std::string>& free;
  std::unique_ptr<TransportModel> model;  // the law as linked: its parameter list and fixed values
  ParameterMap map{};
  std::vector<double> slope{}, height{}, y{}, inv_sigma{};
  bool mean_velocity = false, needs_height = false;
  double v_vib = 0, steepest = 0;
  // Scratch of one evaluation: a cost's block is evaluated on one thread, one block at a time
  // (Ceres's default of one thread; fitting::solver_options).
  mutable std::vector<double> trial{}, dq{};

  bool exact() const { return map.exact(); }

  // The predictions for points [first, first + count), and where `jacobian` is given,
  // ∂prediction_i/∂p_k (free k, as written) in jacobian[(i − first)·n + k].
  bool predict(const double* p, double* out, double* jacobian = nullptr, std::size_t first = 0,
               std::size_t count = std::numeric_limits<std::size_t>::max()) const {
    count = std::min(count, slope.size() - first);
    return evaluate(p, {height.data() + first, count}, {slope.data() + first, count}, {out, count}, jacobian);
  }
  // The same at any (h, S) within the data's slopes (the fitted curve of the figure).
  bool evaluate(const double* p, std::span<const double> h, std::span<const double> s, std::span<double> q,
                double* jacobian = nullptr) const {
    double critical;
    if (exact()) {
      map.trial(p, trial);
      dq.resize(jacobian ? q.size() * trial.size() : 0);
      critical = model->point_fluxes_at(trial, h, s, v_vib, q, dq);  // one virtual call for the whole block
    } else {
      const auto built = trial_law(registry, law, free, p);
      if (!built) return false;
      critical = built->critical_slope();
      built->point_fluxes(h, s, v_vib, q);
    }
    if (!(critical > steepest)) return false;  // the law must be finite at every slope of the data
    const std::size_t n = free.size(), all = trial.size();
    for (std::size_t i = 0; i < q.size(); ++i) {
      const double scale = mean_velocity ? 1.0 / h[i] : 1.0;
      q[i] *= scale;
      if (!std::isfinite(q[i])) return false;
      if (jacobian)
        for (std::size_t k = 0; k < n; ++k) jacobian[i * n + k] = dq[i * all + map.position[k]] * map.si_factor[k] * scale;
    }
    return true;
  }
  // Every free parameter the law is proportional to (c, K_d, U: q ∝ p at every point) moves to its
  // weighted linear least-squares value given the others' starts, within its bounds: the fit then
  // starts at the best value along that direction, as the hand-written models start c, instead of
  // iterating there from a typed guess. Returns the names so started.
  std::vector<std::string> start_proportional(std::vector<double>& p, const std::vector<fitting::Parameter>& bounds) const {
    std::vector<std::string> started;
    std::vector<double> q1(y.size()), q2(y.size());
    if (!predict(p.data(), q1.data())) return started;
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double start = p[k];
      if (!(start != 0)) continue;
      p[k] = 2 * start;
      const bool doubled = predict(p.data(), q2.data());
      p[k] = start;
      if (!doubled) continue;
      double num = 0, den = 0;
      bool proportional = true;
      for (std::size_t i = 0; i < y.size() && proportional; ++i) {
        proportional = std::abs(q2[i] - 2 * q1[i]) <= 1e-12 * std::abs(q2[i]);
        const double g = q1[i] / start, w2 = inv_sigma[i] * inv_sigma[i];
        num += w2 * y[i] * g;
        den += w2 * g * g;
      }
      const double best = num / den;
      if (!proportional || !(den > 0) || !(best >= bounds[k].lower && best <= bounds[k].upper)) continue;
      p[k] = best;
      for (double& q : q1) q *= best / start;  // q ∝ p_k: the predictions at the new start
      started.push_back(free[k]);
    }
    return started;
  }
  bool operator()(double const* const* p, double* residuals) const {  // for Ceres's numerical differences
    if (!predict(p[0], residuals)) return false;
    for (std::size_t i = 0; i < y.size(); ++i) residuals[i] = (y[i] - residuals[i]) * inv_sigma[i];
    return true;
  }
};

// The curve form's cost with the law's exact Jacobian, over a run of consecutive points: small
// blocks keep the Jets and the Jacobian in the cache (as fitting::BatchResidual does).
class ExactCurveCost final : public ceres::CostFunction {
 public:
  static constexpr std::size_t kBlock = 256;
  ExactCurveCost(const CurveModel& curve, std::size_t first, std::size_t count) : curve_(curve), first_(first), count_(count) {
    set_num_residuals(static_cast<int>(count));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(curve.free.size()));
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    double* jacobian = jacobians ? jacobians[0] : nullptr;
    if (!curve_.predict(p[0], residuals, jacobian, first_, count_)) return false;
    const std::size_t n = curve_.free.size();
    for (std::size_t i = 0; i < count_; ++i) {
      const double w = curve_.inv_sigma[first_ + i];
      residuals[i] = (curve_.y[first_ + i] - residuals[i]) * w;
      if (jacobian)
        for (std::size_t k = 0; k < n; ++k) jacobian[i * n + k] *= -w;
    }
    return true;
  }

 private:
  const CurveModel& curve_;
  std::size_t first_, count_;
};

// The relaxation form's cost with the solver's forward sensitivities (ContinuumSolver::
// advance_with_sensitivities) for the law's exact parameter derivatives: one solver run a Jacobian
// instead of 1 + 2N.
class ExactSequenceCost final : public ceres::CostFunction {
 public:
  ExactSequenceCost(const fitting::SequenceResiduals& sequence, ParameterMap map, std::size_t free)
      : sequence_(sequence), map_(std::move(map)), free_(free) {
    set_num_residuals(static_cast<int>((sequence.data.frames() - 1) * sequence.data.r.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(free));
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    if (!jacobians || !jacobians[0]) {
      if (!sequence_.predict(p[0], residuals)) return false;
    } else if (!predict_with_jacobian(p[0], residuals, jacobians[0])) {
      return false;
    }
    const auto& data = sequence_.data;
    std::size_t at = 0;
    for (std::size_t k = 1; k < data.frames(); ++k)
      for (std::size_t i = 0; i < data.r.size(); ++i, ++at) residuals[at] -= data.frame(k)[i];
    return true;
  }

 private:
  bool predict_with_jacobian(const double* p, double* out, double* jacobian) const {
    const std::unique_ptr<TransportModel> law = sequence_.make_law(p);
    if (!law) return false;
    std::vector<double> parameters;
    map_.trial(p, parameters);
    const auto& data = sequence_.data;
    const Sinusoidal plate = fitting::constant_shaking(sequence_.v_vib);
    ContinuumSolver solver(sequence_.setup, *law, plate);
    const std::size_t cells = solver.centres().size(), K = parameters.size();
    std::vector<double> h(cells), sensitivity(K * cells, 0.0);  // the first profile does not depend on p
    for (std::size_t i = 0; i < cells; ++i) h[i] = fitting::interpolate(data.r, data.frame(0), solver.centres()[i]);
    double t = data.times.front();
    try {
      for (std::size_t k = 1; k < data.frames(); ++k) {
        solver.advance_with_sensitivities(h, sensitivity, parameters, t, data.times[k]);
        for (std::size_t i = 0; i < data.r.size(); ++i) {
          *out++ = fitting::interpolate(solver.centres(), h, data.r[i]);
          for (std::size_t j = 0; j < free_; ++j)
            *jacobian++ = fitting::interpolate(solver.centres(), {sensitivity.data() + map_.position[j] * cells, cells}, data.r[i]) *
                          map_.si_factor[j];
        }
      }
    } catch (const Error&) {
      return false;
    }
    return true;
  }

  const fitting::SequenceResiduals& sequence_;
  ParameterMap map_;
  std::size_t free_;
};

// The steady-flow form: the global slope S(q) = (h(0) − h_b)/L of the trial law's steady planar flow
// under each feed q of the data (SteadyLawFlow, §6.2), against the data's slopes.
struct SteadySlopeModel {
  const Registry& registry;
  const ParameterSet& law;
  const std::vector<std::string>& free;
  std::vector<double> flux{}, slope{}, inv_sigma{};
  double v_vib = 0, length = 0, outlet = 0;

  bool global_slopes(const double* p, std::span<const double> q, double* out) const {
    const auto built = trial_law(registry, law, free, p);
    if (!built) return false;
    try {
      for (std::size_t i = 0; i < q.size(); ++i) {
        out[i] = SteadyLawFlow{*built, q[i], v_vib, outlet}.global_slope(length);
        if (!std::isfinite(out[i])) return false;
      }
    } catch (const Error&) {
      return false;  // no steady flow carries q under this trial law: Ceres shortens the step
    }
    return true;
  }
  bool predict(const double* p, double* out) const { return global_slopes(p, flux, out); }
  bool operator()(double const* const* p, double* residuals) const {
    if (!predict(p[0], residuals)) return false;
    for (std::size_t i = 0; i < slope.size(); ++i) residuals[i] = (slope[i] - residuals[i]) * inv_sigma[i];
    return true;
  }
};

class LawFit final : public FittingModel {
 public:
  LawFit(const ParameterSet& p, const Registry& registry)
      : options_(p), registry_(registry), law_(p.plugin("law")), free_(split_names(p.text("free"))) {}
  bool needs_profiles() const override { return options_.text("data") == "profiles"; }

  FitResult fit(const FitData& input) const override { return fit_law(input, linked_law(input)); }

 private:
  // Profiles made by a law of the fit's type (a continuum run's [[laws]] entry): every parameter
  // neither free nor written in [fits.law] is that law's (linked, never retyped), and a written one
  // that contradicts it is refused. Free parameters start from [fits.law] or the schema's default.
  ParameterSet linked_law(const FitData& input) const {
    ParameterSet law = law_;
    if (!input.law || input.law->type() != law_.type()) return law;
    Diagnostics problems;
    for (const auto& [key, value] : input.law->values()) {
      if (std::find(free_.begin(), free_.end(), key) != free_.end()) continue;
      if (!law_.given(key)) {
        law.set(key, value, input.law->where(key), input.law->unit(key), input.law->range(key));
        continue;
      }
      const auto* mine = std::get_if<double>(&law_.values().at(key));
      const auto* theirs = std::get_if<double>(&value);
      if (mine && theirs ? std::abs(*mine - *theirs) > 1e-6 * std::abs(*theirs) : law_.values().at(key) != value)
        problems.add(value_problem(law_, key, "contradicts the law that made these profiles (" + input.law->key_path(key) + " = " +
                                                  value_str(value) + "); remove it from the fit's law table: it follows from the study's law"));
    }
    if (!problems.empty()) throw ConfigError(problems);
    return law;
  }

  // The fit of `law` (the [fits.law] table with what it links from the data).
  FitResult fit_law(const FitData& input, const ParameterSet& law) const {
    const std::string name = "law (" + law.type() + ")";
    const double v = options_.si("vibration_velocity");
    std::vector<double> block;
    for (const auto& f : free_) block.push_back(law.as_written(f));
    FitResult r;
    r.model = "law";
    ceres::Problem problem;
    ceres::NumericDiffOptions diff;
    // Through the adaptive solver the integrator's noise (~rtol/step) needs a larger step than a
    // closed-form curve does (research/continuum.md §3.4, as relaxation_sequence).
    diff.relative_step_size = options_.has("relative_step") ? options_.real("relative_step")
                                                            : options_.text("data") == "profiles" ? 1e-4 : 1e-6;
    std::size_t m = 0;
    std::unique_ptr<CurveModel> curve;
    std::unique_ptr<fitting::SequenceResiduals> sequence;
    std::unique_ptr<SteadySlopeModel> steady;
    bool sequence_exact = false;
    if (options_.text("data") == "steady_slope") {
      steady = steady_problem(input.require_table(name), v, law);
      m = steady->slope.size();
      auto* cost = new ceres::DynamicNumericDiffCostFunction<SteadySlopeModel, ceres::CENTRAL>(steady.get(), ceres::DO_NOT_TAKE_OWNERSHIP, diff);
      cost->AddParameterBlock(static_cast<int>(block.size()));
      cost->SetNumResiduals(static_cast<int>(m));
      problem.AddResidualBlock(cost, nullptr, block.data());
      r.x_name = "flux";
      r.y_name = "slope";
      r.x_unit = "m^2/s";
      r.y_unit = "1";
    } else if (options_.text("data") == "profiles") {
      const ProfileSequence& data = input.require_profiles(name);
      if (data.frames() < 2) throw_located(Location{}, name + ": needs at least two profiles (the first is the initial condition)", {}, ErrorCategory::kUsage);
      const double spacing = (data.r.back() - data.r.front()) / double(data.r.size() - 1);
      ContinuumSetup setup = continuum_grid(options_);
      setup.geometry = data.geometry;
      setup.cells = std::max(4, static_cast<int>(std::lround((data.r.back() + 0.5 * spacing) / spacing)));
      setup.radius = setup.cells * spacing;
      sequence = std::make_unique<fitting::SequenceResiduals>(fitting::SequenceResiduals{
          data, setup, v, [this, &law](const double* p) { return trial_law(registry_, law, free_, p); }});
      m = (data.frames() - 1) * data.r.size();
      ParameterMap map = ParameterMap::of(*registry_.create<TransportModel>(law, 1), law, free_);
      sequence_exact = map.exact();
      if (sequence_exact) {
        problem.AddResidualBlock(new ExactSequenceCost(*sequence, std::move(map), free_.size()), nullptr, block.data());
      } else {
        auto* cost = new ceres::DynamicNumericDiffCostFunction<fitting::SequenceResiduals, ceres::CENTRAL>(sequence.get(),
                                                                                                         ceres::DO_NOT_TAKE_OWNERSHIP, diff);
        cost->AddParameterBlock(static_cast<int>(block.size()));
        cost->SetNumResiduals(static_cast<int>(m));
        problem.AddResidualBlock(cost, nullptr, block.data());
      }
      r.x_name = "sample";
      r.y_name = "height";
      r.x_unit = "1";
      r.y_unit = "m";
    } else {
      const DataTable& table = input.require_table(name);
      curve = curve_problem(table, v, law);
      m = curve->y.size();
      if (curve->exact()) {
        for (std::size_t first = 0; first < m; first += ExactCurveCost::kBlock)
          problem.AddResidualBlock(new ExactCurveCost(*curve, first, std::min(ExactCurveCost::kBlock, m - first)), nullptr, block.data());
      } else {
        auto* cost = new ceres::DynamicNumericDiffCostFunction<CurveModel, ceres::CENTRAL>(curve.get(), ceres::DO_NOT_TAKE_OWNERSHIP, diff);
        cost->AddParameterBlock(static_cast<int>(block.size()));
        cost->SetNumResiduals(static_cast<int>(m));
        problem.AddResidualBlock(cost, nullptr, block.data());
      }
      r.x_name = "slope";
      r.y_name = curve->mean_velocity ? "mean_velocity" : "flux";
      r.x_unit = "1";
      r.y_unit = curve->mean_velocity ? "m/s" : "m^2/s";
    }
    if (m <= block.size())
      throw_located(Location{}, name + ": " + std::to_string(m) + " data values for " + std::to_string(block.size()) +
                                    " free parameters: a fit needs more", {}, ErrorCategory::kUsage);
    std::vector<fitting::Parameter> bounds;
    for (std::size_t k = 0; k < free_.size(); ++k) {
      bounds.push_back(fitting::schema_parameter(law, free_[k]));
      if (std::isfinite(bounds[k].lower)) problem.SetParameterLowerBound(block.data(), int(k), bounds[k].lower);
      if (std::isfinite(bounds[k].upper)) problem.SetParameterUpperBound(block.data(), int(k), bounds[k].upper);
    }
    const std::vector<std::string> linear_starts = curve ? curve->start_proportional(block, bounds) : std::vector<std::string>{};
    // The start (the law's values) must be a law the data can be measured against.
    std::vector<double> fitted(m);
    auto predict = [&](double* out) {
      return curve ? curve->predict(block.data(), out) : steady ? steady->predict(block.data(), out) : sequence->predict(block.data(), out);
    };
    const bool feasible = predict(fitted.data());
    if (!feasible)
      throw_located(Location{}, name + ": the law with its start values cannot be evaluated on these data (a critical slope at or "
                                       "below the data's steepest slope, or a solver failure)",
                    {"start the free parameters elsewhere: set them in the [fits.law] table"}, ErrorCategory::kPhysics);
    ceres::Solver::Summary summary;
    const auto started = std::chrono::steady_clock::now();
    fitting::run_solver(name, problem, summary,
                        {.max_iterations = static_cast<int>(options_.integer("max_iterations")),
                         .max_seconds = options_.real("max_seconds"),
                         .progress = input.progress});
    for (const auto& f : free_) {
      r.names.push_back(f);
      r.units.push_back(law.unit(f).empty() ? "1" : law.unit(f));
      r.fixed.push_back(false);
    }
    r.value = block;
    if (curve) {
      curve->predict(block.data(), fitted.data());
      for (std::size_t i = 0; i < m; ++i) {
        r.x.push_back(curve->slope[i]);
        r.y.push_back(curve->y[i]);
        r.fitted.push_back(fitted[i]);
        r.residuals.push_back(curve->y[i] - fitted[i]);
      }
      if (curve->needs_height) {
        // The law at the data's own inputs, in slope order (with a depth factor it is no single curve).
        std::vector<std::size_t> order(m);
        for (std::size_t i = 0; i < m; ++i) order[i] = i;
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r.x[a] < r.x[b]; });
        for (std::size_t i : order) r.curve_x.push_back(r.x[i]), r.curve_y.push_back(r.fitted[i]);
      } else {
        // One curve: the law on a fine grid over the data's slopes, as every curve model draws it.
        const auto [lo, hi] = std::minmax_element(curve->slope.begin(), curve->slope.end());
        for (int i = 0; i <= 200; ++i) r.curve_x.push_back(*lo + (*hi - *lo) * i / 200.0);
        const std::vector<double> height(r.curve_x.size(), curve->height.front());  // any h: the curve does not depend on it
        r.curve_y.resize(r.curve_x.size());
        curve->evaluate(block.data(), height, r.curve_x, r.curve_y);
      }
    } else if (steady) {
      steady->predict(block.data(), fitted.data());
      for (std::size_t i = 0; i < m; ++i) {
        r.x.push_back(steady->flux[i]);
        r.y.push_back(steady->slope[i]);
        r.fitted.push_back(fitted[i]);
        r.residuals.push_back(steady->slope[i] - fitted[i]);
      }
      const auto [lo, hi] = std::minmax_element(steady->flux.begin(), steady->flux.end());
      for (int i = 0; i <= 200; ++i) r.curve_x.push_back(*lo + (*hi - *lo) * i / 200.0);
      r.curve_y.resize(r.curve_x.size());
      steady->global_slopes(block.data(), r.curve_x, r.curve_y.data());
    } else {
      sequence->predict(block.data(), fitted.data());
      std::size_t at = 0;
      for (std::size_t k = 1; k < sequence->data.frames(); ++k)
        for (std::size_t i = 0; i < sequence->data.r.size(); ++i, ++at) {
          r.x.push_back(double(at));
          r.y.push_back(sequence->data.frame(k)[i]);
          r.fitted.push_back(fitted[at]);
          r.residuals.push_back(r.y.back() - fitted[at]);
        }
      r.curve_x = r.x;
      r.curve_y = r.fitted;
    }
    fitting::finish(r, problem, block.data(), summary, m, block.size());
    // A parameter the data leave open (a critical slope far above every slope of the data, where
    // the law is its linear limit) is no result, even where the Jacobian keeps full rank.
    for (std::size_t k = 0; k < free_.size(); ++k)
      if (!(r.stddev[k] < 10 * std::abs(r.value[k])))
        throw Error(ErrorCategory::kRuntime, name + ": the data do not determine " + free_[k] + " (" + value_str(Value{r.value[k]}) +
                                                 " ± " + value_str(Value{r.stddev[k]}) + ": 1σ above ten times the value)\n  fix it in "
                                                 "[fits.law] and leave it out of free, or fit data that constrain it (for a critical "
                                                 "slope: slopes closer to it)");
    const std::string derivatives = curve && curve->exact() ? "exact (Ceres Jets through the law's formula)"
                                    : sequence_exact ? "the solver's forward sensitivities (Jets through the law's formula, its accepted steps held fixed)"
                                    : "central differences (relative step " + value_str(Value{diff.relative_step_size}) + ") of the " +
                                          (curve ? "law" : steady ? "steady flow" : "solver run") + " with each trial";
    r.summary = "law " + law.type() + ", free: " + options_.text("free") + "; derivatives: " + derivatives +
                (linear_starts.empty() ? "" : "; started at the linear least-squares value: " + join(linear_starts)) + "; " + r.summary;
    r.extras.emplace_back("vibration_velocity_m_per_s", v);
    // What an iteration costs: one evaluation of the law with its Jacobian, or 1 + 2N of the law
    // (of the solver, for profiles) where it is differenced.
    r.extras.emplace_back("seconds_per_iteration",
                          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() / std::max(1, r.iterations));
    return r;
  }

  // The (flux, slope) pairs of steady flows (columns flux and slope, optional sigma).
  std::unique_ptr<SteadySlopeModel> steady_problem(const DataTable& table, double v, const ParameterSet& law) const {
    const std::string name = "law (" + law.type() + ")";
    auto c = std::make_unique<SteadySlopeModel>(SteadySlopeModel{.registry = registry_, .law = law, .free = free_, .v_vib = v,
                                                                  .length = options_.si("length"), .outlet = options_.si("outlet_height")});
    const auto& flux = table.column("flux", name);
    const auto& slope = table.column("slope", name);
    const std::vector<double>* sigma = table.columns.count("sigma") ? &table.columns.at("sigma") : nullptr;
    const bool drop = options_.text("missing") == "drop";
    for (std::size_t i = 0; i < flux.size(); ++i) {
      if (!(flux[i] > 0) || !std::isfinite(flux[i]) || !std::isfinite(slope[i]) || (sigma && !((*sigma)[i] > 0))) {
        if (drop) continue;
        throw_located(Location{}, name + ": row " + std::to_string(i) + " has no usable value (a positive flux, a slope, or sigma)",
                      {"set missing = \"drop\" to leave such rows out"}, ErrorCategory::kUsage);
      }
      c->flux.push_back(flux[i]);
      c->slope.push_back(slope[i]);
      c->inv_sigma.push_back(sigma ? 1.0 / (*sigma)[i] : 1.0);
    }
    if (c->slope.empty()) throw_located(Location{}, name + ": no data points to fit", {}, ErrorCategory::kUsage);
    return c;
  }

  // The analysis table's points: slope, height (where the law depends on it) and q or v̄.
  std::unique_ptr<CurveModel> curve_problem(const DataTable& table, double v, const ParameterSet& law) const {
    const std::string name = "law (" + law.type() + ")";
    auto c = std::make_unique<CurveModel>(CurveModel{.registry = registry_, .law = law, .free = free_,
                                                      .model = registry_.create<TransportModel>(law, 1)});
    const TransportModel* probe = c->model.get();
    // Does q depend on h other than through a factor h (NDT family), and is v̄ or q the data?
    const double q1 = probe->flux(1e-3, 0.1, v), q2 = probe->flux(2e-3, 0.1, v);
    const bool proportional = std::abs(q2 - 2 * q1) <= 1e-12 * std::abs(q2), independent = std::abs(q2 - q1) <= 1e-12 * std::abs(q2);
    std::string form = options_.text("data");
    if (form == "auto") form = probe->depth_weighted() ? "mean_velocity" : "flux";
    const bool mean_velocity = form == "mean_velocity";
    const bool needs_height = mean_velocity ? !proportional : !independent;
    const auto& slope = table.column("slope", name);
    const auto& y = table.column(mean_velocity ? "mean_velocity" : "flux", name);
    const std::vector<double>* height = table.columns.count("height") ? &table.columns.at("height") : nullptr;
    if (needs_height && !height)
      throw_located(Location{}, name + ": the law's " + form + " depends on the layer depth h, and the data have no 'height' column", {},
                    ErrorCategory::kUsage);
    const std::vector<double>* sigma = table.columns.count("sigma") ? &table.columns.at("sigma") : nullptr;
    c->mean_velocity = mean_velocity;
    c->needs_height = needs_height;
    c->v_vib = v;
    c->map = ParameterMap::of(*probe, law, free_);
    const bool drop = options_.text("missing") == "drop";
    for (std::size_t i = 0; i < slope.size(); ++i) {
      const double h = needs_height ? (*height)[i] : 1e-3;  // a law without a depth dependence of its own: any h
      const double s = std::abs(slope[i]);
      if (!std::isfinite(s) || !std::isfinite(y[i]) || !(h > 0) || (sigma && !((*sigma)[i] > 0))) {
        if (drop) continue;
        throw_located(Location{}, name + ": row " + std::to_string(i) + " has no usable value (slope, height, " + form + " or sigma)",
                      {"set missing = \"drop\" to leave such rows out"}, ErrorCategory::kUsage);
      }
      c->slope.push_back(s);
      c->height.push_back(h);
      c->y.push_back(y[i]);
      c->inv_sigma.push_back(sigma ? 1.0 / (*sigma)[i] : 1.0);
      c->steepest = std::max(c->steepest, s);
    }
    if (c->y.empty()) throw_located(Location{}, name + ": no data points to fit", {}, ErrorCategory::kUsage);
    return c;
  }

  ParameterSet options_;
  const Registry& registry_;
  ParameterSet law_;
  std::vector<std::string> free_;
};

}  // namespace

VIBROHEAP_PLUGIN(fitting_model, law) {
  Schema s;
  s.plugin("law", PluginKind::kTransportLaw, "the transport law to fit, with every parameter that stays fixed (a [fits.law] table "
                                             "as in a study's [[laws]])").default_plugin = "ndt";
  s.text("free", "the law's parameters to fit, by name (e.g. [\"diffusivity\", \"critical_slope\"]); every other keeps the law's value")
      .defaults(std::string("efficiency")).names_list();
  s.choice("data", {"auto", "mean_velocity", "flux", "profiles", "steady_slope"},
           "what is fitted: the analysis's v̄ or q at each point's slope and depth (auto: v̄ for depth-weighted laws, q otherwise), "
           "the profile sequence itself through the continuum solver, or the global slope S(q) of steady planar heap flows "
           "(a table with columns flux, slope: §6.2, fig 6.4)")
      .defaults(std::string("auto"));
  s.real("length", "mm", "steady_slope: L, the channel from the feed to the outlet (§6.2: 600 mm)").defaults(600.0).greater_than(0);
  s.real("outlet_height", "mm", "steady_slope: h_b, the layer at the outlet (the thesis: 0)").defaults(0.0).at_least(0);
  s.real("vibration_velocity", "mm/s", "v_vib of the data; follows the study's excitation, typed only for data without one (a lab CSV)")
      .defaults(fitting::kStandardVibrationVelocity).greater_than(0).follow("vibration_velocity", true);
  s.choice("missing", {"error", "drop"}, "rows without a value (NaN): an error, or left out").defaults(std::string("error"));
  s.real("relative_step", "1", "relative step of the central differences (unset: 1e-6 for a curve, 1e-4 through the solver)")
      .unset_by_default().greater_than(0);
  s.integer("max_iterations", "1", "Levenberg–Marquardt iterations at most; reaching it is a failed fit").defaults(std::int64_t{100}).at_least(1);
  s.real("max_seconds", "s", "wall time the fit may take at most; reaching it is a failed fit (exit 4)").defaults(600.0).greater_than(0);
  add_continuum_grid(s, {.edge_height = 1.0, .rtol = 1e-10, .atol = 1e-11, .fluidisation_threshold = 0.0, .grid = false});
  registry.add<FittingModel>(
      PluginInfo{.name = "law",
                 .summary = "any registered transport law, any of its parameters: fitted to v̄ or q at each point's (S, h), or to "
                            "the profile sequence through the continuum solver",
                 .doc = "The law of [fits.law] with the parameters named in `free` fitted, every other kept; start values, bounds and\n"
                        "units from the law's schema. data = mean_velocity/flux: y = q(h, S)/h or q(h, S) at each analysed point;\n"
                        "data = profiles: the continuum solver from the first profile against every later one; data = steady_slope:\n"
                        "the global slope S(q) of the law's steady planar flow (SteadyLawFlow) against (flux, slope) pairs. Derivatives:\n"
                        "exact (Ceres Jets through the law's formula) for the curve, the solver's forward sensitivities for profiles;\n"
                        "central differences for steady flows and for a law without a parameter list.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<FittingModel>([](const ParameterSet& p, const PluginContext& ctx) -> std::unique_ptr<FittingModel> {
        const ParameterSet& law = p.plugin("law");
        Diagnostics problems;
        const auto names = split_names(p.text("free"));
        if (names.empty()) problems.add(value_problem(p, "free", "names no parameter: give the law's parameters to fit"));
        std::vector<std::string> reals;
        for (const auto& [key, value] : law.values())
          if (std::holds_alternative<double>(value) && key != "singular_margin") reals.push_back(key);
        for (const auto& n : names)
          if (std::find(reals.begin(), reals.end(), n) == reals.end()) {
            std::string message = "'" + n + "' is not a number parameter of the transport law '" + law.type() + "'";
            if (auto hint = did_you_mean(n, reals); !hint.empty()) message += "; " + hint;
            problems.add(value_problem(p, "free", message + " (its parameters: " + join(reals) + ")"));
          }
        if (!problems.empty()) throw ConfigError(problems);
        return std::make_unique<LawFit>(p, ctx.registry);
      }));
}

}  // namespace vibroheap
