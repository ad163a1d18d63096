#include "vibroheap/dem/contact_list.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "vibroheap/core/error.hpp"

namespace vibroheap::dem {

namespace {

// A uniform grid over the bounding box of all grains, cells at least one cutoff wide, grains
// bucketed by a stable counting sort (so each cell lists its grains in increasing index).
template <int D>
struct CellGrid {
  Vec<D> low;
  double cell = 1;
  std::array<std::int64_t, D> dims{};
  std::vector<std::uint32_t> start, members, cell_of;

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
    std::int64_t count = 1;
    for (int a = 0; a < D; ++a) {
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
    for (std::size_t k = 0; k < n; ++k) members[fill[cell_of[k]]++] = static_cast<std::uint32_t>(k);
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

}  // namespace

template <int D>
std::size_t ContactList<D>::touching() const {
  std::size_t count = 0;
  for (const auto& u : history) count += norm2(u) > 0;
  return count;
}

template <int D>
void ContactList<D>::build(const Grains<D>& g, const std::vector<std::int64_t>* new_to_old) {
  const std::size_t n = g.size();
  double r_max = 0;
  for (double r : g.radius) r_max = std::max(r_max, r);
  CellGrid<D> grid;
  std::vector<std::uint32_t> new_first(n + 1, 0), new_partner;
  std::vector<Vec<D>> new_history;
  new_partner.reserve(partner.size() + n);
  new_history.reserve(partner.size() + n);
  if (n > 0) grid.build(g, 2 * r_max + skin);
  for (std::size_t i = 0; i < n; ++i) {
    new_first[i] = static_cast<std::uint32_t>(new_partner.size());
    const auto home = grid.coords(g.position[i]);
    // The old pairs of this grain, for carrying the tangential history over.
    std::size_t old_begin = 0, old_end = 0;
    std::int64_t old_i = new_to_old ? (*new_to_old)[i] : static_cast<std::int64_t>(i);
    if (old_i >= 0 && static_cast<std::size_t>(old_i) + 1 < first.size()) {
      old_begin = first[static_cast<std::size_t>(old_i)];
      old_end = first[static_cast<std::size_t>(old_i) + 1];
    }
    std::array<std::int64_t, D> offset{};
    for (int a = 0; a < D; ++a) offset[a] = -1;
    for (;;) {
      std::array<std::int64_t, D> c{};
      bool inside = true;
      for (int a = 0; a < D; ++a) {
        c[a] = home[a] + offset[a];
        inside = inside && c[a] >= 0 && c[a] < grid.dims[a];
      }
      if (inside) {
        const std::int64_t cell = grid.linear(c);
        for (std::uint32_t q = grid.start[cell]; q < grid.start[cell + 1]; ++q) {
          const std::uint32_t j = grid.members[q];
          if (j <= i || (i < g.prescribed && j < g.prescribed)) continue;
          const double reach = g.radius[i] + g.radius[j] + skin;
          if (norm2(g.position[i] - g.position[j]) >= reach * reach) continue;
          Vec<D> u{};
          const std::int64_t old_j = new_to_old ? (*new_to_old)[j] : static_cast<std::int64_t>(j);
          for (std::size_t p = old_begin; p < old_end; ++p)
            if (static_cast<std::int64_t>(partner[p]) == old_j) {
              u = history[p];
              break;
            }
          new_partner.push_back(j);
          new_history.push_back(u);
        }
      }
      int a = D - 1;
      while (a >= 0 && offset[a] == 1) offset[a--] = -1;
      if (a < 0) break;
      ++offset[a];
    }
  }
  new_first[n] = static_cast<std::uint32_t>(new_partner.size());
  first = std::move(new_first);
  partner = std::move(new_partner);
  history = std::move(new_history);
  rebuild_index();
  built_at = g.position;
  ++builds;
}

template <int D>
void ContactList<D>::rebuild_index() {
  const std::size_t n = first.size() - 1;
  // Transposed index: for each grain, the pairs in which it is the partner, in pair order.
  first_as_partner.assign(n + 1, 0);
  for (std::uint32_t j : partner) ++first_as_partner[j + 1];
  for (std::size_t k = 0; k < n; ++k) first_as_partner[k + 1] += first_as_partner[k];
  pair_as_partner.resize(partner.size());
  std::vector<std::uint32_t> fill(first_as_partner.begin(), first_as_partner.end() - 1);
  for (std::size_t p = 0; p < partner.size(); ++p) pair_as_partner[fill[partner[p]]++] = static_cast<std::uint32_t>(p);
  pair_force.resize(partner.size());
  pair_moment.resize(partner.size());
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
