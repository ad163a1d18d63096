// continuum_relaxation — a vibrated heap relaxing under one or more transport laws (thesis §3.4,
// fig 3.7; §6.1.2, fig 6.1 inset): the same initial heap, excitation and grid for every law, the
// profiles at the requested times in /profiles/h_<law>, and one figure comparing them.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "vibroheap/continuum/initial_profile.hpp"
#include "vibroheap/continuum/setup.hpp"
#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

struct LawRun {
  std::string label;
  ParameterSet params;
  std::unique_ptr<TransportModel> model;
};

class ContinuumRelaxation final : public Study {
 public:
  ContinuumRelaxation(ContinuumSetup setup, std::unique_ptr<Excitation> excitation, std::unique_ptr<InitialProfile> initial,
                      std::vector<LawRun> laws, std::vector<double> times, double frame_interval)
      : setup_(setup), excitation_(std::move(excitation)), initial_(std::move(initial)), laws_(std::move(laws)),
        times_(std::move(times)), frame_interval_(frame_interval) {}

  void run(RunContext& ctx) override {
    // Saved frames: the output times, plus every frame_interval if one is set (a laser profiler
    // records at 50 Hz; the pattern-matching analysis needs such frames).
    std::vector<double> frames = times_;
    if (frame_interval_ > 0)
      for (double t = 0; t <= times_.back() * (1 + 1e-12); t += frame_interval_) frames.push_back(t);
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end(),
                             [](double x, double y) { return std::abs(x - y) <= 1e-12 * std::max(1.0, std::abs(y)); }),
                 frames.end());
    std::vector<int> output_rows;  // rows of the saved sequence that are output times (for the figure)
    for (double t : times_)
      output_rows.push_back(int(std::lower_bound(frames.begin(), frames.end(), t * (1 - 1e-12) - 1e-15) - frames.begin()));

    Figure fig{.name = "profiles",
               .title = "Heap relaxation, " + geometry_name(setup_.geometry) + " (thesis fig 3.7)",
               .panels = {Panel{.title = "", .xlabel = setup_.geometry == Geometry::kPlanar ? "x [mm]" : "r [mm]",
                                .ylabel = "h [mm]"}}};
    const double total = times_.back() * double(laws_.size());
    ctx.progress.start("continuum_relaxation", total);
    for (std::size_t k = 0; k < laws_.size(); ++k) {
      LawRun& law = laws_[k];
      ContinuumSolver solver(setup_, *law.model, *excitation_);
      const ProfileFrame frame{setup_.radius, setup_.edge_height};
      std::vector<double> h(solver.centres().size());
      for (std::size_t i = 0; i < h.size(); ++i) h[i] = initial_->height(solver.centres()[i], frame);
      const double volume0 = solver.volume(h);
      ProfileSequence seq{.geometry = setup_.geometry, .r = solver.centres(), .times = {}, .h = {}};
      std::vector<double> volume, boundary;
      double t = 0, worst_budget = 0;
      const auto started = std::chrono::steady_clock::now();
      const double done_before = times_.back() * double(k);
      for (double t_out : frames) {
        solver.advance(h, t, t_out, [&](double tt, std::span<const double> hh) {
          worst_budget = std::max(worst_budget, std::abs(solver.volume(hh) - volume0 - solver.net_boundary_volume()));
          ctx.progress.update(done_before + tt, static_cast<std::uint64_t>(solver.stats().steps));
        });
        seq.add_frame(t_out, h);
        volume.push_back(solver.volume(h));
        boundary.push_back(solver.net_boundary_volume());
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const std::string label = "h_" + law.label, group = "/profiles/" + label;
      const double h_start = seq.frame(0)[0];
      ctx.publish_profiles(label, std::move(seq));
      ctx.profile_laws.insert_or_assign(label, law.params);
      ctx.out.set_attribute(group, "transport_law", law.params.type());
      ctx.out.set_attribute(group, "transport_law_parameters", law.params.to_json());
      const ContinuumStats& st = solver.stats();
      ctx.out.set_attribute(group, "steps", std::int64_t{st.steps});
      ctx.out.set_attribute(group, "rejected_steps", std::int64_t{st.rejected});
      ctx.out.set_attribute(group, "rhs_evaluations", std::int64_t{st.rhs_evaluations});
      ctx.out.set_attribute(group, "continued_faces", std::int64_t{st.continued_faces});
      ctx.out.set_attribute(group, "max_slope_over_critical", st.max_slope_ratio);
      ctx.out.set_attribute(group, "wall_time", wall);
      ctx.out.set_attribute(group, "volume_budget_error", worst_budget / volume0);
      const std::string unit = setup_.geometry == Geometry::kPlanar ? "m^2" : "m^3";
      ctx.out.write_series("/observables/volume_" + law.label, frames, volume, unit);
      ctx.out.write_series("/observables/boundary_volume_" + law.label, frames, boundary, unit);
      if (k == 0) ctx.out.link(group, "/profiles/h");
      ctx.summarize(label + "/implicit_steps", double(st.steps), std::nan(""), "1", std::nan(""), "time steps the solver took to t_end");
      ctx.summarize(label + "/final_centre_height", h[0] * 1e3, std::nan(""), "mm", std::nan(""),
                    "h(0) at the last output time (fig 3.7 starts at 10 mm)");
      ctx.summarize(label + "/volume_budget_error", worst_budget / volume0, std::nan(""), "1", std::nan(""),
                    "largest |V(t) − V(0) − outflow| / V(0): mass conservation");
      std::printf("%s: %ld steps (%ld rejected), %.3g s wall; h(0) %.4g → %.4g mm; volume %.6g → %.6g %s, "
                  "budget error %.1e; slopes reached %.3g of the critical slope%s\n",
                  law.label.c_str(), st.steps, st.rejected, wall, h_start * 1e3, h[0] * 1e3, volume0, volume.back(),
                  unit.c_str(), worst_budget / volume0, st.max_slope_ratio,
                  st.continued_faces ? " (singular continuation used)" : "");
      static const char* const kColours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02",
                                             "#a6761d", "#666666", "#1f78b4", "#b2df8a"};
      for (std::size_t j = 0; j < times_.size(); ++j) {
        char name[64];
        std::snprintf(name, sizeof name, "%s t = %g s", law.label.c_str(), times_[j]);
        fig.panels[0].series.push_back(Series{.x = group + "/r", .y = group + "/value", .label = name,
                                              .row = output_rows[j], .x_scale = 1e3, .y_scale = 1e3,
                                              .style = k == 0 ? "line" : "dashed", .color = kColours[j % 10]});
      }
    }
    ctx.progress.finish();
    ctx.figures.push_back(std::move(fig));
  }

 private:
  ContinuumSetup setup_;
  std::unique_ptr<Excitation> excitation_;
  std::unique_ptr<InitialProfile> initial_;
  std::vector<LawRun> laws_;
  std::vector<double> times_;
  double frame_interval_;
};

}  // namespace

