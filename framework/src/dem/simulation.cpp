#include "vibroheap/dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <type_traits>

#include <omp.h>
#include <limits>
#include <sstream>

#include "vibroheap/core/error.hpp"

namespace vibroheap::dem {

template <int D>
DemSimulation<D>::DemSimulation(Grains<D> grains, const ContactLaw& law, DemSettings settings, BaseDrive drive,
                                DemClock clock)
    : grains_(std::move(grains)),
      law_(&law),
      settings_(settings),
      drive_(std::move(drive)),
      clock_(clock),
      team_(settings_.threads, settings_.adapt_team, grains_.size()),
      gravity_(vertical<D>(-settings_.gravity)) {
  contacts_.skin = settings_.skin;
  contacts_.balance_on_speed = settings_.balance_on_speed;
  move_base();
  contacts_.build(grains_);
  evaluate_forces();
}

template <int D>
DemSimulation<D>::DemSimulation(Grains<D> grains, ContactList<D> contacts, const ContactLaw& law,
                                DemSettings settings, BaseDrive drive, DemClock clock)
    : grains_(std::move(grains)),
      contacts_(std::move(contacts)),
      law_(&law),
      settings_(settings),
      drive_(std::move(drive)),
      clock_(clock),
      team_(settings_.threads, settings_.adapt_team, grains_.size()),
      gravity_(vertical<D>(-settings_.gravity)) {
  contacts_.skin = settings_.skin;
  contacts_.balance_on_speed = settings_.balance_on_speed;
  if (drive_) base_ = drive_(time());
  sum_base_force();
}

// The force the grains exert on the base (the sum over the prescribed grains) and the power the
// base puts into the heap: what the study's (5.2) integral and the T16 weight check read.
template <int D>
void DemSimulation<D>::sum_base_force() {
  base_force_ = {};
  for (std::size_t k = 0; k < grains_.prescribed; ++k) base_force_ += grains_.force[k];
  base_power_ = -base_force_[D - 1] * base_.velocity;
}

template <int D>
void DemSimulation<D>::move_base() {
  if (!drive_) return;
  base_ = drive_(time());
  const Vec<D> lift = vertical<D>(base_.position);
  const Vec<D> speed = vertical<D>(base_.velocity);
  for (std::size_t k = 0; k < grains_.prescribed; ++k) {
    grains_.position[k] = grains_.anchor[k] + lift;
    grains_.velocity[k] = speed;
  }
}

template <int D>
void DemSimulation<D>::set_drive(BaseDrive drive) {
  drive_ = std::move(drive);
  move_base();
}

template <int D>
void DemSimulation<D>::restart_clock(double start_time) {
  clock_.step = 0;
  clock_.start_time = start_time;
  move_base();
}

template <int D>
void DemSimulation<D>::evaluate_forces() {
  const int threads = team_.size();
  std::vector<OverlapRecord>& worst_by = record(clock_.step).worst_by;
  worst_by.assign(static_cast<std::size_t>(threads), OverlapRecord{});
  ForceContext<D> ctx{grains_, contacts_, settings_.dt, base_rows_done_, loops_done_, worst_by};
  contacts_.partition(static_cast<std::size_t>(threads), grains_.prescribed);
  base_rows_done_.reset(threads);
  loops_done_.reset(threads);
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    law_->compute_forces(ctx);
    law_->receive_owed_forces(ctx, Reach::kUnreached);
    law_->receive_owed_forces(ctx, Reach::kReached);
  }
  check_overlap(worst_overlap(clock_.step));
  sum_base_force();
}

template <int D>
OverlapRecord DemSimulation<D>::worst_overlap(std::int64_t step) const {
  OverlapRecord worst;
  for (const OverlapRecord& w : record(step).worst_by) worst.merge(w);  // order-free: ties go to the lower pair
  return worst;
}

template <int D>
void DemSimulation<D>::check_overlap(const OverlapRecord& worst) const {
  if (worst.ratio() <= settings_.max_overlap) return;
  const std::size_t p = worst.pair;
  std::size_t i = 0;
  while (contacts_.first[i + 1] <= p) ++i;
  const std::size_t j = contacts_.partner[p];
  std::ostringstream msg;
  msg.precision(4);
  msg << "grains " << grains_.id[i] << " and " << grains_.id[j] << " overlap by " << worst.ratio()
      << " of the smaller radius at step " << clock_.step << " (t = " << time() << " √(d/g)); the bound is "
      << settings_.max_overlap << "\n  radii " << grains_.radius[i] << " and " << grains_.radius[j]
      << "; the contact is too soft for the impact speeds here, or dt is too large.\n"
      << "  raise the normal stiffness or lower the time step";
  throw Error(ErrorCategory::kRuntime, msg.str());
}

