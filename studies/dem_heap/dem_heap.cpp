// dem_heap — the thesis's numerical experiment (§4.2–§4.3, §5.2–§5.3) as one study: a heap of
// polydisperse grains is filled on a base of grains, settles at its angle of repose, and relaxes
// while the base is vibrated. In-run measurements go to the run file in SI units: surface profiles
// h(r, t) (4.12) in /profiles/h for the analysis pipeline and the fits, depth profiles of velocity
// and packing fraction, the base force, the vibration power (5.2) against M g v_vib, U_g (5.4),
// kinetic energy and outflow, H5MD particle snapshots with an XDMF file for ParaView.
//
// Long runs are safe: checkpoints (atomic) every N steps or M minutes and on SIGINT/SIGTERM hold
// the whole state; the frames measured since the previous checkpoint go into a segment file first.
// `vibroheap resume DIR` continues bitwise and assembles run.h5 from the segments at the end.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "vibroheap/analysis/profile_sequence.hpp"
#include "vibroheap/core/error.hpp"
#include "vibroheap/core/progress.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/checkpoint.hpp"
#include "vibroheap/dem/drive.hpp"
#include "vibroheap/dem/heap.hpp"
#include "vibroheap/dem/lammps.hpp"
#include "vibroheap/dem/lammps_dump.hpp"
#include "vibroheap/dem/xdmf.hpp"
#include "vibroheap/excitation/excitation.hpp"
#include "vibroheap/io/frame_store.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

using namespace dem;
namespace fs = std::filesystem;

struct HeapSettings {
  int dimension = 2;
  HeapShape shape;
  DemUnits units;
  double settle_resolution = 5, settle_energy = 1e-7, settle_time = 400;
  double vibration_resolution = 20;
  double vibration_dt = 0;                 // 0: from vibration_resolution [√(d/g)]
  bool allow_large_timestep = false;
  double vibration_time = 5;               // [s] after the ramp
  double profile_interval = 0.02;          // [s]
  double snapshot_interval = 0.25;         // [s]
  std::vector<double> positions;           // analysis positions [d]
  double window = 2.5;                     // half width of a depth-profile column [d]
  std::size_t depth_bins = 40;
  std::int64_t checkpoint_steps = 0;
  double checkpoint_seconds = 600;       // wall time between checkpoints (0: never by time)
  int threads = 0;
  double outflow_depth = 3;                // grains whose centre falls this far below the base leave [d]
  std::string initial_state;               // a settled heap to start from instead of filling (run.h5 or a LAMMPS dump)
  std::int64_t initial_state_base_type = 2;  // LAMMPS atom type of base grains, left out (the study builds its base)
  bool vibrate = true;                     // false: settle only (the angle of repose, fig 4.2)
  bool lammps_settle = true;               // --engine lammps: LAMMPS settles the heap too (false: vibroheap does)
  std::string study_path;                  // for the LAMMPS deck's header
  std::string contact_name, excitation_name;  // plugin names, for messages and the deck
};

// The per-period observables, /observables/<name>, and their units.
const std::pair<const char*, const char*> kObservables[] = {
    {"base_force", "N"},     {"vibration_power", "W"}, {"power_ratio", "1"}, {"potential_energy", "J"},
    {"potential_rate", "W"}, {"kinetic_energy", "J"},  {"grains", "1"},      {"outflow", "1"},
    {"vibration_velocity", "m/s"}, {"potential_rate_ratio", "1"}};

template <int D>
class HeapRun {
 public:
  HeapRun(const HeapSettings& s, const ContactLaw& law, const Excitation& excitation, RunContext& ctx)
      : s_(s), law_(law), excitation_(excitation), ctx_(ctx) {
    dir_ = ctx.out_dir;
    checkpoint_path_ = dir_ / "checkpoint.h5";
    // --threads first, then the study's key, then every core.
    threads_ = ctx.threads > 0 ? ctx.threads : s.threads > 0 ? s.threads : omp_get_max_threads();
    const double tau = s.units.time();
    // Vibration step: a whole number of steps per period of the excitation's highest frequency, and
    // dt ≤ t_col/resolution for the smallest grain pair (checked once grains exist).
    period_ = 1.0 / (excitation.max_frequency() * tau);
    vibration_start_ = excitation.start_time();
    define_channels();
    wall_start_ = std::chrono::steady_clock::now();
  }

  void run() {
    if (!ctx_.engine.import_dumps.empty()) return import_dumps();
    if (ctx_.engine.name == "lammps" || (ctx_.resume && checkpoint_engine() == "lammps")) return run_on_lammps();
    std::unique_ptr<DemSimulation<D>> sim = ctx_.resume ? restore() : fresh();
    if (s_.vibrate && phase_ == "done" && sim->step_count() < total_steps()) {
      // `resume --until T`: a finished run vibrates on to the longer vibration_time.
      std::fprintf(stderr, "dem_heap: lengthening the finished run from step %lld to %lld (vibration_time = %g s)\n",
                   static_cast<long long>(sim->step_count()), static_cast<long long>(total_steps()), s_.vibration_time);
      phase_ = "vibrate";
    }
    if (phase_ == "settle") {
      settle(*sim);
      if (!s_.vibrate) return end_after_settling(*sim);
      start_vibration(*sim);
    }
    if (!s_.vibrate) return finish(end_state(*sim));  // a finished settle-only run, resumed
    if (phase_ == "vibrate") vibrate(*sim);
    finish(end_state(*sim));
  }

 private:
  // ---------------------------------------------------------------- phases
  // What a run leaves for the summary, whichever engine ran it.
  struct EndState {
    std::int64_t left = 0;      // grains that left over the edge while vibrating
    std::size_t remaining = 0;  // free grains at the end
    int team = 1;               // threads (vibroheap) or ranks (LAMMPS) that ran the steps
    double weight = std::nan("");  // M g of the free grains at the end [N] (fig 6.5 scales F_b by it)
  };
  EndState end_state(const DemSimulation<D>& sim) const {
    return {sim.clock().removed - removed_before_, sim.grains().free_count(), sim.team().mostly(),
            sim.grains().total_free_mass() * s_.units.force()};
  }
  // "2 threads", or "1 of 2 threads: why".
  static std::string team_text(const ThreadTeam& team) {
    const std::string used = std::to_string(team.size()) + (team.size() == 1 ? " thread" : " threads");
    if (team.size() == team.most()) return used;
    return std::to_string(team.size()) + " of " + std::to_string(team.most()) + " threads" +
           (team.note().empty() ? "" : ": " + team.note());
  }
  // One measured configuration: free grains, the excitation's time and the base's top.
  struct Frame {
    const Grains<D>& grains;
    double seconds;
    double base_top;
    std::int64_t step;
    bool first;  // opens the first averaging window of the depth profiles
  };
  Frame frame_of(const DemSimulation<D>& sim) const {
    return {sim.grains(), seconds(sim), base_top(sim), sim.step_count(), sim.step_count() == 0};
  }

  std::unique_ptr<DemSimulation<D>> fresh() {
    std::error_code ec;
    fs::remove(checkpoint_path_, ec);
    fs::remove_all(dir_ / "segments", ec);
    Grains<D> g = initial_grains();
    DemSettings ds;
    ds.dt = settle_dt_;
    ds.threads = threads_;
    ds.outflow_level = -s_.outflow_depth;
    phase_ = "settle";
    return std::make_unique<DemSimulation<D>>(std::move(g), law_, ds);
  }

  // The filled (or loaded) heap on its base, and the time steps it implies.
  Grains<D> initial_grains() {
    Grains<D> g;
    if (s_.initial_state.empty()) {
      HeapShape shape = s_.shape;
      shape.seed = derive_seed(ctx_.seed, "dem_heap.fill");
      fill_ = build_heap(shape, g);
    } else {
      load_initial_state(g);
    }
    g.sort_spatially(kSortCell);
    settle_dt_ = shortest_collision(g, law_).collision_time / s_.settle_resolution;
    // dt ≤ t_col/vibration_resolution with a whole number of steps per period, or the user's dt
    // (rounded to whole steps per period) which is then checked against the same bound.
    const double wanted = s_.vibration_dt > 0 ? s_.vibration_dt : shortest_collision(g, law_).collision_time / s_.vibration_resolution;
    vibration_dt_ = period_ / (s_.vibration_dt > 0 ? std::max(1.0, std::round(period_ / wanted)) : std::ceil(period_ / wanted));
    check_time_step(g, law_, vibration_dt_, s_.vibration_resolution, "vibration_dt", s_.allow_large_timestep);
    if (s_.initial_state.empty())
      std::printf("dem_heap: %dD, R = %g d, %zu grains filled (packing fraction %.3f at lattice spacing %.3f d, %zu sites left empty)\n",
                  D, s_.shape.radius, fill_.grains, fill_.packing_fraction, fill_.lattice_spacing, fill_.skipped_sites);
    else
      std::printf("dem_heap: %dD, R = %g d, %zu grains from %s; settling them again on the study's base\n", D, s_.shape.radius,
                  fill_.grains, s_.initial_state.c_str());
    return g;
  }

