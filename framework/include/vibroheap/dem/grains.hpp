#pragma once
// Grain storage for the DEM: structure of arrays, one contiguous array per field, so that each
// loop streams only the fields it needs (docs/dem.md).
//
// Grains [0, prescribed) follow a prescribed motion (the vibrated base): they are never
// integrated, their position is anchor + z(t)·ê_vertical, and the contact forces on them are summed
// into the base force. Grains [prescribed, size()) are free. Masses follow a constant material
// density with the largest grain (d = 1) of mass 1: m = d² for disks, m = d³ for spheres.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vibroheap/dem/vector.hpp"

namespace vibroheap::dem {

template <int D>
constexpr double grain_mass(double radius) {
  const double diameter = 2 * radius;
  return D == 2 ? diameter * diameter : diameter * diameter * diameter;
}
// Moment of inertia of a uniform disk (m r²/2) or sphere (2 m r²/5).
template <int D>
constexpr double grain_inertia(double radius) {
  return (D == 2 ? 0.5 : 0.4) * grain_mass<D>(radius) * radius * radius;
}

template <int D>
struct Grains {
  std::vector<Vec<D>> position, velocity, force;
  std::vector<Spin<D>> omega, torque;
  std::vector<double> radius, inv_mass, inv_inertia;
  std::vector<std::int64_t> id;  // stable across removals; what errors and snapshots name
  std::vector<Vec<D>> anchor;    // rest position of each prescribed grain
  std::size_t prescribed = 0;

  std::size_t size() const { return radius.size(); }
  std::size_t free_count() const { return size() - prescribed; }

  // Appends a prescribed grain; only valid before any free grain was added.
  void add_prescribed(const Vec<D>& x, double r, std::int64_t grain_id);
  // Appends a free grain of the standard density; inertia can be locked (inv_inertia = 0).
  void add_free(const Vec<D>& x, double r, const Vec<D>& v = {}, std::int64_t grain_id = -1);

  double mass(std::size_t k) const { return inv_mass[k] > 0 ? 1.0 / inv_mass[k] : 0.0; }
  double total_free_mass() const;
  // Removes the free grains for which keep[k] is false, preserving the order of the rest.
  // Returns, for each old index, its new index or -1.
  std::vector<std::int64_t> compact(const std::vector<char>& keep);
  // Reorders the free grains along a cell grid (x-major, then y, then z) of spacing `cell`, with
  // cell borders at whole multiples of it: the order of the neighbour grid (ContactList), whose
  // cells lie on the same borders, so that a grain's partners j > i sit in the cells after its own.
  // Returns, for each new index, the old one (a contact list carries its histories over with it:
  // ContactList::build).
  std::vector<std::int64_t> sort_spatially(double cell);
  // Puts old grain new_to_old[k] at index k, every field with it; prescribed grains keep their
  // places (new_to_old[k] = k below `prescribed`).
  void reorder(const std::vector<std::int64_t>& new_to_old);
};

}  // namespace vibroheap::dem
