// terrain_relaxation — a terrain relaxing on a 2D raster under one or more transport laws (issue 40,
// docs/terrain.md): the same initial terrain, edges and shaking for every law; the surface at the
// output times in /terrain/<law>, its change, a transect, and figures a paper would use (shaded
// relief with contours, the change map, the transect).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/study/study.hpp"
#include "vibroheap/terrain/initial_terrain.hpp"
#include "vibroheap/terrain/solver.hpp"
#include "vibroheap/terrain/xdmf.hpp"

namespace vibroheap {
namespace {

struct LawRun {
  std::string label;
  ParameterSet params;
  std::unique_ptr<TransportModel> model;
};

TerrainEdge edge_of(const std::string& name) {
  return name == "fixed" ? TerrainEdge::kFixed : name == "open" ? TerrainEdge::kOpen : TerrainEdge::kClosed;
}

class TerrainRelaxation final : public Study {
 public:
  TerrainRelaxation(const ParameterSet& p, TerrainState terrain, std::unique_ptr<Excitation> excitation, std::vector<LawRun> laws)
      : p_(p), terrain_(std::move(terrain)), excitation_(std::move(excitation)), laws_(std::move(laws)) {}

  void run(RunContext& ctx) override {
    const Raster& grid = terrain_.surface;
    const int nx = grid.nx, ny = grid.ny;
    const std::size_t n = grid.cells();
    TerrainSetup setup;
    setup.nx = nx;
    setup.ny = ny;
    setup.dx = grid.dx;
    setup.dy = grid.dy;
    setup.edges = {edge_of(p_.text("west")), edge_of(p_.text("east")), edge_of(p_.text("south")), edge_of(p_.text("north"))};
    setup.gamma_c = p_.real("fluidisation_threshold");
    setup.rtol = p_.real("rtol");
    setup.atol = p_.si("atol");
    // Cell centres in the terrain's own coordinates (a grid file's georeference), for files and figures.
    std::vector<double> x(static_cast<std::size_t>(nx)), y(static_cast<std::size_t>(ny));
    for (int i = 0; i < nx; ++i) x[std::size_t(i)] = grid.corner_x() + (i + 0.5) * grid.dx;
    for (int j = 0; j < ny; ++j) y[std::size_t(j)] = grid.corner_y() + (j + 0.5) * grid.dy;
    // Shaking: uniform, or decaying as exp(−d/L) with the distance d from a source.
    std::vector<double> amplitude;
    if (p_.has("source_x")) {
      amplitude.resize(n);
      const double sx = p_.si("source_x"), sy = p_.si("source_y"), L = p_.si("attenuation_length");
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          amplitude[std::size_t(j) * std::size_t(nx) + std::size_t(i)] =
              std::exp(-std::hypot(x[std::size_t(i)] - sx, y[std::size_t(j)] - sy) / L);
    }
    const std::vector<double> times = p_.reals("output_times");
    // The transect: the row nearest transect_y (unset: the middle row).
    const int row = p_.has("transect_y") ? std::clamp(int(std::lround((p_.si("transect_y") - grid.corner_y()) / grid.dy - 0.5)), 0, ny - 1)
                                         : ny / 2;
    ctx.progress.start("terrain_relaxation", times.back() * double(laws_.size()));
    std::vector<TerrainXdmfSeries> xdmf;
    for (std::size_t k = 0; k < laws_.size(); ++k) {
      LawRun& law = laws_[k];
      TerrainSolver solver(setup, *law.model, *excitation_, terrain_.bedrock, grid.valid, amplitude, grid.z);
      std::vector<double> z = grid.z, frames, volume, boundary;
      const double volume0 = solver.volume(z);
      double t = 0, worst_budget = 0;
      const auto started = std::chrono::steady_clock::now();
      for (double t_out : times) {
        solver.advance(z, t, t_out);
        ctx.progress.update(times.back() * double(k) + t, std::uint64_t(solver.stats().steps));
        frames.insert(frames.end(), z.begin(), z.end());
        volume.push_back(solver.volume(z));
        boundary.push_back(solver.net_boundary_volume());
        worst_budget = std::max(worst_budget, std::abs(volume.back() - volume0 - boundary.back()));
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const std::string g = "/terrain/" + law.label;
      ctx.out.write(g + "/x", std::span<const double>(x), "m");
      ctx.out.write(g + "/y", std::span<const double>(y), "m");
      ctx.out.write(g + "/time", std::span<const double>(times), "s");
      ctx.out.write(g + "/z", std::span<const double>(frames), "m", {times.size(), std::size_t(ny), std::size_t(nx)});
      ctx.out.write(g + "/bedrock", std::span<const double>(terrain_.bedrock), "m", {std::size_t(ny), std::size_t(nx)});
      std::vector<double> change(n), transect;
      double rise = 0, fall = 0;
      std::size_t rise_at = 0, fall_at = 0;
      for (std::size_t c = 0; c < n; ++c) {
        change[c] = grid.valid[c] ? z[c] - grid.z[c] : std::nan("");
        if (!grid.valid[c]) continue;
        if (change[c] > rise) rise = change[c], rise_at = c;
        if (change[c] < fall) fall = change[c], fall_at = c;
      }
      for (std::size_t k = 0; k < times.size(); ++k)  // the transect's row of every saved frame
        for (int i = 0; i < nx; ++i) transect.push_back(frames[k * n + std::size_t(row) * std::size_t(nx) + std::size_t(i)]);
      ctx.out.write(g + "/change", std::span<const double>(change), "m", {std::size_t(ny), std::size_t(nx)});
      ctx.out.write(g + "/transect", std::span<const double>(transect), "m", {times.size(), std::size_t(nx)});
      ctx.out.set_attribute(g, "transect_y", y[std::size_t(row)]);
      ctx.out.set_attribute(g, "transport_law", law.params.type());
      ctx.out.set_attribute(g, "transport_law_parameters", law.params.to_json());
      const TerrainStats& st = solver.stats();
      ctx.out.set_attribute(g, "steps", std::int64_t{st.steps});
      ctx.out.set_attribute(g, "rejected_steps", std::int64_t{st.rejected});
      ctx.out.set_attribute(g, "newton_iterations", std::int64_t{st.newton_iterations});
      ctx.out.set_attribute(g, "linear_iterations", std::int64_t{st.linear_iterations});
      ctx.out.set_attribute(g, "continued_faces", std::int64_t{st.continued_faces});
      ctx.out.set_attribute(g, "max_slope_over_critical", st.max_slope_ratio);
      ctx.out.set_attribute(g, "wall_time", wall);
      ctx.out.set_attribute(g, "volume_budget_error", worst_budget / volume0);
      ctx.out.write_series("/observables/volume_" + law.label, times, volume, "m^3");
      ctx.out.write_series("/observables/boundary_volume_" + law.label, times, boundary, "m^3");
      const auto where = [&](std::size_t c) { return std::pair{x[c % std::size_t(nx)], y[c / std::size_t(nx)]}; };
      const auto [rise_x, rise_y] = where(rise_at);
      const auto [fall_x, fall_y] = where(fall_at);
      const std::string key = "terrain/" + law.label;
      ctx.summarize(key + "/largest_rise", rise * 1e3, std::nan(""), "mm", std::nan(""), "the largest fill of the surface by the last output time");
      ctx.summarize(key + "/largest_rise_x", rise_x * 1e3, std::nan(""), "mm", std::nan(""), "where it is (x)");
      ctx.summarize(key + "/largest_rise_y", rise_y * 1e3, std::nan(""), "mm", std::nan(""), "where it is (y)");
      ctx.summarize(key + "/largest_fall", -fall * 1e3, std::nan(""), "mm", std::nan(""), "the largest cut of the surface by the last output time");
      ctx.summarize(key + "/largest_fall_x", fall_x * 1e3, std::nan(""), "mm", std::nan(""), "where it is (x)");
      ctx.summarize(key + "/largest_fall_y", fall_y * 1e3, std::nan(""), "mm", std::nan(""), "where it is (y)");
      ctx.summarize(key + "/volume_in_minus_out", boundary.back() * 1e9, std::nan(""), "mm^3", std::nan(""),
                    "volume that came in through the edges minus what left");
      ctx.summarize(key + "/volume_budget_error", worst_budget / volume0, std::nan(""), "1", std::nan(""),
                    "largest |V(t) − V(0) − (in − out)| / V(0): mass conservation");
      ctx.summarize(key + "/max_slope_over_critical", st.max_slope_ratio, std::nan(""), "1", std::nan(""),
                    "largest S/S_c of the accepted states (0 for a law without a critical slope)");
      ctx.summarize(key + "/steps", double(st.steps), std::nan(""), "1", std::nan(""), "time steps the solver took");
      std::printf("%s: %ld steps (%ld rejected, %ld Newton, %ld BiCGSTAB iterations), %.3g s wall; largest rise %.4g mm at (%.4g, "
                  "%.4g) mm, fall %.4g mm at (%.4g, %.4g) mm; volume in − out %.4g mm^3, budget error %.1e; slopes reached %.3g of "
                  "the critical slope%s\n",
                  law.label.c_str(), st.steps, st.rejected, st.newton_iterations, st.linear_iterations, wall, rise * 1e3,
                  rise_x * 1e3, rise_y * 1e3, -fall * 1e3, fall_x * 1e3, fall_y * 1e3, boundary.back() * 1e9,
                  worst_budget / volume0, st.max_slope_ratio, st.continued_faces ? " (singular continuation used)" : "");
      figures(ctx, law.label, times, y[std::size_t(row)]);
      xdmf.push_back({g, times, nx, ny});
    }
    ctx.progress.finish();
    // ParaView opens run.xdmf: every law's surfaces in time, read from run.h5.
    ctx.companion_files.emplace_back("run.xdmf", terrain_xdmf(ctx.out.final_path().filename().string(), xdmf));
  }

 private:
  void figures(RunContext& ctx, const std::string& label, const std::vector<double>& times, double transect_y) const {
    const std::string g = "/terrain/" + label;
    auto at = [&](std::size_t k) {
      char text[64];
      std::snprintf(text, sizeof text, "t = %g s", times[k]);
      return std::string(text);
    };
    // Shaded relief at up to four of the output times (the first, the last and two between).
    std::vector<std::size_t> shown{0};
    for (std::size_t k : {times.size() / 3, 2 * times.size() / 3, times.size() - 1})
      if (k > shown.back()) shown.push_back(k);
    Figure relief{.name = "terrain_" + label, .title = label + ": shaded relief with contours [mm]"};
    for (std::size_t k : shown)
      relief.panels.push_back(Panel{.title = at(k), .xlabel = "x [mm]", .ylabel = "y [mm]",
                                    .series = {{.x = g + "/x", .y = g + "/y", .row = int(k), .x_scale = 1e3, .y_scale = 1e3,
                                                .style = "hillshade", .z = g + "/z", .z_scale = 1e3}}});
    ctx.figures.push_back(std::move(relief));
    ctx.figures.push_back(Figure{
        .name = "change_" + label,
        .title = label + ": z(" + at(times.size() - 1).substr(4) + ") − z(0)",
        .panels = {Panel{.xlabel = "x [mm]", .ylabel = "y [mm]",
                         .series = {{.x = g + "/x", .y = g + "/y", .x_scale = 1e3, .y_scale = 1e3, .style = "map", .z = g + "/change",
                                     .z_scale = 1e3, .z_label = "Δz [mm]"}}}}});
    char along[64];
    std::snprintf(along, sizeof along, "transect at y = %.4g mm", transect_y * 1e3);
    Figure section{.name = "transect_" + label, .title = label + ": " + along,
                   .panels = {Panel{.xlabel = "x [mm]", .ylabel = "z [mm]"}}};
    for (std::size_t k = 0; k < times.size(); ++k)
      section.panels[0].series.push_back(Series{.x = g + "/x", .y = g + "/transect", .label = at(k), .row = int(k), .x_scale = 1e3,
                                                .y_scale = 1e3, .style = k == 0 ? "dashed" : "line"});
    ctx.figures.push_back(std::move(section));
  }

  ParameterSet p_;
  TerrainState terrain_;
  std::unique_ptr<Excitation> excitation_;
  std::vector<LawRun> laws_;
};

}  // namespace

VIBROHEAP_PLUGIN(study, terrain_relaxation) {
  Schema s = study_schema();
  s.plugin("terrain", PluginKind::kInitialTerrain, "the initial terrain: its raster, surface and bedrock").default_plugin = "crater_on_slope";
  s.plugin("excitation", PluginKind::kExcitation, "the shaking: v_vib(t) and Γ(t) drive the transport laws").default_plugin = "sinusoidal";
  s.plugins("laws", PluginKind::kTransportLaw, "transport laws to run on the same terrain, each as [[laws]]").default_plugin = "ndt";
  for (const char* edge : {"west", "east", "south", "north"})
    s.choice(edge, {"closed", "fixed", "open"},
             std::string("the ") + edge + " edge: no flux, a ghost held at the initial surface continued outward, or a ghost "
                                          "continuing the current slope (material leaves)")
        .defaults(std::string(edge == std::string("west") ? "fixed" : "open"));
  s.reals("output_times", "s", "times at which the surface is saved (increasing, from 0)").defaults(std::vector<double>{0, 1, 2, 5});
  s.real("source_x", "mm", "a seismic source: the shaking decays as exp(−d/L) with the distance d from it (unset: uniform)")
      .unset_by_default();
  s.real("source_y", "mm", "the source's y").defaults(0.0);
  s.real("attenuation_length", "mm", "L of the decay from the source").defaults(100.0).greater_than(0);
  s.real("transect_y", "mm", "the row of the transect figure (unset: the middle)").unset_by_default();
  s.real("fluidisation_threshold", "1", "Γ_c: no transport where the local Γ is below it (3.7)").defaults(1.0).at_least(0);
  s.real("rtol", "1", "relative tolerance of the implicit scheme").defaults(1e-5).greater_than(0).less_than(1);
  s.real("atol", "mm", "absolute tolerance of the implicit scheme").defaults(1e-6).greater_than(0);
  registry.add<Study>(
      PluginInfo{.name = "terrain_relaxation",
                 .summary = "a terrain on a 2D raster relaxing under transport laws (crater on a slope, cone, ridge, a grid file)",
                 .doc = "The terrain solver (docs/terrain.md): z = b + h over the terrain's bedrock, q = −D(h)V(|∇z|)∇z/|∇z| on the\n"
                        "raster's faces for each [[laws]] entry, shaken by the excitation (uniform, or decaying from a source).\n"
                        "Writes /terrain/<law>/{x, y, time, z, bedrock, change, transect} and figures: shaded relief, change, transect.",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check =
                     [](const ParameterSet& p, Diagnostics& out) {
                       const auto& times = p.reals("output_times");
                       if (times.empty() || times.front() != 0)
                         out.add(value_problem(p, "output_times", "must start at 0 (the initial terrain)"));
                       for (std::size_t k = 1; k < times.size(); ++k)
                         if (!(times[k] > times[k - 1])) {
                           out.add(value_problem(p, "output_times", "must increase"));
                           break;
                         }
                     }},
      Factory<Study>([](const ParameterSet& p, const PluginContext& ctx) {
        std::vector<LawRun> laws;
        for (const ParameterSet& law : p.plugins("laws")) {
          std::string label = law.type();
          for (const auto& other : laws)
            if (other.label == label) label += "_" + std::to_string(laws.size());
          laws.push_back({label, law, ctx.registry.create<TransportModel>(law, ctx.seed)});
        }
        return std::make_unique<TerrainRelaxation>(p, ctx.registry.create<InitialTerrain>(p.plugin("terrain"), ctx.seed)->make(),
                                                   ctx.registry.create<Excitation>(p.plugin("excitation"), ctx.seed), std::move(laws));
      }));
}

}  // namespace vibroheap
