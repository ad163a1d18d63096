// fitting_model random_walk — the energy-balance random walk (thesis §6.3, (6.10)–(6.19)) fitted to
// mean-velocity data: c (and optionally μ) such that ⟨v̂⟩(S)·v_vib/(2π) matches v̄(S).
#include "model_helpers.hpp"
#include "vibroheap/continuum/random_walk.hpp"

namespace vibroheap {
namespace {

struct WalkCurve {
  RandomWalkSlice base;
  double v_vib;
  int transient, cycles;
  double operator()(const double* p, double slope) const {
    RandomWalkSlice s = base;
    s.efficiency = p[0];
    s.friction = p[1];
    s.slope = slope;
    return random_walk_mean_velocity(s, transient, cycles) * v_vib / (2 * 3.14159265358979323846);
  }
};

class RandomWalkFit final : public FittingModel {
 public:
  explicit RandomWalkFit(const ParameterSet& p) : options_(p) {}
  FitResult fit(const FitData& input) const override {
    using namespace fitting;
    const DataTable& data = input.require_table("random_walk");
    Problem pr = make_problem("random_walk", data, options_.text("x"), options_.text("y"), options_);
    const bool fix_mu = options_.flag("fix_friction");
    pr.parameters = {schema_parameter(options_, "efficiency"), schema_parameter(options_, "friction", fix_mu)};
    check_problem(pr, options_);
    const double smax = max_of(pr.x);
    bound_critical_slope(pr, 1, options_, "friction", "μ", "fix_friction");
    WalkCurve curve{RandomWalkSlice{.gamma = options_.real("gamma"),
                                    .random_omega = options_.text("omega") == "random",
                                    .seed = static_cast<std::uint64_t>(options_.integer("seed"))},
                    options_.si("vibration_velocity"), static_cast<int>(options_.integer("transient_cycles")),
                    static_cast<int>(options_.integer("cycles"))};
    FitResult r = solve<2, WalkCurve, Derivatives::kCentralDifferences>(pr, curve);
    // How far the walk's mean is from the NDT law (6.17) at the fitted parameters, smallest and
    // largest slope of the data; and the terminal velocities there.
    RandomWalkSlice at = curve.base;
    at.efficiency = r.value[0];
    at.friction = r.value[1];
    for (double s : {*std::min_element(pr.x.begin(), pr.x.end()), smax}) {
      at.slope = s;
      const double mean = random_walk_mean_velocity(at, curve.transient, curve.cycles);
      const std::string where = s == smax ? "at_max_slope" : "at_min_slope";
      r.extras.emplace_back("mean_over_ndt_" + where, mean / at.ndt_mean());
      r.extras.emplace_back("terminal_plus_" + where, at.terminal_plus());
      r.extras.emplace_back("terminal_minus_" + where, at.terminal_minus());
    }
    return r;
  }

 private:
  ParameterSet options_;
};

}  // namespace

using fitting::kStandardVibrationVelocity;

VIBROHEAP_PLUGIN(fitting_model, random_walk) {
  Schema s;
  s.real("efficiency", "1", "c: start value").defaults(0.068).greater_than(0);
  s.real("friction", "1", "μ: the fixed value, or the start value when free").defaults(0.45).greater_than(0);
  s.flag("fix_friction", "keep μ fixed").defaults(true);
  s.real("gamma", "1", "Γ of the vibration (the slice's inertia enters as Γ/(2π)²)").defaults(6.0).greater_than(0);
  s.real("vibration_velocity", "mm/s", "v_vib = A·2πf, to turn v̂ into v = v̂·v_vib/(2π); follows the study's excitation, typed only for data without one (a lab CSV)").defaults(kStandardVibrationVelocity).greater_than(0).follow("vibration_velocity", true);
  s.choice("omega", {"alternating", "random"}, "Ω(T̂_c): +1, −1 by turns every cycle (6.16), or seeded random ±1")
      .defaults(std::string("alternating"));
  s.integer("seed", "1", "seed of the random Ω").defaults(std::int64_t{1}).at_least(0);
  s.integer("transient_cycles", "1", "cycles discarded before averaging").defaults(std::int64_t{20}).at_least(0);
  s.integer("cycles", "1", "cycles averaged for ⟨v̂⟩").defaults(std::int64_t{100}).at_least(1);
  s.text("x", "data column of slopes").defaults(std::string("slope"));
  s.text("y", "data column of mean velocities [m/s]").defaults(std::string("mean_velocity"));
  fitting::add_common_options(s);
  fitting::add_fitting_model<RandomWalkFit>(
      registry,
      PluginInfo{.name = "random_walk",
                 .summary = "the energy-balance random walk (6.15) fitted to v̄(S): c (and μ) of a slice driven by ±2πc kicks",
                 .doc = "(Γ/(2π)²) dÊ/dt̂ = Ω·2πc − (μ − S sgn v̂)v̂, Ê = sgn(v̂)v̂²/2, Ω = ±1 per cycle (thesis 6.15–6.16).\n"
                        "⟨v̂⟩ over `cycles` after `transient_cycles` is compared with v̄·2π/v_vib; derivatives by central\n"
                        "differences. Reports ⟨v̂⟩/NDT (6.17) and v̂± (6.18)–(6.19) at the data's smallest and largest slope.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)});
}

}  // namespace vibroheap
