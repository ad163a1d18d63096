#pragma once
// The DEM engine: velocity Verlet for translation and rotation, gravity, prescribed base motion,
// outflow, and the per-step invariants (docs/dem.md).
//
// One step (LAMMPS nve/sphere order):
//   v += dt/2 (f/m + g), ω += dt/2 T/I, x += dt v    free grains
//   t += dt; base grains take x = anchor + z(t), v = ż(t) from the drive
//   grains below the outflow level are removed; the neighbour list is rebuilt if needed
//   forces (one virtual call into ContactKernel<Law>), overlap check, base force sum
//   v += dt/2 (f/m + g), ω += dt/2 T/I               (within run(n): in the next step's first pass)
// Contact forces see the half-step velocities of free grains and the exact base velocity.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "vibroheap/dem/contact_law.hpp"
#include "vibroheap/dem/grains.hpp"
#include "vibroheap/dem/team_barrier.hpp"
#include "vibroheap/dem/thread_team.hpp"

namespace vibroheap::dem {

// Base displacement and velocity along the vertical, in DEM units, at DEM time t.
struct BaseState {
  double position = 0;
  double velocity = 0;
};
// Called by every thread of a step for the step's time: it must not change any state.
using BaseDrive = std::function<BaseState(double time)>;

struct DemSettings {
  double dt = 0;                  // [√(d/g)]
  double gravity = 1;             // along −vertical [g]
  double skin = 0.3;              // Verlet skin [d]
  int threads = 1;                // the most threads a step may use (thread_team.hpp)
  // The team size follows the measured speed (fewer threads on a busy machine); off, exactly
  // `threads` threads run. Results are bitwise the same either way.
  bool adapt_team = true;
  // Thread ranges follow each thread's measured speed; off, they follow the estimated pair work
  // alone, so that a test reaches the same borders however loaded the machine is.
  bool balance_on_speed = true;
  // Large heaps are put back in cell order (Grains::sort_spatially) at every this many neighbour
  // builds, so that a grain's neighbours stay near it in memory as the heap flows; below the
  // size the caches hold, order does not matter and the run is left as it is.
  std::int64_t resort_every_builds = 50;
  std::size_t resort_min_grains = 50000;
  double max_overlap = 0.2;       // stop when δ exceeds this fraction of the smaller radius
  double outflow_level = -1e300;  // free grains whose centre falls below this height leave
};

// Everything a checkpoint needs besides the grains and the contact list.
struct DemClock {
  std::int64_t step = 0;
  double start_time = 0;          // DEM time of step 0
  std::int64_t removed = 0;       // grains that left through the outflow
  double removed_mass = 0;
};

template <int D>
class DemSimulation {
 public:
  // Takes the grains and computes the forces of the initial state. `law` must outlive this object.
  DemSimulation(Grains<D> grains, const ContactLaw& law, DemSettings settings, BaseDrive drive = {},
                DemClock clock = {});
  // Continues from a saved state (checkpoint): forces, torques and contacts are taken as given.
  DemSimulation(Grains<D> grains, ContactList<D> contacts, const ContactLaw& law, DemSettings settings,
                BaseDrive drive, DemClock clock);

  void step() { run(1); }
  // `steps` steps, bitwise the same as as many step()s. The steps run in one parallel region per
  // team size (ThreadTeam may change it between steps), and each thread does a step's closing
  // half-kick of its grains together with the next step's kick and drift, right after their forces:
  // one place per step where the threads meet, against four with a region per step, and one pass
  // over the grains less.
  // `after_step` is called after each step on one thread while the others go on with the next
  // step's kick: it may read the base (force, power, position), the clock and the grain count, not
  // the free grains, and an exception it throws ends the run at the next step.
  void run(std::int64_t steps, const std::function<void()>& after_step = {});

  double time() const { return time_at(clock_.step); }
  double time_at(std::int64_t step) const { return clock_.start_time + static_cast<double>(step) * settings_.dt; }
  std::int64_t step_count() const { return clock_.step; }
  const DemClock& clock() const { return clock_; }
  const DemSettings& settings() const { return settings_; }
  // The threads that run the steps, and why fewer than settings().threads when they do.
  const ThreadTeam& team() const { return team_; }
  const Grains<D>& grains() const { return grains_; }
  const ContactList<D>& contacts() const { return contacts_; }
  // Force the grains exert on the base during the last force evaluation. [m g]
  const Vec<D>& base_force() const { return base_force_; }
  // Power the base delivers to the grains, −F_base · v_base, at the last evaluation. [m g √(g d)]
  double base_power() const { return base_power_; }
  const BaseState& base() const { return base_; }

  double kinetic_energy() const;      // translational + rotational, free grains [m g d]
  double potential_energy() const;    // Σ m g z over free grains [m g d]
  Vec<D> momentum() const;

  void set_dt(double dt) { settings_.dt = dt; }  // between runs (heap building → vibration)
  // Re-bases the clock: step 0 at `start_time`, keeping the state (for a new phase of a run).
  void restart_clock(double start_time);
  void set_drive(BaseDrive drive);

