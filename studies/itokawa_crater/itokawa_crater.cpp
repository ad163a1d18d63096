// itokawa_crater — thesis §6.4: how large a crater does the seismic shaking of one impact erase?
// The impact model (6.20)–(6.22) gives v_vib(t) and T_seis; the order-of-magnitude mass balance
// (6.24) gives D_cra ~ c V_seis μ⁻² |∇H| T_seis; and the NDT continuum solver relaxes an actual
// bowl-and-rim crater under the decaying shaking until Γ falls below Γ_c, for a sweep of impactors.

#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstdio>

#include "ndt.hpp"
#include "seismic_decay.hpp"
#include "vibroheap/continuum/initial_profile.hpp"
#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

struct CraterRun {
  std::vector<double> times, depth;  // floor depth below the far-field level [m]
  ProfileSequence profiles;
  double remaining = 1;              // final depth / initial depth
};

class ItokawaCrater final : public Study {
 public:
  ItokawaCrater(const ParameterSet& p, const Registry& registry, std::uint64_t seed) : p_(p), registry_(registry), seed_(seed) {}

  // Relaxes a crater of diameter D under the given shaking until Γ < Γ_c; `save` adds profiles.
  CraterRun relax(const Excitation& shaking, double diameter, double duration, bool save) const {
    const double depth = p_.real("depth_ratio") * diameter, level = 2 * depth + 1e-3 * diameter;
    const TransportOperator<Ndt> ndt(Ndt{p_.real("efficiency"), p_.real("friction")}, 1e-3);
    // Not the study keys of add_continuum_grid: R and the absolute tolerance scale with each crater,
    // which the erasure sweep bisects from micrometres to kilometres.
    ContinuumSetup s;
    s.geometry = Geometry::kAxisymmetric;
    s.radius = 1.5 * diameter;  // the rim and its apron, with a closed outer wall
    s.cells = static_cast<int>(p_.integer("cells"));
    s.edge = EdgeCondition::kWall;
    s.gamma_c = p_.real("fluidisation_threshold");
    s.rtol = 1e-6;
    s.atol = 1e-9 * diameter;
    ContinuumSolver solver(s, ndt, shaking);
    // Bowl + rim (the `crater` initial profile), rim height and width from the depth; the values
    // carry their unit, so the plugin reads them in SI whatever its schema's unit.
    ParameterSet crater(PluginKind::kInitialProfile, "crater", "initial");
    crater.set("level", Value{level}, {}, "m");
    crater.set("diameter", Value{diameter}, {}, "m");
    crater.set("depth", Value{depth}, {}, "m");
    crater.set("rim_height", Value{0.25 * depth}, {}, "m");
    crater.set("rim_width", Value{0.1 * diameter}, {}, "m");
    const auto shape = registry_.create<InitialProfile>(crater, seed_);
    std::vector<double> h(solver.centres().size());
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = shape->height(solver.centres()[i], {s.radius, 0});
    CraterRun run;
    run.profiles = {.geometry = Geometry::kAxisymmetric, .r = solver.centres(), .times = {}, .h = {}};
    auto floor_depth = [&] { return h.back() - h.front(); };
    const double initial = floor_depth();
    double t = 0;
    const int samples = 60;
    for (int k = 0; k <= samples; ++k) {
      const double tk = duration * std::pow(double(k) / samples, 2.0);  // denser early, when it moves most
      solver.advance(h, t, tk);
      run.times.push_back(tk);
      run.depth.push_back(floor_depth());
      if (save && k % 10 == 0) run.profiles.add_frame(tk, h);
    }
    run.remaining = floor_depth() / initial;
    return run;
  }

