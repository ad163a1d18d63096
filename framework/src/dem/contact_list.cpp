#include "vibroheap/dem/contact_list.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <omp.h>

#include "vibroheap/core/error.hpp"

namespace vibroheap::dem {


template <int D>
std::size_t ContactList<D>::touching() const {
  std::size_t count = 0;
  for (std::uint8_t flag : in_contact) count += flag;
  return count;
}

// Called by one thread, or by every thread of a parallel region (DemSimulation::step): the grid
// is built in a `single` block; each thread lists the pairs of its own grains into its own chunk,
// and the chunks are then joined in grain order. Each grain's partners come in stencil order, so
// the list is the same whatever the thread count.
template <int D>
void ContactList<D>::build(const Grains<D>& g, const std::vector<std::int64_t>* new_to_old) {
  const std::size_t n = g.size();
  const auto threads = static_cast<std::size_t>(omp_get_num_threads());
  const auto me = static_cast<std::size_t>(omp_get_thread_num());
  const double started = omp_get_wtime();
#pragma omp single
  {
    if (n > 0) grid_.build(g, neighbour_cell(g, skin));
    next_first_.resize(n + 1);
    built_at.resize(n);
    chunks_.resize(threads);
    // The grains each thread lists: the last partition while it fits these grains.
    if (thread_first.size() != threads + 1 || thread_first.back() != n) {
      thread_first.resize(threads + 1);
      for (std::size_t t = 0; t <= threads; ++t) thread_first[t] = n * t / threads;
    }
  }
  // Writes to `found` each partner j > i of grain i within r_i + r_j + skin, in stencil order, and
  // returns how many. Cells along the last axis are adjacent in the grid's order, so each run of
  // three is one contiguous member range. Each member is tested and kept without a branch (which
  // members pass is close to random, and mispredicted jumps cost more than the arithmetic), in one
  // loop: a vectorised test that left a flag per member for a second loop to read cost more than it
  // saved, each flag read back from a 16-byte store (perf: a quarter of the search's samples).
  auto find_partners = [&](std::size_t i, BuildChunk& chunk) {
    std::vector<std::uint32_t>& found = chunk.found;
    const Vec<D> x_i = g.position[i];
    const double reach_i = g.radius[i] + skin;
    // Partners have j > i, and a base grain none among the base grains: one test, j >= smallest.
    const std::uint32_t smallest = static_cast<std::uint32_t>(std::max(i + 1, i < g.prescribed ? g.prescribed : 0));
    const auto home = grid_.coords(x_i);
    const std::int64_t last = grid_.dims[D - 1] - 1;
    std::array<std::int64_t, D> c = home;
    c[D - 1] = std::max<std::int64_t>(home[D - 1] - 1, 0);
    std::array<std::int64_t, D - 1> offset{};
    for (int a = 0; a < D - 1; ++a) offset[a] = -1;
    std::size_t count = 0;
    const std::uint32_t* members = grid_.members.data();
    const double* r = grid_.r.data();
    // Written out per axis, with the grain's coordinates in scalars: a loop over the axes, or a
    // read of x_i inside the member loop, keeps the compiler from vectorising it.
    const double* x0 = grid_.x[0].data();
    const double* x1 = grid_.x[1].data();
    const double* x2 = grid_.x[D - 1].data();
    const double xi0 = x_i[0], xi1 = x_i[1], xi2 = x_i[D - 1];
    for (;;) {
      bool inside = true;
      for (int a = 0; a < D - 1; ++a) {
        c[a] = home[a] + offset[a];
        inside = inside && c[a] >= 0 && c[a] < grid_.dims[a];
      }
      if (inside) {
        const std::int64_t from = grid_.linear(c);
        const std::int64_t to = from + (std::min(home[D - 1] + 1, last) - c[D - 1]);
        // Cells whose grains all come before `smallest` give no partner: in a heap kept in the
        // grid's order (Grains::sort_spatially) those are the cells before the grain's own, about
        // half of them. A cell lists its grains in increasing index, so its last one decides.
        auto gives_partners = [&](std::int64_t cell) {
          const std::uint32_t cell_end = grid_.start[cell + 1];
          return cell_end > grid_.start[cell] && members[cell_end - 1] >= smallest;
        };
        std::int64_t first_cell = from, last_cell = to;
        while (first_cell <= last_cell && !gives_partners(first_cell)) ++first_cell;
        while (last_cell >= first_cell && !gives_partners(last_cell)) --last_cell;
        const std::uint32_t begin = grid_.start[first_cell], end = first_cell <= last_cell ? grid_.start[last_cell + 1] : begin;
        const std::uint32_t length = end - begin;
        if (found.size() < count + length) found.resize(2 * (count + length));
        std::uint32_t* out = found.data();
        for (std::uint32_t q = begin; q < end; ++q) {
          const double dx = xi0 - x0[q], dy = xi1 - x1[q], dz = xi2 - x2[q];
          double d2 = dx * dx + dy * dy;
          if constexpr (D == 3) d2 += dz * dz;
          const double reach = reach_i + r[q];
          out[count] = members[q];
          count += static_cast<std::size_t>(d2 < reach * reach) & static_cast<std::size_t>(members[q] >= smallest);
        }
      }
      int a = D - 2;
      while (a >= 0 && offset[a] == 1) offset[a--] = -1;
      if (a < 0) break;
      ++offset[a];
    }
    return count;
  };
  const std::size_t lo = thread_first[me], hi = thread_first[me + 1];
  BuildChunk& mine = chunks_[me];
  mine.partner.clear();
  mine.history.clear();
  // The history of old pair (a, b), a < b, from a's list, or zero. Only pairs that touch carry one
  // (in_contact marks them).
  auto old_history = [&](std::int64_t a, std::int64_t b) {
    if (a < 0 || b < 0 || static_cast<std::size_t>(a) + 1 >= first.size()) return Vec<D>{};
    for (std::size_t p = first[static_cast<std::size_t>(a)]; p < first[static_cast<std::size_t>(a) + 1]; ++p)
      if (in_contact[p] && static_cast<std::int64_t>(partner[p]) == b) return history[p];
    return Vec<D>{};
  };
  for (std::size_t i = lo; i < hi; ++i) {
    next_first_[i] = static_cast<std::uint32_t>(mine.partner.size());  // within the chunk for now
    const std::int64_t old_i = new_to_old ? (*new_to_old)[i] : static_cast<std::int64_t>(i);
    const std::size_t count = find_partners(i, mine);
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t j = mine.found[k];
      const std::int64_t old_j = new_to_old ? (*new_to_old)[j] : static_cast<std::int64_t>(j);
      // A re-sort (DemSimulation) can swap a pair's order: u_ji = −u_ij, since the relative
      // tangential velocity it integrates changes sign with the pair's order.
      mine.partner.push_back(j);
      mine.history.push_back(old_i < old_j ? old_history(old_i, old_j) : -old_history(old_j, old_i));
    }
  }
#pragma omp barrier
  std::size_t offset = 0, total = 0;
  for (std::size_t t = 0; t < threads; ++t) {
    if (t == me) offset = total;
    total += chunks_[t].partner.size();
  }
#pragma omp single
  {
    next_partner_.resize(total);
    next_history_.resize(total);
    next_in_contact_.resize(total);
    next_first_[n] = static_cast<std::uint32_t>(total);
  }
  for (std::size_t i = lo; i < hi; ++i) {
    next_first_[i] += static_cast<std::uint32_t>(offset);
    built_at[i] = g.position[i];
  }
  for (std::size_t p = 0; p < mine.partner.size(); ++p) {
    next_partner_[offset + p] = mine.partner[p];
    next_history_[offset + p] = mine.history[p];
    next_in_contact_[offset + p] = norm2(mine.history[p]) > 0;
  }
#pragma omp barrier
#pragma omp single
  {
    first.swap(next_first_);
    partner.swap(next_partner_);
    history.swap(next_history_);
    in_contact.swap(next_in_contact_);
    partition(threads, g.prescribed);
    ++builds;
    build_seconds += omp_get_wtime() - started;
  }
}

