#pragma once
// How many threads run the DEM's steps (docs/dem.md, "Threads on a shared machine").
//
// A step's threads meet once (team_barrier.hpp), and a thread waits for the earlier threads' pair
// loops within it, in a parallel region that lasts as long as the team. When another process
// shares a core, the thread on that core is descheduled for whole time slices (milliseconds), and
// the others wait at the next barrier: `perf` finds more than half of such a run spinning in
// libgomp, and two threads become slower than one. Since the forces are bitwise the same for any
// team size (contact_loop.hpp), the team can follow the machine without changing a result:
// ThreadTeam starts with the threads that the free cores and the heap's size justify, times every
// step, and from time to time tries a neighbouring team size for one window, keeping whichever
// runs faster. A lasting slowdown of the current team triggers a try at once.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vibroheap/core/cpu.hpp"

namespace vibroheap::dem {

class ThreadTeam {
 public:
  // `most`: the threads asked for. `adapt` off: always `most` (tests that must reach given thread
  // borders). `grains`: the heap's size; a thread needs a thousand grains to be worth a barrier.
  // `idle_cores`: the free capacity to start from; negative: measured (free_cores()).
  ThreadTeam(int most, bool adapt, std::size_t grains, double idle_cores = -1);

  int size() const { return current_; }
  int most() const { return most_; }
  // After each step: its wall time and the grains it moved.
  void record(double seconds, std::size_t grains);
  // Why fewer threads than asked run now ("" when all do): for the progress line.
  const std::string& note() const { return note_; }
  // Particle-steps run by each team size, [0] for one thread.
  const std::vector<double>& particle_steps() const { return particle_steps_; }
  // The team size that ran most of the particle-steps so far.
  int mostly() const;

  static constexpr std::size_t kGrainsPerThread = 1000;
  static constexpr double kWindowSeconds = 0.1;  // steps are timed in windows of at least this long

 private:
  void end_window();
  void switch_to(int team, const std::string& why);

  int most_ = 1, current_ = 1, cap_ = 1;
  bool adapt_ = false;
  std::vector<double> cost_;  // s per particle-step of each team size (0: not measured)
  std::vector<double> particle_steps_;
  double window_seconds_ = 0, window_particles_ = 0;
  bool warming_ = false;       // the window under way follows a change of team and is not timed
  int probing_ = 0;            // the team size of the window under way when it is a try, else 0
  int previous_ = 0;           // the team to return to after a try
  int windows_ = 0, interval_ = 8;
  int slow_windows_ = 0;       // windows in a row 25 % slower than reference_cost_
  int next_direction_ = -1;    // alternate tries below and above the current size
  double reference_cost_ = 0;  // the current team's cost when it was last confirmed
  std::string note_;
};

}  // namespace vibroheap::dem
