// roering_vs_ndt — thesis §6.2, fig 6.4: a steady heap flow fed at q, the analytic NDT profile
// (6.9) against the time-dependent solver run to steady state, the shear band (5.6), and the global
// slope S(q) over a range of q fitted by both Roering1999 (K_d, S_c) and NDT (c, μ) side by side.

#include <cmath>
#include <cstdio>

#include "roering1999.hpp"  // transport_laws/
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/continuum/setup.hpp"
#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/continuum/steady_profile.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/fitting/fitting_model.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class RoeringVsNdt final : public Study {
 public:
  RoeringVsNdt(const ParameterSet& p, const Registry& registry, std::unique_ptr<Excitation> excitation,
               std::unique_ptr<TransportModel> law)
      : p_(p), registry_(registry), excitation_(std::move(excitation)), law_(std::move(law)) {}

  // Steady state of the planar heap fed with q at x = 0 (time-dependent solver, from a wedge).
  std::vector<double> steady(double q, double dr, std::vector<double>* x = nullptr) const {
    ContinuumSetup s = continuum_grid(p_);
    s.cells = static_cast<int>(std::lround(s.radius / dr));  // dr and dr/2 for the Richardson estimate
    s.influx = q;
    ContinuumSolver solver(s, *law_, *excitation_);
    std::vector<double> h(solver.centres().size());
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = s.edge_height + 0.2 * (s.radius - solver.centres()[i]);
    double t = 0;
    std::vector<double> rate(h.size());
    // Until inflow and outflow balance to 1e-7 of q: many diffusion times R²/(K h). (Far beyond
    // that, the error estimate of ever longer steps is round-off, not the solution's change.)
    bool balanced = false;
    for (double t_end = 1e3; t_end <= 1.1e6 && !balanced; t_end *= 2) {
      solver.advance(h, t, t_end);
      balanced = std::abs(solver.rhs(t, h, rate, false)) < 1e-7 * q;
    }
    if (!balanced)
      throw Error(ErrorCategory::kRuntime, "roering_vs_ndt: no steady state for q = " + value_str(Value{q * 1e6}) +
                                               " mm²/s within 1e6 s");
    if (x) *x = solver.centres();
    return h;
  }

  void run(RunContext& ctx) override {
    const double v = excitation_->vibration_velocity(0.0), R = p_.si("radius");
    const double hb = p_.si("edge_height"), q0 = p_.si("flux"), dr = p_.si("cell_size");
    const ParameterSet& law = p_.plugins("laws").front();
    const bool ndt = law.type() == "ndt";
    // (a) The steady profile at q0: analytic (our outlet condition h(R) = h_b, and the thesis's
    // h(R) = 0) and the time-dependent solver at dr and dr/2 (its Richardson error estimate).
    std::vector<double> x, x_fine;
    const std::vector<double> h = steady(q0, dr, &x), h_fine = steady(q0, dr / 2, &x_fine);
    std::vector<double> analytic, thesis, band_bottom, richardson(x.size());
    double worst = 0, estimate = 0;
    const double a = p_.real("shear_band");
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double fine = 0.5 * (h_fine[2 * i] + h_fine[2 * i + 1]);  // the two fine cells of cell i
      richardson[i] = (h[i] - fine) * 4.0 / 3.0;
      estimate = std::max(estimate, std::abs(richardson[i]));
      if (ndt) {
        const SteadyNdtFlow flow{q0, law.real("efficiency"), law.real("friction"), v, hb};
        analytic.push_back(flow.height(R - x[i]));
        thesis.push_back(SteadyNdtFlow{q0, law.real("efficiency"), law.real("friction"), v, 0.0}.height(R - x[i]));
        worst = std::max(worst, std::abs(h[i] - analytic.back()));
        // Shear band (5.6): h_s = a|∇h| h, at most the whole layer.
        band_bottom.push_back(analytic.back() * (1 - std::min(1.0, a * flow.slope(analytic.back()))));
      }
    }
    ctx.out.write("/analysis/steady/x", std::span<const double>(x), "m");
    ctx.out.write("/analysis/steady/h_solver", std::span<const double>(h), "m");
    ctx.out.write("/analysis/steady/solver_error_estimate", std::span<const double>(richardson), "m");
    if (ndt) {
      ctx.out.write("/analysis/steady/h_analytic", std::span<const double>(analytic), "m");
      ctx.out.write("/analysis/steady/h_thesis_outlet_zero", std::span<const double>(thesis), "m");
      ctx.out.write("/analysis/steady/shear_band_bottom", std::span<const double>(band_bottom), "m");
      ctx.out.set_attribute("/analysis/steady", "max_difference_solver_analytic", worst);
      ctx.summarize("steady/centre_height", h.front() * 1e3, std::nan(""), "mm", std::nan(""), "h(0) of the steady NDT heap, solver");
      ctx.summarize("steady/max_difference_solver_analytic", worst, std::nan(""), "m", std::nan(""), "max |solver − (6.9)| at the same outlet height");
      ctx.summarize("steady/solver_error_estimate", estimate, std::nan(""), "m", std::nan(""), "the solver's Richardson error estimate (dr vs dr/2)");
      std::printf("steady profile at q = %g mm²/s: h(0) = %.4g mm analytic, %.4g mm solver; max |solver − (6.9) with "
                  "h(R) = h_b| = %.2e m, the solver's own error estimate (Richardson, dr = %g mm) %.2e m\n",
                  q0 * 1e6, analytic.front() * 1e3, h.front() * 1e3, worst, dr * 1e3, estimate);
    }
    ctx.out.set_attribute("/analysis/steady", "solver_error_estimate_max", estimate);
    ctx.out.set_attribute("/analysis/steady", "flux", q0);
    ctx.out.set_attribute("/analysis/steady", "vibration_velocity", v);

    // (b) S(q) over the flux range: the data both laws are fitted to (from a CSV if given).
    DataTable data;
    if (p_.has("data")) {
      data = read_table_csv(p_.text("data"));
    } else {
      for (double q : p_.si_list("fluxes")) {
        const std::vector<double> hq = steady(q, dr);
        // h(0) from the centre cell: the centre face carries the feed, so h rises by q dr/(2D) there;
        // the half-cell extrapolation with the first two cells removes that O(dr) bias.
        const double h0 = hq[0] + 0.5 * (hq[0] - hq[1]);
        data.columns["flux"].push_back(q);
        data.columns["slope"].push_back((h0 - hb) / R);
      }
      data.units = {{"flux", "m^2/s"}, {"slope", "1"}};
    }
    const auto& flux = data.column("flux", "roering_vs_ndt"), &slope = data.column("slope", "roering_vs_ndt");
    ctx.out.write("/analysis/global_slope/flux", std::span<const double>(flux), "m^2/s");
    ctx.out.write("/analysis/global_slope/slope", std::span<const double>(slope), "1");
    std::printf("global slope S(q) for q = %g … %g mm²/s (%zu fluxes): S = %.4f … %.4f\n", flux.front() * 1e6, flux.back() * 1e6,
                flux.size(), slope.front(), slope.back());

    auto make = [&](const std::string& toml) {
      Diagnostics d;
      const ParameterSet m = resolve_plugin(parse_study_text(toml, "roering_vs_ndt").root, PluginKind::kFittingModel, "", registry_, d);
      if (!d.empty()) throw ConfigError(d);
      return registry_.create<FittingModel>(m, 1);
    };
    char ndt_toml[256];
    std::snprintf(ndt_toml, sizeof ndt_toml,
                  "type = \"ndt_steady_flow\"\nvibration_velocity = %.17g\nlength = %.17g\noutlet_height = %.17g\n", v * 1e3, R * 1e3,
                  hb * 1e3);
    const FitResult roering = make("type = \"roering1999\"\ncritical_slope = 0.5\n")->fit(FitData{&data});
    const FitResult ndt_fit = make(ndt_toml)->fit(FitData{&data});
    write_fit(ctx.out, "/fits/global_slope/roering1999", roering);
    write_fit(ctx.out, "/fits/global_slope/ndt_steady_flow", ndt_fit);

    // One measure for both: the RMS relative misfit of the predicted global slope (Roering's steady
    // flow under its fitted q(S) law: one uniform slope, SteadyLawFlow).
    const TransportOperator<Roering1999> roering_law(Roering1999{roering.value[0] * 1e-6, roering.value[1]}, 0.0);
    auto roering_slope = [&](double q) { return SteadyLawFlow{roering_law, q, v, hb}.global_slope(R); };
    double rms_roering = 0, rms_ndt = 0;
    std::vector<double> curve_q, curve_roering, curve_ndt;
    for (std::size_t i = 0; i < flux.size(); ++i) {
      rms_roering += std::pow(roering_slope(flux[i]) / slope[i] - 1, 2);
      rms_ndt += std::pow(ndt_fit.fitted[i] / slope[i] - 1, 2);
    }
    rms_roering = std::sqrt(rms_roering / double(flux.size()));
    rms_ndt = std::sqrt(rms_ndt / double(flux.size()));
    for (int k = 0; k <= 100; ++k) {
      const double q = flux.front() * std::pow(flux.back() / flux.front(), k / 100.0);
      curve_q.push_back(q);
      curve_roering.push_back(roering_slope(q));
      curve_ndt.push_back(SteadyNdtFlow{q, ndt_fit.value[0], ndt_fit.value[1], v, hb}.global_slope(R));
    }
    ctx.out.write("/fits/global_slope/curve_flux", std::span<const double>(curve_q), "m^2/s");
    ctx.out.write("/fits/global_slope/curve_roering1999", std::span<const double>(curve_roering), "1");
    ctx.out.write("/fits/global_slope/curve_ndt", std::span<const double>(curve_ndt), "1");
    summarize_fit(ctx.summary, "fits/global_slope/roering1999", roering);
    summarize_fit(ctx.summary, "fits/global_slope/ndt_steady_flow", ndt_fit);
    ctx.summarize("rms_relative_slope_misfit_roering1999", rms_roering, std::nan(""), "1", std::nan(""), "RMS |S_fit/S − 1| of Roering's law");
    ctx.summarize("rms_relative_slope_misfit_ndt", rms_ndt, std::nan(""), "1", std::nan(""), "RMS |S_fit/S − 1| of the NDT law");
    ctx.out.set_attribute("/fits/global_slope", "rms_relative_slope_misfit_roering1999", rms_roering);
    ctx.out.set_attribute("/fits/global_slope", "rms_relative_slope_misfit_ndt", rms_ndt);
    std::printf("\nthe same S(q) data fitted by both laws:\n%s%s", roering.table().c_str(), ndt_fit.table().c_str());
    std::printf("\n  %-18s %-34s %-34s %s\n", "law", "parameter 1", "parameter 2", "RMS |S_fit/S − 1|");
    std::printf("  %-18s K_d = %8.4g ± %-8.2g mm²/s      S_c = %6.4f ± %-8.2g        %.2e\n", "roering1999", roering.value[0],
                roering.stddev[0], roering.value[1], roering.stddev[1], rms_roering);
    std::printf("  %-18s c   = %8.5f ± %-8.2g            μ   = %6.4f ± %-8.2g        %.2e\n", "ndt (steady flow)",
                ndt_fit.value[0], ndt_fit.stddev[0], ndt_fit.value[1], ndt_fit.stddev[1], rms_ndt);

    // Both laws fitted to the same S(q) through the generic law fit (each law's own steady flow):
    // one likelihood, so their AIC and BIC compare (run_fits prints them side by side and keeps the
    // comparison as /fits/global_slope attributes).
    char common[256];
    std::snprintf(common, sizeof common, "data = \"steady_slope\"\nvibration_velocity = %.17g\nlength = %.17g\noutlet_height = %.17g\n",
                  v * 1e3, R * 1e3, hb * 1e3);
    std::vector<ParameterSet> same_likelihood;
    for (const char* law : {"type = \"law\"\nfree = [\"diffusivity\", \"critical_slope\"]\nlaw = {type = \"roering1999\"}\n",
                            "type = \"law\"\nfree = [\"efficiency\", \"friction\"]\nlaw = {type = \"ndt\"}\n"}) {
      Diagnostics d;
      same_likelihood.push_back(
          resolve_plugin(parse_study_text(std::string(law) + common, "roering_vs_ndt").root, PluginKind::kFittingModel, "", registry_, d));
      if (!d.empty()) throw ConfigError(d);
    }
    std::printf("\nboth laws fitted to the same S(q) (their steady flows), one likelihood:\n");
    run_fits(same_likelihood, FitData{&data}, "global_slope", registry_, ctx.out, ctx.figures, &ctx.summary);

    ctx.figures.push_back(Figure{
        .name = "steady_profile",
        .title = "Steady heap flow, q = " + value_str(Value{q0 * 1e6}) + " mm²/s (thesis fig 6.4(a))",
        .panels = {Panel{.xlabel = "x [mm]", .ylabel = "h [mm]",
                         .series = {{.x = "/analysis/steady/x", .y = "/analysis/steady/h_solver", .label = "time-dependent solver, steady",
                                     .x_scale = 1e3, .y_scale = 1e3},
                                    {.x = "/analysis/steady/x", .y = ndt ? "/analysis/steady/h_analytic" : "/analysis/steady/h_solver",
                                     .label = ndt ? "(6.9), h(R) = h_b" : "", .x_scale = 1e3, .y_scale = 1e3, .style = "dashed",
                                     .color = "black"},
                                    {.x = "/analysis/steady/x", .y = ndt ? "/analysis/steady/shear_band_bottom" : "/analysis/steady/h_solver",
                                     .label = ndt ? "bottom of the shear band (5.6), a = " + value_str(Value{a}) : "", .x_scale = 1e3,
                                     .y_scale = 1e3, .style = "dashed", .color = "grey"}}}}});
    ctx.figures.push_back(Figure{
        .name = "global_slope",
        .title = "Global slope vs flux, both laws fitted (thesis fig 6.4(b))",
        .panels = {Panel{.xlabel = "q [mm²/s]", .ylabel = "S = (h(0) − h(R))/R",
                         .series = {{.x = "/analysis/global_slope/flux", .y = "/analysis/global_slope/slope", .label = "data",
                                     .x_scale = 1e6, .style = "points"},
                                    {.x = "/fits/global_slope/curve_flux", .y = "/fits/global_slope/curve_roering1999",
                                     .label = "Roering1999 fit", .x_scale = 1e6, .color = "red"},
                                    {.x = "/fits/global_slope/curve_flux", .y = "/fits/global_slope/curve_ndt", .label = "NDT fit",
                                     .x_scale = 1e6, .style = "dashed", .color = "black"}},
                         .logx = true}}});
  }

 private:
  ParameterSet p_;
  const Registry& registry_;
  std::unique_ptr<Excitation> excitation_;
  std::unique_ptr<TransportModel> law_;
};

}  // namespace