  void run(RunContext& ctx) override {
    const ParameterSet& e = p_.plugin("excitation");
    const double mu = p_.real("friction"), c = p_.real("efficiency"), slope = p_.real("typical_slope");
    const auto shaking = registry_.create<Excitation>(e, seed_);
    const double gamma_c = p_.real("fluidisation_threshold");
    const double v0 = shaking->vibration_velocity(0.0), f = shaking->max_frequency();
    const double t_seis = e.real("quality_factor") / (2 * kPi * f);
    const double duration = t_seis * std::log(shaking->gamma(0.0) / gamma_c);  // until Γ = Γ_c
    const double typical = p_.real("typical_velocity");
    auto estimate = [&](double v) { return c * v / (mu * mu) * slope * t_seis; };  // (6.24)
    std::printf("impactor %.3g m: v_vib(0) = %.3g m/s (6.22: 5.7e-2 for 4 m), Γ(0) = %.3g, T_seis = Q/(2πf) = %.3g s, "
                "Γ < Γ_c = %g after %.3g s\n",
                e.real("impactor_diameter"), v0, shaking->gamma(0.0), t_seis, gamma_c, duration);
    std::printf("(6.24) D_cra ~ c V_seis |∇H| T_seis / μ² = %.2g m with V_seis = %.0e m/s (thesis: ~1e-3 m), %.2g m with "
                "V_seis = v_vib(0)\n",
                estimate(typical), typical, estimate(v0));
    ctx.summarize("vibration_velocity_at_0", v0, std::nan(""), "m/s", 5.7e-2, "v_vib(0) of the impact's shaking (6.20–6.22)");
    ctx.summarize("seismic_duration", t_seis, std::nan(""), "s", 10.0, "T_seis = Q/(2πf) (thesis: ~10 s)");
    ctx.summarize("gamma_at_0", shaking->gamma(0.0), std::nan(""), "1", std::nan(""), "Γ(0) of the shaking");
    ctx.summarize("shaking_until", duration, std::nan(""), "s", std::nan(""), "time until Γ falls below Γ_c");
    ctx.summarize("erased_diameter_6_24_typical_velocity", estimate(typical), std::nan(""), "m", 1e-3,
                  "(6.24) D_cra with V_seis = typical_velocity (thesis: ~1e-3 m)");
    ctx.summarize("erased_diameter_6_24_peak_velocity", estimate(v0), std::nan(""), "m", std::nan(""), "(6.24) D_cra with V_seis = v_vib(0)");
    ctx.out.set_attribute("/analysis/seismic", "vibration_velocity_at_0", v0);
    ctx.out.set_attribute("/analysis/seismic", "gamma_at_0", shaking->gamma(0.0));
    ctx.out.set_attribute("/analysis/seismic", "seismic_duration", t_seis);
    ctx.out.set_attribute("/analysis/seismic", "shaking_until", duration);
    ctx.out.set_attribute("/analysis/seismic", "erased_diameter_6_24_typical_velocity", estimate(typical));
    ctx.out.set_attribute("/analysis/seismic", "erased_diameter_6_24_peak_velocity", estimate(v0));

    // The reference crater relaxing under this impact's shaking.
    const double diameter = p_.real("crater_diameter");
    const CraterRun ref = relax(*shaking, diameter, duration, true);
    ctx.publish_profiles("h", ref.profiles);
    ctx.out.write_series("/observables/crater_depth", ref.times, ref.depth, "m");
    std::vector<double> v;
    for (double t : ref.times) v.push_back(shaking->vibration_velocity(t));
    ctx.out.write_series("/observables/vibration_velocity", ref.times, v, "m/s");
    ctx.summarize("reference_crater_remaining_depth", ref.remaining, std::nan(""), "1", std::nan(""),
                  "depth fraction the reference crater keeps after the shaking");
    std::printf("a %.3g m crater (depth/diameter %.2g) keeps %.1f %% of its depth after the shaking\n", diameter,
                p_.real("depth_ratio"), 100 * ref.remaining);

    // Largest crater one impact erases (depth below erased_fraction of the initial), per impactor:
    // the root in x = ln D of remaining(D) − erased_fraction, which falls with D (the NDT law is
    // scale-free), by Boost.Math's bracketing TOMS 748 to 0.2 % in D (bisection took ~10 runs to 2 %).
    std::vector<double> impactors = p_.reals("impactor_diameters"), largest, estimates;
    for (double d_imp : impactors) {
      ParameterSet each = e;
      each.set("impactor_diameter", Value{d_imp});
      const auto s = registry_.create<Excitation>(each, seed_);
      const double until = t_seis * std::log(s->gamma(0.0) / gamma_c);
      const double erased = p_.real("erased_fraction");
      auto excess = [&](double x) { return relax(*s, std::exp(x), until, false).remaining - erased; };
      const double lo = std::log(1e-6), hi = std::log(1e3);  // [ln m]: a micrometre crater is erased, a kilometre one not
      const double f_lo = excess(lo), f_hi = excess(hi);
      if (!(f_lo <= 0 && f_hi > 0))
        throw Error(ErrorCategory::kRuntime, "itokawa_crater: impactor " + exact_number_str(d_imp) + " m: the largest erased crater lies "
                                             "outside 1 µm – 1 km (a " + std::string(f_lo > 0 ? "1 µm crater keeps" : "1 km crater loses") +
                                             " its depth), so it cannot be bracketed");
      std::uintmax_t evaluations = 40;
      const auto bracket = boost::math::tools::toms748_solve(
          excess, lo, hi, f_lo, f_hi, [](double a, double b) { return std::abs(b - a) < 2e-3; }, evaluations);
      largest.push_back(std::exp(0.5 * (bracket.first + bracket.second)));
      estimates.push_back(estimate(typical * s->vibration_velocity(0.0) / v0));
      ctx.summarize("largest_erased_diameter/impactor=" + exact_number_str(d_imp) + "m", largest.back(), std::nan(""), "m", std::nan(""),
                    "largest crater one impact erases (depth below erased_fraction), continuum NDT run");
      std::printf("impactor %6.3g m: largest crater erased %.3g m (continuum), (6.24) estimate %.2g m\n", d_imp, largest.back(),
                  estimates.back());
      throw_if_interrupted();
    }
    ctx.out.write("/analysis/erasure/impactor_diameter", std::span<const double>(impactors), "m");
    ctx.out.write("/analysis/erasure/largest_erased_diameter", std::span<const double>(largest), "m");
    ctx.out.write("/analysis/erasure/estimate_6_24", std::span<const double>(estimates), "m");
    ctx.out.set_attribute("/analysis/erasure", "erased_when",
                          std::string("floor depth after the shaking <= erased_fraction of the initial depth"));

    ctx.figures.push_back(Figure{
        .name = "crater_relaxation",
        .title = "Crater relaxation under impact-induced shaking (thesis §6.4)",
        .panels = {Panel{.xlabel = "", .ylabel = "v_vib [m/s]",
                         .series = {{.x = "/observables/vibration_velocity/time", .y = "/observables/vibration_velocity/value",
                                     .label = "v_vib(t), (6.21)"}},
                         .logy = true},
                   Panel{.xlabel = "t [s]", .ylabel = "crater depth [mm]",
                         .series = {{.x = "/observables/crater_depth/time", .y = "/observables/crater_depth/value",
                                     .label = "floor below the far field", .y_scale = 1e3}}}},
        .share_x = true});
    ctx.figures.push_back(Figure{
        .name = "erased_crater_sweep",
        .title = "Largest crater erased by one impact",
        .panels = {Panel{.xlabel = "impactor diameter [m]", .ylabel = "crater diameter [m]",
                         .series = {{.x = "/analysis/erasure/impactor_diameter", .y = "/analysis/erasure/largest_erased_diameter",
                                     .label = "continuum NDT run", .style = "points"},
                                    {.x = "/analysis/erasure/impactor_diameter", .y = "/analysis/erasure/estimate_6_24",
                                     .label = "(6.24) with V_seis scaled from 1e-2 m/s", .style = "dashed"}},
                         .logx = true,
                         .logy = true}}});
  }

