#include "vibroheap/dem/grains.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace vibroheap::dem {

template <int D>
void Grains<D>::add_prescribed(const Vec<D>& x, double r, std::int64_t grain_id) {
  if (prescribed != size()) throw std::logic_error("prescribed grains must come before free grains");
  position.push_back(x);
  anchor.push_back(x);
  velocity.push_back({});
  force.push_back({});
  omega.push_back({});
  torque.push_back({});
  radius.push_back(r);
  inv_mass.push_back(0.0);
  inv_inertia.push_back(0.0);
  id.push_back(grain_id);
  ++prescribed;
}

template <int D>
void Grains<D>::add_free(const Vec<D>& x, double r, const Vec<D>& v, std::int64_t grain_id) {
  position.push_back(x);
  velocity.push_back(v);
  force.push_back({});
  omega.push_back({});
  torque.push_back({});
  radius.push_back(r);
  inv_mass.push_back(1.0 / grain_mass<D>(r));
  inv_inertia.push_back(1.0 / grain_inertia<D>(r));
  id.push_back(grain_id >= 0 ? grain_id : static_cast<std::int64_t>(size()) - 1);
}

template <int D>
double Grains<D>::total_free_mass() const {
  double m = 0;
  for (std::size_t k = prescribed; k < size(); ++k) m += 1.0 / inv_mass[k];
  return m;
}

template <int D>
std::vector<std::int64_t> Grains<D>::compact(const std::vector<char>& keep) {
  std::vector<std::int64_t> old_to_new(size(), -1);
  std::size_t out = 0;
  for (std::size_t k = 0; k < size(); ++k) {
    if (k >= prescribed && !keep[k]) continue;
    old_to_new[k] = static_cast<std::int64_t>(out);
    if (out != k) {
      position[out] = position[k];
      velocity[out] = velocity[k];
      force[out] = force[k];
      omega[out] = omega[k];
      torque[out] = torque[k];
      radius[out] = radius[k];
      inv_mass[out] = inv_mass[k];
      inv_inertia[out] = inv_inertia[k];
      id[out] = id[k];
    }
    ++out;
  }
  for (auto* v : {&position, &velocity, &force}) v->resize(out);
  omega.resize(out);
  torque.resize(out);
  radius.resize(out);
  inv_mass.resize(out);
  inv_inertia.resize(out);
  id.resize(out);
  return old_to_new;
}

template <int D>
std::vector<std::int64_t> Grains<D>::sort_spatially(double cell) {
  const std::size_t n = size();
  std::vector<std::int64_t> order(n);
  std::iota(order.begin(), order.end(), std::int64_t{0});
  if (n == prescribed) return order;
  std::vector<std::array<std::int64_t, D>> key(n);
  for (std::size_t k = prescribed; k < n; ++k)
    for (int a = 0; a < D; ++a) key[k][a] = static_cast<std::int64_t>(std::floor(position[k][a] / cell));
  std::stable_sort(order.begin() + static_cast<std::ptrdiff_t>(prescribed), order.end(),
                   [&](std::int64_t a, std::int64_t b) { return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)]; });
  reorder(order);
  return order;
}

template <int D>
void Grains<D>::reorder(const std::vector<std::int64_t>& new_to_old) {
  auto permute = [&](auto& field) {
    auto copy = field;
    for (std::size_t k = prescribed; k < size(); ++k) field[k] = copy[static_cast<std::size_t>(new_to_old[k])];
  };
  permute(position);
  permute(velocity);
  permute(force);
  permute(omega);
  permute(torque);
  permute(radius);
  permute(inv_mass);
  permute(inv_inertia);
  permute(id);
}

template struct Grains<2>;
template struct Grains<3>;

}  // namespace vibroheap::dem
