#pragma once
// The contact loop, compiled once per law (include only from a contact-law plugin).
#include <algorithm>
#include <cmath>
#include <vector>

#include <omp.h>

#include "vibroheap/dem/contact_law.hpp"

namespace vibroheap::dem {

namespace detail {

template <int D>
inline Spin<D> lever(double radius, const Spin<D>& moment) {
  return -radius * moment;  // T_i = −(d_i/2) n_ij × f_t (4.7)
}

template <int D>
using PairBatch = typename ContactList<D>::ThreadShare::PairBatch;

// Finds the touching pairs of grains [lo, hi), visited from the last, and lists them in the batch
// in that order (each grain's pairs in list order), with |r_ij|² from the test. Which candidates
// touch is found without branches (it is close to random in a dense heap, where mispredicted
// jumps would cost more than the arithmetic): every candidate is written and the count advanced
// by the test's result. Clears the history of pairs that stopped touching. Returns the count.
template <int D>
[[gnu::always_inline]] inline std::size_t find_touching(const Grains<D>& g, ContactList<D>& c, std::size_t from,
                                                        std::size_t lo, std::size_t hi, PairBatch<D>& b) {
  b.fit(c.first[hi] - c.first[lo]);
  double* const dist2_of = b.column(PairBatch<D>::kDistance2);
  std::uint32_t* const pair = b.pair.data();
  std::uint32_t* const grain = b.grain.data();
  // Raw pointers in locals: a store to in_contact (bytes, which may alias anything) would
  // otherwise make every vector's data pointer be loaded again.
  const std::uint32_t* const first = c.first.data();
  const std::uint32_t* const partner = c.partner.data();
  std::uint8_t* const in_contact = c.in_contact.data();
  Vec<D>* const history = c.history.data();
  const Vec<D>* const position = g.position.data();
  const double* const radius = g.radius.data();
  const std::size_t nb = g.prescribed;
  std::size_t n = 0;
  for (std::size_t i = hi; i-- > lo;) {
    // Only the touching pairs read their history, a few scattered lines that the hardware does not
    // fetch ahead: those of the grain visited a few grains later are asked for now.
    constexpr std::size_t kAhead = 4;
    if (i >= from + kAhead) {  // `from`: the sweep's first grain, below this block
      const std::uint32_t ahead = first[i - kAhead], ahead_end = first[i - kAhead + 1];
      if (ahead_end > ahead) {
        __builtin_prefetch(&history[ahead]);
        __builtin_prefetch(&history[ahead_end - 1]);
      }
      // A base grain's partners, the grains resting on it, lie far apart in the arrays: their
      // positions and radii are asked for ahead as well (bench/README.md item 15).
      if (i - kAhead < nb)
        for (std::uint32_t p = ahead; p < ahead_end; ++p) {
          __builtin_prefetch(&position[partner[p]]);
          __builtin_prefetch(&radius[partner[p]]);
        }
    }
    const Vec<D> x = position[i];
    const double r = radius[i];
    for (std::uint32_t p = first[i], end = first[i + 1]; p < end; ++p) {
      const std::size_t j = partner[p];
      const double reach = r + radius[j], dist2 = norm2(x - position[j]);
      const bool touches = dist2 < reach * reach;
      pair[n] = p;
      grain[n] = static_cast<std::uint32_t>(i);
      dist2_of[n] = dist2;
      n += touches;
      // A contact that just opened loses its spring; the flag keeps the other pairs' histories out
      // of the cache.
      if (in_contact[p] > touches) history[p] = Vec<D>{};
      in_contact[p] = touches;
    }
  }
  return n;
}

// The forces of the batch's first n pairs, side by side in vector lanes (the grains' fields are
// gathered by index): each pair's force on i, n_ij × f_t, overlap and new tangential displacement,
// into the batch's columns. Every pair takes the same operations wherever it stands in the batch
// (the contact loop is compiled without fused multiply-adds, which the vector body and its
// remainder could place differently), so a pair's bits do not depend on where a thread's range
// ends.
template <int D, class Law>
[[gnu::always_inline]] inline void batch_forces(const Law& law, const Grains<D>& g, const ContactList<D>& c,
                                                PairBatch<D>& b, std::size_t n, double dt) {
  using B = PairBatch<D>;
  const std::size_t cap = b.capacity;
  double* const out = b.values.data();
  const std::uint32_t* const pair = b.pair.data();
  const std::uint32_t* const grain = b.grain.data();
#pragma GCC ivdep
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = grain[k], p = pair[k], j = c.partner[p];
    const Vec<D> r_ij = g.position[i] - g.position[j], v_ij = g.velocity[i] - g.velocity[j];
    Vec<D> u = c.history[p];
    const double dist2 = out[B::kDistance2 * cap + k], reach = g.radius[i] + g.radius[j];
    // 1/|r| as |r|·(1/|r|²): the divide starts with the root instead of waiting for it.
    const double dist = std::sqrt(dist2), inv_dist2 = 1.0 / dist2;
    ContactGeometry<D> geo;
    geo.normal = r_ij * (dist * inv_dist2);
    geo.overlap = reach - dist;
    geo.normal_velocity = dot(v_ij, geo.normal);
    geo.tangential_velocity =
        v_ij - geo.normal_velocity * geo.normal - cross(g.radius[i] * g.omega[i] + g.radius[j] * g.omega[j], geo.normal);
    if constexpr (Law::kUsesEffectiveProperties) {
      geo.effective_mass = 1.0 / (g.inv_mass[i] + g.inv_mass[j]);
      geo.effective_radius = g.radius[i] * g.radius[j] / reach;
    }
    // Keep u on the current tangent plane: the discrete form of the correction term of (4.5).
    u -= dot(u, geo.normal) * geo.normal;
    const ContactForce<D> f = law.force(geo, u, dt);
    const Vec<D> force = f.normal * geo.normal + f.tangential;
    const Spin<D> moment = cross(geo.normal, f.tangential);
    for (int a = 0; a < D; ++a) {
      out[(B::kForce + a) * cap + k] = force[a];
      out[(B::kHistory + a) * cap + k] = u[a];
    }
    if constexpr (D == 2) {
      out[B::kMoment * cap + k] = moment;
    } else {
      for (int a = 0; a < 3; ++a) out[(B::kMoment + a) * cap + k] = moment[a];
    }
    out[B::kOverlap * cap + k] = geo.overlap;
  }
}

}  // namespace detail

