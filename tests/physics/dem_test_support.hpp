#pragma once
// Small builders shared by the DEM physics tests.
#include <cmath>

#include "hertz_mindlin.hpp"
#include "linear_spring_dashpot.hpp"
#include "vibroheap/dem/contact_loop.hpp"
#include "vibroheap/dem/simulation.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap::dem::testing {

template <int D>
Vec<D> at(double x, double y, double z = 0) {
  Vec<D> v;
  v[0] = x;
  if constexpr (D == 2) {
    v[1] = y;
  } else {
    v[1] = z;  // y is horizontal in 3D; tests pass the vertical as the second argument
    v[2] = y;
  }
  return v;
}

// Builds a plugin the way a study does: TOML table → schema → factory.
template <class Interface>
std::unique_ptr<Interface> make_plugin(const Registry& registry, PluginKind kind, const std::string& toml) {
  const StudyFile f = parse_study_text(toml, "test.toml");
  Diagnostics problems;
  const ParameterSet p = resolve_plugin(f.root, kind, "plugin", registry, problems);
  if (!problems.empty()) throw ConfigError(problems);
  return registry.create<Interface>(p, 1);
}

inline LinearSpringDashpot thesis_law() { return {1e4, 1e4 * 2.0 / 7.0, 10.0, 0.8}; }

inline DemSettings settings(double dt, double gravity = 1.0) {
  DemSettings s;
  s.dt = dt;
  s.gravity = gravity;
  return s;
}

// A binary collision along the vertical, without gravity: grain 1 above grain 0, closing at
// `speed`. Grain 0 is prescribed (fixed) or free and at rest.
struct Impact {
  double duration = 0, restitution = 0, peak_force = 0;
  double momentum_error = 0;  // |Δp| / (m |v|), free pairs only
};

template <int D, class Law>
Impact collide(const Law& law, double r0, double r1, bool fixed, double speed, double resolution) {
  const ContactKernel<Law> kernel(law);
  const double m0 = grain_mass<D>(r0), m1 = grain_mass<D>(r1);
  const double m_eff = fixed ? m1 : m0 * m1 / (m0 + m1);
  const double dt = kernel.collision_time(m_eff, r0 * r1 / (r0 + r1)) / resolution;
  Grains<D> g;
  if (fixed) {
    g.add_prescribed(at<D>(0, 0), r0, 0);
  } else {
    g.add_free(at<D>(0, 0), r0, {}, 0);
  }
  g.add_free(at<D>(0, r0 + r1 + 2.5 * speed * dt), r1, vertical<D>(-speed), 1);
  DemSimulation<D> sim(std::move(g), kernel, settings(dt, 0.0));
  auto overlap = [&] { return r0 + r1 - norm(sim.grains().position[1] - sim.grains().position[0]); };
  auto momentum = [&] {
    Vec<D> p = m1 * sim.grains().velocity[1];
    if (!fixed) p += m0 * sim.grains().velocity[0];
    return p;
  };
  const Vec<D> p0 = momentum();
  double previous = overlap(), start = -1;
  Impact out;
  for (int s = 0; s < 100 * static_cast<int>(resolution); ++s) {
    sim.step();
    const double now = overlap();
    out.peak_force = std::max(out.peak_force, norm(sim.grains().force[1]));
    if (start < 0 && now > 0) start = sim.time() - dt * now / (now - previous);
    if (start >= 0 && now <= 0) {
      const double end = sim.time() - dt * now / (now - previous);
      out.duration = end - start;
      break;
    }
    previous = now;
  }
  sim.run(3);  // free flight: velocities are final
  const double v_rel = sim.grains().velocity[1][D - 1] - sim.grains().velocity[0][D - 1];
  out.restitution = v_rel / speed;
  out.momentum_error = norm(momentum() - p0) / (m1 * speed);
  return out;
}

}  // namespace vibroheap::dem::testing
