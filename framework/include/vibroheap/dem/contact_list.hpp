#pragma once
// Neighbour list with a Verlet skin and the per-contact tangential history (docs/dem.md).
//
// A half list in CSR form: the candidate partners j > i of grain i are partner[first[i] ..
// first[i+1]), every pair whose centres are closer than r_i + r_j + skin at the last build. The
// tangential displacement u_ij of each pair lives next to it (history[p]) and is carried over to
// the new list at every rebuild. The list is the same for any number of threads.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <cstdint>
#include <vector>

#include "vibroheap/dem/grains.hpp"

namespace vibroheap::dem {

// A force one thread's pair puts on a grain of another thread: −force and −radius·moment are
// added to the grain (contact_loop.hpp).
// A thread's grains by what completes their forces: those that no earlier thread's free grains
// reach, and the others (ContactList::receiver).
enum class Reach { kUnreached, kReached };

template <int D>
struct Crossing {
  std::uint32_t grain;
  Vec<D> force;
  Spin<D> moment;
};

namespace detail {
// A uniform grid over the bounding box of all grains, cells at least one cutoff wide, grains
// bucketed by a stable counting sort (so each cell lists its grains in increasing index). Each
// member's coordinates and radius are copied in member order, one array each, so that the search
// reads them in sequence and tests several members in one vector instruction.
template <int D>
struct CellGrid {
  Vec<D> low;
  double cell = 1;
  std::array<std::int64_t, D> dims{};
  std::vector<std::uint32_t> start, members, cell_of;
  std::array<std::vector<double>, D> x;  // x[a][q]: coordinate a of grain members[q]
  std::vector<double> r;                 // r[q]: its radius

  void build(const Grains<D>& g, double cutoff) {
    const std::size_t n = g.size();
    Vec<D> high = g.position[0];
    low = g.position[0];
    for (std::size_t k = 0; k < n; ++k)
      for (int a = 0; a < D; ++a) {
        low[a] = std::min(low[a], g.position[k][a]);
        high[a] = std::max(high[a], g.position[k][a]);
      }
    cell = cutoff;
    // Grains flung far apart would make the grid huge: coarsen it to at most ~4 cells per grain.
    const double budget = 4.0 * static_cast<double>(n) + 64.0;
    for (;;) {
      double total = 1;
      for (int a = 0; a < D; ++a) total *= std::floor((high[a] - low[a]) / cell) + 1;
      if (total <= budget) break;
      cell *= 1.5;
    }
    // Cell borders at whole multiples of the cell, wherever the grains are: the order
    // Grains::sort_spatially puts them in, which a grain keeps until it changes cells.
    std::int64_t count = 1;
    for (int a = 0; a < D; ++a) {
      low[a] = std::floor(low[a] / cell) * cell;
      dims[a] = static_cast<std::int64_t>(std::floor((high[a] - low[a]) / cell)) + 1;
      count *= dims[a];
    }
    cell_of.resize(n);
    start.assign(static_cast<std::size_t>(count) + 1, 0);
    for (std::size_t k = 0; k < n; ++k) {
      cell_of[k] = static_cast<std::uint32_t>(linear(coords(g.position[k])));
      ++start[cell_of[k] + 1];
    }
    for (std::size_t c = 0; c + 1 < start.size(); ++c) start[c + 1] += start[c];
    members.resize(n);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (int a = 0; a < D; ++a) x[a].resize(n);
    r.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t q = fill[cell_of[k]]++;
      members[q] = static_cast<std::uint32_t>(k);
      for (int a = 0; a < D; ++a) x[a][q] = g.position[k][a];
      r[q] = g.radius[k];
    }
  }
  std::array<std::int64_t, D> coords(const Vec<D>& x) const {
    std::array<std::int64_t, D> c{};
    for (int a = 0; a < D; ++a)
      c[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((x[a] - low[a]) / cell)), 0, dims[a] - 1);
    return c;
  }
  std::int64_t linear(const std::array<std::int64_t, D>& c) const {
    std::int64_t index = 0;
    for (int a = 0; a < D; ++a) index = index * dims[a] + c[a];
    return index;
  }
};

}  // namespace detail

// The neighbour grid's cell: the cutoff of the two largest grains, 2 r_max + skin.
template <int D>
double neighbour_cell(const Grains<D>& g, double skin) {
  double r_max = 0;
  for (double r : g.radius) r_max = std::max(r_max, r);
  return 2 * r_max + skin;
}

template <int D>
struct ContactList {
  std::vector<std::uint32_t> first{0};  // size n + 1
  std::vector<std::uint32_t> partner;
  std::vector<Vec<D>> history;          // u_ij, zero while the pair does not touch
  std::vector<std::uint8_t> in_contact;             // the pair touched at the last evaluation (history ≠ 0)
  std::vector<Vec<D>> built_at;      // positions at the last build (displacement check)
  double skin = 0.3;
  std::int64_t builds = 0;
  double build_seconds = 0;          // wall time spent in build() (a bench's breakdown)