// The sums, in one order for any number of threads: grains are visited from the last to the first,
// and each grain's force is set to the sum of its own pairs (in list order) when it is visited;
// since a pair (i, j) has j > i, every −f that reaches j as a partner arrives afterwards, in order
// of decreasing i, those of the base grains (the lowest indices) last. Each thread takes a
// contiguous range of grains (ContactList::thread_first) and adds the partner forces that stay in
// its range at once; those for a later thread's grains go into its list of owed forces, which the
// owner adds once the loop is over (receive_owed_forces), threads in decreasing order. The base
// grains, the grains resting on which lie in every range, are shared out by where their partners
// lie (ContactList::base_first) and their rows come first in each thread's loop, so that the
// other threads can move those partners early; their partner forces wait in lists of their own
// (ThreadShare::base_owed) and are added after the others. Either way the sums run in the
// very sequence one thread would use: forces are bitwise identical for 1 and N threads, and the
// only extra work is at the ranges' borders. Called by every thread of the simulation's parallel
// region (DemSimulation::run_team), or by one thread outside any region.
template <int D, class Law>
void compute_contact_forces(const Law& law, ForceContext<D>& ctx) {
  Grains<D>& g = ctx.grains;
  ContactList<D>& c = ctx.contacts;
  const double dt = ctx.dt;
  const int me = omp_get_thread_num();
  const auto [lo, hi] = c.my_grains(me);
  typename ContactList<D>::ThreadShare& share = c.threads[static_cast<std::size_t>(me)];
  std::vector<Crossing<D>>& owed = share.owed;
  owed.clear();
  for (std::vector<Crossing<D>>& list : share.base_owed) list.clear();
  OverlapRecord worst;
  const std::size_t nb = g.prescribed, free_lo = std::max(lo, nb);
  // Grains i in [from, to), from the last, a block at a time: the block's touching pairs are found
  // and their forces computed side by side (detail::batch_forces), then added in the order of a
  // grain-by-grain loop. `partner` adds grain i's partner force.
  constexpr std::size_t kBlockGrains = 1024;  // bench/README.md item 20
  detail::PairBatch<D>& b = share.batch;
  using B = detail::PairBatch<D>;
  auto sweep = [&](std::size_t from, std::size_t to, auto&& partner) {
    for (std::size_t top = to; top > from;) {
      const std::size_t bottom = top - std::min(kBlockGrains, top - from);
      const std::size_t n = detail::find_touching<D>(g, c, from, bottom, top, b);
      detail::batch_forces<D>(law, g, c, b, n, dt);
      // Each grain's force is the sum of its own pairs in list order, then its partners' in the
      // order they come: set to zero first, as a grain-by-grain loop would start its sum.
      Vec<D>* const force = g.force.data();
      Spin<D>* const torque = g.torque.data();
      const double* const radius = g.radius.data();
      const std::uint32_t* const partners = c.partner.data();
      Vec<D>* const history = c.history.data();
      for (std::size_t i = bottom; i < top; ++i) force[i] = Vec<D>{}, torque[i] = Spin<D>{};
      const std::size_t cap = b.capacity;
      const double* const v = b.values.data();
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t p = b.pair[k];
        const std::size_t i = b.grain[k], j = partners[p];
        Vec<D> f, u;
        Spin<D> m;
        for (int a = 0; a < D; ++a) {
          f[a] = v[(B::kForce + a) * cap + k];
          u[a] = v[(B::kHistory + a) * cap + k];
        }
        if constexpr (D == 2) {
          m = v[B::kMoment * cap + k];
        } else {
          for (int a = 0; a < 3; ++a) m[a] = v[(B::kMoment + a) * cap + k];
        }
        history[p] = u;
        const double r_i = radius[i], overlap = v[B::kOverlap * cap + k], smaller = std::min(r_i, radius[j]);
        if (worst.worse(overlap, smaller)) worst = {overlap, smaller, p};
        force[i] += f;
        torque[i] += detail::lever<D>(r_i, m);
        partner(j, f, m);
      }
      top = bottom;
    }
  };
  sweep(c.base_first[static_cast<std::size_t>(me)], c.base_first[static_cast<std::size_t>(me) + 1], [&](std::size_t j, const Vec<D>& f, const Spin<D>& m) {
    share.base_owed[c.receiver[j]].push_back({static_cast<std::uint32_t>(j), f, m});
  });
  ctx.base_rows_done.post(me);
  sweep(free_lo, hi, [&](std::size_t j, const Vec<D>& f, const Spin<D>& m) {
    if (j < hi) {
      g.force[j] -= f;
      g.torque[j] += detail::lever<D>(g.radius[j], m);
    } else {
      owed.push_back({static_cast<std::uint32_t>(j), f, m});
    }
  });
  ctx.worst_by[static_cast<std::size_t>(me)] = worst;  // read by the caller after its next barrier
  ctx.loops_done.post(me);
}

