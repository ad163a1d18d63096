#pragma once
// The DEM run driver (docs/dem.md): one heap through its phases — fill (or load a settled heap),
// settle at dt = t_col/settle_resolution, then the excitation's ramp and vibration at
// dt ≤ t_col/vibration_resolution with a whole number of steps per period — on vibroheap's own
// engine or on LAMMPS (docs/lammps.md), or measured from imported LAMMPS dumps. It owns the time
// steps and their t_col check, checkpoints (atomic, every N steps or M minutes and on
// SIGINT/SIGTERM) and `vibroheap resume`, the frame store whose rows go to segment files at each
// checkpoint, and it feeds the study's measurements (dem/measurement.hpp) from whichever engine
// runs. A DEM study composes one: its settings, contact law, excitation and [[measurements]].
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vibroheap/dem/heap.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/dem/simulation.hpp"
#include "vibroheap/dem/units.hpp"

namespace vibroheap {

namespace dem {
class ContactLaw;
}
class Excitation;
struct RunContext;

struct DemRunSettings {
  int dimension = 2;
  dem::HeapShape shape;                    // the fill: radius R, slope, packing fraction, diameters [d]
  dem::DemUnits units;
  double settle_resolution = 5, settle_energy = 1e-7, settle_time = 400;
  double vibration_resolution = 20;
  double vibration_dt = 0;                 // 0: from vibration_resolution [√(d/g)]
  bool allow_large_timestep = false;
  dem::TimeStepPair time_step_pair = dem::TimeStepPair::kShortestCollision;
  double vibration_time = 5;               // [s] after the ramp
  double profile_interval = 0.02;          // [s]
  double snapshot_interval = 0.25;         // [s]
  std::vector<double> positions;           // analysis positions [d]
  double window = 2.5;                     // half width of a depth-profile column [d]
  std::size_t depth_bins = 40;
  std::int64_t checkpoint_steps = 0;
  double checkpoint_seconds = 600;         // wall time between checkpoints (0: never by time)
  int threads = 0;
  double outflow_depth = 3;                // grains whose centre falls this far below the base leave [d]
  std::string initial_state;               // a settled heap to start from instead of filling (run.h5 or a LAMMPS dump)
  std::int64_t initial_state_base_type = 2;  // LAMMPS atom type of base grains, left out (the study builds its base)
  bool vibrate = true;                     // false: settle only (the angle of repose, fig 4.2)
  bool lammps_settle = true;               // --engine lammps: LAMMPS settles the heap too (false: vibroheap does)
  std::string study_path;                  // for the LAMMPS deck's header
  std::string contact_name, excitation_name;  // plugin names, for messages and the deck
};

class DemRun {
 public:
  // `names` are the measurements' types, each once (two of one type would write the same
  // datasets; a study refuses that when it is validated).
  DemRun(DemRunSettings settings, const dem::ContactLaw& law, const Excitation& excitation,
         std::vector<std::unique_ptr<Measurement>> measurements, std::vector<std::string> measurement_names);
  // Runs (or resumes: ctx.resume) the heap and writes its run file's datasets into ctx.out.
  void run(RunContext& ctx);

 private:
  DemRunSettings settings_;
  const dem::ContactLaw& law_;
  const Excitation& excitation_;
  std::vector<std::unique_ptr<Measurement>> measurements_;
  std::vector<std::string> names_;
};

}  // namespace vibroheap
