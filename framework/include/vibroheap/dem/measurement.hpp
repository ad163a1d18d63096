#pragma once
// DEM measurements as plugins (kind `measurement`; docs/dem.md, "Measurements").
//
// The DEM run driver (dem/dem_run.hpp) runs the phases of a heap; what is measured while it
// vibrates is the study's [[measurements]]: profile (4.12), depth profiles, base force, W'_vib
// (5.2), U_g and its rate (5.4), kinetic energy, outflow, snapshots. A measurement
//   - declares its channels (rows with units in the run's FrameStore: a checkpoint moves them to a
//     segment file, so an interrupted run loses no row and measures none twice),
//   - receives the events it asks for: every step, samples at a number per period, the profile
//     and snapshot frames, and one summary per period,
//   - keeps what it accumulates between events as named checkpoint state (state()),
//   - and at the end writes its datasets, headline numbers and figures (finish()).
// The events are engine-neutral: vibroheap's engine calls them from its steps, the LAMMPS engine
// from LAMMPS's dumps and period tables, `import lammps` from dump frames alone (no steps, no
// period means), so one measurement serves every engine and says what an engine cannot give.
//
// A new measurement is one file in framework/measurements/ plus its line in register.cpp
// (docs/dem.md has a worked example).
#include <cmath>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "vibroheap/core/parameters.hpp"
#include "vibroheap/dem/grains.hpp"
#include "vibroheap/dem/units.hpp"
#include "vibroheap/io/frame_store.hpp"

namespace vibroheap {

struct RunContext;
struct Figure;
class OutputFile;

namespace dem {
class NamedState;
}

// What the engine running the heap can give its measurements.
struct MeasurementSource {
  bool steps = true;          // on_step() every step (vibroheap's own engine only)
  bool period_means = false;  // the engine's own means over each period (LAMMPS's period tables)
  bool periodic = true;       // summaries come once per period (false: once per imported frame)
  bool velocities = true;     // grain velocities are known (a dump may hold positions only)
  bool base_force() const { return steps || period_means; }
};

// What the run tells its measurements before the first event.
struct MeasurementSetup {
  int dimension = 2;
  dem::DemUnits units;
  double radius = 80;               // R [d]: the base's half-width (2D) or radius (3D)
  std::vector<double> positions;    // analysis positions of the depth profiles [d]
  std::size_t depth_bins = 40;      // depth bins of 1 d below the local surface
  double window = 2.5;              // half width of a depth-profile column [d]
  double period = 1;                // of the excitation's highest frequency [√(d/g)]
  MeasurementSource source;
};

// The configuration of the free grains at one step (the base grains are grains.prescribed first).
template <int D>
struct GrainFrame {
  const dem::Grains<D>& grains;
  double seconds;     // excitation time [s]
  double base_top;    // height of the base's top [d]
  std::int64_t step;  // since vibration began
  bool first;         // the frame vibration begins with
};

// The base at one step, in DEM units: the free grains' vertical force on the base [m g] and the
// base's position [d].
struct BaseSample {
  std::int64_t step = 0;
  double seconds = 0;
  double force = 0;
  double position = 0;
};

// One period of vibration (or, for imported dumps, one frame), whichever engine ran it; DEM units.
struct PeriodSummary {
  double seconds = 0;                   // excitation time at its end [s]
  double duration = 0;                  // [√(d/g)]
  double base_force = std::nan("");     // the engine's mean force on the base (period_means); else NaN
  double power = std::nan("");          // the engine's mean W'_vib (period_means); else NaN
  double potential_energy = 0;          // U_g of the free grains at its end [m g d]
  double kinetic_energy = std::nan(""); // [m g d], NaN without velocities
  double mass = 0;                      // of the free grains [m]
  double free_grains = 0;
  double left = 0;                      // grains that left over the edge since vibration began
  double v_vib = 0;                     // the excitation's v_vib at its end [√(g d)]
};

// What the run knows when vibration begins (step 0).
struct VibrationStart {
  std::int64_t steps_per_period = 1;
  double potential_energy = 0;   // [m g d]
  BaseSample base;               // NaN force and position where the engine gives no steps
  std::size_t most_grains = 0;   // the most free grains any later frame holds (grains only leave)
};

// What a run leaves when it ends, for the measurements' last numbers.
struct RunEnd {
  bool vibrated = true;           // false: a settle-only run (fig 4.2) has only its settled heap
  double settled_grains = 0;      // free grains of the settled heap
  double left = 0;                // grains that left over the edge while vibrating
  double weight = std::nan("");   // M g of the free grains at the end [N]
};

// What finish() writes into: the run file, the study's context (summary, figures, published
// profiles), every channel's rows from the whole run, and how the run ended.
struct MeasurementOutput {
  OutputFile& out;
  RunContext& ctx;
  const FrameStore& frames;
  const RunEnd& end;
  std::set<std::string>& not_measured;  // names an engine could not give (/observables attribute)
  std::vector<std::string>& report;     // parts of the run's closing line ("W'_vib/(M g v_vib) = 0.72 ...")
  // The figure of that name, added if it is not there yet: measurements share one figure by
  // adding panels to it (the power figure holds W'_vib, U̇_g and the grain count).
  Figure& figure(const std::string& name, const std::string& title, bool share_x = false);
};

// The mean of v's finite values at t > 0 (the periods after the excitation's ramp); NaN if none.
double mean_after_ramp(const std::vector<double>& t, const std::vector<double>& v);

class Measurement {
 public:
  static constexpr PluginKind kKind = PluginKind::kMeasurement;
  virtual ~Measurement() = default;

  // Defines the channels in `frames` (kept: every event appends to them).
  virtual void start(const MeasurementSetup& setup, FrameStore& frames) = 0;
  // Which events to deliver: every step (vibroheap's engine) and samples per period (a grain
  // sample, a base sample): 0 for none.
  virtual bool wants_steps() const { return false; }
  virtual int grain_samples_per_period() const { return 0; }
  virtual int base_samples_per_period() const { return 0; }

  virtual void vibration_starts(const VibrationStart&) {}
  virtual void on_step(const BaseSample&) {}
  virtual void on_base_sample(const BaseSample&) {}
  virtual void on_grain_sample(const GrainFrame<2>&) {}
  virtual void on_grain_sample(const GrainFrame<3>&) {}
  virtual void on_profile_frame(const GrainFrame<2>&) {}  // every profile_interval, and at step 0
  virtual void on_profile_frame(const GrainFrame<3>&) {}
  virtual void on_snapshot(const GrainFrame<2>&) {}       // every snapshot_interval, at step 0, and of a settle-only heap
  virtual void on_snapshot(const GrainFrame<3>&) {}
  virtual void on_period(const PeriodSummary&) {}

  // Its accumulators by name, for checkpoints (checkpoint.hpp NamedState, prefix
  // "measurement.<name>."): every field whose value a later event needs.
  virtual void state(dem::NamedState&) {}
  virtual void finish(MeasurementOutput& output) = 0;
};

}  // namespace vibroheap