VIBROHEAP_PLUGIN(study, continuum_relaxation) {
  Schema s = study_schema();
  s.plugin("excitation", PluginKind::kExcitation, "the vibration: v_vib(t) and Γ(t) drive the transport laws").default_plugin =
      "sinusoidal";
  s.plugins("laws", PluginKind::kTransportLaw, "transport laws to run on the same heap, each as [[laws]]").default_plugin = "ndt";
  s.plugin("initial", PluginKind::kInitialProfile, "initial heap shape").default_plugin = "power_law";
  add_continuum_grid(s);
  s.real("influx", "mm^3/s", "Q_in: volume fed per second at the centre of an axisymmetric heap").defaults(0.0).at_least(0);
  s.real("influx_per_width", "mm^2/s", "q_in: feed per unit width at the centre of a planar heap").defaults(0.0).at_least(0);
  s.reals("output_times", "s", "times at which profiles are saved and drawn (increasing, from 0)")
      .defaults(std::vector<double>{0, 0.26, 0.5, 1, 2, 3, 5});
  s.real("frame_interval", "s", "also save a profile every this often, like a laser profiler (0: only output_times)")
      .defaults(0.0).at_least(0);
  s.choice("scheme", {"implicit", "explicit"}, "implicit adaptive TR-BDF2, or the thesis's explicit reference scheme")
      .defaults(std::string("implicit"));
  s.real("time_step", "s", "dt of the explicit scheme (thesis: 1e-5 s)").defaults(1e-5).greater_than(0);
  registry.add<Study>(
      PluginInfo{.name = "continuum_relaxation",
                 .summary = "a heap relaxing under one or more transport laws: profiles h(r, t) and a fig 3.7-like figure",
                 .doc = "Solves ∂h/∂t = −∇·q (thesis 3.13, 6.6) for each law in [[laws]] from the same initial heap and\n"
                        "excitation. Writes /profiles/h_<law>/{time,r,value} (and /profiles/h for the first law), the volume\n"
                        "and boundary budget in /observables, solver statistics as attributes, and figures/profiles.png.\n"
                        "With an [analysis] table each law's profiles are analysed into /analysis/h_<law>.",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check =
                     [](const ParameterSet& p, Diagnostics& out) {
                       const auto& times = p.reals("output_times");
                       bool ordered = !times.empty() && times.front() >= 0;
                       for (std::size_t i = 1; i < times.size(); ++i) ordered = ordered && times[i] > times[i - 1];
                       if (!ordered) out.add(value_problem(p, "output_times", "must be non-empty, start at t >= 0 and increase"));
                       const bool planar = p.text("geometry") == "planar";
                       if (planar ? p.si("influx") > 0 : p.si("influx_per_width") > 0)
                         out.add(value_problem(p, planar ? "influx" : "influx_per_width",
                                               planar ? "is the feed of an axisymmetric heap [mm³/s]; a planar heap is fed per unit width: influx_per_width [mm²/s]"
                                                      : "is the feed of a planar heap [mm²/s]; an axisymmetric heap takes influx [mm³/s]"));
                       check_continuum_grid(p, out);
                       const double cells = p.si("radius") / p.si("cell_size");
                       // Saved profiles: one row of cells per output time and per frame, for each law.
                       const double frames = double(times.size()) + (p.real("frame_interval") > 0 && !times.empty()
                                                                          ? times.back() / p.real("frame_interval") + 1 : 0.0);
                       if (auto problem = memory_problem(3.0 * 8 * cells * (frames + 30), "the saved profiles (" +
                                                             value_str(Value{cells}) + " cells × " + value_str(Value{frames}) + " frames)");
                           !problem.empty())
                         out.add(value_problem(p, "cell_size", "the run " + problem + "; use a coarser cell_size, a smaller radius or fewer frames"));
                     }},
      Factory<Study>([](const ParameterSet& p, const PluginContext& ctx) {
        ContinuumSetup setup = continuum_grid(p);
        setup.influx = setup.geometry == Geometry::kPlanar ? p.si("influx_per_width") : p.si("influx");
        setup.scheme = p.text("scheme") == "explicit" ? TimeScheme::kExplicit : TimeScheme::kImplicit;
        setup.explicit_dt = p.real("time_step");
        std::vector<LawRun> laws;
        for (const ParameterSet& law : p.plugins("laws")) {
          std::string label = law.type();
          for (const auto& other : laws)
            if (other.label == label) label += "_" + std::to_string(laws.size());
          laws.push_back({label, law, ctx.registry.create<TransportModel>(law, ctx.seed)});
        }
        if (setup.edge == EdgeCondition::kOutflow && setup.edge_height == 0) {
          for (const auto& law : laws)
            if (law.model->depth_weighted()) {
              Diagnostics d;
              d.add(value_problem(p, "edge_height",
                                  "a depth-weighted law (" + law.label + ") carries no flux through an edge of zero height, so "
                                  "the outflow edge would act as a wall; give h_R > 0 (a few grain diameters) or edge = \"wall\"",
                                  ErrorCategory::kPhysics));
              throw ConfigError(std::move(d));
            }
        }
        return std::make_unique<ContinuumRelaxation>(setup, ctx.registry.create<Excitation>(p.plugin("excitation"), ctx.seed),
                                                     ctx.registry.create<InitialProfile>(p.plugin("initial"), ctx.seed),
                                                     std::move(laws), p.reals("output_times"), p.real("frame_interval"));
      }));
}

}  // namespace vibroheap
