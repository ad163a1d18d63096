#pragma once
// Contact-law plugins (kind contact_law) and the compile-time contact loop (docs/dem.md).
//
// A law is a small struct with
//   static constexpr bool kUsesEffectiveProperties;   // wants m_eff and r_eff (Hertz does)
//   ContactForce<D> force(const ContactGeometry<D>&, Vec<D>& u, double dt) const;
//   double collision_time(double m_eff, double r_eff) const;
// The registry hands out a ContactKernel<Law>: one virtual call per time step runs the whole
// contact loop (contact_loop.hpp) with Law::force inlined; nothing is virtual per contact. The
// loop computes a block of pairs' forces in vector lanes: a force() that is plain arithmetic,
// std::sqrt and ifs that assign values (both shipped laws) vectorises; a call the compiler cannot
// inline keeps that loop scalar, slower but with the same bits.
#include <cstddef>
#include <limits>
#include <memory>
#include <string>

#include "vibroheap/core/parameters.hpp"
#include "vibroheap/dem/contact_list.hpp"
#include "vibroheap/dem/team_barrier.hpp"

namespace vibroheap::dem {

// What a law sees of one touching pair (i, j); n points from j to i.
template <int D>
struct ContactGeometry {
  Vec<D> normal;               // n_ij = r_ij/|r_ij|
  double overlap;              // δ_ij = r_i + r_j − |r_ij| (4.1), ≥ 0 here
  double normal_velocity;      // v_ij · n_ij (4.2), negative when approaching
  Vec<D> tangential_velocity;  // v_ij^(t) at the contact point (4.6)
  double effective_mass;       // m_i m_j/(m_i + m_j); m_i against a prescribed grain (set only
  double effective_radius;     // r_i r_j/(r_i + r_j)    when kUsesEffectiveProperties)
};

template <int D>
struct ContactForce {
  double normal;      // f^(n) along n_ij (may be slightly negative as the thesis's (4.3) allows)
  Vec<D> tangential;  // f^(t), on the tangent plane
};

// The worst overlap of a force evaluation relative to the smaller radius of the pair, kept as a
// fraction so the hot loop compares by cross-multiplying instead of dividing.
struct alignas(64) OverlapRecord {  // one per thread, a cache line apart (ForceContext::worst_by)
  double overlap = 0, radius = 1;
  std::size_t pair = std::numeric_limits<std::size_t>::max();
  double ratio() const { return overlap / radius; }
  bool worse(double o, double r) const { return o * radius > overlap * r; }
  void merge(const OverlapRecord& o) {
    if (worse(o.overlap, o.radius) || (o.overlap * radius == overlap * o.radius && o.pair < pair)) *this = o;
  }
};

template <int D>
struct ForceContext {
  Grains<D>& grains;
  ContactList<D>& contacts;
  double dt;
  RoundMarks& base_rows_done;             // each thread's loops through its base grains' rows
  RoundMarks& loops_done;                 // each thread's finished pair loops
  std::vector<OverlapRecord>& worst_by;   // each thread's deepest overlap, one entry per thread
};

class ContactLaw {
 public:
  static constexpr PluginKind kKind = PluginKind::kContactLaw;
  virtual ~ContactLaw() = default;

  // Sets grains.force and grains.torque to the sum of all contact forces and torques.
  virtual void compute_forces(ForceContext<2>& context) const = 0;
  virtual void compute_forces(ForceContext<3>& context) const = 0;
  // After compute_forces, by each thread: completes the forces of one part of its grains, waiting
  // for the earlier threads as far as needed; returns the seconds it waited (contact_loop.hpp).
  // Compiled with the loop, so that these sums round as the loop's own.
  virtual double receive_owed_forces(ForceContext<2>& context, Reach part) const = 0;
  virtual double receive_owed_forces(ForceContext<3>& context, Reach part) const = 0;
  // Duration of a binary collision of a pair with these effective properties (thesis (4.11) for
  // the linear law). [√(d/g)]
  virtual double collision_time(double effective_mass, double effective_radius) const = 0;
  // Normal coefficient of restitution of that collision (4.10).
  virtual double restitution(double effective_mass, double effective_radius) const = 0;
  // Why collision_time is not a finite positive number for this pair ("" when it is): an
  // overdamped spring never rebounds, so no time step can be derived from it.
  virtual std::string collision_problem(double effective_mass, double effective_radius) const = 0;
  // The same law as the arguments of LAMMPS's `pair_coeff * *` for `pair_style granular`
  // (docs/lammps.md); "" when LAMMPS has no equal form, with the reason in `refusal`.
  virtual std::string lammps_pair_coeff(std::string& refusal) const = 0;
};

}  // namespace vibroheap::dem
