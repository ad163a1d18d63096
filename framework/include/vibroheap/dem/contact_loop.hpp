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

// Grain i's fields, loaded once for all of its pairs.
template <int D>
struct Home {
  Vec<D> x, v;
  Spin<D> w;
  double r, inv_m;
};

// Pair (i, j) when their centres are closer than r_i + r_j: the force on i and n_ij × f_t.
template <int D, class Law>
[[gnu::always_inline]] inline void touching_pair(const Law& law, const Home<D>& a, const Grains<D>& g, std::size_t j,
                                                 const Vec<D>& r_ij, double dist2, double reach, Vec<D>& u, double dt,
                                                 Vec<D>& force, Spin<D>& moment, double& overlap, double& smaller) {
  // 1/|r| as |r|·(1/|r|²): the divide starts with the root instead of waiting for it. A contact's
  // force is one long chain of dependent operations, and its length is what the loop waits on.
  const double dist = std::sqrt(dist2), inv_dist2 = 1.0 / dist2;
  ContactGeometry<D> geo;
  geo.normal = r_ij * (dist * inv_dist2);
  geo.overlap = reach - dist;
  const Vec<D> v_ij = a.v - g.velocity[j];
  geo.normal_velocity = dot(v_ij, geo.normal);
  geo.tangential_velocity = v_ij - geo.normal_velocity * geo.normal - cross(a.r * a.w + g.radius[j] * g.omega[j], geo.normal);
  if constexpr (Law::kUsesEffectiveProperties) {
    geo.effective_mass = 1.0 / (a.inv_m + g.inv_mass[j]);
    geo.effective_radius = a.r * g.radius[j] / reach;
  }
  // Keep u on the current tangent plane: the discrete form of the correction term of (4.5).
  u -= dot(u, geo.normal) * geo.normal;
  const ContactForce<D> f = law.force(geo, u, dt);
  force = f.normal * geo.normal + f.tangential;
  moment = cross(geo.normal, f.tangential);
  overlap = geo.overlap;
  smaller = a.r < g.radius[j] ? a.r : g.radius[j];
}

// Runs `body(p, j, force, moment)` for every touching pair of grain i, in list order; clears the
// history of pairs that stopped touching. Which candidates touch is found first without branches
// (it is close to random in a dense heap, where mispredicted jumps would cost more than the
// arithmetic); `hits` is the calling thread's scratch.
template <int D, class Law, class Body>
[[gnu::always_inline]] inline void for_each_contact(const Law& law, const Grains<D>& g, ContactList<D>& c, std::size_t i,
                                                    double dt, OverlapRecord& worst,
                                                    std::vector<typename ContactList<D>::ThreadShare::Hit>& hits,
                                                    Body&& body) {
  const Home<D> a{g.position[i], g.velocity[i], g.omega[i], g.radius[i], g.inv_mass[i]};
  const std::uint32_t begin = c.first[i], end = c.first[i + 1];
  if (hits.size() < end - begin) hits.resize(2 * (end - begin));
  std::size_t count = 0;
  for (std::uint32_t p = begin; p < end; ++p) {
    const std::size_t j = c.partner[p];
    const double reach = a.r + g.radius[j], dist2 = norm2(a.x - g.position[j]);
    const bool touches = dist2 < reach * reach;
    hits[count] = {p, dist2};
    count += touches;
    // A contact that just opened loses its spring; the flag keeps the other pairs' histories out
    // of the cache.
    if (c.in_contact[p] > touches) c.history[p] = Vec<D>{};
    c.in_contact[p] = touches;
  }
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t p = hits[k].pair;
    const std::size_t j = c.partner[p];
    const Vec<D> r_ij = a.x - g.position[j];
    const double reach = a.r + g.radius[j];
    Vec<D> f;
    Spin<D> m;
    double overlap, smaller;
    touching_pair(law, a, g, j, r_ij, hits[k].dist2, reach, c.history[p], dt, f, m, overlap, smaller);
    if (worst.worse(overlap, smaller)) worst = {overlap, smaller, p};
    body(p, j, f, m);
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
  // Grains i in [from, to), from the last; `partner` adds grain i's partner force.
  auto sweep = [&](std::size_t from, std::size_t to, auto&& partner) {
    // Only the touching pairs read their history, a few scattered lines that the hardware does not
    // fetch ahead: the histories of the grain visited a few grains later are asked for now.
    constexpr std::size_t kAhead = 4;
    for (std::size_t i = to; i-- > from;) {
      if (i >= from + kAhead) {
        const std::uint32_t ahead = c.first[i - kAhead], ahead_end = c.first[i - kAhead + 1];
        if (ahead_end > ahead) {
          __builtin_prefetch(&c.history[ahead]);
          __builtin_prefetch(&c.history[ahead_end - 1]);
        }
        // A base grain's partners, the grains resting on it, lie far apart in the arrays: their
        // positions and radii are asked for ahead as well (bench/README.md item 15).
        if (i - kAhead < nb)
          for (std::uint32_t p = ahead; p < ahead_end; ++p) {
            const std::uint32_t j = c.partner[p];
            __builtin_prefetch(&g.position[j]);
            __builtin_prefetch(&g.radius[j]);
          }
      }
      Vec<D> own_f{};
      Spin<D> own_t{};
      const double r_i = g.radius[i];
      detail::for_each_contact(law, g, c, i, dt, worst, share.hits, [&](std::size_t, std::size_t j, const Vec<D>& f, const Spin<D>& m) {
        own_f += f;
        own_t += detail::lever<D>(r_i, m);
        partner(j, f, m);
      });
      g.force[i] = own_f;
      g.torque[i] = own_t;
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
