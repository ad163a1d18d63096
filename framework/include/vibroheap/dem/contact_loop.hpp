#pragma once
// The contact loop, compiled once per law (include only from a contact-law plugin).
//
// One thread: forces are scattered pair by pair (i += f, j −= f). Several threads: each pair's
// force is stored, then every grain gathers its pairs, first those where it is the partner (in
// increasing pair order), then its own. That is exactly the order in which the single-thread
// scatter adds them, so the sums, and hence the trajectories, are bitwise identical for any number
// of threads.
#include <cmath>

#include "vibroheap/dem/contact_law.hpp"

namespace vibroheap::dem {

namespace detail {

template <int D>
inline Spin<D> lever(double radius, const Spin<D>& moment) {
  return -radius * moment;  // T_i = −(d_i/2) n_ij × f_t (4.7)
}

// Evaluates pair p = (i, j): returns false when they do not touch (history cleared).
template <int D, class Law>
inline bool evaluate_pair(const Law& law, Grains<D>& g, ContactList<D>& c, std::size_t p, std::size_t i,
                          std::size_t j, double dt, Vec<D>& force, Spin<D>& moment, OverlapRecord& worst) {
  const Vec<D> r_ij = g.position[i] - g.position[j];
  const double reach = g.radius[i] + g.radius[j];
  const double dist2 = norm2(r_ij);
  Vec<D>& u = c.history[p];
  if (dist2 >= reach * reach) {
    u = Vec<D>{};
    return false;
  }
  const double dist = std::sqrt(dist2);
  ContactGeometry<D> geo;
  geo.normal = r_ij * (1.0 / dist);
  geo.overlap = reach - dist;
  const Vec<D> v_ij = g.velocity[i] - g.velocity[j];
  geo.normal_velocity = dot(v_ij, geo.normal);
  geo.tangential_velocity = v_ij - geo.normal_velocity * geo.normal -
                            cross(g.radius[i] * g.omega[i] + g.radius[j] * g.omega[j], geo.normal);
  if constexpr (Law::kUsesEffectiveProperties) {
    geo.effective_mass = 1.0 / (g.inv_mass[i] + g.inv_mass[j]);
    geo.effective_radius = g.radius[i] * g.radius[j] / reach;
  }
  // Keep u on the current tangent plane: the discrete form of the correction term of (4.5).
  u -= dot(u, geo.normal) * geo.normal;
  const ContactForce<D> f = law.force(geo, u, dt);
  force = f.normal * geo.normal + f.tangential;
  moment = cross(geo.normal, f.tangential);
  const double ratio = geo.overlap / std::fmin(g.radius[i], g.radius[j]);
  if (ratio > worst.ratio) worst = {ratio, p};
  return true;
}

}  // namespace detail

template <int D, class Law>
void compute_contact_forces(const Law& law, ForceContext<D>& ctx) {
  Grains<D>& g = ctx.grains;
  ContactList<D>& c = ctx.contacts;
  const std::size_t n = g.size();
  const double dt = ctx.dt;
  OverlapRecord worst;
  if (ctx.threads <= 1) {
    for (std::size_t k = 0; k < n; ++k) {
      g.force[k] = Vec<D>{};
      g.torque[k] = Spin<D>{};
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t p = c.first[i]; p < c.first[i + 1]; ++p) {
        const std::size_t j = c.partner[p];
        Vec<D> f;
        Spin<D> m{};
        if (!detail::evaluate_pair(law, g, c, p, i, j, dt, f, m, worst)) continue;
        g.force[i] += f;
        g.force[j] -= f;
        g.torque[i] += detail::lever<D>(g.radius[i], m);
        g.torque[j] += detail::lever<D>(g.radius[j], m);
      }
    }
  } else {
    c.pair_force.resize(c.pairs());
    c.pair_moment.resize(c.pairs());
#pragma omp parallel num_threads(ctx.threads)
    {
      OverlapRecord local;
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t p = c.first[i]; p < c.first[i + 1]; ++p) {
          Vec<D> f{};
          Spin<D> m{};
          if (!detail::evaluate_pair(law, g, c, p, i, c.partner[p], dt, f, m, local)) {
            f = Vec<D>{};
            m = Spin<D>{};
          }
          c.pair_force[p] = f;
          c.pair_moment[p] = m;
        }
      }
#pragma omp for schedule(static)
      for (std::size_t k = 0; k < n; ++k) {
        Vec<D> f{};
        Spin<D> t{};
        for (std::size_t q = c.first_as_partner[k]; q < c.first_as_partner[k + 1]; ++q) {
          const std::size_t p = c.pair_as_partner[q];
          f -= c.pair_force[p];
          t += detail::lever<D>(g.radius[k], c.pair_moment[p]);
        }
        for (std::size_t p = c.first[k]; p < c.first[k + 1]; ++p) {
          f += c.pair_force[p];
          t += detail::lever<D>(g.radius[k], c.pair_moment[p]);
        }
        g.force[k] = f;
        g.torque[k] = t;
      }
#pragma omp critical
      worst.merge(local);
    }
  }
  ctx.worst_overlap = worst;
}

// The plugin object: owns the law, runs the loop for either dimension.
template <class Law>
class ContactKernel final : public ContactLaw {
 public:
  explicit ContactKernel(Law law) : law_(law) {}
  void compute_forces(ForceContext<2>& context) const override { compute_contact_forces<2>(law_, context); }
  void compute_forces(ForceContext<3>& context) const override { compute_contact_forces<3>(law_, context); }
  double collision_time(double m, double r) const override { return law_.collision_time(m, r); }
  double restitution(double m, double r) const override { return law_.restitution(m, r); }
  const Law& law() const { return law_; }

 private:
  Law law_;
};

}  // namespace vibroheap::dem