  // A settled heap from an earlier run (the first snapshot of its /particles: the heap as vibration
  // began) or a LAMMPS dump (lengths in d, as ../shared/bench/lammps writes them), put on this
  // study's base. Contact histories are not stored there, so the settling phase runs again; it
  // ends as soon as the kinetic energy is below settle_energy (after at least 10 √(d/g)).
  void load_initial_state(Grains<D>& g) {
    std::int64_t id = add_base_grains(s_.shape.radius, g);
    const std::string& path = s_.initial_state;
    auto refuse = [&](const std::string& why) {
      throw Error(ErrorCategory::kUsage, "initial_state '" + path + "': " + why);
    };
    auto place = [&](const Vec<D>& x, double r) {
      if (!(r > 0 && r <= 0.5 * (1 + 1e-9)))
        refuse("a grain of radius " + std::to_string(r) + " d; grains must have 0 < r <= 1/2 d (the study's grain_diameter is the largest)");
      double rho = std::fabs(x[0]);
      if constexpr (D == 3) rho = std::hypot(x[0], x[1]);
      if (!(rho <= s_.shape.radius + 1) || !(x[D - 1] > 0))
        refuse("a grain at r = " + std::to_string(rho) + " d, height " + std::to_string(x[D - 1]) +
               " d lies off this study's base (R = " + std::to_string(s_.shape.radius) + " d): is the radius or grain_diameter different?");
      g.add_free(x, r, Vec<D>{}, id++);
    };
    if (path.size() > 3 && path.substr(path.size() - 3) == ".h5") {
      const InputFile in(path);
      if (!in.exists("/particles/grains/position/value"))
        refuse("has no /particles/grains snapshots (a run of the dem_heap study writes them)");
      std::vector<std::size_t> shape;
      const auto x = in.read_reals("/particles/grains/position/value", &shape);
      const auto radius = in.read_reals("/particles/grains/radius/value");
      const auto count = in.read_reals("/particles/grains/count/value");
      if (shape.size() != 3 || shape[2] != std::size_t(D))
        refuse("its grains are not " + std::to_string(D) + "D (position shape does not end in " + std::to_string(D) + ")");
      if (count.empty() || !(count[0] >= 1 && count[0] <= double(shape[1])) || radius.size() < shape[1])
        refuse("its first snapshot has no grains");
      const double L = s_.units.length;
      for (std::size_t k = 0; k < static_cast<std::size_t>(count[0]); ++k) {
        Vec<D> p;
        for (int a = 0; a < D; ++a) p[a] = x[k * D + a] / L;
        place(p, radius[k] / L);
      }
    } else {
      const DumpSnapshot dump = read_lammps_dump(path);
      if (dump.dimension != D) refuse("a " + std::to_string(dump.dimension) + "D dump for a " + std::to_string(D) + "D study");
      for (std::size_t k = 0; k < dump.id.size(); ++k) {
        if (dump.type[k] == s_.initial_state_base_type) continue;
        Vec<D> p;
        for (int a = 0; a < D; ++a) p[a] = dump.position[k][a];
        place(p, dump.radius[k]);
      }
    }
    fill_ = FillReport{g.free_count(), 0.0, 0.0, 0};
    if (fill_.grains == 0) refuse("holds no free grains");
  }

  void settle(DemSimulation<D>& sim) {
    const auto chunk = static_cast<std::int64_t>(std::ceil(1.0 / settle_dt_));  // one unit of √(d/g)
    ctx_.progress.start("settling the heap", s_.settle_time);
    double ke = sim.kinetic_energy() / std::max<std::size_t>(1, sim.grains().free_count());
    while (sim.time() < s_.settle_time) {
      sim.step();
      maybe_checkpoint(sim);
      if (sim.step_count() % chunk == 0) {
        ke = sim.kinetic_energy() / std::max<std::size_t>(1, sim.grains().free_count());
        ctx_.progress.set_detail(team_text(sim.team()));
        ctx_.progress.update(sim.time(), static_cast<std::uint64_t>(sim.step_count()), sim.grains().size());
        if (ke < s_.settle_energy && sim.time() > 10) break;
      }
    }
    ctx_.progress.finish();
    settled_.ke = ke;
    settled_.time = sim.time();
    settled_.grains = sim.grains().free_count();
    settled_.profile = surface_profile(sim.grains(), s_.shape.radius, 0.5);
    settled_.slope = repose_slope(settled_.profile, s_.shape.radius);
    settled_.base_ratio = -sim.base_force()[D - 1] / sim.grains().total_free_mass();  // T16 on the heap: 1 at rest
    std::printf("dem_heap: settled after %.1f √(d/g) (kinetic energy %.2e m g d per grain%s): %zu grains, tanθ_c = %.3f, "
                "base force / weight = %.6f\n",
                settled_.time, ke, ke < s_.settle_energy ? "" : ", above the threshold: settle_time reached", settled_.grains,
                settled_.slope, settled_.base_ratio);
  }

  // vibrate = false (fig 4.2: the angle of repose only): the settled heap is the run's one
  // snapshot, so that it can be the initial_state of vibrated runs.
  void end_after_settling(DemSimulation<D>& sim) {
    removed_before_ = sim.clock().removed;
    max_grains_ = sim.grains().free_count();
    record_snapshot(frame_of(sim));
    phase_ = "done";
    write_checkpoint(sim);
    finish(end_state(sim));
  }

  void start_vibration(DemSimulation<D>& sim) {
    sim.set_dt(vibration_dt_);
    sim.set_drive(excitation_drive(excitation_, s_.units, vibration_start_));
    sim.restart_clock(0.0);
    removed_before_ = sim.clock().removed;
    max_grains_ = sim.grains().size() - sim.grains().prescribed;
    phase_ = "vibrate";
    steps_per_period_ = static_cast<std::int64_t>(std::llround(period_ / vibration_dt_));
    record_profile(frame_of(sim));
    record_snapshot(frame_of(sim));
    previous_potential_ = sim.potential_energy();
    previous_force_ = sim.base_force()[D - 1];
    previous_base_ = sim.base().position;
    write_checkpoint(sim);
  }

