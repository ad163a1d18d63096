#pragma once
// A forward-mode dual number a + b·ε (ε² = 0): the continuum solver differentiates each transport
// law's velocity V(S) with it, so a law is written once, as a template on its scalar type, and
// Ceres can differentiate the same template with its Jets (fitting/).

#include <cmath>

namespace vibroheap {

struct Dual {
  double v = 0;  // value
  double d = 0;  // derivative
  constexpr Dual() = default;
  constexpr Dual(double value, double derivative = 0) : v(value), d(derivative) {}
};

constexpr Dual operator+(Dual a, Dual b) { return {a.v + b.v, a.d + b.d}; }
constexpr Dual operator-(Dual a, Dual b) { return {a.v - b.v, a.d - b.d}; }
constexpr Dual operator-(Dual a) { return {-a.v, -a.d}; }
constexpr Dual operator*(Dual a, Dual b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
constexpr Dual operator/(Dual a, Dual b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
constexpr Dual operator+(Dual a, double b) { return {a.v + b, a.d}; }
constexpr Dual operator+(double a, Dual b) { return {a + b.v, b.d}; }
constexpr Dual operator-(Dual a, double b) { return {a.v - b, a.d}; }
constexpr Dual operator-(double a, Dual b) { return {a - b.v, -b.d}; }
constexpr Dual operator*(Dual a, double b) { return {a.v * b, a.d * b}; }
constexpr Dual operator*(double a, Dual b) { return {a * b.v, a * b.d}; }
constexpr Dual operator/(Dual a, double b) { return {a.v / b, a.d / b}; }
constexpr Dual operator/(double a, Dual b) { return {a / b.v, -a * b.d / (b.v * b.v)}; }
constexpr bool operator<(Dual a, Dual b) { return a.v < b.v; }
constexpr bool operator<(Dual a, double b) { return a.v < b; }
constexpr bool operator>(Dual a, double b) { return a.v > b; }
inline Dual exp(Dual a) { const double e = std::exp(a.v); return {e, e * a.d}; }
inline Dual expm1(Dual a) { return {std::expm1(a.v), std::exp(a.v) * a.d}; }
inline Dual sqrt(Dual a) { const double s = std::sqrt(a.v); return {s, a.d / (2 * s)}; }
inline Dual log(Dual a) { return {std::log(a.v), a.d / a.v}; }
// aⁿ for a real exponent; at a = 0 the derivative is 0 for n > 1, a.d for n = 1 and 0 for n = 0
// (laws declare exponents where their flux stays differentiable, e.g. m >= 1 for h^m).
inline Dual pow(Dual a, double n) {
  if (n == 0) return {1.0, 0.0};
  const double p = std::pow(a.v, n);
  if (a.v == 0) return {p, n == 1 ? a.d : 0.0};
  return {p, n * p / a.v * a.d};
}

}  // namespace vibroheap