template <int D>
std::vector<std::int64_t> DemSimulation<D>::remove_grains(const std::function<bool(std::size_t)>& leaves) {
  const std::size_t n = grains_.size();
  std::vector<char> keep(n, 1);
  for (std::size_t k = grains_.prescribed; k < n; ++k)
    if (leaves(k)) {
      keep[k] = 0;
      ++clock_.removed;
      clock_.removed_mass += grains_.mass(k);
    }
  const std::vector<std::int64_t> old_to_new = grains_.compact(keep);
  std::vector<std::int64_t> new_to_old(grains_.size());
  for (std::size_t k = 0; k < n; ++k)
    if (old_to_new[k] >= 0) new_to_old[static_cast<std::size_t>(old_to_new[k])] = static_cast<std::int64_t>(k);
  return new_to_old;
}

template <int D>
void DemSimulation<D>::run(std::int64_t steps, const std::function<void()>& after_step) {
  while (steps > 0) steps -= run_team(steps, after_step);
}

// The closing half-kick, v += dt/2 (f/m + g) and ω += dt/2 T/I, of the free grains in [lo, hi).
template <int D>
void DemSimulation<D>::close_step(std::pair<std::size_t, std::size_t> range) {
  Grains<D>& g = grains_;
  const double half = 0.5 * settings_.dt;
  for (std::size_t k = std::max(range.first, g.prescribed); k < range.second; ++k) {
    g.velocity[k] += half * (g.inv_mass[k] * g.force[k] + gravity_);
    g.omega[k] += (half * g.inv_inertia[k]) * g.torque[k];
  }
}

