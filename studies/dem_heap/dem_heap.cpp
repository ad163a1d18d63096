// dem_heap — the thesis's numerical experiment (§4.2–§4.3, §5.2–§5.3) as one study: a heap of
// polydisperse grains is filled on a base of grains, settles at its angle of repose, and relaxes
// while the base is vibrated. The study is a composition: its keys become the settings of the
// framework's DEM run driver (dem/dem_run.hpp: phases, time steps, checkpoints and resume, the
// LAMMPS engine), which feeds the study's [[measurements]] (framework/measurements/: surface
// profiles (4.12), depth profiles, base force, W'_vib (5.2), U_g (5.4), kinetic energy, outflow,
// H5MD snapshots). What stays here: the schema, the fill's size and memory estimate, and the
// thesis's time-step rules checked before any grain exists.
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>

#include "vibroheap/core/error.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/contact_law.hpp"
#include "vibroheap/dem/dem_run.hpp"
#include "vibroheap/dem/heap.hpp"
#include "vibroheap/dem/simulation.hpp"
#include "vibroheap/excitation/excitation.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

using namespace dem;
namespace fs = std::filesystem;

// The study: a contact law, an excitation and the [[measurements]] composed into one DEM run.
class DemHeap final : public Study {
 public:
  DemHeap(std::unique_ptr<ContactLaw> law, std::unique_ptr<Excitation> excitation, DemRun run)
      : law_(std::move(law)), excitation_(std::move(excitation)), run_(std::move(run)) {}
  std::vector<std::string> engines() const override { return {"vibroheap", "lammps"}; }
  void run(RunContext& ctx) override { run_.run(ctx); }

 private:
  std::unique_ptr<ContactLaw> law_;  // the run holds references to these two
  std::unique_ptr<Excitation> excitation_;
  DemRun run_;
};

// Grains in the filled triangle (cone) at the fill's packing fraction, with diameters uniform in
// [min_diameter, 1], plus the base: what the fill will make (dem_heap_2d: 5975 estimated, 5891 free
// and 161 base grains made).
double estimated_grains(const DemRunSettings& h) {
  const double a = h.shape.min_diameter, R = h.shape.radius, phi = h.shape.packing_fraction;
  if (h.dimension == 2) return phi * R * R * h.shape.fill_slope / (kPi / 4 * (1 + a + a * a) / 3) + 2 * R;
  return phi * (kPi * R * R * R * h.shape.fill_slope / 3) / (kPi / 6 * (1 + a + a * a + a * a * a) / 4) + kPi * R * R;
}

// The engine's state and neighbour lists (~1 kB a grain) and the snapshot frames, held twice while
// run.h5 is assembled: 2D + spin + radius + id doubles per grain and frame.
double estimated_memory(const DemRunSettings& h) {
  const double grains = estimated_grains(h), frames = h.vibration_time / h.snapshot_interval + 2;
  const double per_snapshot = 8.0 * (2 * h.dimension + (h.dimension == 2 ? 1 : 3) + 2);
  return grains * (1024 + 2 * per_snapshot * frames);
}

