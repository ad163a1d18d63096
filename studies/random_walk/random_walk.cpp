// random_walk — thesis fig 6.6: the energy-balance random walk (6.15) of a granular slice, v̂(t̂)
// for one slope at several Γ and for one Γ at several slopes, against the NDT mean (6.17) and the
// terminal velocities (6.18)–(6.19); the time to reach 0.9 v̂₊ per slope, integrated and closed-form.

#include <cmath>
#include <cstdio>

#include "vibroheap/continuum/random_walk.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class RandomWalkStudy final : public Study {
 public:
  explicit RandomWalkStudy(const ParameterSet& p) : p_(p) {}

  void run(RunContext& ctx) override {
    const int cycles = static_cast<int>(p_.integer("cycles"));
    const bool random = p_.text("omega") == "random";
    const auto& gammas = p_.reals("gammas");
    const auto& slopes = p_.reals("slopes");
    RandomWalkSlice base{.efficiency = p_.real("efficiency"), .friction = p_.real("friction"), .random_omega = random,
                         .seed = ctx.seed, .steps_per_cycle = static_cast<int>(p_.integer("steps_per_cycle"))};
    std::vector<double> t;
    for (int k = 0; k <= cycles * base.steps_per_cycle; ++k) t.push_back(double(k) / base.steps_per_cycle);
    const int transient = static_cast<int>(p_.integer("transient_cycles"));

    Figure fig{.name = "random_walk", .title = std::string("Energy-balance random walk (thesis fig 6.6), Ω ") +
                                                   (random ? "seeded random" : "alternating"),
               .panels = {Panel{.title = "(a) |∇h| = " + value_str(Value{p_.real("slope")}) + ", Γ varied",
                                .xlabel = "", .ylabel = "v̂"},
                          Panel{.title = "(b) Γ = " + value_str(Value{p_.real("gamma")}) + ", |∇h| varied", .xlabel = "t̂ = f t",
                                .ylabel = "v̂"}},
               .share_x = true};
    static const char* const kColours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02"};
    auto add_case = [&](const RandomWalkSlice& s, const std::string& name, std::size_t panel, std::size_t colour) {
      const std::string g = "/observables/random_walk/" + name;
      ctx.out.write_series(g, t, random_walk_velocity(s, cycles), "1");
      const double mean = random_walk_mean_velocity(s, transient, cycles - transient);
      ctx.out.set_attribute(g, "gamma", s.gamma);
      ctx.out.set_attribute(g, "slope", s.slope);
      ctx.out.set_attribute(g, "mean_velocity", mean);
      ctx.out.set_attribute(g, "ndt_mean", s.ndt_mean());
      ctx.out.set_attribute(g, "terminal_plus", s.terminal_plus());
      ctx.out.set_attribute(g, "terminal_minus", s.terminal_minus());
      std::vector<double> flat(t.size(), s.ndt_mean());
      ctx.out.write_series(g + "/ndt_mean", t, flat, "1");
      const char* c = kColours[colour % 6];
      char label[96];
      std::snprintf(label, sizeof label, "Γ = %g, |∇h| = %g: ⟨v̂⟩ = %.3f (NDT %.3f)", s.gamma, s.slope, mean, s.ndt_mean());
      fig.panels[panel].series.push_back({.x = g + "/time", .y = g + "/value", .label = label, .color = c});
      fig.panels[panel].series.push_back({.x = g + "/ndt_mean/time", .y = g + "/ndt_mean/value", .label = "",
                                          .style = "dashed", .color = c});
      char what[96];
      std::snprintf(what, sizeof what, "⟨v̂⟩/NDT mean (6.17) at Γ = %g, |∇h| = %g%s", s.gamma, s.slope, s.random_omega ? ", random Ω" : "");
      ctx.summarize(name + "/mean_over_ndt", mean / s.ndt_mean(), std::nan(""), "1", std::nan(""), what);
      std::printf("Γ = %4g, |∇h| = %.2f: ⟨v̂⟩ = %.4f, NDT (6.17) %.4f (ratio %.3f), v̂± = %+.4f / %+.4f\n", s.gamma, s.slope,
                  mean, s.ndt_mean(), mean / s.ndt_mean(), s.terminal_plus(), s.terminal_minus());
    };
    for (std::size_t k = 0; k < gammas.size(); ++k) {
      RandomWalkSlice s = base;
      s.gamma = gammas[k];
      s.slope = p_.real("slope");
      add_case(s, "a" + std::to_string(k), 0, k);
    }
    std::vector<double> closed, integrated;
    for (std::size_t k = 0; k < slopes.size(); ++k) {
      RandomWalkSlice s = base;
      s.gamma = p_.real("gamma");
      s.slope = slopes[k];
      add_case(s, "b" + std::to_string(k), 1, k);
      RandomWalkSlice rise = s;
      rise.random_omega = false;
      closed.push_back(rise.rise_time_closed_form());
      integrated.push_back(random_walk_rise_time(rise));
      // The thesis quotes the rise times at Γ = 6 for |∇h| = 0.1–0.4 (§6.3): 0.72, 1.4, 4.0, 35.
      const double quoted[] = {0.72, 1.4, 4.0, 35.0};
      const int index = int(std::lround(s.slope * 10)) - 1;
      const bool thesis = s.gamma == 6 && std::abs(s.slope * 10 - std::round(s.slope * 10)) < 1e-9 && index >= 0 && index < 4;
      char what[96];
      std::snprintf(what, sizeof what, "time from rest to 0.9 v̂₊ at Γ = %g, |∇h| = %g (integrated)", s.gamma, s.slope);
      ctx.summarize("b" + std::to_string(k) + "/rise_time", integrated.back(), std::nan(""), "1", thesis ? quoted[index] : std::nan(""), what);
      std::printf("  time from rest to 0.9 v̂₊ at |∇h| = %.2f: %.4f integrated, %.4f closed form\n", s.slope, integrated.back(),
                  closed.back());
    }
    ctx.out.write("/analysis/rise_time/slope", std::span<const double>(slopes), "1");
    ctx.out.write("/analysis/rise_time/integrated", std::span<const double>(integrated), "1");
    ctx.out.write("/analysis/rise_time/closed_form", std::span<const double>(closed), "1");
    ctx.out.set_attribute("/analysis/rise_time", "definition",
                          std::string("t̂ from v̂ = 0 to 0.9 v̂₊ with Ω = +1 held; closed form (Γ/(2π)²)(2πc/(μ−S)²)(ln 10 − 0.9)"));
    ctx.figures.push_back(std::move(fig));
  }

 private:
  ParameterSet p_;
};

}  // namespace