// A step's first pass over this thread's grains (ContactList::my_grains, whose forces it gathered):
// the base grains take their place at the step's time (`base`), the free grains their kick and
// drift, after the last step's closing kick when `closing`. The flags are or-ed without branches,
// so that the loops can vectorise: `broken` asks for the error (a position that is not finite),
// `below` for a removal.
template <int D>
void DemSimulation<D>::first_pass(int thread, std::int64_t step, bool closing, const BaseState& base, Reach which) {
  Grains<D>& g = grains_;
  const double dt = settings_.dt, half = 0.5 * dt, outflow = settings_.outflow_level;
  const Vec<D>& gravity = gravity_;
  const bool driven = static_cast<bool>(drive_);
  const Vec<D> lift = vertical<D>(base.position), base_velocity = vertical<D>(base.velocity);
  const std::size_t nb = g.prescribed;
  const auto [lo, hi] = contacts_.my_grains(thread);
  const std::size_t base_lo = std::min(lo, nb), base_hi = std::min(hi, nb);
  const std::size_t free_lo = std::max(lo, nb), free_hi = std::max(hi, nb);
  const std::vector<Vec<D>>& built_at = contacts_.built_at;
  // Displacements since the build are measured from the base's own (the shift is the same for
  // every grain, so it cancels in any pair's separation): a heap riding the plate up and down
  // then moves by what it flows, not by the plate's 2A.
  const Vec<D> shift = driven && nb > 0 ? g.anchor[0] + lift - built_at[0] : Vec<D>{};
  // The two largest squared displacements of this thread's grains, and its flags: the reached
  // grains' pass adds to those of the others.
  PassResult& result = record(step).pass_by[static_cast<std::size_t>(thread)];
  if (which == Reach::kUnreached) result = PassResult{};
  double top = result.top, second = result.second;
  auto rank = [&](double d2) {
    second = std::max(second, std::min(top, d2));
    top = std::max(top, d2);
  };
  // A loop given to in_blocks vectorises over a block of grains and leaves the block's squared
  // displacements in `moved2`, ranked after it (a running maximum inside the loop would keep the
  // whole loop scalar): eight lanes each keep the two largest of theirs, which are ranked at the
  // end, so that the ranking is not one chain of dependent maxima either. The loops go component
  // by component: copies of a whole 2D vector keep the compiler from vectorising. The operations
  // and their order are those of x = anchor + z(t), v += dt/2 (f/m + g), x += dt v and
  // |x − x_built − s|².
  constexpr std::size_t kBlock = 256, kLanes = 8;
  double moved2[kBlock];
  auto in_blocks = [&](std::size_t from_grain, std::size_t to_grain, auto&& block) {
    for (std::size_t from = from_grain; from < to_grain; from += kBlock) {
      const std::size_t to = std::min(from + kBlock, to_grain), count = to - from;
      block(from, to);
      double lane_top[kLanes] = {}, lane_second[kLanes] = {};  // displacements are ≥ 0
      std::size_t q = 0;
      for (; q + kLanes <= count; q += kLanes)
        for (std::size_t l = 0; l < kLanes; ++l) {
          lane_second[l] = std::max(lane_second[l], std::min(lane_top[l], moved2[q + l]));
          lane_top[l] = std::max(lane_top[l], moved2[q + l]);
        }
      for (; q < count; ++q) rank(moved2[q]);
      for (std::size_t l = 0; l < kLanes; ++l) rank(lane_top[l]), rank(lane_second[l]);
    }
  };
  int broken = result.broken, below = result.below;
  // `owed`: the last step's closing half-kick, added first as the same operations in the same
  // order as close_step: (v + a) + a, not v + 2a.
  auto kick_and_drift = [&](std::size_t k, auto owed) {
    double d2 = 0;
    for (int a = 0; a < D; ++a) {
      const double kick = half * (g.inv_mass[k] * g.force[k][a] + gravity[a]);
      const double v = (owed ? g.velocity[k][a] + kick : g.velocity[k][a]) + kick;
      const double x = g.position[k][a] + dt * v;
      g.velocity[k][a] = v;
      g.position[k][a] = x;
      const double dx = x - built_at[k][a] - shift[a];
      d2 += dx * dx;
    }
    const Spin<D> spin = (half * g.inv_inertia[k]) * g.torque[k];
    if (owed) g.omega[k] += spin;
    g.omega[k] += spin;
    below |= g.position[k][D - 1] < outflow;
    broken |= !(d2 - d2 == 0);
    return d2;
  };
  // The free grains of [from_grain, to_grain).
  // Vectorised blocks: 11-15 % faster than ranking as it goes for a 3D heap; for a 2D one 8 %
  // slower on the two-lane machine of bench/README.md item 8 and 3-7 % faster on the AVX-512 one
  // (item 19).
  auto kick_free = [&](std::size_t from_grain, std::size_t to_grain, auto owed) {
    in_blocks(from_grain, to_grain, [&](std::size_t from, std::size_t to) {
#pragma GCC ivdep
      for (std::size_t k = from; k < to; ++k) moved2[k - from] = kick_and_drift(k, owed);
    });
  };
  const std::vector<std::uint32_t>& reached = contacts_.threads[static_cast<std::size_t>(thread)].reached;
  auto pass = [&](auto owed) {
    if (which == Reach::kReached) {
      // The grains at the range's border, not quite contiguous: asked for ahead.
      constexpr std::size_t kAhead = 4;
      for (std::size_t q = 0; q < reached.size(); ++q) {
        if (q + kAhead < reached.size()) {
          const std::uint32_t ahead = reached[q + kAhead];
          __builtin_prefetch(&g.position[ahead], 1);
          __builtin_prefetch(&g.velocity[ahead], 1);
          __builtin_prefetch(&g.omega[ahead], 1);
          __builtin_prefetch(&g.force[ahead]);
          __builtin_prefetch(&g.torque[ahead]);
          __builtin_prefetch(&built_at[ahead]);
        }
        rank(kick_and_drift(reached[q], owed));
      }
      return;
    }
    std::size_t from = free_lo;  // the runs of free grains between reached ones
    for (const std::uint32_t k : reached) {
      kick_free(from, k, owed);
      from = k + 1;
    }
    kick_free(from, free_hi, owed);
  };
  if (which == Reach::kUnreached) {  // the base grains: never partners, so never reached
    in_blocks(base_lo, base_hi, [&](std::size_t from, std::size_t to) {
#pragma GCC ivdep
      for (std::size_t k = from; k < to; ++k) {
        double d2 = 0;
        for (int a = 0; a < D; ++a) {
          const double x = driven ? g.anchor[k][a] + lift[a] : g.position[k][a];
          g.position[k][a] = x;
          g.velocity[k][a] = driven ? base_velocity[a] : g.velocity[k][a];
          const double dx = x - built_at[k][a] - shift[a];
          d2 += dx * dx;
        }
        moved2[k - from] = d2;
      }
    });
  }
  if (closing)
    pass(std::true_type{});
  else
    pass(std::false_type{});
  result = {top, second, broken, below};
}