namespace detail {

// Adds the entries of `owed` whose grains `wanted` picks. The grains that receive from a list are
// spread over a range (those resting on base grains over the whole heap): each entry is a cache
// miss unless its grain is asked for ahead.
template <int D, class Wanted>
void add_owed(Grains<D>& g, const std::vector<Crossing<D>>& owed, Wanted&& wanted) {
  constexpr std::size_t kAhead = 8;
  for (std::size_t q = 0; q < owed.size(); ++q) {
    if (q + kAhead < owed.size()) {
      const std::uint32_t ahead = owed[q + kAhead].grain;
      __builtin_prefetch(&g.force[ahead], 1);
      __builtin_prefetch(&g.torque[ahead], 1);
      __builtin_prefetch(&g.radius[ahead]);
    }
    const Crossing<D>& e = owed[q];
    if (wanted(e.grain)) {
      g.force[e.grain] -= e.force;
      g.torque[e.grain] += detail::lever<D>(g.radius[e.grain], e.moment);
    }
  }
}

}  // namespace detail

// Completes the forces of this thread's grains after compute_contact_forces, in two parts. Those
// that no earlier thread's free grains reach (kUnreached) get the base grains' partner forces once
// every thread is through its base rows; the others (ContactList::receiver) get the forces
// earlier threads' loops owe them once those loops are over, and then the base grains'. Lists are
// added threads in decreasing order. Returns the seconds it waited.
template <int D>
double receive_owed_forces(ForceContext<D>& ctx, Reach part) {
  const int me = omp_get_thread_num();
  Grains<D>& g = ctx.grains;
  const ContactList<D>& c = ctx.contacts;
  const auto [lo, hi] = c.my_grains(me);
  double waited = 0;
  auto wait_for = [&](const RoundMarks& marks, int t) {
    const double from = omp_get_wtime();
    marks.wait_for(t, marks.posted(me));
    waited += omp_get_wtime() - from;
  };
  if (part == Reach::kReached)
    for (int t = me - 1; t >= 0; --t) {
      wait_for(ctx.loops_done, t);
      detail::add_owed(g, c.threads[static_cast<std::size_t>(t)].owed, [&](std::uint32_t j) { return j >= lo && j < hi; });
    }
  // Every thread may hold base rows (ContactList::base_first); later threads hold higher indices.
  for (int t = omp_get_num_threads() - 1; t >= 0; --t) {
    if (t != me) wait_for(ctx.base_rows_done, t);
    detail::add_owed(g, c.threads[static_cast<std::size_t>(t)].base_owed[ContactList<D>::receiver_of(me, part)],
                     [](std::uint32_t) { return true; });
  }
  return waited;
}

