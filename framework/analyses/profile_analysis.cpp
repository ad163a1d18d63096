// profile_analysis — the one profile-analysis pipeline (thesis §3.1, §3.3, Appendices A–C):
// flux (A.7), local slope, height and v̄ = q/h at analysis positions over log-increasing time bins,
// surface velocity by profile pattern matching, and the relaxation time τ(t).

#include <cmath>
#include <cstdio>

#include "vibroheap/analysis/analysis.hpp"
#include "vibroheap/analysis/profile_analysis.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/io/output_file.hpp"

namespace vibroheap {
namespace {

class ProfileAnalysis final : public Analysis {
 public:
  explicit ProfileAnalysis(ProfileAnalysisOptions options) : options_(std::move(options)) {}

  DataTable analyze(const ProfileSequence& seq, const std::string& label, OutputFile& out,
                    std::vector<Figure>& figures) const override {
    const ProfileAnalysisResult r = analyze_profiles(seq, options_);
    const std::string g = "/analysis/" + label;
    const std::size_t np = r.positions.size(), nb = r.bins();
    const std::vector<std::size_t> shape{np, nb};
    out.write(g + "/positions", std::span<const double>(r.positions), "m");
    out.write(g + "/bin_start", std::span<const double>(r.bin_start), "s");
    out.write(g + "/bin_length", std::span<const double>(r.bin_length), "s");
    out.write(g + "/slope", std::span<const double>(r.slope), "1", shape);
    out.write(g + "/height", std::span<const double>(r.height), "m", shape);
    out.write(g + "/flux", std::span<const double>(r.flux), "m^2/s", shape);
    out.write(g + "/mean_velocity", std::span<const double>(r.mean_velocity), "m/s", shape);
    out.write(g + "/surface_velocity", std::span<const double>(r.surface_velocity), "m/s", shape);
    out.write(g + "/surface_correlation", std::span<const double>(r.correlation), "1", shape);
    out.write_series(g + "/relaxation_time", seq.times, r.tau, "s");
    out.set_attribute(g, "geometry", geometry_name(seq.geometry));
    out.set_attribute(g, "layout", std::string("[position, bin]: row p is analysis position p"));
    // NaN in these tables means "no estimate" (a bin without slope, a window without texture); it
    // is counted and said, never mistaken for a value.
    std::int64_t no_slope = 0, no_surface = 0;
    for (std::size_t i = 0; i < r.slope.size(); ++i) {
      no_slope += !std::isfinite(r.mean_velocity[i]) || !std::isfinite(r.slope[i]);
      no_surface += options_.surface_velocity && !std::isfinite(r.surface_velocity[i]);
    }
    out.set_attribute(g, "bins_without_mean_velocity", no_slope);
    out.set_attribute(g, "bins_without_surface_velocity", no_surface);
    out.set_attribute(g, "bins_without_mean_velocity.unit", std::string("1"));  // counts, for the ensemble table
    out.set_attribute(g, "bins_without_surface_velocity.unit", std::string("1"));
    std::printf("analysis of %s: %zu positions × %zu time bins", label.c_str(), np, nb);
    if (no_slope) std::printf("; %lld without slope or v̄ (no estimate)", static_cast<long long>(no_slope));
    if (no_surface) std::printf("; %lld without surface velocity (no texture or no accepted lag)", static_cast<long long>(no_surface));
    std::printf("\n");

    Figure flux{.name = "flux_slope_" + label, .title = "Flux vs local slope (thesis fig 3.1): " + label,
                .panels = {Panel{.xlabel = "|∇h|", .ylabel = "q [mm²/s]"}}};
    Figure velocity{.name = "velocity_slope_" + label, .title = "Velocities vs local slope (figs 3.3, 3.5): " + label,
                    .panels = {Panel{.xlabel = "", .ylabel = "v̄ = q/h [mm/s]"}}, .share_x = true};
    if (options_.surface_velocity) velocity.panels.push_back(Panel{.xlabel = "|∇h|", .ylabel = "v_t0 [mm/s]"});
    else velocity.panels[0].xlabel = "|∇h|";
    for (std::size_t p = 0; p < np; ++p) {
      char name[32];
      std::snprintf(name, sizeof name, "r = %g mm", r.positions[p] * 1e3);
      const Series base{.x = g + "/slope", .y = g + "/flux", .label = name, .row = int(p), .style = "points"};
      Series q = base;
      q.y_scale = 1e6;
      flux.panels[0].series.push_back(q);
      Series v = base;
      v.y = g + "/mean_velocity";
      v.y_scale = 1e3;
      velocity.panels[0].series.push_back(v);
      if (options_.surface_velocity) {
        v.y = g + "/surface_velocity";
        velocity.panels[1].series.push_back(v);
      }
    }
    Figure tau{.name = "relaxation_time_" + label, .title = "Relaxation time τ(t) (thesis fig B.1): " + label,
               .panels = {Panel{.xlabel = "t [s]", .ylabel = "τ [s]",
                                .series = {{.x = g + "/relaxation_time/time", .y = g + "/relaxation_time/value",
                                            .label = "τ = H_ch/|dH_ch/dt|", .style = "points"}},
                                .logy = true}}};
    figures.push_back(std::move(flux));
    figures.push_back(std::move(velocity));
    figures.push_back(std::move(tau));

    DataTable table;
    table.columns = {{"slope", r.slope}, {"height", r.height}, {"flux", r.flux}, {"mean_velocity", r.mean_velocity},
                     {"surface_velocity", r.surface_velocity}, {"surface_correlation", r.correlation}};
    table.units = {{"slope", "1"}, {"height", "m"}, {"flux", "m^2/s"}, {"mean_velocity", "m/s"},
                   {"surface_velocity", "m/s"}, {"surface_correlation", "1"}, {"position", "m"}};
    for (double x : r.positions) table.columns["position"].insert(table.columns["position"].end(), nb, x);
    // Each row's time bin, for stages that average other measurements over the same bins.
    for (std::size_t p = 0; p < np; ++p) {
      table.columns["bin_start"].insert(table.columns["bin_start"].end(), r.bin_start.begin(), r.bin_start.end());
      table.columns["bin_length"].insert(table.columns["bin_length"].end(), r.bin_length.begin(), r.bin_length.end());
    }
    table.units["bin_start"] = table.units["bin_length"] = "s";
    return table;
  }