VIBROHEAP_PLUGIN(study, random_walk) {
  Schema s = study_schema();
  s.real("efficiency", "1", "c").defaults(0.068).greater_than(0);
  s.real("friction", "1", "μ").defaults(0.45).greater_than(0);
  s.real("slope", "1", "|∇h| of panel (a)").defaults(0.2).at_least(0);
  s.reals("gammas", "1", "Γ values of panel (a)").defaults(std::vector<double>{2, 4, 6, 10}).greater_than(0);
  s.real("gamma", "1", "Γ of panel (b)").defaults(6.0).greater_than(0);
  s.reals("slopes", "1", "|∇h| values of panel (b)").defaults(std::vector<double>{0.1, 0.2, 0.3, 0.4}).at_least(0);
  s.choice("omega", {"alternating", "random"}, "Ω(T̂_c = 1): alternating (6.16) or seeded random ±1 (from the study's seed)")
      .defaults(std::string("alternating"));
  s.integer("cycles", "1", "vibration cycles integrated").defaults(std::int64_t{40}).at_least(2);
  s.integer("transient_cycles", "1", "cycles left out of ⟨v̂⟩").defaults(std::int64_t{10}).at_least(0);
  s.integer("steps_per_cycle", "1", "samples of v̂ per cycle in the velocity traces (the integration is adaptive, tolerance 1e-10)").defaults(std::int64_t{400}).at_least(10);
  registry.add<Study>(
      PluginInfo{.name = "random_walk",
                 .summary = "fig 6.6: the energy-balance random walk v̂(t̂) vs the NDT mean, and the time to 0.9 v̂₊",
                 .doc = "Integrates (6.15) for panel (a) (one slope, several Γ) and panel (b) (one Γ, several slopes).\n"
                        "Writes /observables/random_walk/<case>/{time,value} with ⟨v̂⟩, the NDT mean (6.17) and v̂± (6.18)–(6.19)\n"
                        "as attributes, /analysis/rise_time/{slope,integrated,closed_form}, and figures/random_walk.png.",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check =
                     [](const ParameterSet& p, Diagnostics& out) {
                       if (p.integer("transient_cycles") >= p.integer("cycles"))
                         out.add(value_problem(p, "transient_cycles", "must be less than cycles"));
                       for (double s : p.reals("slopes"))
                         if (s >= p.real("friction"))
                           out.add(value_problem(p, "slopes", "every slope must be below friction μ: v̂₊ = 2πc/(μ − S)", ErrorCategory::kPhysics));
                     }},
      Factory<Study>([](const ParameterSet& p, const PluginContext&) { return std::make_unique<RandomWalkStudy>(p); }));
}

}  // namespace vibroheap