  void vibrate(DemSimulation<D>& sim) {
    const double tau = s_.units.time();
    const std::int64_t total = total_steps();
    const auto per_profile = std::max<std::int64_t>(1, std::llround(s_.profile_interval / (vibration_dt_ * tau)));
    const auto per_snapshot = std::max<std::int64_t>(1, std::llround(s_.snapshot_interval / (vibration_dt_ * tau)));
    const std::int64_t per_sample = std::max<std::int64_t>(1, steps_per_period_ / 8);
    const std::int64_t per_force = std::max<std::int64_t>(1, steps_per_period_ / 32);
    ctx_.progress.start("vibrating", s_.vibration_time - vibration_start_);
    const auto started = std::chrono::steady_clock::now();
    while (sim.step_count() < total) {
      sim.step();
      const std::int64_t k = sim.step_count();
      const double force = sim.base_force()[D - 1], z = sim.base().position;
      work_ += -0.5 * (force + previous_force_) * (z - previous_base_);  // (5.2), trapezoidal in Z
      force_sum_ += force;
      previous_force_ = force;
      previous_base_ = z;
      const auto measuring = std::chrono::steady_clock::now();
      if (k % per_force == 0) {
        frames_.append("base_force/time", seconds(sim));
        frames_.append("base_force/value", force * s_.units.force());
      }
      if (k % per_sample == 0) sample_depth_profiles(frame_of(sim));
      if (k % steps_per_period_ == 0) record_observables(sim);
      if (k % per_profile == 0) record_profile(frame_of(sim));
      if (k % per_snapshot == 0) record_snapshot(frame_of(sim));
      maybe_checkpoint(sim);
      output_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - measuring).count();
      if (k % 256 == 0) {
        ctx_.progress.set_detail(team_text(sim.team()));
        ctx_.progress.update(seconds(sim) - vibration_start_, static_cast<std::uint64_t>(k), sim.grains().size());
      }
    }
    ctx_.progress.finish();
    vibration_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    phase_ = "done";
    write_checkpoint(sim);
  }

  std::int64_t total_steps() const {
    return std::llround((s_.vibration_time - vibration_start_) / (s_.units.time() * vibration_dt_));
  }
  double seconds(const DemSimulation<D>& sim) const { return vibration_start_ + sim.time() * s_.units.time(); }

  // ---------------------------------------------------------------- measurements
  void define_channels() {
    const auto bins = static_cast<std::size_t>(std::ceil(s_.shape.radius));
    const std::size_t np = s_.positions.size();
    frames_.define("profile/time", {}, "s");
    frames_.define("profile/value", {bins}, "m");
    frames_.define("depth/time", {}, "s");
    frames_.define("depth/velocity", {np, s_.depth_bins}, "m/s");
    frames_.define("depth/packing_fraction", {np, s_.depth_bins}, "1");
    frames_.define("depth/surface", {np}, "m");
    frames_.define("observables/time", {}, "s");
    for (const auto& [name, unit] : kObservables) frames_.define(std::string("observables/") + name, {}, unit);
    frames_.define("base_force/time", {}, "s");
    frames_.define("base_force/value", {}, "N");
    frames_.define("snapshot/time", {}, "s");
    frames_.define("snapshot/step", {}, "1");
    frames_.define("snapshot/count", {}, "1");
    // The snapshot rows' width (the grain count) is known once grains exist: define_snapshot_channels.
  }
  void define_snapshot_channels() {
    frames_.define("snapshot/position", {max_grains_, static_cast<std::size_t>(D)}, "m");
    frames_.define("snapshot/velocity", {max_grains_, static_cast<std::size_t>(D)}, "m/s");
    frames_.define(D == 2 ? "snapshot/omega2" : "snapshot/omega3", D == 2 ? std::vector<std::size_t>{max_grains_}
                                                                          : std::vector<std::size_t>{max_grains_, 3},
                   "1/s");
    frames_.define("snapshot/radius", {max_grains_}, "m");
    frames_.define("snapshot/id", {max_grains_}, "1");
  }

  double v_vib_dimless(const DemSimulation<D>& sim) const {
    return excitation_.vibration_velocity(seconds(sim)) / s_.units.velocity();
  }
  double base_top(const DemSimulation<D>& sim) const { return 0.5 + sim.base().position; }

  void record_profile(const Frame& f) {
    const std::vector<double> h = surface_profile(f.grains, s_.shape.radius, f.base_top);
    std::vector<double> h_m(h.size());
    for (std::size_t n = 0; n < h.size(); ++n) h_m[n] = h[n] * s_.units.length;
    frames_.append("profile/time", f.seconds);
    frames_.append("profile/value", h_m);
    if (f.first) return;  // the first frame opens the first averaging window
    // Depth profiles averaged over the window that ends here.
    const std::size_t np = s_.positions.size(), nb = s_.depth_bins;
    std::vector<double> v(np * nb, std::nan("")), phi(np * nb, std::nan("")), surface(np);
    for (std::size_t p = 0; p < np; ++p) {
      const double local = interpolate(h, s_.positions[p]);
      surface[p] = local * s_.units.length;
      const double volume = depth_bin_volume<D>(s_.positions[p], s_.window) * std::max(1.0, samples_);
      for (std::size_t b = 0; b < nb; ++b) {
        const DepthProfileSums& sum = depth_[p];
        if (sum.count[b] > 0 && velocities_measured_) v[p * nb + b] = sum.velocity[b] / sum.count[b] * s_.units.velocity();
        // Bins below the base are not part of the heap: no packing fraction there.
        if (static_cast<double>(b) < local + 1) phi[p * nb + b] = sum.volume[b] / volume;
      }
    }
    frames_.append("depth/time", f.seconds);
    frames_.append("depth/velocity", v);
    frames_.append("depth/packing_fraction", phi);
    frames_.append("depth/surface", surface);
    reset_depth_profiles();
  }
  static double interpolate(const std::vector<double>& h, double r) {
    const double x = std::clamp(r - 0.5, 0.0, static_cast<double>(h.size() - 1));
    const auto n = std::min(static_cast<std::size_t>(x), h.size() - 2);
    return h[n] + (x - static_cast<double>(n)) * (h[n + 1] - h[n]);
  }
  void reset_depth_profiles() {
    depth_.assign(s_.positions.size(), {});
    for (auto& d : depth_) d.resize(s_.depth_bins);
    samples_ = 0;
  }
  void sample_depth_profiles(const Frame& f) {
    if (s_.positions.empty()) return;
    if (depth_.size() != s_.positions.size()) reset_depth_profiles();
    const std::vector<double> h = surface_profile(f.grains, s_.shape.radius, f.base_top);
    for (std::size_t p = 0; p < s_.positions.size(); ++p)
      accumulate_depth_profile(f.grains, s_.positions[p], s_.window, interpolate(h, s_.positions[p]), f.base_top, depth_[p]);
    samples_ += 1;
  }

  void record_observables(const DemSimulation<D>& sim) {
    const double period_time = static_cast<double>(steps_per_period_) * vibration_dt_;
    const double mass = sim.grains().total_free_mass();
    const double power = work_ / period_time, v_vib = v_vib_dimless(sim);
    const double potential = sim.potential_energy();
    frames_.append("observables/time", seconds(sim));
    frames_.append("observables/base_force", force_sum_ / static_cast<double>(steps_per_period_) * s_.units.force());
    frames_.append("observables/vibration_power", power * s_.units.power());
    frames_.append("observables/power_ratio", v_vib > 0 ? power / (mass * v_vib) : std::nan(""));
    frames_.append("observables/potential_energy", potential * s_.units.energy());
    frames_.append("observables/potential_rate", (potential - previous_potential_) / period_time * s_.units.power());
    frames_.append("observables/kinetic_energy", sim.kinetic_energy() * s_.units.energy());
    frames_.append("observables/grains", static_cast<double>(sim.grains().free_count()));
    frames_.append("observables/outflow", static_cast<double>(sim.clock().removed - removed_before_));
    frames_.append("observables/vibration_velocity", v_vib * s_.units.velocity());
    // Fig 5.4's inset: the rate at which the heap loses potential energy against W_vib^tot = M g v_vib (5.1).
    frames_.append("observables/potential_rate_ratio",
                   v_vib > 0 ? -(potential - previous_potential_) / period_time / (mass * v_vib) : std::nan(""));
    previous_potential_ = potential;
    work_ = 0;
    force_sum_ = 0;
  }

  void record_snapshot(const Frame& f) {
    if (!snapshot_channels_) {
      define_snapshot_channels();
      snapshot_channels_ = true;
    }
    const Grains<D>& g = f.grains;
    const std::size_t n = g.free_count(), nb = g.prescribed, spin = kSpin;
    if (n > max_grains_)  // grains only leave; an imported frame with more is not of this run
      throw Error(ErrorCategory::kIo, "a snapshot at t = " + exact_number_str(f.seconds) + " s holds " + std::to_string(n) +
                                          " grains, more than the " + std::to_string(max_grains_) + " the run started vibrating with");
    std::vector<double> x(max_grains_ * D, std::nan("")), v(max_grains_ * D, std::nan("")), w(max_grains_ * spin, std::nan(""));
    std::vector<double> r(max_grains_, std::nan("")), id(max_grains_, -1);
    const double L = s_.units.length, V = s_.units.velocity(), W = 1 / s_.units.time();
    for (std::size_t k = 0; k < n; ++k) {
      for (int a = 0; a < D; ++a) {
        x[k * D + a] = g.position[nb + k][a] * L;
        v[k * D + a] = g.velocity[nb + k][a] * V;
      }
      if constexpr (D == 2) {
        w[k] = g.omega[nb + k] * W;
      } else {
        for (int a = 0; a < 3; ++a) w[k * 3 + a] = g.omega[nb + k][a] * W;
      }
      r[k] = g.radius[nb + k] * L;
      id[k] = static_cast<double>(g.id[nb + k]);
    }
    frames_.append("snapshot/time", f.seconds);
    frames_.append("snapshot/step", static_cast<double>(f.step));
    frames_.append("snapshot/count", static_cast<double>(n));
    frames_.append("snapshot/position", x);
    frames_.append("snapshot/velocity", v);
    frames_.append(D == 2 ? "snapshot/omega2" : "snapshot/omega3", w);
    frames_.append("snapshot/radius", r);
    frames_.append("snapshot/id", id);
  }

  // ---------------------------------------------------------------- checkpoints
  fs::path segment_path(std::int64_t k) const {
    char name[32];
    std::snprintf(name, sizeof name, "segment_%06lld.h5", static_cast<long long>(k));
    return dir_ / "segments" / name;
  }

  void maybe_checkpoint(const DemSimulation<D>& sim) {
    const std::int64_t k = sim.step_count();
    bool due = s_.checkpoint_steps > 0 && k % s_.checkpoint_steps == 0;
    if (!due && k % 512 == 0 && s_.checkpoint_seconds > 0)
      due = std::chrono::steady_clock::now() - last_checkpoint_ > std::chrono::duration<double>(s_.checkpoint_seconds);
    const bool interrupted = interrupt_requested();
    if (!due && !interrupted) return;
    write_checkpoint(sim);
    if (interrupted) {
      std::ostringstream msg;
      msg << "interrupted during " << (phase_ == "settle" ? "settling" : "vibration") << " at step " << k
          << ": checkpoint written to " << checkpoint_path_.string() << "\n  continue with: vibroheap resume " << dir_.string();
      throw Error(interrupt_category(), msg.str());
    }
  }

  // What `vibroheap resume` rebuilds the study from, whichever engine runs it.
  StudyState study_for_resume() const {
    StudyState st;
    st.texts["study_text"] = ctx_.study_file ? ctx_.study_file->text : "";
    st.texts["study_path"] = ctx_.study_file ? ctx_.study_file->path : "";
    std::string overrides;
    if (ctx_.study_file)
      for (const auto& o : ctx_.study_file->overrides) overrides += o + "\n";
    st.texts["overrides"] = overrides;
    st.numbers["dimension"] = {double(D)};
    return st;
  }

  void write_checkpoint(const DemSimulation<D>& sim) {
    if (!frames_.empty()) {
      OutputFile segment(segment_path(segments_));
      frames_.write(segment);
      segment.commit();
      frames_.clear();
      ++segments_;
    }
    OutputFile out(checkpoint_path_);
    write_dem_state(out, "/dem", sim);
    StudyState st = study_for_resume();
    st.texts["phase"] = phase_;
    st.numbers["segments"] = {double(segments_)};
    st.numbers["dt"] = {settle_dt_, vibration_dt_, sim.settings().dt};
    st.numbers["fill"] = {double(fill_.grains), fill_.packing_fraction, fill_.lattice_spacing, double(fill_.skipped_sites)};
    st.numbers["settled"] = {settled_.ke, settled_.time, double(settled_.grains), settled_.slope, settled_.base_ratio};
    st.numbers["settled_profile"] = settled_.profile;
    st.numbers["vibration"] = {double(removed_before_), double(max_grains_), double(steps_per_period_), work_, force_sum_,
                               previous_force_, previous_base_, previous_potential_, samples_};
    for (std::size_t p = 0; p < depth_.size(); ++p) {
      st.numbers["depth_count_" + std::to_string(p)] = depth_[p].count;
      st.numbers["depth_velocity_" + std::to_string(p)] = depth_[p].velocity;
      st.numbers["depth_volume_" + std::to_string(p)] = depth_[p].volume;
    }
    write_study_state(out, st);
    out.commit();
    last_checkpoint_ = std::chrono::steady_clock::now();
  }

  std::unique_ptr<DemSimulation<D>> restore() {
    if (!fs::exists(checkpoint_path_))
      throw Error(ErrorCategory::kIo, "no checkpoint to resume in " + dir_.string() + " (expected " + checkpoint_path_.string() + ")");
    const InputFile in(checkpoint_path_);
    const StudyState st = read_study_state(in);
    if (const std::int64_t dimension = st.whole("dimension", 2, 3); dimension != D)
      throw Error(ErrorCategory::kIo, "checkpoint " + checkpoint_path_.string() + " holds a " + std::to_string(dimension) +
                                          "D heap, the study a " + std::to_string(D) + "D one");
    DemState<D> state = read_dem_state<D>(in, "/dem");
    phase_ = st.text("phase", {"settle", "vibrate", "done"});
    segments_ = st.whole("segments", 0, 1e9);
    // Segments written after this checkpoint are re-measured, bit for bit, from here.
    for (std::int64_t k = segments_;; ++k) {
      std::error_code ec;
      if (!fs::remove(segment_path(k), ec)) break;
    }
    for (std::int64_t k = 0; k < segments_; ++k)
      if (!fs::exists(segment_path(k)))
        throw Error(ErrorCategory::kIo, "checkpoint " + checkpoint_path_.string() + " needs " + segment_path(k).string() +
                                            ", which is missing: the frames measured before it are lost; start the run again");
    const auto& dt = st.values("dt", 3);
    for (double x : dt)
      if (!(x > 0)) throw Error(ErrorCategory::kIo, "checkpoint " + checkpoint_path_.string() + " is damaged: a time step is not > 0");
    settle_dt_ = dt[0];
    vibration_dt_ = dt[1];
    const auto& fill = st.values("fill", 4);
    fill_ = FillReport{static_cast<std::size_t>(fill[0] >= 0 ? fill[0] : 0), fill[1], fill[2],
                       static_cast<std::size_t>(fill[3] >= 0 ? fill[3] : 0)};
    const auto& settled = st.values("settled", 5, phase_ != "settle");  // measured when settling ends
    settled_ = {settled[0], settled[1], static_cast<std::size_t>(settled[2] >= 0 ? settled[2] : 0), settled[3], settled[4],
                st.values("settled_profile")};
    const auto& v = st.values("vibration", 9);
    removed_before_ = static_cast<std::int64_t>(v[0]);
    // max_grains: the free grains when vibration began, no fewer than are left (grains only leave).
    const double free_now = double(state.grains.size() - state.grains.prescribed);
    if (v[2] < 1 || v[0] < 0 || v[1] != std::floor(v[1]) || (phase_ != "settle" && !(v[1] >= free_now && v[1] < 1e12)))
      throw Error(ErrorCategory::kIo, "checkpoint " + checkpoint_path_.string() + " is damaged: its vibration counters are out of range");
    max_grains_ = static_cast<std::size_t>(v[1]);
    steps_per_period_ = static_cast<std::int64_t>(v[2]);
    work_ = v[3];
    force_sum_ = v[4];
    previous_force_ = v[5];
    previous_base_ = v[6];
    previous_potential_ = v[7];
    samples_ = v[8];
    if (st.numbers.count("depth_count_0")) {
      depth_.assign(s_.positions.size(), {});
      for (std::size_t p = 0; p < depth_.size(); ++p) {
        depth_[p].count = st.values("depth_count_" + std::to_string(p), s_.depth_bins);
        depth_[p].velocity = st.values("depth_velocity_" + std::to_string(p), s_.depth_bins);
        depth_[p].volume = st.values("depth_volume_" + std::to_string(p), s_.depth_bins);
      }
    }
    if (phase_ != "settle") {
      define_snapshot_channels();
      snapshot_channels_ = true;
    }
    DemSettings ds;
    ds.dt = dt[2];
    ds.threads = threads_;
    ds.outflow_level = -s_.outflow_depth;
    BaseDrive drive = phase_ == "settle" ? BaseDrive{} : excitation_drive(excitation_, s_.units, vibration_start_);
    std::fprintf(stderr, "dem_heap: resuming at step %lld of the %s phase from %s\n", static_cast<long long>(state.clock.step),
                 phase_ == "settle" ? "settling" : "vibration", checkpoint_path_.c_str());
    return std::make_unique<DemSimulation<D>>(std::move(state.grains), std::move(state.contacts), law_, ds, std::move(drive),
                                              state.clock);
  }


  // ---------------------------------------------------------------- the LAMMPS engine (docs/lammps.md)
  fs::path lammps_dir() const { return dir_ / "lammps"; }
  std::string checkpoint_engine() const {
    if (!fs::exists(checkpoint_path_)) return "vibroheap";
    const StudyState st = read_study_state(InputFile(checkpoint_path_));
    return st.texts.count("engine") ? st.texts.at("engine") : "vibroheap";
  }

  LammpsDeck lammps_deck() const {
    LammpsDeck k;
    k.dimension = D;
    k.units = s_.units;
    k.radius = s_.shape.radius;
    k.study_path = s_.study_path;
    k.contact_name = s_.contact_name;
    k.excitation_name = s_.excitation_name;
    std::string refusal;
    k.pair_coeff = law_.lammps_pair_coeff(refusal);
    if (k.pair_coeff.empty())
      throw Error(ErrorCategory::kUsage, "LAMMPS engine: the contact law '" + s_.contact_name + "' cannot be exported: " + refusal +
                                             "\n  exportable: linear_spring_dashpot, hertz_mindlin (docs/lammps.md)");
    k.motion = excitation_.lammps_motion();
    if (k.motion.position.empty())
      throw Error(ErrorCategory::kUsage, "LAMMPS engine: the excitation '" + s_.excitation_name + "' cannot be exported: " +
                                             k.motion.refusal + "\n  exportable: sinusoidal, square_wave, seismic_decay, random_acoustic (docs/lammps.md)");
    k.excitation_start = vibration_start_;
    k.settle = s_.lammps_settle;
    k.settle_dt = settle_dt_;
    k.settle_time = s_.settle_time;
    k.settle_energy = s_.settle_energy;
    k.vibration_dt = vibration_dt_;
    k.vibration_steps = total_steps();
    k.steps_per_period = std::llround(period_ / vibration_dt_);
    const double tau = s_.units.time();
    k.profile_steps = std::max<std::int64_t>(1, std::llround(s_.profile_interval / (vibration_dt_ * tau)));
    k.snapshot_steps = std::max<std::int64_t>(1, std::llround(s_.snapshot_interval / (vibration_dt_ * tau)));
    k.restart_steps = s_.checkpoint_steps > 0 ? s_.checkpoint_steps : k.snapshot_steps;
    k.outflow_depth = s_.outflow_depth;
    return k;
  }

  // What `resume` needs besides LAMMPS's restart: the study, the time steps, the fill and (when
  // vibroheap settled the heap) the settled state.
  void write_lammps_checkpoint(const LammpsLaunch& launch) {
    OutputFile out(checkpoint_path_);
    StudyState st = study_for_resume();
    st.texts["engine"] = "lammps";
    st.texts["phase"] = "lammps";
    st.texts["launcher"] = launch.launcher;
    st.numbers["ranks"] = {double(launch.ranks)};
    st.numbers["dt"] = {settle_dt_, vibration_dt_};
    st.numbers["fill"] = {double(fill_.grains), fill_.packing_fraction, fill_.lattice_spacing, double(fill_.skipped_sites)};
    st.numbers["settled"] = {settled_.ke, settled_.time, double(settled_.grains), settled_.slope, settled_.base_ratio, previous_potential_};
    st.numbers["settled_profile"] = settled_.profile;
    write_study_state(out, st);
    out.commit();
  }
  void read_lammps_checkpoint(LammpsLaunch& launch) {
    const StudyState st = read_study_state(InputFile(checkpoint_path_));
    launch.launcher = st.text("launcher");
    launch.ranks = static_cast<int>(st.whole("ranks", 1, 1e7));
    const auto& dt = st.values("dt", 2);
    if (!(dt[0] > 0 && dt[1] > 0))
      throw Error(ErrorCategory::kIo, "checkpoint " + checkpoint_path_.string() + " is damaged: a time step is not > 0");
    settle_dt_ = dt[0];
    vibration_dt_ = dt[1];
    const auto& fill = st.values("fill", 4);
    fill_ = FillReport{static_cast<std::size_t>(std::max(0.0, fill[0])), fill[1], fill[2], static_cast<std::size_t>(std::max(0.0, fill[3]))};
    const auto& settled = st.values("settled", 6, false);
    settled_ = {settled[0], settled[1], static_cast<std::size_t>(std::max(0.0, settled[2])), settled[3], settled[4], st.values("settled_profile", 0, false)};
    previous_potential_ = settled[5];
  }

  void run_on_lammps() {
    lammps_ = true;
    if (!s_.vibrate)
      throw Error(ErrorCategory::kUsage, "LAMMPS engine: vibrate = false (settle only) runs on vibroheap's own engine; leave out --engine lammps");
    if (!ctx_.engine.export_only) lammps_executable();  // a missing lmp is said before the heap is built
    const fs::path ldir = lammps_dir();
    LammpsLaunch launch{ctx_.engine.launcher, ctx_.engine.ranks};
    std::string restart = "none", phase = s_.lammps_settle ? "settle" : "vibrate";
    int session = 0;
    if (ctx_.resume) {
      read_lammps_checkpoint(launch);
      // The newest restart LAMMPS wrote: its own (every restart_steps) or the one of the halt.
      fs::file_time_type newest{};
      for (const char* p : {"settle", "vibrate"})
        for (const char* suffix : {".restart", ".a.restart", ".b.restart"}) {
          const fs::path f = ldir / (std::string(p) + suffix);
          std::error_code ec;
          const auto time = fs::last_write_time(f, ec);
          if (!ec && (restart == "none" || time > newest)) {
            newest = time;
            restart = f.filename().string();
            phase = p;
          }
        }
      while (fs::exists(ldir / ("log." + std::to_string(session) + ".lammps"))) ++session;
      if (!fs::exists(ldir / "done") && restart == "none")
        throw Error(ErrorCategory::kIo, "no LAMMPS restart in " + ldir.string() + " to continue from; start the run again with --overwrite");
      std::fprintf(stderr, "dem_heap: resuming the LAMMPS run from %s (%s)\n", (ldir / restart).c_str(), phase.c_str());
    } else {
      std::error_code ec;
      fs::remove(checkpoint_path_, ec);
      fs::remove_all(ldir, ec);
      fs::create_directories(ldir);
      Grains<D> g = initial_grains();
      if (!s_.lammps_settle) {  // vibroheap settles; LAMMPS vibrates what it left
        DemSettings ds;
        ds.dt = settle_dt_;
        ds.threads = threads_;
        ds.outflow_level = -s_.outflow_depth;
        DemSimulation<D> sim(std::move(g), law_, ds);
        settle(sim);
        previous_potential_ = sim.potential_energy();
        g = sim.grains();
      }
      const LammpsDeck deck = lammps_deck();
      // Keys with no LAMMPS form are said, not dropped silently.
      std::printf("dem_heap: LAMMPS restarts every %lld steps (checkpoint_steps, else snapshot_interval); checkpoint_minutes "
                  "has no LAMMPS form%s\n", static_cast<long long>(deck.restart_steps),
                  s_.threads > 0 ? "; threads does not apply (LAMMPS runs MPI ranks: --np)" : "");
      write_file_atomically(ldir / LammpsFiles::kDeck, lammps_deck_text(deck));
      write_lammps_data(ldir / LammpsFiles::kData, g, deck);
      if (ctx_.engine.export_only) {
        std::printf("wrote %s\nwrote %s (%zu grains)\n  run it: cd %s && lmp -in %s   (or mpirun -np N lmp -in %s)\n",
                    (ldir / LammpsFiles::kDeck).c_str(), (ldir / LammpsFiles::kData).c_str(), g.size(), ldir.c_str(),
                    LammpsFiles::kDeck, LammpsFiles::kDeck);
        return;
      }
      write_lammps_checkpoint(launch);
    }
    if (!fs::exists(ldir / "done")) {
      try {
        report_ = run_lammps(ldir, LammpsFiles::kDeck, "log." + std::to_string(session) + ".lammps", launch,
                             {{"resume", restart == "none" ? "0" : "1"}, {"restart_file", restart}, {"phase", phase}, {"session", std::to_string(session)}}, ctx_.progress);
      } catch (const Error& e) {
        if (e.category() != interrupt_category()) throw;
        throw Error(e.category(), std::string("interrupted: ") + e.what() + "\n  continue with: vibroheap resume " + dir_.string());
      }
      write_file_atomically(ldir / "done", report_.version + "\n" + report_.command + "\n");
    } else {
      std::ifstream done(ldir / "done");
      std::getline(done, report_.version);
      std::getline(done, report_.command);
    }
    import_lammps_run(launch);
  }

  std::vector<fs::path> session_files(const std::string& stem, const std::string& extension) const {
    std::vector<fs::path> files;
    for (int k = 0;; ++k) {
      const fs::path f = lammps_dir() / (stem + "." + std::to_string(k) + extension);
      if (!fs::exists(f)) {
        if (!fs::exists(lammps_dir() / ("log." + std::to_string(k) + ".lammps"))) break;
        continue;
      }
      files.push_back(f);
    }
    return files;
  }

  // Free grains of a dump frame (every type but `base_type`), and its base's mean height.
  static Grains<D> frame_grains(const DumpFrame& frame, std::int64_t base_type, double* base_height = nullptr) {
    Grains<D> g;
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < frame.id.size(); ++k) {
      if (frame.type[k] == base_type) {
        sum += frame.position[k][D - 1];
        ++n;
        continue;
      }
      Vec<D> x, v;
      for (int a = 0; a < D; ++a) {
        x[a] = frame.position[k][a];
        v[a] = frame.velocity[k][a];
      }
      g.add_free(x, frame.radius[k], v, frame.id[k]);
      if constexpr (D == 2) {
        g.omega.back() = frame.omega[k][2];
      } else {
        for (int a = 0; a < 3; ++a) g.omega.back()[a] = frame.omega[k][a];
      }
    }
    if (base_height) *base_height = n ? sum / double(n) : 0.0;
    return g;
  }

  void settled_from(const Grains<D>& g, double base_top) {
    settled_.grains = g.free_count();
    settled_.profile = surface_profile(g, s_.shape.radius, base_top);
    settled_.slope = repose_slope(settled_.profile, s_.shape.radius);
  }

  // LAMMPS's outputs (DIR/lammps) into the same channels as vibroheap's own engine measures.
  void import_lammps_run(const LammpsLaunch& launch) {
    const fs::path ldir = lammps_dir();
    const double tau = s_.units.time(), L = s_.units.length;
    steps_per_period_ = std::llround(period_ / vibration_dt_);
    if (s_.lammps_settle) {
      const auto rows = read_lammps_table({ldir / "settled.txt"});
      if (rows.empty() || rows[0].size() < 6) throw Error(ErrorCategory::kIo, "LAMMPS wrote no settled state in " + (ldir / "settled.txt").string());
      const auto& r = rows[0];
      read_lammps_dump_frames({ldir / "settled.dump"}, [&](const DumpFrame& f) { settled_from(frame_grains(f, 2), 0.5); });
      settled_.time = r[0];
      settled_.ke = r[1];
      settled_.base_ratio = r[4] > 0 ? -r[3] / r[4] : std::nan("");
      previous_potential_ = r[5];
      std::printf("dem_heap (LAMMPS): settled after %.1f √(d/g) (kinetic energy %.2e m g d per grain): %zu grains, tanθ_c = %.3f\n",
                  settled_.time, settled_.ke, settled_.grains, settled_.slope);
    }
    max_grains_ = settled_.grains;
    auto seconds_at = [&](double step) { return vibration_start_ + step * vibration_dt_ * tau; };
    auto base_top_at = [&](double t) { return 0.5 + excitation_.motion(t).position / L; };
    reset_depth_profiles();
    read_lammps_dump_frames(session_files("profiles", ".dump"), [&](const DumpFrame& f) {
      const Grains<D> g = frame_grains(f, 2);
      const double t = seconds_at(double(f.timestep));
      const Frame frame{g, t, base_top_at(t), f.timestep, f.timestep == 0};
      if (!frame.first) sample_depth_profiles(frame);  // one instantaneous sample per frame, as the thesis's
      record_profile(frame);
      if (frame.first) reset_depth_profiles();
    });
    read_lammps_dump_frames(session_files("snapshots", ".dump"), [&](const DumpFrame& f) {
      const Grains<D> g = frame_grains(f, 2);
      const double t = seconds_at(double(f.timestep));
      record_snapshot(Frame{g, t, base_top_at(t), f.timestep, false});
    });
    // Means over each period (ending at its step) and the values at its end, joined by step.
    const auto means = read_lammps_table(session_files("period_means", ".txt"));
    std::map<double, std::vector<double>> ends;
    for (auto& row : read_lammps_table(session_files("period_ends", ".txt"))) ends[row[0]] = row;
    const double period_time = double(steps_per_period_) * vibration_dt_;
    double left = 0, remaining = double(settled_.grains), weight = std::nan("");
    for (const auto& m : means) {
      const auto found = ends.find(m[0]);
      if (m.size() < 3 || found == ends.end() || found->second.size() < 5)
        throw Error(ErrorCategory::kIo, "LAMMPS's period tables in " + ldir.string() + " do not match at step " + lammps_number(m[0]));
      const auto& e = found->second;
      const double t = seconds_at(m[0]), v_vib = excitation_.vibration_velocity(t) / s_.units.velocity();
      frames_.append("observables/time", t);
      frames_.append("observables/base_force", m[1] * s_.units.force());
      frames_.append("observables/vibration_power", m[2] * s_.units.power());
      frames_.append("observables/power_ratio", v_vib > 0 && e[4] > 0 ? m[2] / (e[4] * v_vib) : std::nan(""));
      frames_.append("observables/potential_energy", e[1] * s_.units.energy());
      frames_.append("observables/potential_rate", (e[1] - previous_potential_) / period_time * s_.units.power());
      frames_.append("observables/kinetic_energy", e[2] * s_.units.energy());
      frames_.append("observables/grains", e[3]);
      frames_.append("observables/outflow", double(settled_.grains) - e[3]);
      frames_.append("observables/vibration_velocity", v_vib * s_.units.velocity());
      frames_.append("observables/potential_rate_ratio",
                     v_vib > 0 && e[4] > 0 ? -(e[1] - previous_potential_) / period_time / (e[4] * v_vib) : std::nan(""));
      previous_potential_ = e[1];
      left = double(settled_.grains) - e[3];
      remaining = e[3];
      weight = e[4] * s_.units.force();
    }
    for (const auto& row : read_lammps_table(session_files("base_force", ".txt"))) {
      if (row[0] == 0) continue;  // vibroheap's samples start after the first step
      frames_.append("base_force/time", seconds_at(row[0]));
      frames_.append("base_force/value", row[1] * s_.units.force());
    }
    OutputFile& out = ctx_.out;
    out.set_attribute("/engine", "name", std::string("lammps"));
    out.set_attribute("/engine", "version", report_.version);
    out.set_attribute("/engine", "command", report_.command);
    out.set_attribute("/engine", "ranks", static_cast<std::int64_t>(launch.ranks));
    out.set_attribute("/engine", "settled_by", std::string(s_.lammps_settle ? "lammps" : "vibroheap"));
    std::ifstream deck(ldir / LammpsFiles::kDeck);
    out.set_attribute("/engine", "deck", std::string(std::istreambuf_iterator<char>(deck), {}));
    out.set_attribute("/engine", "depth_profile_samples", std::string("one instantaneous sample per profile frame"));
    finish(EndState{static_cast<std::int64_t>(left), static_cast<std::size_t>(remaining), launch.ranks, weight});
  }

  // `vibroheap import lammps DUMP...`: any dump sequence measured as a run of this study would be.
  void import_dumps() {
    lammps_ = true;
    const auto& files = ctx_.engine.import_dumps;
    const std::int64_t base_type = ctx_.engine.import_base_type;
    const double tau = s_.units.time();
    std::size_t frames = 0, most = 0, base_grains = 0;
    bool timed = true, velocities = true;
    read_lammps_dump_frames(files, [&](const DumpFrame& f) {
      if (f.dimension != D)
        throw Error(ErrorCategory::kUsage, "import lammps: the dumps are " + std::to_string(f.dimension) + "D, the geometry asked for is " +
                                               (D == 2 ? "planar (2D)" : "axisymmetric (3D)"));
      std::size_t base = 0;
      for (int type : f.type) base += type == base_type;
      most = std::max(most, f.id.size() - base);
      if (frames == 0) base_grains = base;
      timed = timed && std::isfinite(f.time);
      velocities = velocities && f.has_velocity;
      ++frames;
    });
    if (!timed && !(ctx_.engine.import_dt > 0))
      throw Error(ErrorCategory::kUsage, "import lammps: the dumps carry no ITEM: TIME (dump_modify time yes); give the time step with --dt (in sqrt(d/g))");
    max_grains_ = most;
    velocities_measured_ = velocities;
    unmeasured_ = {"base_force", "vibration_power", "power_ratio", "potential_rate", "vibration_velocity", "potential_rate_ratio"};
    if (!velocities) unmeasured_.insert({"kinetic_energy", "velocity_profile"});
    std::printf("dem_heap: importing %zu frames of %zu files (%zu base grains of type %lld)%s\n", frames, files.size(), base_grains,
                static_cast<long long>(base_type), velocities ? "" : "; the dumps hold no velocities: no velocity profiles or kinetic energy");
    reset_depth_profiles();
    bool first = true;
    read_lammps_dump_frames(files, [&](const DumpFrame& f) {
      double base_height = 0;
      const Grains<D> g = frame_grains(f, base_type, &base_height);
      const double t = (timed ? f.time : double(f.timestep) * ctx_.engine.import_dt) * tau;
      const Frame frame{g, t, 0.5 + base_height, f.timestep, first};
      if (first) settled_from(g, frame.base_top);
      if (!first) sample_depth_profiles(frame);
      record_profile(frame);
      record_snapshot(frame);
      if (first) reset_depth_profiles();
      double kinetic = 0, potential = 0;
      for (std::size_t i = 0; i < g.size(); ++i) {
        kinetic += 0.5 * g.mass(i) * norm2(g.velocity[i]);
        potential += g.mass(i) * g.position[i][D - 1];
      }
      frames_.append("observables/time", t);
      for (const auto& [name, unit] : kObservables)  // what a dump cannot give stays NaN (and is not written)
        if (unmeasured_.count(name)) frames_.append(std::string("observables/") + name, std::nan(""));
      frames_.append("observables/potential_energy", potential * s_.units.energy());
      if (velocities) frames_.append("observables/kinetic_energy", kinetic * s_.units.energy());
      frames_.append("observables/grains", double(g.free_count()));
      frames_.append("observables/outflow", double(settled_.grains) - double(g.free_count()));
      first = false;
    });
    OutputFile& out = ctx_.out;
    out.set_attribute("/engine", "name", std::string("lammps (imported dumps)"));
    std::string names;
    for (const auto& f : files) names += (names.empty() ? "" : "\n") + f.string();
    out.set_attribute("/engine", "dumps", names);
    out.set_attribute("/engine", "depth_profile_samples", std::string("one instantaneous sample per frame"));
    const std::size_t last = frames_["observables/grains"].data.empty() ? 0 : std::size_t(frames_["observables/grains"].data.back());
    finish(EndState{static_cast<std::int64_t>(settled_.grains) - static_cast<std::int64_t>(last), last, 1});
  }

  // ---------------------------------------------------------------- output
  void finish(const EndState& end) {
    // All frames: the segments in order, then what is still in memory.
    FrameStore all = frames_.empty_copy();
    for (std::int64_t k = 0; k < segments_; ++k) all.append_file(InputFile(segment_path(k)));
    all.append_all(frames_);
    OutputFile& out = ctx_.out;
    const double L = s_.units.length;
    const bool vibrated = s_.vibrate;  // false: a settle-only run (fig 4.2) has only the settled heap
    const bool powered = vibrated && !unmeasured_.count("power_ratio");
    const std::size_t np = vibrated ? s_.positions.size() : 0, nb = s_.depth_bins;
    double mean_ratio = std::nan(""), mean_potential_ratio = std::nan("");
    // Surface profiles: the analysis pipeline and the fits read /profiles/h.
    ProfileSequence seq;
    seq.geometry = D == 2 ? Geometry::kPlanar : Geometry::kAxisymmetric;
    const std::size_t bins = all["profile/value"].row_shape[0];
    for (std::size_t n = 0; n < bins; ++n) seq.r.push_back((static_cast<double>(n) + 0.5) * L);
    if (vibrated) {
      for (std::size_t f = 0; f < all["profile/time"].rows; ++f)
        seq.add_frame(all["profile/time"].data[f], std::span<const double>(all["profile/value"].data.data() + f * bins, bins));
      ctx_.publish_profiles("h", seq);
      // Observables.
      const auto& t = all["observables/time"].data;
      for (const auto& [name, unit] : kObservables)
        if (!unmeasured_.count(name)) out.write_series(std::string("/observables/") + name, t, all[std::string("observables/") + name].data, unit);
      if (powered) {
        std::vector<double> reference(t.size(), 2 / M_PI);
        out.write_series("/observables/power_ratio_two_over_pi", t, reference, "1");
        out.write_series("/observables/base_force_samples", all["base_force/time"].data, all["base_force/value"].data, "N");
      }
      // Depth profiles.
      out.write_series("/observables/velocity_profile", all["depth/time"].data, all["depth/velocity"].data, "m/s", {np, nb});
      out.write_series("/observables/packing_fraction_profile", all["depth/time"].data, all["depth/packing_fraction"].data, "1", {np, nb});
      out.write_series("/observables/profile_surface", all["depth/time"].data, all["depth/surface"].data, "m", {np});
      std::vector<double> depth(nb), positions(np);
      for (std::size_t b = 0; b < nb; ++b) depth[b] = (static_cast<double>(b) + 0.5) * L;
      for (std::size_t p = 0; p < np; ++p) positions[p] = s_.positions[p] * L;
      out.write("/observables/velocity_profile/depth", std::span<const double>(depth), "m");
      out.write("/observables/velocity_profile/positions", std::span<const double>(positions), "m");
      // The same per analysis position, [time × depth], for plotting and for fitting (5.5).
      const std::size_t frames = all["depth/time"].rows;
      for (std::size_t p = 0; p < np; ++p) {
        std::vector<double> v(frames * nb), phi(frames * nb);
        for (std::size_t f = 0; f < frames; ++f)
          for (std::size_t b = 0; b < nb; ++b) {
            v[f * nb + b] = all["depth/velocity"].data[(f * np + p) * nb + b];
            phi[f * nb + b] = all["depth/packing_fraction"].data[(f * np + p) * nb + b];
          }
        const std::string suffix = "/position_" + std::to_string(p);
        out.write("/observables/velocity_profile" + suffix, std::span<const double>(v), "m/s", {frames, nb});
        out.write("/observables/packing_fraction_profile" + suffix, std::span<const double>(phi), "1", {frames, nb});
      }
      // The depth profiles go on to the shear-band stage of the [analysis] (study/shear_band.hpp).
      if (np > 0 && !unmeasured_.count("velocity_profile"))
        ctx_.publish_depth_profiles("h", DepthProfiles{positions, depth, L, all["depth/time"].data, all["depth/velocity"].data,
                                                       all["depth/packing_fraction"].data});
      // Fig 6.5: F_b/(M g) over the last four periods, M the free grains' mass at the end.
      if (powered && end.weight > 0 && all["base_force/time"].rows > 0) {
        const auto& ft = all["base_force/time"].data;
        const auto& fv = all["base_force/value"].data;
        const double T = period_ * s_.units.time(), from = ft.back() - 4 * T;
        std::vector<double> phase, over_weight;
        for (std::size_t k = 0; k < ft.size(); ++k)
          if (ft[k] > from) {
            phase.push_back((ft[k] - from) / T);
            over_weight.push_back(-fv[k] / end.weight);
          }
        out.write("/observables/base_force_periods/t_over_T", std::span<const double>(phase), "1");
        out.write("/observables/base_force_periods/over_weight", std::span<const double>(over_weight), "1");
        out.set_attribute("/observables/base_force_periods", "start", from, "s");
        base_force_periods_ = true;
      }
      // Means over the periods after the ramp (t > 0).
      auto mean_after_ramp = [&](const std::vector<double>& v) {
        double sum = 0;
        std::size_t n = 0;
        for (std::size_t k = 0; k < v.size(); ++k)
          if (t[k] > 0 && std::isfinite(v[k])) {
            sum += v[k];
            ++n;
          }
        return n ? sum / double(n) : std::nan("");
      };
      mean_ratio = mean_after_ramp(all["observables/power_ratio"].data);
      mean_potential_ratio = mean_after_ramp(all["observables/potential_rate_ratio"].data);
    }  // vibrated
    // Particle snapshots (H5MD; rows beyond each frame's count are NaN, ids −1).
    const auto& st = all["snapshot/time"].data;
    out.write_series("/particles/grains/position", st, all["snapshot/position"].data, "m", {max_grains_, std::size_t(D)});
    out.write_series("/particles/grains/velocity", st, all["snapshot/velocity"].data, "m/s", {max_grains_, std::size_t(D)});
    if constexpr (D == 2) {
      out.write_series("/particles/grains/omega", st, all["snapshot/omega2"].data, "1/s", {max_grains_});
    } else {
      out.write_series("/particles/grains/omega", st, all["snapshot/omega3"].data, "1/s", {max_grains_, 3});
    }
    out.write_series("/particles/grains/radius", st, all["snapshot/radius"].data, "m", {max_grains_});
    out.write_series("/particles/grains/id", st, all["snapshot/id"].data, "1", {max_grains_});
    out.write_series("/particles/grains/count", st, all["snapshot/count"].data, "1");
    out.set_attribute("/particles/grains", "dimension", std::int64_t{D});
    // The settled heap and the run's summary.
    std::vector<double> settled_h(settled_.profile.size());
    for (std::size_t n = 0; n < settled_h.size(); ++n) settled_h[n] = settled_.profile[n] * L;
    out.write("/heap/settled_profile", std::span<const double>(settled_h), "m");
    out.write("/heap/settled_profile_r", std::span<const double>(seq.r), "m");
    out.set_attribute("/heap", "tan_repose", settled_.slope, "1");
    out.set_attribute("/heap", "settled_base_force_ratio", settled_.base_ratio, "1");
    if (s_.initial_state.empty()) {
      out.set_attribute("/heap", "fill_packing_fraction", fill_.packing_fraction, "1");
      out.set_attribute("/heap", "fill_grains", static_cast<std::int64_t>(fill_.grains));
    } else {
      out.set_attribute("/heap", "initial_state", s_.initial_state);
      out.set_attribute("/heap", "initial_grains", static_cast<std::int64_t>(fill_.grains));
    }
    out.set_attribute("/heap", "settled_grains", static_cast<std::int64_t>(settled_.grains));
    out.set_attribute("/heap", "settle_time", settled_.time * s_.units.time(), "s");
    out.set_attribute("/heap", "settle_kinetic_energy_per_grain", settled_.ke, "m g d");
    out.set_attribute("/heap", "dt_settle", settle_dt_, "sqrt(d/g)");
    if (vibrated) {
      out.set_attribute("/heap", "dt_vibration", vibration_dt_, "sqrt(d/g)");
      out.set_attribute("/heap", "steps_per_period", static_cast<std::int64_t>(steps_per_period_));
    }
    // The team that ran most of this session's steps (a resumed finished run takes none: what was
    // asked), and what was asked: the engine uses fewer threads while they are faster.
    out.set_attribute("/heap", lammps_ ? "ranks" : "threads", static_cast<std::int64_t>(end.team));
    if (!lammps_) out.set_attribute("/heap", "threads_asked", static_cast<std::int64_t>(threads_));
    ctx_.summarize("heap/tan_repose", settled_.slope, std::nan(""), "1", D == 2 ? 0.36 : 0.39,
                   "tan θ_c of the settled heap over r in [0.25R, 0.75R] (thesis §4.2: 0.36 in 2D, 0.39 in 3D)");
    if (powered) {
      out.set_attribute("/observables/power_ratio", "mean_after_ramp", mean_ratio);
      out.set_attribute("/heap", "power_ratio_after_ramp", mean_ratio, "1");
      ctx_.summarize("heap/power_ratio_after_ramp", mean_ratio, std::nan(""), "1", std::nan(""), "W'_vib/(M g v_vib) after the ramp (5.2)");
      out.set_attribute("/heap", "potential_rate_ratio_after_ramp", mean_potential_ratio, "1");
      ctx_.summarize("heap/potential_rate_ratio_after_ramp", mean_potential_ratio, std::nan(""), "1", std::nan(""),
                     "−U̇_g/(M g v_vib) after the ramp: the potential energy released against the vibration's power (fig 5.4 inset)");
    } else if (vibrated) {
      std::string names;
      for (const auto& n : unmeasured_) names += (names.empty() ? "" : ", ") + n;
      out.set_attribute("/observables", "not_measured", names);
    }
    ctx_.summarize("heap/settled_grains", double(settled_.grains), std::nan(""), "1", std::nan(""), "free grains of the settled heap");  // W'_vib/(M g v_vib) (5.2), for the results table
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    out.set_attribute("/heap", "wall_time_this_session", wall, "s");
    // What the measurements, segments and checkpoints cost while vibrating (this session).
    const double output_fraction = vibration_seconds_ > 0 ? output_seconds_ / vibration_seconds_ : std::nan("");
    if (std::isfinite(output_fraction)) out.set_attribute("/heap", "output_time_fraction", output_fraction, "1");
    const auto left = static_cast<double>(end.left);
    if (vibrated && settled_.grains) {
      out.set_attribute("/heap", "outflow_fraction", left / double(settled_.grains), "1");
      ctx_.summarize("heap/outflow_fraction", left / double(settled_.grains), std::nan(""), "1", std::nan(""),
                     "fraction of the settled grains that left over the edge while vibrating");
    }
    // XDMF next to the run file, for ParaView.
    SnapshotLayout layout{D, max_grains_, st, {}, ctx_.out.final_path().filename().string()};
    for (double c : all["snapshot/count"].data) layout.counts.push_back(static_cast<std::size_t>(c));
    write_file_atomically(dir_ / "run.xdmf", xdmf_text(layout));
    std::printf("dem_heap: tanθ_c = %.3f (settled, %zu grains)", settled_.slope, settled_.grains);
    if (powered) std::printf("; W'_vib/(M g v_vib) = %.3f after the ramp (2/π = 0.637)", mean_ratio);
    if (vibrated) std::printf("; %lld grains left over the edge; %zu grains remain", static_cast<long long>(end.left), end.remaining);
    else std::printf("; settle only (vibrate = false)");
    if (std::isfinite(output_fraction)) std::printf("; measurements and output took %.1f %% of the vibration time", 100 * output_fraction);
    std::printf("\n");
    add_figures(np);
  }

  void add_figures(std::size_t np) {
    if (!s_.vibrate) {
      ctx_.figures.push_back(Figure{.name = "dem_heap_settled", .title = "The settled heap (§4.2): tan θ_c = " +
                                                                         std::to_string(settled_.slope).substr(0, 5),
                                    .panels = {Panel{.xlabel = "r [mm]", .ylabel = "h [mm]",
                                                     .series = {{.x = "/heap/settled_profile_r", .y = "/heap/settled_profile",
                                                                 .label = "settled", .x_scale = 1e3, .y_scale = 1e3}}}}});
      return;
    }
    Figure heap{.name = "dem_heap_profiles", .title = "Surface profiles h(r, t) (4.12)"};
    Panel p{.title = "", .xlabel = "r [mm]", .ylabel = "h [mm]"};
    const std::size_t frames = ctx_.profiles.back().second.frames();
    for (std::size_t f = 0; f < frames; f += std::max<std::size_t>(1, frames / 6))
      p.series.push_back({.x = "/profiles/h/r", .y = "/profiles/h/value",
                          .label = "t = " + std::to_string(ctx_.profiles.back().second.times[f]).substr(0, 5) + " s",
                          .row = static_cast<int>(f), .x_scale = 1e3, .y_scale = 1e3});
    heap.panels.push_back(p);
    ctx_.figures.push_back(heap);
    if (unmeasured_.count("power_ratio")) return add_depth_figure(np);
    Figure power{.name = "dem_heap_power", .title = "Vibration power (5.2) and energies", .share_x = true};
    power.panels.push_back({.xlabel = "", .ylabel = "W'_vib / (M g v_vib)",
                            .series = {{.x = "/observables/power_ratio/time", .y = "/observables/power_ratio/value", .label = "DEM"},
                                       {.x = "/observables/power_ratio_two_over_pi/time", .y = "/observables/power_ratio_two_over_pi/value",
                                        .label = "2/π (thesis 5.3)", .style = "dashed", .color = "red"}}});
    power.panels.push_back({.xlabel = "", .ylabel = "−U̇_g / (M g v_vib)",
                            .series = {{.x = "/observables/potential_rate_ratio/time", .y = "/observables/potential_rate_ratio/value",
                                        .label = "potential energy released (fig 5.4 inset)"}}});
    power.panels.push_back({.xlabel = "t [s]", .ylabel = "grains",
                            .series = {{.x = "/observables/grains/time", .y = "/observables/grains/value", .label = "on the plate"},
                                       {.x = "/observables/outflow/time", .y = "/observables/outflow/value", .label = "left over the edge"}}});
    ctx_.figures.push_back(power);
    if (base_force_periods_)
      ctx_.figures.push_back(Figure{.name = "dem_heap_base_force", .title = "Force on the base grains over the last four periods (thesis fig 6.5)",
                                    .panels = {Panel{.xlabel = "t / T", .ylabel = "F_b / (M g)",
                                                     .series = {{.x = "/observables/base_force_periods/t_over_T",
                                                                 .y = "/observables/base_force_periods/over_weight", .label = "DEM"}}}}});
    add_depth_figure(np);
  }

  void add_depth_figure(std::size_t np) {
    if (np > 0 && ctx_.profiles.back().second.frames() > 1 && !unmeasured_.count("velocity_profile")) {
      // The thesis's fig 5.5 and 5.7(a): profiles at the middle analysis position, several times.
      const std::size_t pos = np / 2, frames = ctx_.profiles.back().second.frames() - 1;
      const std::string where = "r = " + std::to_string(s_.positions[pos] * s_.units.length * 1e3).substr(0, 4) + " mm";
      Figure depth{.name = "dem_heap_depth_profiles", .title = "Velocity and packing fraction below the surface, " + where};
      Panel vp{.title = "", .xlabel = "", .ylabel = "v_t [mm/s]"}, pp{.title = "", .xlabel = "z' [mm]", .ylabel = "φ"};
      for (std::size_t f = 0; f < frames; f += std::max<std::size_t>(1, frames / 5)) {
        const std::string label = "t = " + std::to_string(ctx_.profiles.back().second.times[f + 1]).substr(0, 5) + " s";
        vp.series.push_back({.x = "/observables/velocity_profile/depth", .y = "/observables/velocity_profile/position_" + std::to_string(pos),
                             .label = label, .row = static_cast<int>(f), .x_scale = 1e3, .y_scale = 1e3});
        pp.series.push_back({.x = "/observables/velocity_profile/depth",
                             .y = "/observables/packing_fraction_profile/position_" + std::to_string(pos), .label = label,
                             .row = static_cast<int>(f), .x_scale = 1e3});
      }
      depth.panels = {vp, pp};
      depth.share_x = true;
      ctx_.figures.push_back(depth);
    }
  }

  struct Settled {
    double ke = 0, time = 0;
    std::size_t grains = 0;
    double slope = std::nan("");
    double base_ratio = std::nan("");  // base force / weight of the settled heap
    std::vector<double> profile;
  };

  HeapSettings s_;
  const ContactLaw& law_;
  const Excitation& excitation_;
  RunContext& ctx_;
  fs::path dir_, checkpoint_path_;
  int threads_ = 1;
  std::string phase_ = "settle";
  double period_ = 1, vibration_start_ = 0, settle_dt_ = 0, vibration_dt_ = 0;
  FillReport fill_;
  Settled settled_;
  std::int64_t removed_before_ = 0, steps_per_period_ = 1, segments_ = 0;
  static constexpr std::size_t kSpin = D == 2 ? 1 : 3;  // components of ω
  std::size_t max_grains_ = 0;
  bool snapshot_channels_ = false;
  double output_seconds_ = 0, vibration_seconds_ = 0;  // wall time of this session
  double work_ = 0, force_sum_ = 0, previous_force_ = 0, previous_base_ = 0, previous_potential_ = 0, samples_ = 0;
  std::vector<DepthProfileSums> depth_;
  std::set<std::string> unmeasured_;     // observables a LAMMPS dump import cannot give (no invented numbers)
  bool velocities_measured_ = true, lammps_ = false, base_force_periods_ = false;
  LammpsRunReport report_;
  FrameStore frames_;
  std::chrono::steady_clock::time_point wall_start_, last_checkpoint_ = std::chrono::steady_clock::now();
};