// The thesis's time steps (§4.1), checked when the study is validated, before any grain exists:
// the smallest grain the study may draw sets the shortest collision.
void check_time_steps(const ParameterSet& p, const DemRunSettings& h, const ContactLaw& law) {
  const double smallest = 0.5 * h.shape.min_diameter, base = 0.5;
  const CollisionTimeCheck c = h.dimension == 2 ? time_step_collision<2>(law, smallest, base, true, h.time_step_pair)
                                                : time_step_collision<3>(law, smallest, base, true, h.time_step_pair);
  Diagnostics problems;
  if (!c.problem.empty()) {
    problems.add(value_problem(p, "contact", "no time step can be derived for " + c.problem, ErrorCategory::kPhysics));
    throw ConfigError(problems);
  }
  char tcol[160];
  std::snprintf(tcol, sizeof tcol, "t_col = %.4g √(d/g) for %s (thesis (4.11))", c.collision_time, c.pair.c_str());
  const auto refuse = [&](const std::string& key, const std::string& what, const std::string& fix) {
    problems.add(value_problem(p, key, what + "; " + tcol + "\n  " + fix + ", or set allow_large_timestep = true to run anyway",
                               ErrorCategory::kPhysics));
  };
  if (!h.allow_large_timestep) {
    if (h.settle_resolution < 5)
      refuse("settle_resolution", "dt = t_col/" + value_str(Value{h.settle_resolution}) + " is above the thesis's t_col/5 for building (§4.1)",
             "use settle_resolution >= 5");
    if (h.vibration_resolution < 20)
      refuse("vibration_resolution", "dt = t_col/" + value_str(Value{h.vibration_resolution}) + " is above the thesis's t_col/20 while vibrating (§4.1)",
             "use vibration_resolution >= 20");
    char limit[64];
    std::snprintf(limit, sizeof limit, "%.4g", c.collision_time / h.vibration_resolution);
    if (h.vibration_dt > c.collision_time / h.vibration_resolution)
      refuse("vibration_dt", "larger than t_col/" + value_str(Value{h.vibration_resolution}) + " = " + limit + " √(d/g)",
             "use vibration_dt <= " + std::string(limit));
  }
  if (!problems.empty()) throw ConfigError(problems);
}

}  // namespace

