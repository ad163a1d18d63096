#pragma once
// Small fixed-size vectors for the DEM hot loops (docs/dem.md).
//
// Vec<D> is a position, velocity or force in D = 2 (disks in the x–y plane, gravity along −y) or
// D = 3 (spheres, gravity along −z). The last component is always the vertical one. A rotation
// (angular velocity, torque) is a scalar about z in 2D and a 3-vector in 3D: Spin<D>.
#include <cmath>
#include <type_traits>

namespace vibroheap::dem {

template <int D>
struct Vec {
  static_assert(D == 2 || D == 3, "vibroheap's DEM is 2D (disks) or 3D (spheres)");
  double c[D] = {};

  constexpr double& operator[](int k) { return c[k]; }
  constexpr double operator[](int k) const { return c[k]; }
  constexpr Vec& operator+=(const Vec& o) {
    for (int k = 0; k < D; ++k) c[k] += o.c[k];
    return *this;
  }
  constexpr Vec& operator-=(const Vec& o) {
    for (int k = 0; k < D; ++k) c[k] -= o.c[k];
    return *this;
  }
  constexpr Vec& operator*=(double s) {
    for (int k = 0; k < D; ++k) c[k] *= s;
    return *this;
  }
  friend constexpr Vec operator+(Vec a, const Vec& b) { return a += b; }
  friend constexpr Vec operator-(Vec a, const Vec& b) { return a -= b; }
  friend constexpr Vec operator*(Vec a, double s) { return a *= s; }
  friend constexpr Vec operator*(double s, Vec a) { return a *= s; }
  friend constexpr Vec operator-(Vec a) { return a *= -1.0; }
  friend constexpr bool operator==(const Vec& a, const Vec& b) {
    for (int k = 0; k < D; ++k)
      if (a.c[k] != b.c[k]) return false;
    return true;
  }
};

template <int D>
constexpr double dot(const Vec<D>& a, const Vec<D>& b) {
  double s = 0;
  for (int k = 0; k < D; ++k) s += a[k] * b[k];
  return s;
}
template <int D>
constexpr double norm2(const Vec<D>& a) { return dot(a, a); }
template <int D>
double norm(const Vec<D>& a) { return std::sqrt(norm2(a)); }

template <int D>
using Spin = std::conditional_t<D == 2, double, Vec<3>>;

// ω × n: the velocity of a contact point at unit offset n on a spinning grain.
inline Vec<2> cross(double w, const Vec<2>& n) { return {{-w * n[1], w * n[0]}}; }
inline Vec<3> cross(const Vec<3>& a, const Vec<3>& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
// a × b for in-plane vectors: the z component.
inline double cross(const Vec<2>& a, const Vec<2>& b) { return a[0] * b[1] - a[1] * b[0]; }

template <int D>
constexpr Vec<D> vertical(double value) {
  Vec<D> v;
  v[D - 1] = value;
  return v;
}

inline double spin_norm2(double w) { return w * w; }
inline double spin_norm2(const Vec<3>& w) { return norm2(w); }

}  // namespace vibroheap::dem