 private:
  ProfileAnalysisOptions options_;
};


}  // namespace

VIBROHEAP_PLUGIN(analysis, profile_analysis) {
  Schema s;
  s.reals("positions", "mm", "analysis positions r′ (experiment: 5, 15, 25, 35 mm; DEM: 10, 20, 30 mm); default: the study's measurement positions where it has them")
      .defaults(std::vector<double>{5, 15, 25, 35}).greater_than(0).follow("positions", false);
  s.real("slope_window", "mm", "Δr: the local slope is the least-squares slope over r′ ± Δr/2").defaults(10.0).greater_than(0);
  s.reals("bin_edges", "s", "explicit time-bin edges (unset: log bins from start_time)").unset_by_default().at_least(0);
  s.real("start_time", "s", "first edge of the log bins").defaults(0.0).at_least(0);
  s.real("first_bin", "s", "length of the first log bin (Appendix B: 0.1 s)").defaults(0.1).greater_than(0);
  s.real("bin_growth", "1", "ratio of successive bin lengths (Appendix B: √2)").defaults(std::sqrt(2.0)).greater_than(1);
  s.flag("surface_velocity", "measure v_t0 by profile pattern matching (needs surface texture and frames at the lags)")
      .defaults(true);
  s.real("correlation_window", "mm", "r_e − r_s of the pattern-matching window (C.2)").defaults(10.0).greater_than(0);
  s.reals("lag_offsets", "s", "Δt₀ per position (unset: table C.1, Δt₀ = max(0, 0.14 s − 0.004 s/mm·r′))")
      .unset_by_default().at_least(0);
  s.real("lag_step", "s", "Δt_k = Δt₀ + k·lag_step (the laser profiler's 0.02 s)").defaults(0.02).greater_than(0);
  s.integer("lag_count", "1", "number of lags k = 1..n (C.4: 6)").defaults(std::int64_t{6}).at_least(1);
  s.real("correlation_threshold", "1", "lags whose correlation peak is below this are discarded (C.4: 0.4)").defaults(0.4)
      .at_least(0).less_than(1);
  s.real("max_shift", "mm", "largest displacement δr searched").defaults(5.0).greater_than(0);
  s.real("pattern_contrast", "1", "a correlation peak must stand this far above the median f_cc of the searched shifts "
                                  "(texture; a smooth profile matches itself everywhere)").defaults(0.2).greater_than(0).at_most(2);
  s.flag("shear_band", "where the study measures depth profiles (dem_heap): the shear-band stage of §5.3 on the same "
                       "positions and time bins — (5.5) per bin, a of (5.6), c₀ of (3.10), χ-NDT (6.1), the check of (3.12)")
      .defaults(true);
  s.real("shear_band_friction", "1", "μ, fixed in the shear-band stage's (3.10), (3.8) and (6.1) fits (the thesis's DEM: 0.29); "
                                     "bins with |∇h| >= μ are left out of them").defaults(0.29).greater_than(0);
  registry.add<Analysis>(
      PluginInfo{.name = "profile_analysis",
                 .summary = "flux, slope, v̄ = q/h, surface velocity and τ(t) from profiles (thesis §3.1, §3.3, App. A–C)",
                 .doc = "q(r′,t′) = −1/(r′Δt)∫₀^{r′}Δh r dr (A.7; planar: −1/Δt∫₀^{x′}Δh dx) over bins dt = 0.1·√2ⁿ s (App. B),\n"
                        "S = |least-squares slope over r′ ± Δr/2|, v̄ = q/h, v_t0 by detrended normalised cross-correlation\n"
                        "over six lags with threshold 0.4 and f_cc²-weighted mean (App. C), τ = H_ch/|dH_ch/dt| (B.1–B.2).\n"
                        "Writes /analysis/<label>/{positions, bin_start, bin_length, slope, height, flux, mean_velocity,\n"
                        "surface_velocity, surface_correlation} as [position × bin] and /analysis/<label>/relaxation_time.\n"
                        "With a DEM study's depth profiles, also /analysis/shear_band and /fits/shear_band (docs/analysis.md).",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check =
                     [](const ParameterSet& p, Diagnostics& out) {
                       if (p.has("lag_offsets") && p.reals("lag_offsets").size() != p.si_list("positions").size())
                         out.add(value_problem(p, "lag_offsets", "needs one Δt₀ per analysis position (" +
                                                                     std::to_string(p.si_list("positions").size()) + ")"));
                       if (p.has("bin_edges") && p.reals("bin_edges").size() < 2)
                         out.add(value_problem(p, "bin_edges", "needs at least two edges"));
                     }},
      Factory<Analysis>([](const ParameterSet& p, const PluginContext&) {
        ProfileAnalysisOptions o;
        o.positions = p.si_list("positions");
        o.slope_window = p.si("slope_window");
        if (p.has("bin_edges")) o.bin_edges = p.reals("bin_edges");
        o.start_time = p.real("start_time");
        o.first_bin = p.real("first_bin");
        o.bin_growth = p.real("bin_growth");
        o.surface_velocity = p.flag("surface_velocity");
        o.pattern.window = p.si("correlation_window");
        o.pattern.lag_step = p.real("lag_step");
        o.pattern.lag_count = static_cast<int>(p.integer("lag_count"));
        o.pattern.threshold = p.real("correlation_threshold");
        o.pattern.max_shift = p.si("max_shift");
        o.pattern.min_contrast = p.real("pattern_contrast");
        if (p.has("lag_offsets")) o.lag_offsets = p.reals("lag_offsets");
        return std::make_unique<ProfileAnalysis>(std::move(o));
      }));
}

}  // namespace vibroheap