template <int D>
void ContactList<D>::drop_grains(const std::vector<std::int64_t>& new_to_old) {
  const std::size_t n = new_to_old.size(), old_n = first.size() - 1;
  old_to_new_.assign(old_n, -1);
  for (std::size_t k = 0; k < n; ++k) old_to_new_[static_cast<std::size_t>(new_to_old[k])] = static_cast<std::int64_t>(k);
  // In place, front to back: grain k's row and fields come from old index new_to_old[k] ≥ k, whose
  // row bounds are read before first[k] is overwritten.
  std::uint32_t out = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto old = static_cast<std::size_t>(new_to_old[k]);
    const std::uint32_t begin = first[old], end = first[old + 1];
    first[k] = out;
    for (std::uint32_t p = begin; p < end; ++p) {
      const std::int64_t j = old_to_new_[partner[p]];
      if (j < 0) continue;
      partner[out] = static_cast<std::uint32_t>(j);
      history[out] = history[p];
      in_contact[out] = in_contact[p];
      ++out;
    }
    built_at[k] = built_at[old];
    receiver[k] = receiver[old];
  }
  first[n] = out;
  first.resize(n + 1);
  partner.resize(out);
  history.resize(out);
  in_contact.resize(out);
  built_at.resize(n);
  receiver.resize(n);
  for (std::size_t& border : thread_first)
    border = static_cast<std::size_t>(std::lower_bound(new_to_old.begin(), new_to_old.end(), static_cast<std::int64_t>(border)) - new_to_old.begin());
  for (ThreadShare& t : threads) {
    std::size_t kept = 0;
    for (const std::uint32_t j : t.reached)
      if (const std::int64_t k = old_to_new_[j]; k >= 0) t.reached[kept++] = static_cast<std::uint32_t>(k);
    t.reached.resize(kept);
  }
}