 private:
  ParameterSet p_;
  const Registry& registry_;
  std::uint64_t seed_;
};

}  // namespace

VIBROHEAP_PLUGIN(study, itokawa_crater) {
  Schema s = study_schema();
  s.plugin("excitation", PluginKind::kExcitation, "the seismic shaking (its impactor_diameter is the reference impact)")
      .default_plugin = "seismic_decay";
  s.real("efficiency", "1", "c of the NDT law (size-independent, §5.4)").defaults(0.068).greater_than(0);
  s.real("friction", "1", "μ = tan 35° on Itokawa (Fujiwara et al. 2006)").defaults(0.7002075382097097).greater_than(0);
  s.real("typical_slope", "1", "|∇H| ~ H/D of (6.24)").defaults(0.1).greater_than(0);
  s.real("typical_velocity", "m/s", "V_seis of (6.24) for the reference impact (thesis: ~1e-2)").defaults(1e-2).greater_than(0);
  s.real("crater_diameter", "m", "diameter of the crater relaxed under the reference impact").defaults(0.1).greater_than(0);
  s.real("depth_ratio", "1", "crater depth/diameter (fresh craters ≈ 0.1)").defaults(0.1).greater_than(0).less_than(0.5);
  s.real("erased_fraction", "1", "a crater counts as erased when its depth falls below this fraction").defaults(0.1)
      .greater_than(0).less_than(1);
  s.reals("impactor_diameters", "m", "impactors of the sweep").defaults(std::vector<double>{1, 2, 4, 8, 16}).greater_than(0);
  s.integer("cells", "1", "radial cells of each crater run").defaults(std::int64_t{120}).at_least(10);
  s.real("fluidisation_threshold", "1", "Γ_c: the shaking stops moving regolith below it").defaults(1.0).greater_than(0);
  registry.add<Study>(
      PluginInfo{.name = "itokawa_crater",
                 .summary = "§6.4: v_vib(t) and T_seis of an impact on Itokawa, (6.24), and NDT crater relaxation under it",
                 .doc = "Reports v_vib(0) (6.22), T_seis = Q/(2πf), and (6.24) D_cra ~ c V_seis μ⁻²|∇H| T_seis; relaxes a bowl+rim\n"
                        "crater (depth/diameter 0.1) with the NDT law under the decaying shaking until Γ < Γ_c; finds, per impactor\n"
                        "of the sweep, the largest crater whose depth falls below erased_fraction. Writes /analysis/seismic,\n"
                        "/observables/{crater_depth, vibration_velocity}, /profiles/h, /analysis/erasure and two figures.",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check =
                     [](const ParameterSet& p, Diagnostics& out) {
                       if (p.plugin("excitation").type() != "seismic_decay")
                         out.add(value_problem(p, "excitation", "must be a seismic_decay excitation (the impact model)"));
                     }},
      Factory<Study>([](const ParameterSet& p, const PluginContext& ctx) {
        return std::make_unique<ItokawaCrater>(p, ctx.registry, ctx.seed);
      }));
}

}  // namespace vibroheap
