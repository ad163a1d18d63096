// The DEM run driver (dem/dem_run.hpp, docs/dem.md): phases, time steps, checkpoints and resume,
// the frame store, the LAMMPS engine and dump import, and the events that feed the measurements.
#include "vibroheap/dem/dem_run.hpp"
#include "vibroheap/io/paths.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "vibroheap/core/error.hpp"
#include "vibroheap/core/progress.hpp"
#include "vibroheap/dem/checkpoint.hpp"
#include "vibroheap/dem/contact_law.hpp"
#include "vibroheap/dem/drive.hpp"
#include "vibroheap/dem/lammps.hpp"
#include "vibroheap/dem/lammps_dump.hpp"
#include "vibroheap/excitation/excitation.hpp"
#include "vibroheap/io/frame_store.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

using namespace dem;
namespace fs = std::filesystem;

template <int D>
class Driver {
 public:
  Driver(const DemRunSettings& s, const ContactLaw& law, const Excitation& excitation,
         const std::vector<std::unique_ptr<Measurement>>& measurements, const std::vector<std::string>& names, RunContext& ctx)
      : s_(s), law_(law), excitation_(excitation), ctx_(ctx), names_(names) {
    for (const auto& m : measurements) measurements_.push_back(m.get());
    dir_ = ctx.out_dir;
    checkpoint_path_ = dir_ / "checkpoint.h5";
    // --threads first, then the study's key, then every core.
    threads_ = ctx.threads > 0 ? ctx.threads : s.threads > 0 ? s.threads : omp_get_max_threads();
    const double tau = s.units.time();
    // Vibration step: a whole number of steps per period of the excitation's highest frequency, and
    // dt ≤ t_col/resolution for the pair of time_step_pair (checked once grains exist).
    period_ = 1.0 / (excitation.max_frequency() * tau);
    vibration_start_ = excitation.start_time();
    wall_start_ = std::chrono::steady_clock::now();
  }

