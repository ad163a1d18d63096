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
// and the prefix sums run in `single` blocks, the two passes over the grains (count, then fill)
// are shared out. Each grain's partners come in stencil order whatever the thread count.
template <int D>
void ContactList<D>::build(const Grains<D>& g, const std::vector<std::int64_t>* new_to_old) {
  const std::size_t n = g.size();
#pragma omp single
  {
    double r_max = 0;
    for (double r : g.radius) r_max = std::max(r_max, r);
    if (n > 0) grid_.build(g, 2 * r_max + skin);
    next_first_.assign(n + 1, 0);
  }
  // Calls visit(j) for each partner j > i of grain i within r_i + r_j + skin. Cells along the last
  // axis are adjacent in the grid's order, so each run of three is one contiguous member range.
  auto for_each_partner = [&](std::size_t i, auto&& visit) {
    const auto home = grid_.coords(g.position[i]);
    const std::int64_t last = grid_.dims[D - 1] - 1;
    std::array<std::int64_t, D> c = home;
    c[D - 1] = std::max<std::int64_t>(home[D - 1] - 1, 0);
    std::array<std::int64_t, D - 1> offset{};
    for (int a = 0; a < D - 1; ++a) offset[a] = -1;
    for (;;) {
      bool inside = true;
      for (int a = 0; a < D - 1; ++a) {
        c[a] = home[a] + offset[a];
        inside = inside && c[a] >= 0 && c[a] < grid_.dims[a];
      }
      if (inside) {
        const std::int64_t from = grid_.linear(c);
        const std::int64_t to = from + (std::min(home[D - 1] + 1, last) - c[D - 1]);
        for (std::uint32_t q = grid_.start[from]; q < grid_.start[to + 1]; ++q) {
          const std::uint32_t j = grid_.members[q];
          if (j <= i || (i < g.prescribed && j < g.prescribed)) continue;
          const double reach = g.radius[i] + g.radius[j] + skin;
          if (norm2(g.position[i] - g.position[j]) < reach * reach) visit(j);
        }
      }
      int a = D - 2;
      while (a >= 0 && offset[a] == 1) offset[a--] = -1;
      if (a < 0) break;
      ++offset[a];
    }
  };
  // Several threads count first, so that each knows where its grains' pairs go; one thread
  // appends in a single pass. Both give the same list.
  const bool alone = omp_get_num_threads() == 1;
  if (alone) {
    next_partner_.clear();
    next_history_.clear();
  } else {
#pragma omp for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t count = 0;
      for_each_partner(i, [&](std::uint32_t) { ++count; });
      next_first_[i + 1] = count;
    }
#pragma omp single
    {
      for (std::size_t i = 0; i < n; ++i) next_first_[i + 1] += next_first_[i];
      next_partner_.resize(next_first_[n]);
      next_history_.resize(next_first_[n]);
    }
  }
#pragma omp for schedule(dynamic, 64)
  for (std::size_t i = 0; i < n; ++i) {
    if (alone) {
      next_first_[i] = static_cast<std::uint32_t>(next_partner_.size());
      next_partner_.resize(next_partner_.size() + 16);  // room; trimmed below
      next_history_.resize(next_partner_.size());
    }
    // The old pairs of this grain, for carrying the tangential history over.
    std::size_t old_begin = 0, old_end = 0;
    const std::int64_t old_i = new_to_old ? (*new_to_old)[i] : static_cast<std::int64_t>(i);
    if (old_i >= 0 && static_cast<std::size_t>(old_i) + 1 < first.size()) {
      old_begin = first[static_cast<std::size_t>(old_i)];
      old_end = first[static_cast<std::size_t>(old_i) + 1];
    }
    std::size_t out = next_first_[i];
    for_each_partner(i, [&](std::uint32_t j) {
      Vec<D> u{};
      const std::int64_t old_j = new_to_old ? (*new_to_old)[j] : static_cast<std::int64_t>(j);
      for (std::size_t p = old_begin; p < old_end; ++p)
        if (static_cast<std::int64_t>(partner[p]) == old_j) {
          u = history[p];
          break;
        }
      if (alone && out == next_partner_.size()) {
        next_partner_.resize(out + 16);
        next_history_.resize(out + 16);
      }
      next_partner_[out] = j;
      next_history_[out] = u;
      ++out;
    });
    if (alone) {
      next_partner_.resize(out);
      next_history_.resize(out);
      next_first_[i + 1] = static_cast<std::uint32_t>(out);
    }
  }
#pragma omp single
  {
    first.swap(next_first_);
    partner.swap(next_partner_);
    history.swap(next_history_);
    rebuild_index();
    partition(static_cast<std::size_t>(omp_get_num_threads()));
    built_at = g.position;
    ++builds;
  }
}

template <int D>
void ContactList<D>::partition(std::size_t threads) {
  const std::size_t n = first.size() - 1;
  thread_first.assign(threads + 1, n);
  thread_first[0] = 0;
  // Work of grain i: its own pairs, the pairs it gathers as a partner, and the grain itself.
  const double total = static_cast<double>(2 * partner.size() + n);
  std::size_t t = 1;
  double done = 0;
  for (std::size_t i = 0; i < n && t < threads; ++i) {
    done += static_cast<double>(first[i + 1] - first[i] + first_as_partner[i + 1] - first_as_partner[i] + 1);
    if (done >= total * static_cast<double>(t) / static_cast<double>(threads)) thread_first[t++] = i + 1;
  }
}

template <int D>
void ContactList<D>::rebuild_index() {
  const std::size_t n = first.size() - 1;
  // Transposed index: each grain's pairs as a partner get consecutive slots, in pair order.
  first_as_partner.assign(n + 1, 0);
  for (std::uint32_t j : partner) ++first_as_partner[j + 1];
  for (std::size_t k = 0; k < n; ++k) first_as_partner[k + 1] += first_as_partner[k];
  std::vector<std::uint32_t> fill(first_as_partner.begin(), first_as_partner.end() - 1);
  partner_slot.resize(partner.size());
  for (std::size_t p = 0; p < partner.size(); ++p) partner_slot[p] = fill[partner[p]]++;
  const std::size_t pairs = partner.size();
  pair_force.resize(pairs);
  pair_moment.resize(pairs);
  partner_force.resize(pairs);
  partner_moment.resize(pairs);
  pair_stamp.assign(pairs, 0);
  partner_stamp.assign(pairs, 0);
  stamp = 0;
  in_contact.resize(pairs);
  for (std::size_t p = 0; p < pairs; ++p) in_contact[p] = norm2(history[p]) > 0;
}

template <int D>
void ContactList<D>::throw_non_finite(const Grains<D>& g, std::int64_t step, double time) const {
  std::size_t k = 0;
  while (k + 1 < g.size() && moved(g, k) != 2) ++k;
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