// The steps of one region. Each step, the threads meet once, after the first pass (every grain
// has moved: the list is checked and rebuilt if needed, grains that left are dropped). After its pair loop
// each thread does the closing kick of its grains together with the next step's kick and drift
// (first_pass), first of the grains that no earlier thread's free grains reach (once every thread
// is through its base grains' rows, which come first); then it waits for the earlier threads'
// loops to end, adds the forces they owe its grains (receive_owed_forces) and moves the rest. So
// within a step a thread waits for a later one only until that one is through its base rows,
// early in its loop, and the ranges are balanced on each thread's time at work, loop and pass
// together. The region's first thread meanwhile closes the step's books (the base force, the
// team's timing, after_step). What it decides there (a team change, a new partition, a failure)
// every thread reads after the next meeting point, so that all take the same branches.
template <int D>
std::int64_t DemSimulation<D>::run_team(std::int64_t steps, const std::function<void()>& after_step) {
  Grains<D>& g = grains_;
  const int threads = team_.size();
  const auto team = static_cast<std::size_t>(threads);
  const std::int64_t first_step = clock_.step + 1, end_step = clock_.step + steps;
  // The partition of the last build, unless the team size or the grains changed since (a restored
  // checkpoint has none yet); between builds the ranges follow the threads' measured speed every
  // kRebalanceSteps steps. A team still learning its shares rebalances ten times as often: the
  // estimated pair work alone left the first thread 15 % more of the pair loop in a heap of 10⁶
  // grains, whose steps are slow.
  if (contacts_.thread_first.size() != team + 1 || contacts_.thread_first.back() != g.size()) {
    contacts_.partition(team, g.prescribed);
    since_partition_ = 0;
  }
  for (StepRecord& r : records_) r = {std::vector<PassResult>(team), std::vector<OverlapRecord>(team), false, false};
  const bool driven = static_cast<bool>(drive_);
  auto base_at = [&](std::int64_t step) { return driven ? drive_(time_at(step)) : base_; };
  base_rows_done_.reset(threads);
  loops_done_.reset(threads);
  std::exception_ptr failure;
  std::int64_t region_last = end_step;
  double step_started = omp_get_wtime();
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const int me = omp_get_thread_num();
    const bool first_thread = me == 0;
    std::int64_t last = end_step;
    BaseState base = base_at(first_step);
    first_pass(me, first_step, closing_owed_, base, Reach::kUnreached);
    first_pass(me, first_step, closing_owed_, base, Reach::kReached);
    for (std::int64_t k = first_step;; ++k) {
      barrier_.wait(threads);
      // Step k has moved every grain; the forces of step k − 1 are complete.
      const StepRecord& moved = record(k), &forces = record(k - 1);
      if (forces.stop) last = k;
      double top = 0, second = 0;
      bool broken = false, below = false;
      for (const PassResult& p : moved.pass_by) {
        second = std::max({second, p.second, std::min(top, p.top)});
        top = std::max(top, p.top);
        broken = broken || p.broken;
        below = below || p.below;
      }
      const bool too_deep = k > first_step && worst_overlap(k - 1).ratio() > settings_.max_overlap;
      if (broken || too_deep) {
        if (first_thread) try {
            if (too_deep) check_overlap(worst_overlap(k - 1));  // at step k − 1, where it happened
            clock_.step = k;
            contacts_.throw_non_finite(g, k, time());
          } catch (...) {
            failure = std::current_exception();
          }
        break;
      }
      if (first_thread) {
        clock_.step = k;
        if (driven) base_ = base;  // base_at reads base_ when the base stands still
      }
      // A pair missing from the list was farther apart than r_i + r_j + skin at the build; it can
      // touch only once its two grains have moved by more than the skin together, which the two
      // largest displacements bound (LAMMPS's "check yes" asks this of each grain alone, half the
      // skin apiece).
      // Grains that left need no build: the list drops them (ContactList::drop_grains).
      const bool rebuild = std::sqrt(top) + std::sqrt(second) > contacts_.skin;
      const bool resort = rebuild && g.size() >= settings_.resort_min_grains && settings_.resort_every_builds > 0 &&
                          (contacts_.builds + 1) % settings_.resort_every_builds == 0;
      if (below || resort) {
        if (first_thread) try {
            const double outflow = settings_.outflow_level;
            if (below) removal_map_ = remove_grains([&](std::size_t q) { return g.position[q][D - 1] < outflow; });
            if (resort) {
              // new index → index before the sort → index before the removal
              std::vector<std::int64_t> order = g.sort_spatially(neighbour_cell(g, contacts_.skin));
              if (below)
                for (std::int64_t& q : order) q = removal_map_[static_cast<std::size_t>(q)];
              removal_map_ = std::move(order);
            }
            if (below && !rebuild) contacts_.drop_grains(removal_map_);
          } catch (...) {
            failure = std::current_exception();
          }
        barrier_.wait(threads);
        if (failure) break;
      }
      if (rebuild) {
        contacts_.build(g, below || resort ? &removal_map_ : nullptr);
      } else if (forces.repartition) {
        if (first_thread) contacts_.partition(team, g.prescribed), since_partition_ = 0;
        barrier_.wait(threads);
      }
      const double at_work_from = omp_get_wtime();
      StepRecord& this_step = record(k);
      ForceContext<D> ctx{grains_, contacts_, settings_.dt, base_rows_done_, loops_done_, this_step.worst_by};
      law_->compute_forces(ctx);
      double waited = law_->receive_owed_forces(ctx, Reach::kUnreached);
      if (k != last) base = base_at(k + 1), first_pass(me, k + 1, true, base, Reach::kUnreached);
      waited += law_->receive_owed_forces(ctx, Reach::kReached);
      if (first_thread) {
        // The base grains' forces are their rows' alone (base grains are not partners), and
        // receive_owed_forces has waited for every thread to be through its base rows.
        sum_base_force();
        const double now = omp_get_wtime();
        team_.record(now - step_started, g.size());
        step_started = now;
        if (after_step && !failure) try {
            after_step();
          } catch (...) {
            failure = std::current_exception();
            this_step.stop = true;
          }
        if (team_.size() != threads) this_step.stop = true;
        if (contacts_.builds != builds_seen_) builds_seen_ = contacts_.builds, since_partition_ = 0;
        const std::int64_t rebalance_steps = contacts_.timed_partitions < kLearningPartitions ? kRebalanceSteps / 10 : kRebalanceSteps;
        this_step.repartition = threads > 1 && settings_.balance_on_speed && ++since_partition_ >= rebalance_steps;
        if (k == last) region_last = k;
      }
      if (k == last) {
        if (k == end_step) close_step(contacts_.my_grains(me));
        break;
      }
      first_pass(me, k + 1, true, base, Reach::kReached);
      contacts_.threads[static_cast<std::size_t>(me)].seconds += omp_get_wtime() - at_work_from - waited;
    }
  }
  if (failure) std::rethrow_exception(failure);
  closing_owed_ = region_last < end_step;  // a team change: the next region's first pass closes the step
  check_overlap(worst_overlap(region_last));
  return region_last - first_step + 1;
}