 private:
  // One parallel region of at most `steps` steps, all with the current team; returns the steps run.
  std::int64_t run_team(std::int64_t steps, const std::function<void()>& after_step);
  // Moves `thread`'s grains to step `step` (the base to `base`): those that no earlier thread's
  // free grains reach, which may move while those threads are still in their pair loops, or the
  // others (ThreadShare::reached).
  void first_pass(int thread, std::int64_t step, bool closing, const BaseState& base, Reach which);
  void close_step(std::pair<std::size_t, std::size_t> range);
  void sum_base_force();
  void move_base();
  void evaluate_forces();
  OverlapRecord worst_overlap(std::int64_t step) const;  // in the forces of `step`
  void check_overlap(const OverlapRecord& worst) const;  // throws when the deepest overlap is too deep
  // Compacts the grains, counting the removed ones; returns new index → old index.
  std::vector<std::int64_t> remove_grains(const std::function<bool(std::size_t)>& leaves);

  Grains<D> grains_;
  ContactList<D> contacts_;
  const ContactLaw* law_;
  DemSettings settings_;
  BaseDrive drive_;
  DemClock clock_;
  BaseState base_;
  Vec<D> base_force_;
  std::vector<std::int64_t> removal_map_;
  struct alignas(64) PassResult {  // one thread's, from a step's first pass (a cache line apart)
    double top = 0, second = 0;    // the two largest squared displacements since the last build
    int broken = 0;                // a position is not finite
    int below = 0;                 // a free grain is below the outflow level
  };
  // What a step leaves for every thread to read after the next meeting point. A thread through
  // with its step writes the next one's while a slower one may still be reading this one's, so
  // there are two, taken by the parity of the step they belong to.
  struct StepRecord {
    std::vector<PassResult> pass_by;      // the first passes that moved the grains to the step
    std::vector<OverlapRecord> worst_by;  // each thread's deepest overlap in the step's forces
    // Written by the region's first thread after the step's forces.
    bool repartition = false;             // draw the thread ranges again before the next step's forces
    bool stop = false;                    // end the region after the next step (a team change, a failure)
  };
  std::array<StepRecord, 2> records_;
  StepRecord& record(std::int64_t step) { return records_[static_cast<std::size_t>(step & 1)]; }
  const StepRecord& record(std::int64_t step) const { return records_[static_cast<std::size_t>(step & 1)]; }
  ThreadTeam team_;
  TeamBarrier barrier_;
  RoundMarks base_rows_done_, loops_done_;  // ForceContext
  // Gravity as a vector read from memory. Built in place as (0, −g), GCC 12 turns f/m + g into an
  // add-subtract pair and fuses it with the multiply (vfmsubadd) in spite of -ffp-contract=off,
  // in some loops and not others: the kick then differed in the last bit between the loop that
  // closes a step and the one that closes it inside the next step's first pass.
  Vec<D> gravity_;
  bool closing_owed_ = false;  // inside run(): the last step's closing half-kick is still to do
  static constexpr std::int64_t kRebalanceSteps = 100;
  static constexpr int kLearningPartitions = 4;
  std::int64_t since_partition_ = 0;      // steps since the thread ranges were last drawn
  std::int64_t builds_seen_ = -1;
  double base_power_ = 0;
};

// The pair whose collision time t_col sets the time steps dt = t_col/resolution.
enum class TimeStepPair {
  kShortestCollision,  // the shortest collision present (two smallest free grains, or one on a base grain)
  kLargestGrains,      // two grains of the unit diameter d (mass m), the largest the fill draws: the thesis's
                       // t_col ((4.10)–(4.11), e = 0.8) and the LAMMPS decks'; smaller pairs get t_col,min/dt ≈ 14 in 2D
};

// The collision time that sets the time steps, and its pair's description for messages.
struct CollisionTimeCheck {
  double collision_time = 0;
  double effective_mass = 0;
  double effective_radius = 0;
  std::string pair;     // "two grains of d = 0.707"
  std::string problem;  // why some pair has no collision time (overdamped), "" when all have one
};
template <int D>
CollisionTimeCheck time_step_collision(const Grains<D>& grains, const ContactLaw& law,
                                       TimeStepPair pair = TimeStepPair::kShortestCollision);
// The same before any grain exists, for the smallest free grain a study may draw and its base
// grains (radius 0 when there are none): what `validate` checks.
template <int D>
CollisionTimeCheck time_step_collision(const ContactLaw& law, double smallest_free_radius, double base_radius,
                                       bool several_free = true, TimeStepPair pair = TimeStepPair::kShortestCollision);

// Refuses dt > t_col/resolution (thesis §4.1: t_col/20 while vibrating, t_col/5 while building),
// unless `allow` is set. Throws a physics Error naming both numbers and the fix.
template <int D>
void check_time_step(const Grains<D>& grains, const ContactLaw& law, double dt, double resolution,
                     const std::string& setting_name, bool allow, TimeStepPair pair = TimeStepPair::kShortestCollision);

}  // namespace vibroheap::dem
