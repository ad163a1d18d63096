#pragma once
// LAMMPS as vibroheap's scale-out engine (docs/lammps.md): the dem_heap study's physics written as
// a LAMMPS deck and data file, LAMMPS run under a launcher with progress and a clean interruption,
// and LAMMPS's dumps read back frame by frame. The study (studies/dem_heap) decides what to run;
// this file knows LAMMPS's commands and files.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "vibroheap/core/progress.hpp"
#include "vibroheap/dem/grains.hpp"
#include "vibroheap/dem/lammps_dump.hpp"
#include "vibroheap/dem/units.hpp"
#include "vibroheap/excitation/excitation.hpp"

namespace vibroheap::dem {

// Everything the deck says, in the DEM's units (d = m = g = 1) unless marked.
struct LammpsDeck {
  int dimension = 2;
  DemUnits units;
  double radius = 80;               // R [d], for the comments and the box
  std::string study_path;           // for the header
  std::string contact_name, pair_coeff;
  std::string excitation_name;
  LammpsMotion motion;              // SI formulas of v_t [s]
  double excitation_start = 0;      // excitation time of the first vibration step [s]
  bool settle = true;               // settle in LAMMPS (false: the data file holds a settled heap)
  double settle_dt = 0, settle_time = 400, settle_energy = 1e-7;
  double vibration_dt = 0;
  std::int64_t vibration_steps = 0, steps_per_period = 1, profile_steps = 1, snapshot_steps = 1, restart_steps = 0;
  int base_samples_per_period = 32;  // samples of the base force a period (the base_force measurement's; 0: none)
  double outflow_depth = 3;         // [d] below the base
};

// `text` as it may stand in a deck comment or the data file's title line: every character that
// could end the comment or change its meaning to LAMMPS (control characters, '&', '$', quotes,
// backslashes, non-ASCII) becomes '?'. docs/errors.md, "Security".
std::string lammps_comment_text(const std::string& text);

// The lines that move the base (group `base`) with the excitation from excitation time `start` [s]
// at step 0, one step being dt [√(d/g)]: `fix move variable` with z(t) and ż(t) in d and √(g d).
std::string lammps_drive_lines(const LammpsMotion& motion, int dimension, double start, double dt, const DemUnits& units);
// The deck text (in.vibroheap): comments name the study keys and thesis equations of each line.
std::string lammps_deck_text(const LammpsDeck& deck);
// The data file: base grains type 2, free grains type 1, atom_style sphere (the deck sets the
// thesis's masses m = D² (2D) or D³ (3D) with `set ... density`).
template <int D>
void write_lammps_data(const std::filesystem::path& path, const Grains<D>& grains, const LammpsDeck& deck);

// Files of a LAMMPS run directory (DIR/lammps).
struct LammpsFiles {
  static constexpr const char* kDeck = "in.vibroheap";
  static constexpr const char* kData = "heap.data";
  static constexpr const char* kStop = "stop";  // vibroheap writes it on SIGINT/SIGTERM
};

// How to start LAMMPS: `lmp` (or $VIBROHEAP_LMP) under an optional launcher ("mpirun", "srun
// --mpi=pmix", ...) with `ranks` processes (mpirun/mpiexec get -np, srun -n).
struct LammpsLaunch {
  std::string launcher;
  int ranks = 1;
};
// The executable, or an Error naming the install command when there is none.
std::string lammps_executable();

// Runs the deck `deck` in `dir` with `-var NAME VALUE` pairs, writing `log`; shows progress from
// the deck's "vibroheap phase NAME STEPS" lines and thermo output; on SIGINT/SIGTERM writes the
// stop file, so that LAMMPS halts and writes a restart, then throws Error(interrupt_category()).
// A LAMMPS ERROR becomes an Error with LAMMPS's message and the deck line. Returns the command
// line it ran and LAMMPS's version line.
struct LammpsRunReport {
  std::string command, version;
};
LammpsRunReport run_lammps(const std::filesystem::path& dir, const std::string& deck, const std::string& log,
                           const LammpsLaunch& launch, const std::vector<std::pair<std::string, std::string>>& variables,
                           Progress& progress);

// Every frame of a sequence of `dump custom` text files (gzipped too), in step order: a frame
// written twice (a resumed run repeats the steps after its restart) is taken from the later file.
// Columns: id type x y [z] radius, and vx vy [vz], omegaz / omegax omegay omegaz where present.
struct DumpFrame : DumpSnapshot {
  std::vector<std::array<double, 3>> omega;  // zero when not dumped
  double time = std::numeric_limits<double>::quiet_NaN();  // ITEM: TIME (dump_modify time yes), else NaN
  bool has_velocity = false, has_omega = false;
};
void read_lammps_dump_frames(const std::vector<std::filesystem::path>& files, const std::function<void(const DumpFrame&)>& frame);

// A `fix ave/time` or `print ... file` output: one row of numbers per line (# comments skipped),
// rows with a step already seen in column 0 replaced by the later one.
std::vector<std::vector<double>> read_lammps_table(const std::vector<std::filesystem::path>& files);

}  // namespace vibroheap::dem