template <int D>
void ContactList<D>::partition(std::size_t team, std::size_t prescribed) {
  const std::size_t n = first.size() - 1;
  // Work of grain i in units of one distance check: its candidate pairs, the force of those that
  // touch (~8 checks each on the 3D bench heap) and the grain's own update (~2). A base grain's
  // rows are counted in the first range although base_first (below) shares them out: the measured
  // speeds (ThreadShare::seconds) correct the shares within the first few partitions.
  auto work = [&](std::size_t i) {
    double w = 2;
    for (std::size_t p = first[i]; p < first[i + 1]; ++p) w += 1 + 8 * in_contact[p];
    return w;
  };
  if (threads.size() != team) {
    // A team size seen before gets back the shares it had learnt (ThreadTeam switches back and
    // forth; relearning them takes several rebuilds), a new one starts from equal shares.
    if (shares_by_team.size() <= std::max(team, threads.size())) shares_by_team.resize(std::max(team, threads.size()) + 1);
    std::vector<double>& left = shares_by_team[threads.size()];
    left.clear();
    for (const ThreadShare& t : threads) left.push_back(t.share);
    const std::vector<double> learnt = shares_by_team[team];
    threads.assign(team, ThreadShare{});
    for (std::size_t t = 0; t < team; ++t) threads[t].share = learnt.size() == team ? learnt[t] : 1.0 / static_cast<double>(team);
    if (learnt.size() != team) timed_partitions = 0;
  } else {
    // Give more to the threads that got through their work faster (half-way each time, so that
    // noise in the timings does not make the borders swing).
    bool timed = balance_on_speed;
    double speed_sum = 0;
    for (const ThreadShare& t : threads) {
      timed = timed && t.seconds > 0 && t.work > 0;
      if (timed) speed_sum += t.work / t.seconds;
    }
    if (timed) {
      for (ThreadShare& t : threads) t.share = 0.5 * t.share + 0.5 * (t.work / t.seconds) / speed_sum;
      ++timed_partitions;
    }
  }
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) total += work(i);
  thread_first.assign(team + 1, n);
  thread_first[0] = 0;
  for (ThreadShare& s : threads) s.work = 0;
  std::size_t t = 0;
  double done = 0, border = threads[0].share * total, last_border_work = 0;
  for (std::size_t i = 0; i < n && t + 1 < team; ++i) {
    if (done >= border) {
      threads[t].work = done - last_border_work;
      last_border_work = done;
      thread_first[++t] = i;
      border += threads[t].share * total;
    }
    done += work(i);
  }
  threads[t].work = total - last_border_work;
  for (ThreadShare& s : threads) s.seconds = 0;
  // A base grain goes to the thread that owns its first partner; the shares stay contiguous (the
  // base grains' contributions are summed in index order, threads in decreasing order), counted as
  // if the owners rose with the index, which they do where the base lies in cell order.
  base_first.assign(team + 1, 0);
  for (std::size_t i = 0; i < prescribed; ++i) {
    const std::size_t j = first[i] < first[i + 1] ? partner[first[i]] : 0;
    const auto owner = static_cast<std::size_t>(std::upper_bound(thread_first.begin() + 1, thread_first.end() - 1, j) - thread_first.begin() - 1);
    ++base_first[owner + 1];
  }
  for (std::size_t t = 0; t < team; ++t) base_first[t + 1] += base_first[t];
  receiver.resize(n);
  for (std::size_t r = 0; r < team; ++r) {
    threads[r].reached.clear();
    threads[r].base_owed.resize(2 * team);
    std::fill(receiver.begin() + static_cast<std::ptrdiff_t>(thread_first[r]), receiver.begin() + static_cast<std::ptrdiff_t>(thread_first[r + 1]),
              receiver_of(static_cast<int>(r), Reach::kUnreached));
  }
  // A pair (i, j) has j > i: only free grains of an earlier range reach into a later one. The
  // base grains' rows are not counted (they come first in each thread's loop, and every thread
  // waits for all of them, contact_loop.hpp); base grains are never partners, so every reached
  // grain is free.
  std::size_t range = 0;
  for (std::size_t i = prescribed; i < thread_first[team - 1]; ++i) {
    while (i >= thread_first[range + 1]) ++range;
    const std::size_t range_end = thread_first[range + 1];
    for (std::size_t p = first[i]; p < first[i + 1]; ++p)
      if (partner[p] >= range_end) receiver[partner[p]] |= 1;
  }
  for (std::size_t r = 1; r < team; ++r)
    for (std::size_t j = thread_first[r]; j < thread_first[r + 1]; ++j)
      if (receiver[j] & 1) threads[r].reached.push_back(static_cast<std::uint32_t>(j));
}

template <int D>
void ContactList<D>::mark_touching() {
  in_contact.resize(history.size());
  for (std::size_t p = 0; p < history.size(); ++p) in_contact[p] = norm2(history[p]) > 0;
}

template <int D>
void ContactList<D>::throw_non_finite(const Grains<D>& g, std::int64_t step, double time) const {
  std::size_t k = 0;
  while (k + 1 < g.size() && std::isfinite(norm2(g.position[k]))) ++k;
  std::ostringstream msg;
  msg.precision(6);
  msg << "grain " << g.id[k] << " has a non-finite position at step " << step << " (t = " << time << " √(d/g)): x = (";
  for (int a = 0; a < D; ++a) msg << (a ? ", " : "") << g.position[k][a];
  msg << "), v = (";
  for (int a = 0; a < D; ++a) msg << (a ? ", " : "") << g.velocity[k][a];
  msg << ")\n  the time step is probably too large for the contact stiffness, or a grain was placed inside another";
  throw Error(ErrorCategory::kRuntime, msg.str());
}

template struct ContactList<2>;
template struct ContactList<3>;

}  // namespace vibroheap::dem