  void run() {
    if (!ctx_.engine.import_dumps.empty()) return import_dumps();
    if (ctx_.engine.name == "lammps" || (ctx_.resume && checkpoint_engine() == "lammps")) return run_on_lammps();
    start_measurements(MeasurementSource{});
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
  // Progress, interruptions and the checkpoint clock are looked at every this many steps.
  static constexpr std::int64_t kCheckEvery = 256;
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
  using Frame = GrainFrame<D>;
  Frame frame_of(const DemSimulation<D>& sim) const {
    return {sim.grains(), seconds(sim), base_top(sim), sim.step_count(), sim.step_count() == 0};
  }

  std::unique_ptr<DemSimulation<D>> fresh() {
    std::error_code ec;
    fs::remove(checkpoint_path_, ec);
    fs::remove_all(dir_ / "segments", ec);  // a link there is removed, not followed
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
    g.sort_spatially(neighbour_cell(g, DemSettings{}.skin));
    const double t_col = time_step_collision(g, law_, s_.time_step_pair).collision_time;
    settle_dt_ = t_col / s_.settle_resolution;
    // dt ≤ t_col/vibration_resolution with a whole number of steps per period, or the user's dt
    // (rounded to whole steps per period) which is then checked against the same bound.
    const double wanted = s_.vibration_dt > 0 ? s_.vibration_dt : t_col / s_.vibration_resolution;
    vibration_dt_ = period_ / (s_.vibration_dt > 0 ? std::max(1.0, std::round(period_ / wanted)) : std::ceil(period_ / wanted));
    check_time_step(g, law_, vibration_dt_, s_.vibration_resolution, "vibration_dt", s_.allow_large_timestep, s_.time_step_pair);
    steps_per_period_ = static_cast<std::int64_t>(std::llround(period_ / vibration_dt_));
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

  // The first step after k at which one of `every` (0: never) falls: the steps between go to
  // DemSimulation::run in one piece, which closes each step's kick in the next step's first pass.
  static std::int64_t next_multiple(std::int64_t k, std::initializer_list<std::int64_t> every) {
    std::int64_t next = std::numeric_limits<std::int64_t>::max();
    for (std::int64_t e : every)
      if (e > 0) next = std::min(next, (k / e + 1) * e);
    return next;
  }

  void settle(DemSimulation<D>& sim) {
    const auto chunk = static_cast<std::int64_t>(std::ceil(1.0 / settle_dt_));  // one unit of √(d/g)
    ctx_.progress.start("settling the heap", s_.settle_time);
    double ke = sim.kinetic_energy() / std::max<std::size_t>(1, sim.grains().free_count());
    while (sim.time() < s_.settle_time) {
      // Up to the next energy check or checkpoint test, stopping as a step-by-step loop would.
      const std::int64_t k = sim.step_count(), next = next_multiple(k, {chunk, kCheckEvery, s_.checkpoint_steps});
      std::int64_t steps = 1;
      while (k + steps < next && sim.time_at(k + steps) < s_.settle_time) ++steps;
      sim.run(steps);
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
    snapshot(frame_of(sim));
    phase_ = "done";
    write_checkpoint(sim);
    finish(end_state(sim));
  }

  void start_vibration(DemSimulation<D>& sim) {
    sim.set_dt(vibration_dt_);
    sim.set_drive(excitation_drive(excitation_, s_.units, vibration_start_));
    sim.restart_clock(0.0);
    removed_before_ = sim.clock().removed;
    phase_ = "vibrate";
    begin_vibration(VibrationStart{steps_per_period_, sim.potential_energy(), base_sample(sim), sim.grains().free_count()});
    profile_frame(frame_of(sim));
    snapshot(frame_of(sim));
    write_checkpoint(sim);
  }

  void vibrate(DemSimulation<D>& sim) {
    const double tau = s_.units.time();
    const std::int64_t total = total_steps();
    const auto per_profile = std::max<std::int64_t>(1, std::llround(s_.profile_interval / (vibration_dt_ * tau)));
    const auto per_snapshot = std::max<std::int64_t>(1, std::llround(s_.snapshot_interval / (vibration_dt_ * tau)));
    // The measurements that take every step, and those that sample n times a period.
    std::vector<Measurement*> stepped;
    std::vector<std::pair<Measurement*, std::int64_t>> base_sampled, grain_sampled;
    for (Measurement* m : measurements_) {
      if (m->wants_steps()) stepped.push_back(m);
      if (const int n = m->base_samples_per_period(); n > 0) base_sampled.push_back({m, std::max<std::int64_t>(1, steps_per_period_ / n)});
      if (const int n = m->grain_samples_per_period(); n > 0) grain_sampled.push_back({m, std::max<std::int64_t>(1, steps_per_period_ / n)});
    }
    // The steps between two events that read the grains (samples, periods, profiles, snapshots,
    // checkpoints, progress) run in one piece; the base is measured after every step.
    auto next_event = [&](std::int64_t k) {
      std::int64_t next = std::min(total, next_multiple(k, {steps_per_period_, per_profile, per_snapshot, kCheckEvery, s_.checkpoint_steps}));
      for (const auto& [m, every] : grain_sampled) next = std::min(next, next_multiple(k, {every}));
      return next;
    };
    auto measure_base = [&] {
      const std::int64_t k = sim.step_count();
      const BaseSample base = base_sample(sim);
      for (Measurement* m : stepped) m->on_step(base);
      for (const auto& [m, every] : base_sampled)
        if (k % every == 0) m->on_base_sample(base);
    };
    ctx_.progress.start("vibrating", s_.vibration_time - vibration_start_);
    const auto started = std::chrono::steady_clock::now();
    while (sim.step_count() < total) {
      sim.run(next_event(sim.step_count()) - sim.step_count(), measure_base);
      const std::int64_t k = sim.step_count();
      const auto measuring = std::chrono::steady_clock::now();
      for (const auto& [m, every] : grain_sampled)
        if (k % every == 0) m->on_grain_sample(frame_of(sim));
      if (k % steps_per_period_ == 0) period(period_summary(sim));
      if (k % per_profile == 0) profile_frame(frame_of(sim));
      if (k % per_snapshot == 0) snapshot(frame_of(sim));
      maybe_checkpoint(sim);
      output_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - measuring).count();
      if (k % kCheckEvery == 0) {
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
  // Every measurement learns the engine, the heap's geometry and the sampling before any event.
  void start_measurements(const MeasurementSource& source) {
    const MeasurementSetup setup{.dimension = D, .units = s_.units, .radius = s_.shape.radius, .positions = s_.positions,
                                 .depth_bins = s_.depth_bins, .window = s_.window, .period = period_,
                                 .source = source};
    for (Measurement* m : measurements_) m->start(setup, frames_);
  }
  double v_vib_dimless(const DemSimulation<D>& sim) const {
    return excitation_.vibration_velocity(seconds(sim)) / s_.units.velocity();
  }
  double base_top(const DemSimulation<D>& sim) const { return 0.5 + sim.base().position; }
  BaseSample base_sample(const DemSimulation<D>& sim) const {
    return {sim.step_count(), seconds(sim), sim.base_force()[D - 1], sim.base().position};
  }
  PeriodSummary period_summary(const DemSimulation<D>& sim) const {
    PeriodSummary p;
    p.seconds = seconds(sim);
    p.duration = static_cast<double>(steps_per_period_) * vibration_dt_;
    p.potential_energy = sim.potential_energy();
    p.kinetic_energy = sim.kinetic_energy();
    p.mass = sim.grains().total_free_mass();
    p.free_grains = static_cast<double>(sim.grains().free_count());
    p.left = static_cast<double>(sim.clock().removed - removed_before_);
    p.v_vib = v_vib_dimless(sim);
    return p;
  }
  void begin_vibration(const VibrationStart& start) {
    for (Measurement* m : measurements_) m->vibration_starts(start);
  }
  void period(const PeriodSummary& p) {
    for (Measurement* m : measurements_) m->on_period(p);
  }
  void profile_frame(const Frame& f) {
    for (Measurement* m : measurements_) m->on_profile_frame(f);
  }
  void snapshot(const Frame& f) {
    for (Measurement* m : measurements_) m->on_snapshot(f);
  }
  // LAMMPS and imported dumps: one instantaneous grain sample per profile frame, as the thesis's.
  void grain_sample(const Frame& f) {
    for (Measurement* m : measurements_)
      if (m->grain_samples_per_period() > 0) m->on_grain_sample(f);
  }
  // The largest number of base samples any measurement asks for a period (the LAMMPS deck's).
  int base_samples_per_period() const {
    int most = 0;
    for (const Measurement* m : measurements_) most = std::max(most, m->base_samples_per_period());
    return most;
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
    if (!due && k % kCheckEvery == 0 && s_.checkpoint_seconds > 0)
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

  // The driver's numbers and every measurement's accumulators, by name: written into a checkpoint
  // (restoring = false) or read back from one.
  void run_state(StudyState& st, bool restoring) {
    // A checkpoint of the vibroheap before named state kept these numbers as positions in arrays.
    if (restoring && !st.numbers.count("dt_settle") && st.numbers.count("dt"))
      throw Error(ErrorCategory::kIo, "checkpoint " + checkpoint_path_.string() + " was written by an older vibroheap (before the DEM's "
                                      "measurements became plugins), whose state this one cannot read\n  finish it with the vibroheap "
                                      "that started it, or start the run again: vibroheap run ... --overwrite");
    NamedState s(st, "", restoring);
    s.field("segments", segments_);
    s.field("dt_settle", settle_dt_);
    s.field("dt_vibration", vibration_dt_);
    s.field("fill_grains", fill_.grains);
    s.field("fill_packing_fraction", fill_.packing_fraction);
    s.field("fill_lattice_spacing", fill_.lattice_spacing);
    s.field("fill_skipped_sites", fill_.skipped_sites);
    s.field("settled_kinetic_energy", settled_.ke);
    s.field("settled_time", settled_.time);
    s.field("settled_grains", settled_.grains);
    s.field("settled_slope", settled_.slope);
    s.field("settled_base_force_ratio", settled_.base_ratio);
    s.field("settled_profile", settled_.profile);
    s.field("settled_potential_energy", settled_potential_);
    s.field("removed_before", removed_before_);
    s.field("steps_per_period", steps_per_period_);
    if (restoring && (!(settle_dt_ > 0) || !(vibration_dt_ > 0) || steps_per_period_ < 1 || removed_before_ < 0 || segments_ < 0))
      throw Error(ErrorCategory::kIo, "checkpoint " + checkpoint_path_.string() + " is damaged: a time step or counter is out of range");
    for (std::size_t i = 0; i < measurements_.size(); ++i) {
      NamedState m(st, "measurement." + names_[i] + ".", restoring);
      measurements_[i]->state(m);
    }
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
    st.numbers["dt_now"] = {sim.settings().dt};
    run_state(st, false);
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
    StudyState named = st;
    run_state(named, true);
    const double dt_now = st.values("dt_now", 1)[0];
    if (!(dt_now > 0)) throw Error(ErrorCategory::kIo, "checkpoint " + checkpoint_path_.string() + " is damaged: a time step is not > 0");
    require_no_symlink(dir_ / "segments");
    // Segments written after this checkpoint are re-measured, bit for bit, from here.
    for (std::int64_t k = segments_;; ++k) {
      std::error_code ec;
      if (!fs::remove(segment_path(k), ec)) break;
    }
    for (std::int64_t k = 0; k < segments_; ++k)
      if (!fs::exists(segment_path(k)))
        throw Error(ErrorCategory::kIo, "checkpoint " + checkpoint_path_.string() + " needs " + segment_path(k).string() +
                                            ", which is missing: the frames measured before it are lost; start the run again");
    DemSettings ds;
    ds.dt = dt_now;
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
    k.steps_per_period = steps_per_period_;
    k.base_samples_per_period = base_samples_per_period();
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
    st.numbers["vibration_steps"] = {double(total_steps())};
    run_state(st, false);
    write_study_state(out, st);
    out.commit();
  }
  // The launcher is never taken from the checkpoint: a run directory may come from someone else,
  // and what it stores must not choose a program to start (docs/errors.md, "Security"). `resume`
  // runs LAMMPS as its own command line says (--np, --launcher) and names what the run started with.
  // Returns the vibration steps the checkpointed run was to take.
  double read_lammps_checkpoint(const LammpsLaunch& launch) {
    StudyState st = read_study_state(InputFile(checkpoint_path_));
    const std::string started_with = st.texts.count("launcher") ? st.text("launcher") : "";
    const double ranks = st.numbers.count("ranks") ? st.values("ranks", 1)[0] : 1.0;
    if (started_with != launch.launcher || ranks != double(launch.ranks)) {
      std::string shown = lammps_comment_text(started_with);
      if (shown.size() > 200) shown = shown.substr(0, 200) + "...";
      std::fprintf(stderr, "dem_heap: the run started with --np %s%s; resuming with --np %d%s (give --np and --launcher to resume "
                           "as it started)\n", std::isfinite(ranks) ? exact_number_str(ranks).c_str() : "?",
                   shown.empty() ? "" : (" --launcher '" + shown + "'").c_str(), launch.ranks,
                   launch.launcher.empty() ? "" : (" --launcher '" + launch.launcher + "'").c_str());
    }
    run_state(st, true);
    return st.numbers.count("vibration_steps") ? st.values("vibration_steps", 1)[0] : std::nan("");
  }

  void run_on_lammps() {
    lammps_ = true;
    start_measurements(MeasurementSource{.steps = false, .period_means = true});
    if (!s_.vibrate)
      throw Error(ErrorCategory::kUsage, "LAMMPS engine: vibrate = false (settle only) runs on vibroheap's own engine; leave out --engine lammps");
    if (!ctx_.engine.export_only) lammps_executable();  // a missing lmp is said before the heap is built
    const fs::path ldir = lammps_dir();
    LammpsLaunch launch{ctx_.engine.launcher, ctx_.engine.ranks};
    std::string restart = "none", phase = s_.lammps_settle ? "settle" : "vibrate";
    int session = 0;
    if (ctx_.resume) {
      const double steps_before = read_lammps_checkpoint(launch);
      // The deck is the study's, made again from the study and the checkpoint's time steps: a deck
      // found in the directory is never run as it stands.
      const std::string deck = lammps_deck_text(lammps_deck());
      // Nothing in the LAMMPS folder may lead elsewhere: LAMMPS opens its outputs through links.
      require_no_symlink(ldir);
      std::error_code ec;
      for (const auto& entry : fs::directory_iterator(ldir, ec)) require_no_symlink(entry.path());
      const std::string found = read_text_file(ldir / LammpsFiles::kDeck, "LAMMPS deck").value_or("");
      auto body = [](const std::string& text) { return text.substr(std::min(text.size(), text.find('\n'))); };  // past the version line
      if (found != deck) {
        if (!found.empty() && body(found) != body(deck))
          std::fprintf(stderr, "dem_heap: %s is not the deck of this run's study; writing the study's deck again\n",
                       (ldir / LammpsFiles::kDeck).c_str());
        write_file_atomically(ldir / LammpsFiles::kDeck, deck);
      }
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
      if (fs::exists(ldir / "done") && std::isfinite(steps_before) && double(total_steps()) > steps_before) {
        // `resume --until T` of a finished run: LAMMPS vibrates on from its newest restart (the
        // steps after it are run again and their outputs replace the first ones, step by step).
        if (restart == "none")
          throw Error(ErrorCategory::kIo, "no LAMMPS restart in " + ldir.string() + " to lengthen the run from; start it again with --overwrite");
        std::fprintf(stderr, "dem_heap: lengthening the finished LAMMPS run to %lld vibration steps (vibration_time = %g s)\n",
                     static_cast<long long>(total_steps()), s_.vibration_time);
        fs::remove(ldir / "done");
        write_lammps_checkpoint(launch);
      }
      if (!fs::exists(ldir / "done") && restart == "none")
        throw Error(ErrorCategory::kIo, "no LAMMPS restart in " + ldir.string() + " to continue from; start the run again with --overwrite");
      std::fprintf(stderr, "dem_heap: resuming the LAMMPS run from %s (%s)\n", (ldir / restart).c_str(), phase.c_str());
    } else {
      std::error_code ec;
      fs::remove(checkpoint_path_, ec);
      fs::remove_all(ldir, ec);  // a link there is removed, not followed
      fs::create_directories(ldir);
      Grains<D> g = initial_grains();
      if (!s_.lammps_settle) {  // vibroheap settles; LAMMPS vibrates what it left
        DemSettings ds;
        ds.dt = settle_dt_;
        ds.threads = threads_;
        ds.outflow_level = -s_.outflow_depth;
        DemSimulation<D> sim(std::move(g), law_, ds);
        settle(sim);
        settled_potential_ = sim.potential_energy();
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
        // A LAMMPS that was killed or failed leaves its periodic restarts: say how to go on from them.
        if (e.category() != interrupt_category())
          throw Error(e.category(), std::string(e.what()) + "\n  its restarts are kept: once the cause is mended, continue with "
                                                              "vibroheap resume " + dir_.string() + " [--np N]");
        throw Error(e.category(), std::string("interrupted: ") + e.what() + "\n  continue with: vibroheap resume " + dir_.string());
      }
      write_file_atomically(ldir / "done", report_.version + "\n" + report_.command + "\n");
    } else {
      std::istringstream done(read_text_file(ldir / "done", "LAMMPS run record", 1 << 20).value_or(""));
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
    if (s_.lammps_settle) {
      const auto rows = read_lammps_table({ldir / "settled.txt"});
      if (rows.empty() || rows[0].size() < 6) throw Error(ErrorCategory::kIo, "LAMMPS wrote no settled state in " + (ldir / "settled.txt").string());
      const auto& r = rows[0];
      read_lammps_dump_frames({ldir / "settled.dump"}, [&](const DumpFrame& f) { settled_from(frame_grains(f, 2), 0.5); });
      settled_.time = r[0];
      settled_.ke = r[1];
      settled_.base_ratio = r[4] > 0 ? -r[3] / r[4] : std::nan("");
      settled_potential_ = r[5];
      std::printf("dem_heap (LAMMPS): settled after %.1f √(d/g) (kinetic energy %.2e m g d per grain): %zu grains, tanθ_c = %.3f\n",
                  settled_.time, settled_.ke, settled_.grains, settled_.slope);
    }
    auto seconds_at = [&](double step) { return vibration_start_ + step * vibration_dt_ * tau; };
    auto base_top_at = [&](double t) { return 0.5 + excitation_.motion(t).position / L; };
    const double nan = std::nan("");
    begin_vibration(VibrationStart{steps_per_period_, settled_potential_, BaseSample{0, seconds_at(0), nan, nan}, settled_.grains});
    read_lammps_dump_frames(session_files("profiles", ".dump"), [&](const DumpFrame& f) {
      const Grains<D> g = frame_grains(f, 2);
      const double t = seconds_at(double(f.timestep));
      const Frame frame{g, t, base_top_at(t), f.timestep, f.timestep == 0};
      if (!frame.first) grain_sample(frame);
      profile_frame(frame);
    });
    read_lammps_dump_frames(session_files("snapshots", ".dump"), [&](const DumpFrame& f) {
      const Grains<D> g = frame_grains(f, 2);
      const double t = seconds_at(double(f.timestep));
      snapshot(Frame{g, t, base_top_at(t), f.timestep, false});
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
      if (!(e[3] >= 0 && e[3] <= double(settled_.grains) && e[3] == std::floor(e[3])))
        throw Error(ErrorCategory::kIo, "LAMMPS's period table in " + ldir.string() + " counts " + lammps_number(e[3]) + " grains at step " +
                                            lammps_number(m[0]) + ", not a whole number of the " + std::to_string(settled_.grains) +
                                            " settled grains");
      PeriodSummary p;
      p.seconds = seconds_at(m[0]);
      p.duration = period_time;
      p.base_force = m[1];
      p.power = m[2];
      p.potential_energy = e[1];
      p.kinetic_energy = e[2];
      p.free_grains = e[3];
      p.mass = e[4];
      p.left = double(settled_.grains) - e[3];
      p.v_vib = excitation_.vibration_velocity(p.seconds) / s_.units.velocity();
      period(p);
      left = double(settled_.grains) - e[3];
      remaining = e[3];
      weight = e[4] * s_.units.force();
    }
    for (const auto& row : read_lammps_table(session_files("base_force", ".txt"))) {
      if (row[0] == 0) continue;  // vibroheap's samples start after the first step
      const BaseSample sample{static_cast<std::int64_t>(row[0]), seconds_at(row[0]), row[1], nan};
      for (Measurement* m : measurements_)
        if (m->base_samples_per_period() > 0) m->on_base_sample(sample);
    }
    OutputFile& out = ctx_.out;
    out.set_attribute("/engine", "name", std::string("lammps"));
    out.set_attribute("/engine", "version", report_.version);
    out.set_attribute("/engine", "command", report_.command);
    out.set_attribute("/engine", "ranks", static_cast<std::int64_t>(launch.ranks));
    out.set_attribute("/engine", "settled_by", std::string(s_.lammps_settle ? "lammps" : "vibroheap"));
    out.set_attribute("/engine", "deck", read_text_file(ldir / LammpsFiles::kDeck, "LAMMPS deck").value_or(""));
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
    start_measurements(MeasurementSource{.steps = false, .period_means = false, .periodic = false, .velocities = velocities});
    std::printf("dem_heap: importing %zu frames of %zu files (%zu base grains of type %lld)%s\n", frames, files.size(), base_grains,
                static_cast<long long>(base_type), velocities ? "" : "; the dumps hold no velocities: no velocity profiles or kinetic energy");
    bool first = true;
    double last = 0;
    read_lammps_dump_frames(files, [&](const DumpFrame& f) {
      double base_height = 0;
      const Grains<D> g = frame_grains(f, base_type, &base_height);
      const double t = (timed ? f.time : double(f.timestep) * ctx_.engine.import_dt) * tau;
      const Frame frame{g, t, 0.5 + base_height, f.timestep, first};
      PeriodSummary p;  // one per frame: no period means, no rates
      p.seconds = t;
      p.kinetic_energy = velocities ? 0.0 : std::nan("");
      for (std::size_t i = 0; i < g.size(); ++i) {
        if (velocities) p.kinetic_energy += 0.5 * g.mass(i) * norm2(g.velocity[i]);
        p.potential_energy += g.mass(i) * g.position[i][D - 1];
        p.mass += g.mass(i);
      }
      if (first) {
        settled_from(g, frame.base_top);
        begin_vibration(VibrationStart{1, p.potential_energy, BaseSample{f.timestep, t, std::nan(""), std::nan("")}, most});
      }
      if (!first) grain_sample(frame);
      profile_frame(frame);
      snapshot(frame);
      p.free_grains = double(g.free_count());
      p.left = double(settled_.grains) - p.free_grains;
      p.v_vib = std::nan("");
      period(p);
      last = p.free_grains;
      first = false;
    });
    OutputFile& out = ctx_.out;
    out.set_attribute("/engine", "name", std::string("lammps (imported dumps)"));
    std::string names;
    for (const auto& f : files) names += (names.empty() ? "" : "\n") + f.string();
    out.set_attribute("/engine", "dumps", names);
    out.set_attribute("/engine", "depth_profile_samples", std::string("one instantaneous sample per frame"));
    finish(EndState{static_cast<std::int64_t>(settled_.grains) - static_cast<std::int64_t>(last), static_cast<std::size_t>(last), 1});
  }

  // ---------------------------------------------------------------- output
  // The run file: every measurement's datasets from all frames (the segments in order, then what
  // is still in memory), the settled heap, the time steps and the team, and the summary.
  void finish(const EndState& end) {
    FrameStore all = frames_.empty_copy();
    for (std::int64_t k = 0; k < segments_; ++k) all.append_file(InputFile(segment_path(k)));
    all.append_all(frames_);
    OutputFile& out = ctx_.out;
    const double L = s_.units.length;
    const bool vibrated = s_.vibrate;  // false: a settle-only run (fig 4.2) has only the settled heap
    const RunEnd run_end{vibrated, double(settled_.grains), double(end.left), end.weight};
    std::set<std::string> not_measured;
    std::vector<std::string> report;
    MeasurementOutput output{out, ctx_, all, run_end, not_measured, report};
    for (Measurement* m : measurements_) m->finish(output);
    if (vibrated && !not_measured.empty()) {
      std::string names;
      for (const auto& n : not_measured) names += (names.empty() ? "" : ", ") + n;
      out.set_attribute("/observables", "not_measured", names);
    }
    // The settled heap and the run's summary.
    std::vector<double> settled_h(settled_.profile.size()), settled_r(static_cast<std::size_t>(std::ceil(s_.shape.radius)));
    for (std::size_t n = 0; n < settled_h.size(); ++n) settled_h[n] = settled_.profile[n] * L;
    for (std::size_t n = 0; n < settled_r.size(); ++n) settled_r[n] = (static_cast<double>(n) + 0.5) * L;
    out.write("/heap/settled_profile", std::span<const double>(settled_h), "m");
    out.write("/heap/settled_profile_r", std::span<const double>(settled_r), "m");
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
    // The t_col both steps were drawn from (settle_dt = t_col/settle_resolution exactly).
    out.set_attribute("/heap", "time_step_pair", std::string(s_.time_step_pair == dem::TimeStepPair::kLargestGrains ? "largest_grains"
                                                                                                                 : "shortest_collision"));
    out.set_attribute("/heap", "collision_time", settle_dt_ * s_.settle_resolution, "sqrt(d/g)");
    if (vibrated) {
      out.set_attribute("/heap", "dt_vibration", vibration_dt_, "sqrt(d/g)");
      out.set_attribute("/heap", "steps_per_period", static_cast<std::int64_t>(steps_per_period_));
    }
    std::string measured;
    for (const auto& n : names_) measured += (measured.empty() ? "" : ", ") + n;
    out.set_attribute("/heap", "measurements", measured);
    // The team that ran most of this session's steps (a resumed finished run takes none: what was
    // asked), and what was asked: the engine uses fewer threads while they are faster.
    out.set_attribute("/heap", lammps_ ? "ranks" : "threads", static_cast<std::int64_t>(end.team));
    if (!lammps_) out.set_attribute("/heap", "threads_asked", static_cast<std::int64_t>(threads_));
    ctx_.summarize("heap/tan_repose", settled_.slope, std::nan(""), "1", D == 2 ? 0.36 : 0.39,
                   "tan θ_c of the settled heap over r in [0.25R, 0.75R] (thesis §4.2: 0.36 in 2D, 0.39 in 3D)");
    ctx_.summarize("heap/settled_grains", double(settled_.grains), std::nan(""), "1", std::nan(""), "free grains of the settled heap");
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    out.set_attribute("/heap", "wall_time_this_session", wall, "s");
    // What the measurements, segments and checkpoints cost while vibrating (this session).
    const double output_fraction = vibration_seconds_ > 0 ? output_seconds_ / vibration_seconds_ : std::nan("");
    if (std::isfinite(output_fraction)) out.set_attribute("/heap", "output_time_fraction", output_fraction, "1");
    std::printf("dem_heap: tanθ_c = %.3f (settled, %zu grains)", settled_.slope, settled_.grains);
    for (const auto& r : report) std::printf("; %s", r.c_str());
    if (vibrated) std::printf("; %lld grains left over the edge; %zu grains remain", static_cast<long long>(end.left), end.remaining);
    else std::printf("; settle only (vibrate = false)");
    if (std::isfinite(output_fraction)) std::printf("; measurements and output took %.1f %% of the vibration time", 100 * output_fraction);
    std::printf("\n");
    if (!vibrated)
      ctx_.figures.push_back(Figure{.name = "dem_heap_settled", .title = "The settled heap (§4.2): tan θ_c = " +
                                                                         std::to_string(settled_.slope).substr(0, 5),
                                    .panels = {Panel{.xlabel = "r [mm]", .ylabel = "h [mm]",
                                                     .series = {{.x = "/heap/settled_profile_r", .y = "/heap/settled_profile",
                                                                 .label = "settled", .x_scale = 1e3, .y_scale = 1e3}}}}});
  }

  struct Settled {
    double ke = 0, time = 0;
    std::size_t grains = 0;
    double slope = std::nan("");
    double base_ratio = std::nan("");  // base force / weight of the settled heap
    std::vector<double> profile;
  };

  const DemRunSettings& s_;
  const ContactLaw& law_;
  const Excitation& excitation_;
  RunContext& ctx_;
  std::vector<Measurement*> measurements_;
  const std::vector<std::string>& names_;  // their types: the checkpoint prefix of each one's state
  fs::path dir_, checkpoint_path_;
  int threads_ = 1;
  std::string phase_ = "settle";
  double period_ = 1, vibration_start_ = 0, settle_dt_ = 0, vibration_dt_ = 0;
  FillReport fill_;
  Settled settled_;
  double settled_potential_ = 0;  // U_g when vibration begins [m g d] (LAMMPS's period tables start from it)
  std::int64_t removed_before_ = 0, steps_per_period_ = 1, segments_ = 0;
  double output_seconds_ = 0, vibration_seconds_ = 0;  // wall time of this session
  bool lammps_ = false;
  LammpsRunReport report_;
  FrameStore frames_;
  std::chrono::steady_clock::time_point wall_start_, last_checkpoint_ = std::chrono::steady_clock::now();
};


}  // namespace

DemRun::DemRun(DemRunSettings settings, const dem::ContactLaw& law, const Excitation& excitation,
               std::vector<std::unique_ptr<Measurement>> measurements, std::vector<std::string> names)
    : settings_(std::move(settings)), law_(law), excitation_(excitation), measurements_(std::move(measurements)), names_(std::move(names)) {
  for (std::size_t i = 0; i < names_.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (names_[i] == names_[j]) throw Error(ErrorCategory::kUsage, "DemRun: measurement '" + names_[i] + "' given twice");
}

void DemRun::run(RunContext& ctx) {
  if (settings_.dimension == 2) {
    Driver<2>(settings_, law_, excitation_, measurements_, names_, ctx).run();
  } else {
    Driver<3>(settings_, law_, excitation_, measurements_, names_, ctx).run();
  }
}

}  // namespace vibroheap