// The plugin object: owns the law, runs the loop for either dimension.
template <class Law>
class ContactKernel final : public ContactLaw {
 public:
  explicit ContactKernel(Law law) : law_(law) {}
  void compute_forces(ForceContext<2>& context) const override { compute_contact_forces<2>(law_, context); }
  void compute_forces(ForceContext<3>& context) const override { compute_contact_forces<3>(law_, context); }
  double receive_owed_forces(ForceContext<2>& context, Reach part) const override { return dem::receive_owed_forces(context, part); }
  double receive_owed_forces(ForceContext<3>& context, Reach part) const override { return dem::receive_owed_forces(context, part); }
  double collision_time(double m, double r) const override { return law_.collision_time(m, r); }
  double restitution(double m, double r) const override { return law_.restitution(m, r); }
  std::string collision_problem(double m, double r) const override {
    if constexpr (requires { law_.collision_problem(m, r); }) {
      return law_.collision_problem(m, r);
    } else {
      const double t = law_.collision_time(m, r);
      return std::isfinite(t) && t > 0 ? "" : "the law gives no finite collision time for this pair";
    }
  }
  std::string lammps_pair_coeff(std::string& refusal) const override {
    if constexpr (requires { law_.lammps_pair_coeff(refusal); }) {
      return law_.lammps_pair_coeff(refusal);
    } else {
      refusal = "the law has no LAMMPS form (its struct defines no lammps_pair_coeff())";
      return "";
    }
  }
  const Law& law() const { return law_; }

 private:
  Law law_;
};

}  // namespace vibroheap::dem