template <int D>
double DemSimulation<D>::kinetic_energy() const {
  double e = 0;
  for (std::size_t k = grains_.prescribed; k < grains_.size(); ++k) {
    e += 0.5 * norm2(grains_.velocity[k]) / grains_.inv_mass[k];
    if (grains_.inv_inertia[k] > 0) e += 0.5 * spin_norm2(grains_.omega[k]) / grains_.inv_inertia[k];
  }
  return e;
}

template <int D>
double DemSimulation<D>::potential_energy() const {
  double e = 0;
  for (std::size_t k = grains_.prescribed; k < grains_.size(); ++k)
    e += settings_.gravity * grains_.position[k][D - 1] / grains_.inv_mass[k];
  return e;
}

template <int D>
Vec<D> DemSimulation<D>::momentum() const {
  Vec<D> p;
  for (std::size_t k = grains_.prescribed; k < grains_.size(); ++k) p += grains_.velocity[k] * (1.0 / grains_.inv_mass[k]);
  return p;
}

template <int D>
CollisionTimeCheck time_step_collision(const ContactLaw& law, double r_free, double r_fixed, bool several_free, TimeStepPair pair) {
  CollisionTimeCheck best{std::numeric_limits<double>::infinity(), 0, 0, "", ""};
  auto consider = [&](double m_eff, double r_eff, std::string what) {
    if (const std::string problem = law.collision_problem(m_eff, r_eff); !problem.empty()) {
      if (best.problem.empty()) best.problem = what + ": " + problem;
      return;
    }
    const double t = law.collision_time(m_eff, r_eff);
    if (t < best.collision_time) best = {t, m_eff, r_eff, std::move(what), best.problem};
  };
  if (pair == TimeStepPair::kLargestGrains) {
    // Every pair present must still collide (not be overdamped), or no step is safe for it.
    const CollisionTimeCheck fastest = time_step_collision<D>(law, r_free, r_fixed, several_free, TimeStepPair::kShortestCollision);
    if (!fastest.problem.empty()) return fastest;
    // The largest grains are those of the units, d = 1 and m = 1 (the fill draws diameters up to d),
    // not the largest one drawn: the thesis's t_col is a property of the model, not of the sample.
    consider(grain_mass<D>(0.5) / 2, 0.25, "two grains of the largest d = 1");
    return best;
  }
  std::ostringstream d;
  d.precision(3);
  d << 2 * r_free;
  if (std::isfinite(r_free) && r_free > 0) {
    const double m = grain_mass<D>(r_free);
    if (several_free) consider(m / 2, r_free / 2, "two free grains of d = " + d.str());
    if (std::isfinite(r_fixed) && r_fixed > 0)
      consider(m, r_free * r_fixed / (r_free + r_fixed), "a free grain of d = " + d.str() + " on a base grain");
  }
  return best;
}