class DemHeap final : public Study {
 public:
  DemHeap(HeapSettings s, std::unique_ptr<ContactLaw> law, std::unique_ptr<Excitation> excitation)
      : s_(std::move(s)), law_(std::move(law)), excitation_(std::move(excitation)) {}
  std::vector<std::string> engines() const override { return {"vibroheap", "lammps"}; }
  void run(RunContext& ctx) override {
    if (s_.dimension == 2) {
      HeapRun<2>(s_, *law_, *excitation_, ctx).run();
    } else {
      HeapRun<3>(s_, *law_, *excitation_, ctx).run();
    }
  }

 private:
  HeapSettings s_;
  std::unique_ptr<ContactLaw> law_;
  std::unique_ptr<Excitation> excitation_;
};

// Grains in the filled triangle (cone) at the fill's packing fraction, with diameters uniform in
// [min_diameter, 1], plus the base: what the fill will make (dem_heap_2d: 5975 estimated, 5891 free
// and 161 base grains made).
double estimated_grains(const HeapSettings& h) {
  const double a = h.shape.min_diameter, R = h.shape.radius, phi = h.shape.packing_fraction;
  if (h.dimension == 2) return phi * R * R * h.shape.fill_slope / (kPi / 4 * (1 + a + a * a) / 3) + 2 * R;
  return phi * (kPi * R * R * R * h.shape.fill_slope / 3) / (kPi / 6 * (1 + a + a * a + a * a * a) / 4) + kPi * R * R;
}