  // Each thread's grains [thread_first[t], thread_first[t+1]): contiguous ranges, used by the pair
  // loop and the kick after it, so that a grain's forces stay with one core. Results do not depend on
  // them; partition() sizes them to the pair work and to how fast each thread got through its
  // share since the last partition.
  std::vector<std::size_t> thread_first{0, 0};
  // Each thread's base grains [base_first[t], base_first[t+1]), whose rows it computes: those whose
  // partners lie mostly in its range, so that the grains resting on the base are read by the core
  // that moves them (contact_loop.hpp). Set by partition().
  std::vector<std::size_t> base_first{0, 0};
  struct alignas(64) ThreadShare {  // one cache line apart, so that threads do not share one
    std::vector<Crossing<D>> owed;  // forces on later threads' grains, in evaluation order (contact_loop.hpp)
    // Its base grains' forces on their partners, in evaluation order, one list per
    // ContactList::receiver of the partner (so that each thread reads only its own entries).
    std::vector<std::vector<Crossing<D>>> base_owed;
    // Scratch of the pair loop: the touching pairs of a block of its grains and, one array per
    // quantity (`column`), what their forces need from the touch test and what they give, so that
    // the forces are computed side by side in vector lanes (contact_loop.hpp). Grows to the
    // largest block and stays.
    struct PairBatch {
      static constexpr int kSpin = D == 2 ? 1 : 3;
      enum Column : int {
        kDistance2 = 0,              // |r_ij|² from the touch test
        kHistory,                    // the new u_ij, D columns
        kForce = kHistory + D,       // the force on i, D columns
        kMoment = kForce + D,        // n_ij × f_t, kSpin columns
        kOverlap = kMoment + kSpin,  // δ_ij
        kColumns
      };
      std::size_t capacity = 0;
      std::vector<std::uint32_t> pair, grain;  // the touching pairs (i, partner[pair]) in loop order
      std::vector<double> values;              // column c holds values[c · capacity ...]
      double* column(int c) { return values.data() + static_cast<std::size_t>(c) * capacity; }
      // An odd number of 8-value lines per column: no two columns lie a multiple of 4 KiB apart,
      // which would make the loads of one wait on the stores of another.
      void fit(std::size_t pairs) {
        if (pairs <= capacity) return;
        capacity = (std::max(pairs, 2 * capacity) + 15) / 16 * 16 + 8;
        pair.resize(capacity);
        grain.resize(capacity);
        values.resize(static_cast<std::size_t>(kColumns) * capacity);
      }
    };
    PairBatch batch;
    // Its grains that earlier threads' free grains' pairs reach, in index order (set by partition()).
    std::vector<std::uint32_t> reached;
    double seconds = 0;             // time at work in the steps (pair loop and pass, not waiting) since the last partition
    double work = 0;                // estimated work of its grains at the last partition
    double share = 1;               // fraction of the work it was given
  };
  std::vector<ThreadShare> threads{1};
  // Per grain, 2 t + 1 when pairs of free grains of ranges before its own (thread t's) reach it:
  // it may move only once those threads' pair loops are over (DemSimulation::run_team); 2 t when
  // none do. Set by partition().
  std::vector<std::uint32_t> receiver;
  static std::uint32_t receiver_of(int thread, Reach part) { return 2 * static_cast<std::uint32_t>(thread) + (part == Reach::kReached); }
  std::vector<std::vector<double>> shares_by_team;  // the shares each team size had when it was left
  void partition(std::size_t threads, std::size_t prescribed);  // prescribed: the base grains, the lowest indices
  int timed_partitions = 0;  // partitions that followed measured speeds since the team got equal shares
  bool balance_on_speed = true;  // DemSettings::balance_on_speed
  // Valid after partition(T) for the team size T of the calling region.
  std::pair<std::size_t, std::size_t> my_grains(int thread) const {
    return {thread_first.at(static_cast<std::size_t>(thread)), thread_first.at(static_cast<std::size_t>(thread) + 1)};
  }

  // Scratch of build(), kept to reuse its memory.
  detail::CellGrid<D> grid_;
  std::vector<std::uint32_t> next_first_, next_partner_;
  std::vector<Vec<D>> next_history_;
  std::vector<std::uint8_t> next_in_contact_;
  struct alignas(64) BuildChunk {  // one thread's grains' new pairs, before they are joined
    std::vector<std::uint32_t> found;   // one grain's partners
    std::vector<std::uint32_t> partner;
    std::vector<Vec<D>> history;
  };
  std::vector<BuildChunk> chunks_;
  std::vector<std::int64_t> old_to_new_;  // scratch of drop_grains()

  std::size_t pairs() const { return partner.size(); }
  std::size_t touching() const;

  // Rebuilds from the current positions. `new_to_old[k]` is grain k's index in the previous list
  // (after a compaction; null: unchanged); the history of pairs that survive is copied over.
  void build(const Grains<D>& grains, const std::vector<std::int64_t>* new_to_old = nullptr);
  // Follows Grains::compact without a new search: drops the pairs and rows of the grains that
  // left and re-indexes the rest (`new_to_old`, increasing), in the order they had. The list stays
  // valid until the next displacement check asks for a build: the grains that remain keep their
  // positions at the build, and a pair missing from it is still one that was farther apart than
  // the skin then. The thread ranges keep their borders between the same grains.
  void drop_grains(const std::vector<std::int64_t>& new_to_old);
  // Sets in_contact from the histories (after a checkpoint).
  void mark_touching();
  // Throws a runtime Error naming the first grain whose position is not finite.
  [[noreturn]] void throw_non_finite(const Grains<D>& grains, std::int64_t step, double time) const;
};

}  // namespace vibroheap::dem