template <int D>
CollisionTimeCheck time_step_collision(const Grains<D>& g, const ContactLaw& law, TimeStepPair pair) {
  double r_free = std::numeric_limits<double>::infinity(), r_fixed = r_free;
  for (std::size_t k = 0; k < g.size(); ++k) {
    double& smallest = k < g.prescribed ? r_fixed : r_free;
    smallest = std::min(smallest, g.radius[k]);
  }
  return time_step_collision<D>(law, r_free, r_fixed, g.free_count() > 1, pair);
}

template <int D>
void check_time_step(const Grains<D>& grains, const ContactLaw& law, double dt, double resolution,
                     const std::string& setting_name, bool allow, TimeStepPair pair) {
  const CollisionTimeCheck c = time_step_collision(grains, law, pair);
  if (!c.problem.empty()) throw Error(ErrorCategory::kPhysics, "no time step can be derived for " + c.problem);
  if (!std::isfinite(c.collision_time) || dt <= c.collision_time / resolution || allow) return;
  std::ostringstream msg;
  msg.precision(4);
  msg << "time step " << setting_name << " = " << dt << " √(d/g) is larger than t_col/" << resolution << " = "
      << c.collision_time / resolution << " √(d/g)\n  t_col = " << c.collision_time
      << " √(d/g) (thesis (4.11)) for "
      << (pair == TimeStepPair::kShortestCollision ? "the shortest collision here, " : "time_step_pair = largest_grains, ") << c.pair
      << "\n  use " << setting_name
      << " <= " << c.collision_time / resolution << ", or set allow_large_timestep = true to run anyway";
  throw Error(ErrorCategory::kPhysics, msg.str());
}

template class DemSimulation<2>;
template class DemSimulation<3>;
template CollisionTimeCheck time_step_collision<2>(const Grains<2>&, const ContactLaw&, TimeStepPair);
template CollisionTimeCheck time_step_collision<2>(const ContactLaw&, double, double, bool, TimeStepPair);
template CollisionTimeCheck time_step_collision<3>(const ContactLaw&, double, double, bool, TimeStepPair);
template CollisionTimeCheck time_step_collision<3>(const Grains<3>&, const ContactLaw&, TimeStepPair);
template void check_time_step<2>(const Grains<2>&, const ContactLaw&, double, double, const std::string&, bool, TimeStepPair);
template void check_time_step<3>(const Grains<3>&, const ContactLaw&, double, double, const std::string&, bool, TimeStepPair);

}  // namespace vibroheap::dem