// The engine's state and neighbour lists (~1 kB a grain) and the snapshot frames, held twice while
// run.h5 is assembled: 2D + spin + radius + id doubles per grain and frame.
double estimated_memory(const HeapSettings& h) {
  const double grains = estimated_grains(h), frames = h.vibration_time / h.snapshot_interval + 2;
  const double per_snapshot = 8.0 * (2 * h.dimension + (h.dimension == 2 ? 1 : 3) + 2);
  return grains * (1024 + 2 * per_snapshot * frames);
}

// The thesis's time steps (§4.1), checked when the study is validated, before any grain exists:
// the smallest grain the study may draw sets the shortest collision.
void check_time_steps(const ParameterSet& p, const HeapSettings& h, const ContactLaw& law) {
  const double smallest = 0.5 * h.shape.min_diameter, base = 0.5;
  const CollisionTimeCheck c = h.dimension == 2 ? shortest_collision<2>(law, smallest, base) : shortest_collision<3>(law, smallest, base);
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
  s.flag("allow_large_timestep", "run with time steps above the thesis's t_col/5 (settling) and t_col/20 (vibration)").defaults(false);
  s.real("vibration_time", "s", "vibration after the ramp (thesis: 5 s)").defaults(5.0).greater_than(0);
  s.real("profile_interval", "s", "surface and depth profiles every this long (the lab profiler's 50 Hz: 0.02 s)").defaults(0.02).greater_than(0);
  s.real("snapshot_interval", "s", "particle snapshots every this long").defaults(0.25).greater_than(0);
  s.reals("positions", "mm", "analysis positions of the velocity and packing-fraction profiles (thesis §5.3: 10, 20, 30 mm)")
      .defaults(std::vector<double>{10.0, 20.0, 30.0}).share_as("positions");
  s.integer("depth_bins", "1", "depth bins of 1 d below the local surface").defaults(std::int64_t{40}).at_least(1);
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
                        "number of steps per period). Grains falling 3 d below the base leave. Writes /profiles/h (4.12),\n"
                        "/observables (base force, vibration power (5.2) and its ratio to M g v_vib, U_g (5.4), its rate,\n"
                        "kinetic energy, grains, outflow, velocity and packing-fraction profiles), /particles (H5MD) and\n"
                        "run.xdmf. Checkpoints in DIR/checkpoint.h5; `vibroheap resume DIR` continues bitwise, and\n"
                        "`vibroheap resume DIR --until T` lengthens a finished run to vibration_time = T. With initial_state\n"
                        "the heap of an earlier run (or a LAMMPS dump) is settled again on the base instead of filled.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<Study>([](const ParameterSet& p, const PluginContext& ctx) {
        HeapSettings h;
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
        return std::make_unique<DemHeap>(std::move(h), std::move(law), std::move(excitation));
      }));
}

}  // namespace vibroheap