VIBROHEAP_PLUGIN(study, roering_vs_ndt) {
  Schema s = study_schema();
  s.plugin("excitation", PluginKind::kExcitation, "the vibration (§6.2: v_vib = 47 mm/s, Γ = 6 at 200 Hz)").default_plugin =
      "sinusoidal";
  s.plugins("laws", PluginKind::kTransportLaw, "the law of the time-dependent runs (the first is used)").default_plugin = "ndt";
  s.real("flux", "mm^2/s", "q of the steady profile (§6.2: 100)").defaults(100.0).greater_than(0);
  s.reals("fluxes", "mm^2/s", "q values of the S(q) curve").defaults(std::vector<double>{100, 200, 300, 400, 500, 600, 700, 800, 900, 1000})
      .greater_than(0);
  // The planar grid from feed (x = 0) to outlet (x = R, Roering et al.'s box: 600 mm), h_b = h_R at the
  // outlet face (the thesis's closed form takes 0), tight tolerances and no fluidisation threshold.
  add_continuum_grid(s, {.geometry = "planar", .radius = 600.0, .cell_size = 4.0, .edge_height = 0.5, .rtol = 1e-9, .atol = 1e-10,
                         .fluidisation_threshold = 0.0});
  s.real("shear_band", "1", "a of h_s/h = a|∇h| (5.6), for the shear-band region (fig 6.4(a): 3.6)").defaults(3.6).greater_than(0);
  s.text("data", "a CSV with columns flux, slope to fit instead of the computed S(q)").unset_by_default();
  registry.add<Study>(
      PluginInfo{.name = "roering_vs_ndt",
                 .summary = "§6.2, fig 6.4: steady heap flow (6.9) vs the solver, and S(q) fitted by Roering1999 and NDT",
                 .doc = "Planar heap fed at x = 0 with q, open at x = R (h(R) = h_b). The solver is run to steady state and\n"
                        "compared with the closed form (6.9) (with h_b; the thesis's h(R) = 0 form is stored too) and its own\n"
                        "Richardson error; the global slope S(q) over `fluxes` (or a CSV) is fitted by roering1999 and by\n"
                        "ndt_steady_flow, side by side. Writes /analysis/steady, /analysis/global_slope, /fits/global_slope.",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check =
                     [](const ParameterSet& p, Diagnostics& out) {
                       check_continuum_grid(p, out);
                       if (p.si("radius") / p.si("cell_size") < 8)
                         out.add(value_problem(p, "cell_size", "must divide radius into at least 8 cells (dr/2 is run too)"));
                       if (p.text("geometry") != "planar")
                         out.add(value_problem(p, "geometry", "the steady flow (6.9) is a planar heap: geometry = \"planar\""));
                       if (p.text("edge") != "outflow")
                         out.add(value_problem(p, "edge", "the heap flows out at x = R: edge = \"outflow\""));
                       if (!(p.si("edge_height") > 0)) out.add(value_problem(p, "edge_height", "h_b must be > 0 at the outlet"));
                     }},
      Factory<Study>([](const ParameterSet& p, const PluginContext& ctx) {
        return std::make_unique<RoeringVsNdt>(p, ctx.registry, ctx.registry.create<Excitation>(p.plugin("excitation"), ctx.seed),
                                              ctx.registry.create<TransportModel>(p.plugins("laws").front(), ctx.seed));
      }));
}

}  // namespace vibroheap