VIBROHEAP_PLUGIN(study, dem_heap) {
  Schema s = study_schema();
  s.choice("dimension", {"2", "3"}, "2: disks on a line of base grains; 3: spheres on a square grid").defaults(std::string("2"));
  s.real("radius", "mm", "R: half-width (2D) or radius (3D) of the base (thesis: 40 mm = 80 d)").defaults(40.0).greater_than(0);
  s.real("grain_diameter", "mm", "d: the largest grain, the DEM's unit of length (thesis 0.5 mm)").defaults(0.5).greater_than(0);
  s.real("grain_mass", "mg", "m: mass of the largest grain, the unit of mass (thesis 2.5e-4 g)").defaults(0.25).greater_than(0);
  s.real("min_diameter", "d", "smallest diameter; diameters are uniform in [min_diameter, 1] (thesis: 1/√2)")
      .defaults(0.70710678118654752).greater_than(0).at_most(1);
  s.real("fill_slope", "1", "H/R of the filled triangle (cone); must exceed the angle of repose").defaults(0.7).greater_than(0);
  s.real("packing_fraction", "1", "packing fraction aimed at by the fill (thesis: 0.75 in 2D, 0.55 in 3D); no initial overlaps")
      .defaults(0.75).greater_than(0).less_than(0.9);
  s.plugin("contact", PluginKind::kContactLaw, "the grain–grain contact law (thesis: linear_spring_dashpot, table 4.1)")
      .default_plugin = "linear_spring_dashpot";
  s.plugin("excitation", PluginKind::kExcitation, "the base motion (thesis: A = 0.04 mm, f = 200 Hz, T_a = 0.25 s)")
      .default_plugin = "sinusoidal";
  s.real("settle_resolution", "1", "settling time step dt = t_col/settle_resolution (thesis §4.1: 5; below 5 only with allow_large_timestep)").defaults(5.0).greater_than(0);
  s.real("settle_energy", "m g d", "settling ends when the kinetic energy per grain falls below this").defaults(1e-7).greater_than(0);
  s.real("settle_time", "sqrt(d/g)", "longest settling, in DEM time units").defaults(400.0).greater_than(0);
  s.real("vibration_resolution", "1", "vibration time step dt ≤ t_col/vibration_resolution (thesis §4.1: 20; below 20 only with allow_large_timestep)").defaults(20.0).greater_than(0);
  s.real("vibration_dt", "sqrt(d/g)", "vibration time step (unset: the largest dt ≤ t_col/vibration_resolution with whole steps per period)")
      .unset_by_default().greater_than(0);
  s.choice("time_step_pair", {"shortest_collision", "largest_grains"},
           "whose collision time t_col sets the time steps: shortest_collision (the fastest pair present: two of "
           "the smallest grains, or one on a base grain) or largest_grains (two grains of diameter d, the thesis's "
           "t_col of (4.10)-(4.11) with its unit mass m, and the LAMMPS decks'; 1.41x fewer steps in the thesis's heaps)")
      .defaults(std::string("shortest_collision"));
  s.flag("allow_large_timestep", "run with time steps above the thesis's t_col/5 (settling) and t_col/20 (vibration)").defaults(false);
  s.real("vibration_time", "s", "vibration after the ramp (thesis: 5 s)").defaults(5.0).greater_than(0);
  s.real("profile_interval", "s", "surface and depth profiles every this long (the lab profiler's 50 Hz: 0.02 s)").defaults(0.02).greater_than(0);
  s.real("snapshot_interval", "s", "particle snapshots every this long").defaults(0.25).greater_than(0);
  s.reals("positions", "mm", "analysis positions of the velocity and packing-fraction profiles (thesis §5.3: 10, 20, 30 mm)")
      .defaults(std::vector<double>{10.0, 20.0, 30.0}).share_as("positions");
  s.integer("depth_bins", "1", "depth bins of 1 d below the local surface").defaults(std::int64_t{40}).at_least(1);
  s.plugins("measurements", PluginKind::kMeasurement, "what is measured while the heap vibrates (`vibroheap list measurement`); "
                                                      "leave out for every registered one; a list names all that run")
      .default_every_registered = true;
  s.integer("checkpoint_steps", "1", "checkpoint every this many steps (0: only by time and on SIGINT/SIGTERM)")
      .defaults(std::int64_t{0}).at_least(0);
  s.real("checkpoint_minutes", "min", "checkpoint at least this often in wall time (0: never by time)").defaults(10.0).at_least(0);
  s.integer("threads", "1", "most OpenMP threads (0: all cores); fewer run while they are faster (a busy core, a small heap), "
                               "and the progress line says why; results are bitwise the same for any number").defaults(std::int64_t{0}).at_least(0);
  s.text("initial_state", "start from this settled heap instead of filling: a dem_heap run.h5 (its first snapshot) or a "
                          "LAMMPS dump custom file in d (relative to the study file); unset: fill and settle")
      .unset_by_default();
  s.flag("vibrate", "false: settle only and end with the settled heap (its /heap numbers and one /particles snapshot, "
                    "usable as initial_state; fig 4.2's angle of repose)").defaults(true);
  s.flag("lammps_settle", "with --engine lammps: LAMMPS fills and settles the heap too (false: vibroheap settles it and LAMMPS "
                          "vibrates it; contact histories do not cross over)").defaults(true);
  s.integer("initial_state_base_type", "1", "LAMMPS atom type of the dump's base grains, left out (the study builds its own base)")
      .defaults(std::int64_t{2});
  registry.add<Study>(
      PluginInfo{.name = "dem_heap",
                 .summary = "DEM heap on a vibrated base of grains (thesis §4.2–§5.3): settle, vibrate, measure; checkpointed",
                 .doc = "Fills a triangle (2D) or cone (3D) of polydisperse grains above a base of d = 1 grains, settles it at\n"
                        "dt = t_col/5 until its kinetic energy is below settle_energy (angle of repose from the settled\n"
                        "profile over r in [0.25R, 0.75R]), then moves the base with the excitation at dt ≤ t_col/20 (a whole\n"
                        "number of steps per period). Grains falling 3 d below the base leave. Its [[measurements]] (by\n"
                        "default all: `vibroheap list measurement`) write /profiles/h (4.12), /observables (base force,\n"
                        "vibration power (5.2) and its ratio to M g v_vib, U_g (5.4), its rate, kinetic energy, grains, outflow,\n"
                        "velocity and packing-fraction profiles), /particles (H5MD) and run.xdmf. Checkpoints in DIR/checkpoint.h5; `vibroheap resume DIR` continues bitwise, and\n"
                        "`vibroheap resume DIR --until T` lengthens a finished run to vibration_time = T. With initial_state\n"
                        "the heap of an earlier run (or a LAMMPS dump) is settled again on the base instead of filled.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<Study>([](const ParameterSet& p, const PluginContext& ctx) {
        DemRunSettings h;
        h.dimension = p.text("dimension") == "3" ? 3 : 2;
        h.units.length = p.si("grain_diameter");
        h.units.mass = p.si("grain_mass");
        const double d = h.units.length;
        h.shape.radius = p.si("radius") / d;
        h.shape.fill_slope = p.real("fill_slope");
        h.shape.packing_fraction = p.real("packing_fraction");
        h.shape.min_diameter = p.real("min_diameter");
        h.settle_resolution = p.real("settle_resolution");
        h.settle_energy = p.real("settle_energy");
        h.settle_time = p.real("settle_time");
        h.vibration_resolution = p.real("vibration_resolution");
        h.allow_large_timestep = p.flag("allow_large_timestep");
        if (p.text("time_step_pair") == "largest_grains") h.time_step_pair = TimeStepPair::kLargestGrains;
        if (p.has("vibration_dt")) h.vibration_dt = p.real("vibration_dt");
        h.vibration_time = p.real("vibration_time");
        h.profile_interval = p.real("profile_interval");
        h.snapshot_interval = p.real("snapshot_interval");
        for (double r : p.si_list("positions")) h.positions.push_back(r / d);
        h.depth_bins = static_cast<std::size_t>(p.integer("depth_bins"));
        h.checkpoint_steps = p.integer("checkpoint_steps");
        h.checkpoint_seconds = p.si("checkpoint_minutes");
        h.threads = static_cast<int>(p.integer("threads"));
        h.lammps_settle = p.flag("lammps_settle");
        h.vibrate = p.flag("vibrate");
        h.study_path = p.location().file;
        h.contact_name = p.plugin("contact").type();
        h.excitation_name = p.plugin("excitation").type();
        Diagnostics problems;
        if (p.has("initial_state")) {
          h.initial_state = study_relative_path(p, "initial_state");
          h.initial_state_base_type = p.integer("initial_state_base_type");
          std::error_code ec;
          if (!fs::is_regular_file(h.initial_state, ec))
            problems.add(value_problem(p, "initial_state", "no such file: " + h.initial_state));
        }
        for (double r : h.vibrate ? p.si_list("positions") : std::vector<double>{})  // settle only: no profiles below the surface
          if (r <= 0 || r >= p.si("radius"))
            problems.add(value_problem(p, "positions", "each position must lie inside the base, 0 < r < radius = " +
                                                           p.shown("radius") + "; got " + value_str(Value{r * 1e3}) + " mm"));
        std::set<std::string> listed;
        for (const ParameterSet& m : p.plugins("measurements"))
          if (!listed.insert(m.type()).second)
            problems.add(value_problem(p, "measurements", "'" + m.type() + "' is listed twice; each measurement writes its own "
                                                          "datasets: list it once"));
        if (h.shape.radius < 6) problems.add(value_problem(p, "radius", "must be at least 6 grain diameters (3 mm for d = 0.5 mm)"));
        if (auto memory = memory_problem(estimated_memory(h), "about " + std::to_string(std::llround(std::min(estimated_grains(h), 9e18))) +
                                                                  " grains and their snapshots");
            !memory.empty())
          problems.add(value_problem(p, "radius", "the heap " + memory + "; use a smaller radius, fewer snapshots "
                                                  "(snapshot_interval), or the LAMMPS engine on a cluster", ErrorCategory::kUsage));
        if (!problems.empty()) throw ConfigError(problems);
        auto excitation = ctx.registry.create<Excitation>(p.plugin("excitation"), ctx.seed);
        auto law = ctx.registry.create<ContactLaw>(p.plugin("contact"), ctx.seed);
        check_time_steps(p, h, *law);
        std::vector<std::unique_ptr<Measurement>> measurements;
        std::vector<std::string> names;
        for (const ParameterSet& m : p.plugins("measurements")) {
          measurements.push_back(ctx.registry.create<Measurement>(m, ctx.seed));
          names.push_back(m.type());
        }
        DemRun run(std::move(h), *law, *excitation, std::move(measurements), std::move(names));
        return std::make_unique<DemHeap>(std::move(law), std::move(excitation), std::move(run));
      }));
}

}  // namespace vibroheap
