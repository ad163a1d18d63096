#pragma once
// The thesis's numerical experiment, grain side (§4.2–§4.3, §5.2–§5.3): building a heap on a base
// of grains and measuring a heap from its grains. Lengths in d, heights from the base's top.
#include <cstdint>
#include <vector>

#include "vibroheap/dem/grains.hpp"

namespace vibroheap::dem {

struct HeapShape {
  double radius = 80;             // R: half-width (2D) or radius (3D) of the base [d]
  double fill_slope = 0.7;        // H/R of the filled triangle or cone, steeper than repose
  double packing_fraction = 0.75; // aimed at; the fill never overlaps, so it may fall short
  double min_diameter = 0.70710678118654752;  // diameters uniform in [min_diameter, 1] (thesis: d/√2)
  std::uint64_t seed = 1;
};

struct FillReport {
  std::size_t grains = 0;
  double packing_fraction = 0;  // grain area (volume) over the triangle (cone)
  double lattice_spacing = 0;
  std::size_t skipped_sites = 0;  // lattice sites where no grain ≥ min_diameter fitted
};

// 2D: base grains of d = 1 touching on y = 0 over −R..R; 3D: d = 1 on the integer grid inside
// radius R at z = 0. Then a hex (2D) or fcc (3D) lattice fill of the triangle/cone above z = 1.1,
// spaced for the aimed packing fraction; each grain's drawn diameter is reduced where needed so
// that it overlaps no grain placed before it (sites where even min_diameter does not fit stay
// empty). The base grains are prescribed.
template <int D>
FillReport build_heap(const HeapShape& shape, Grains<D>& grains);

// The base alone (the first step of build_heap): prescribed grains of d = 1 over −R..R (2D) or on
// the integer grid inside R (3D); returns the next free id.
template <int D>
std::int64_t add_base_grains(double radius, Grains<D>& grains);

// Surface profile (4.12): in bins of 1 d of r (2D: r = |x|, the two flanks averaged; 3D: annuli),
// the top of the highest grain above the base's top (`base_top`), then a 5 d moving average
// (bins mirrored at r = 0, zero beyond the rim). Returns one value per bin, r_n = n + 1/2.
template <int D>
std::vector<double> surface_profile(const Grains<D>& grains, double radius, double base_top);

// tanθ of a surface profile: least-squares slope of h(r) over r ∈ [0.25R, 0.75R] (the flank,
// as ../shared/bench/lammps/repose.py measures it).
double repose_slope(const std::vector<double>& profile, double radius);

// Depth profiles at one analysis position: grains whose centre lies within half_width of r,
// binned by depth z' = h(r) − z below the local surface, 1 d per bin.
struct DepthProfileSums {
  std::vector<double> count, velocity, volume;  // per bin; velocity: Σ outward horizontal v
  void resize(std::size_t bins) {
    count.assign(bins, 0);
    velocity.assign(bins, 0);
    volume.assign(bins, 0);
  }
};
template <int D>
void accumulate_depth_profile(const Grains<D>& grains, double r, double half_width, double surface, double base_top,
                              DepthProfileSums& sums);
// Bin volume (2D: area) of a depth bin at position r of the given half width.
template <int D>
double depth_bin_volume(double r, double half_width);

}  // namespace vibroheap::dem
