// power_law_creep — q = K (h/h_ref)^m |∇h|^n: nonlinear creep of a granular layer whose flux grows
// as a power of its thickness and slope (the "q = K hᵐ Sⁿ" family of geomorphic transport laws,
// e.g. Dietrich et al. 2003). m = 1, n = 1 is linear diffusion weighted by depth; the NDT law is the
// singular, slope-limited member of the depth-weighted family. The example law of
// docs/writing-plugins.md: one file and one line in register.cpp.
#include <array>
#include <limits>
#include <string_view>

#include "law_registration.hpp"

namespace vibroheap {
namespace {

template <class P = double>
struct BasicPowerLawCreep {
  static constexpr bool kDepthWeighted = true;  // q depends on h, through depth_factor below
  // The fields, in this order, by their names in the schema below (SI).
  static constexpr std::array<std::string_view, 4> kParameters{"coefficient", "reference_depth", "depth_exponent", "slope_exponent"};
  template <class Q>
  using Rebind = BasicPowerLawCreep<Q>;
  P coefficient;      // K [m²/s]: the flux at h = h_ref, |∇h| = 1
  P reference_depth;  // h_ref [m]
  P depth_exponent;   // m
  P slope_exponent;   // n

  template <class T>
  T depth_factor(const T& h) const {  // D(h) = (h/h_ref)^m
    using std::pow;
    return pow(h / T(reference_depth), depth_exponent);
  }
  template <class T>
  T velocity(const T& slope, double) const {  // V(S) = K S^n; v_vib does not enter
    using std::pow;
    return T(coefficient) * pow(slope, slope_exponent);
  }
  double critical_slope() const { return std::numeric_limits<double>::infinity(); }  // never diverges
};
using PowerLawCreep = BasicPowerLawCreep<double>;

}  // namespace

VIBROHEAP_PLUGIN(transport_law, power_law_creep) {
  Schema s;
  s.real("coefficient", "mm^2/s", "K: flux at h = h_ref and |∇h| = 1").defaults(100.0).greater_than(0);
  s.real("reference_depth", "mm", "h_ref: the depth K refers to").defaults(1.0).greater_than(0);
  s.real("depth_exponent", "1", "m: q ∝ h^m (m >= 1 keeps the flux differentiable at h = 0)").defaults(1.0).at_least(1);
  s.real("slope_exponent", "1", "n: q ∝ |∇h|^n (n >= 1 keeps it differentiable at |∇h| = 0)").defaults(1.0).at_least(1);
  add_transport_law<PowerLawCreep>(
      registry,
      PluginInfo{.name = "power_law_creep",
                 .summary = "q = K (h/h_ref)^m |∇h|^n: power-law creep in depth and slope",
                 .doc = "q = K·(h/h_ref)^m·|∇h|^n, downslope. A geomorphic creep law of the q = K hᵐ Sⁿ family (Dietrich et al.\n"
                        "2003, Geophys. Monogr. 135): m = n = 1 is depth-weighted linear diffusion; no critical slope, and\n"
                        "v_vib does not enter (the study's fluidisation threshold Γ_c still switches transport off).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)});
}

}  // namespace vibroheap
