#pragma once
// Transport laws and the operator that evaluates them on every face of the continuum grid.
//
// A law gives the downslope flux of a heap surface as q(h, S) = D(h)·V(S), S = |∇h|, with
// D(h) = h for depth-averaged-velocity laws (NDT family, Sánchez: V is v̄), D ≡ 1 for geomorphic
// flux laws (Roering1999, linear diffusion: V is q itself), or any D(h) a law defines (power-law
// creep: (h/h_ref)^m). A law is a small struct (docs/writing-plugins.md):
//
//   struct MyLaw {
//     static constexpr bool kDepthWeighted = true;          // q depends on h: D(h) = h ...
//     template <class T> T depth_factor(const T& h) const;  // ... or this D(h), if defined
//     template <class T> T velocity(const T& S, double v_vib) const;   // V(S) >= 0, V(0) = 0
//     double critical_slope() const;                        // where V diverges (μ, S_c), or +inf
//   };
//
// templated on its scalar so that the solver differentiates it with Dual and Ceres with Jets.
// TransportOperator<Law> runs the whole face loop with the law inlined: one virtual call per
// flux evaluation of the grid, none per face (docs/architecture.md, "Hot loops").
//
// Singular laws (V → ∞ as S → S_c) are continued linearly (C¹) above S* = (1 − δ)S_c:
//   V(S) = V(S*) + V'(S*)(S − S*)  for S > S*.
// A slope at or beyond S_c (a cone steeper than the law allows) then relaxes very fast but
// finitely, as an avalanche would, instead of producing infinities; the faces that used the
// continuation are counted so that a study can report how often the law was left.

#include <ceres/jet.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "vibroheap/continuum/dual.hpp"
#include "vibroheap/core/parameters.hpp"

namespace vibroheap {

struct FaceStats {
  long continued_faces = 0;  // faces with S > S* that used the linear continuation
  double max_slope_ratio = 0;  // max S/S_c over faces (0 for non-singular laws)
};

class TransportModel {
 public:
  static constexpr PluginKind kKind = PluginKind::kTransportLaw;
  virtual ~TransportModel() = default;

  // Signed face fluxes (positive towards +r) from the heights on either side of each face:
  //   h_f = max(0, (left + right)/2),  g_f = (right − left)/spacing,  q_f = −D(h_f) V(|g_f|) sign(g_f)
  // dq_dleft/dq_dright, when not empty, receive ∂q_f/∂left and ∂q_f/∂right. [m, m/s, m²/s]
  virtual FaceStats fluxes(std::span<const double> left, std::span<const double> right, double spacing,
                           double v_vib, std::span<double> q, std::span<double> dq_dleft,
                           std::span<double> dq_dright) const = 0;
  // Flux magnitude at one point (steady profiles, analysis, docs). [m²/s]
  virtual double flux(double h, double slope, double v_vib) const = 0;
  // V(S): the depth-averaged velocity for depth-weighted laws [m/s], the flux otherwise [m²/s].
  virtual double velocity(double slope, double v_vib) const = 0;
  virtual double critical_slope() const = 0;
  virtual bool depth_weighted() const = 0;
  // q_i = D(h_i)·V(S_i) at many points at once, by the law itself (no continuation beyond S*: a fit
  // must see the law), in one virtual call: what the generic law fit evaluates. [m²/s]
  virtual void point_fluxes(std::span<const double> h, std::span<const double> slope, double v_vib, std::span<double> q) const {
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = flux(h[i], slope[i], v_vib);
  }
  // V(S) and dV/dS at many slopes S >= 0, continued linearly above S* exactly as fluxes() does
  // (the continued ones counted), and D(h), dD/dh at many depths h >= 0: the law's two factors for
  // a solver on another grid (the terrain solver's faces, terrain/solver.hpp). [m/s or m²/s; 1 or m]
  virtual FaceStats slope_factors(std::span<const double> slope, double v_vib, std::span<double> v, std::span<double> dv) const = 0;
  virtual void depth_factors(std::span<const double> h, std::span<double> d, std::span<double> dd) const = 0;
  // The law's parameters by schema name, in the order point_fluxes_at takes them; empty for a law
  // written without a parameter list (a fit then differences it numerically).
  virtual std::span<const std::string_view> parameter_names() const { return {}; }
  // q_i = D(h_i)·V(S_i) of the same law at other parameter values (SI, in parameter_names' order),
  // and, where dq_dparameters is not empty, ∂q_i/∂p_k in dq_dparameters[i·K + k], exact: Ceres Jets
  // through the law's own formula. Returns that law's critical slope. Only for a law with a list.
  virtual double point_fluxes_at(std::span<const double> parameters, std::span<const double> h, std::span<const double> slope,
                                 double v_vib, std::span<double> q, std::span<double> dq_dparameters) const;
  // ∂q_f/∂p_k of the face fluxes exactly as fluxes() computes them (the continuation above S*
  // included) for the same law at `parameters` (SI, parameter_names' order), in
  // dq_dparameters[f·K + k]: Jets through the law's formula; on a continued face, where S* moves
  // with the law's critical slope, central differences of that face's flux. The continuum solver's
  // forward sensitivities (a fit through the solver) use it. Only for a law with a list.
  virtual void face_flux_parameter_derivatives(std::span<const double> parameters, std::span<const double> left,
                                               std::span<const double> right, double spacing, double v_vib,
                                               std::span<double> dq_dparameters) const;
};

inline double TransportModel::point_fluxes_at(std::span<const double>, std::span<const double>, std::span<const double>, double,
                                             std::span<double>, std::span<double>) const {
  throw std::logic_error("point_fluxes_at: this transport law has no parameter list (parameter_names() is empty)");
}
inline void TransportModel::face_flux_parameter_derivatives(std::span<const double>, std::span<const double>, std::span<const double>,
                                                            double, double, std::span<double>) const {
  throw std::logic_error("face_flux_parameter_derivatives: this transport law has no parameter list (parameter_names() is empty)");
}

// A law written on its parameters' scalar with their names (every shipped law).
template <class Law>
concept HasParameterList = requires {
  Law::kParameters.size();
  typename Law::template Rebind<double>;
};

// The law of the same family with parameter values `values` (in kParameters' order, of scalar P).
template <class Law, class P, std::size_t... I>
typename Law::template Rebind<P> rebind_law(const P* values, std::index_sequence<I...>) {
  return typename Law::template Rebind<P>{values[I]...};
}
template <class Law, class P>
typename Law::template Rebind<P> rebind_law(const P* values) {
  return rebind_law<Law>(values, std::make_index_sequence<Law::kParameters.size()>{});
}

// A law with its own D(h) (template <class T> T depth_factor(const T& h) const).
template <class Law>
concept HasDepthFactor = requires(const Law& law, Dual h) { law.depth_factor(h); };

template <class Law>
class TransportOperator final : public TransportModel {
 public:
  TransportOperator(Law law, double singular_margin) : law_(law), margin_(singular_margin) {}

  FaceStats fluxes(std::span<const double> left, std::span<const double> right, double spacing, double v_vib,
                   std::span<double> q, std::span<double> dq_dleft, std::span<double> dq_dright) const override {
    FaceStats stats;
    const double s_c = law_.critical_slope();
    const double s_star = (1 - margin_) * s_c;
    const bool singular = std::isfinite(s_c);
    const Dual at_star = singular ? law_.velocity(Dual(s_star, 1.0), v_vib) : Dual();
    const bool derivatives = !dq_dleft.empty();
    const double inv_spacing = 1.0 / spacing;
    for (std::size_t f = 0; f < q.size(); ++f) {
      const double g = (right[f] - left[f]) * inv_spacing;
      const double slope = std::abs(g);
      const double sign = g > 0 ? 1.0 : (g < 0 ? -1.0 : 0.0);
      Dual v;
      if (singular && slope > s_star) {
        v = Dual(at_star.v + at_star.d * (slope - s_star), at_star.d);
        ++stats.continued_faces;
      } else {
        v = law_.velocity(Dual(slope, 1.0), v_vib);
      }
      if (singular) stats.max_slope_ratio = std::max(stats.max_slope_ratio, slope / s_c);
      double depth = 1.0, d_depth = 0.0;
      if constexpr (HasDepthFactor<Law>) {
        const double mean = 0.5 * (left[f] + right[f]);
        const Dual factor = law_.depth_factor(mean > 0 ? Dual(mean, 0.5) : Dual(0.0, 0.0));  // ∂h_f/∂left = 1/2
        depth = factor.v;
        d_depth = factor.d;
      } else if constexpr (Law::kDepthWeighted) {
        const double mean = 0.5 * (left[f] + right[f]);
        depth = mean > 0 ? mean : 0.0;
        d_depth = mean > 0 ? 0.5 : 0.0;
      }
      q[f] = -depth * v.v * sign;
      if (derivatives) {
        // ∂|g|/∂left = −sign/spacing, and sign² = 1 wherever V'(0) matters (V(|g|)sign(g) ≈ V'(0)g).
        const double diffusive = depth * v.d * inv_spacing;
        dq_dleft[f] = -d_depth * v.v * sign + diffusive;
        dq_dright[f] = -d_depth * v.v * sign - diffusive;
      }
    }
    return stats;
  }

  double velocity(double slope, double v_vib) const override {
    const double s_c = law_.critical_slope(), s_star = (1 - margin_) * s_c;
    if (std::isfinite(s_c) && slope > s_star) {
      const Dual at = law_.velocity(Dual(s_star, 1.0), v_vib);
      return at.v + at.d * (slope - s_star);
    }
    return law_.velocity(Dual(slope, 0.0), v_vib).v;
  }
  double flux(double h, double slope, double v_vib) const override {
    if constexpr (HasDepthFactor<Law>) return law_.depth_factor(Dual(std::max(h, 0.0), 0.0)).v * velocity(slope, v_vib);
    return (Law::kDepthWeighted ? std::max(h, 0.0) : 1.0) * velocity(slope, v_vib);
  }
  double critical_slope() const override { return law_.critical_slope(); }
  bool depth_weighted() const override { return HasDepthFactor<Law> || Law::kDepthWeighted; }
  void point_fluxes(std::span<const double> h, std::span<const double> slope, double v_vib, std::span<double> q) const override {
    point_fluxes_of(law_, h, slope, v_vib, q);
  }
  FaceStats slope_factors(std::span<const double> slope, double v_vib, std::span<double> v, std::span<double> dv) const override {
    FaceStats stats;
    const double s_c = law_.critical_slope(), s_star = (1 - margin_) * s_c;
    const bool singular = std::isfinite(s_c);
    const Dual at_star = singular ? law_.velocity(Dual(s_star, 1.0), v_vib) : Dual();
    for (std::size_t i = 0; i < slope.size(); ++i) {
      Dual w;
      if (singular && slope[i] > s_star) {
        w = Dual(at_star.v + at_star.d * (slope[i] - s_star), at_star.d);
        ++stats.continued_faces;
      } else {
        w = law_.velocity(Dual(slope[i], 1.0), v_vib);
      }
      if (singular) stats.max_slope_ratio = std::max(stats.max_slope_ratio, slope[i] / s_c);
      v[i] = w.v;
      dv[i] = w.d;
    }
    return stats;
  }
  void depth_factors(std::span<const double> h, std::span<double> d, std::span<double> dd) const override {
    for (std::size_t i = 0; i < h.size(); ++i) {
      const double depth = std::max(h[i], 0.0);
      if constexpr (HasDepthFactor<Law>) {
        const Dual f = law_.depth_factor(Dual(depth, depth > 0 ? 1.0 : 0.0));
        d[i] = f.v;
        dd[i] = f.d;
      } else {
        d[i] = Law::kDepthWeighted ? depth : 1.0;
        dd[i] = Law::kDepthWeighted && depth > 0 ? 1.0 : 0.0;
      }
    }
  }
  std::span<const std::string_view> parameter_names() const override {
    if constexpr (HasParameterList<Law>) return Law::kParameters;
    return {};
  }
  double point_fluxes_at(std::span<const double> parameters, std::span<const double> h, std::span<const double> slope, double v_vib,
                         std::span<double> q, std::span<double> dq_dparameters) const override {
    if constexpr (HasParameterList<Law>) {
      constexpr std::size_t K = Law::kParameters.size();
      const auto plain = rebind_law<Law>(parameters.data());
      if (dq_dparameters.empty()) {
        point_fluxes_of(plain, h, slope, v_vib, q);
        return plain.critical_slope();
      }
      using Jet = ceres::Jet<double, static_cast<int>(K)>;
      std::array<Jet, K> p;
      for (std::size_t k = 0; k < K; ++k) p[k] = Jet(parameters[k], static_cast<int>(k));
      const auto law = rebind_law<Law>(p.data());
      for (std::size_t i = 0; i < q.size(); ++i) {
        const Jet depth(std::max(h[i], 0.0));
        Jet factor = Law::kDepthWeighted ? depth : Jet(1.0);
        if constexpr (HasDepthFactor<Law>) factor = law.depth_factor(depth);
        const Jet qi = factor * law.velocity(Jet(slope[i]), v_vib);
        q[i] = qi.a;
        for (std::size_t k = 0; k < K; ++k) dq_dparameters[i * K + k] = qi.v[k];
      }
      return plain.critical_slope();
    } else {
      return TransportModel::point_fluxes_at(parameters, h, slope, v_vib, q, dq_dparameters);
    }
  }
  void face_flux_parameter_derivatives(std::span<const double> parameters, std::span<const double> left, std::span<const double> right,
                                       double spacing, double v_vib, std::span<double> dq_dparameters) const override {
    if constexpr (HasParameterList<Law>) {
      constexpr std::size_t K = Law::kParameters.size();
      using Jet = ceres::Jet<double, static_cast<int>(K)>;
      std::array<Jet, K> p;
      for (std::size_t k = 0; k < K; ++k) p[k] = Jet(parameters[k], static_cast<int>(k));
      const auto law = rebind_law<Law>(p.data());
      const auto plain = rebind_law<Law>(parameters.data());
      const double s_star = (1 - margin_) * plain.critical_slope();
      for (std::size_t f = 0; f < left.size(); ++f) {
        const double g = (right[f] - left[f]) / spacing, slope = std::abs(g);
        const double sign = g > 0 ? 1.0 : (g < 0 ? -1.0 : 0.0);
        double* out = dq_dparameters.data() + f * K;
        if (slope > s_star) {  // continued: V(S*) + V'(S*)(S − S*), S* = (1 − δ)S_c(p)
          for (std::size_t k = 0; k < K; ++k) {
            const double step = 1e-7 * std::max(std::abs(parameters[k]), 1e-300);
            std::array<double, K> up, down;
            std::copy(parameters.begin(), parameters.end(), up.begin());
            down = up;
            up[k] += step;
            down[k] -= step;
            const TransportOperator above(rebind_law<Law>(up.data()), margin_), below(rebind_law<Law>(down.data()), margin_);
            double q_up = 0, q_down = 0;
            above.fluxes(left.subspan(f, 1), right.subspan(f, 1), spacing, v_vib, {&q_up, 1}, {}, {});
            below.fluxes(left.subspan(f, 1), right.subspan(f, 1), spacing, v_vib, {&q_down, 1}, {}, {});
            out[k] = (q_up - q_down) / (2 * step);
          }
          continue;
        }
        const double mean = 0.5 * (left[f] + right[f]);
        const Jet depth(mean > 0 ? mean : 0.0);
        Jet factor = Law::kDepthWeighted ? depth : Jet(1.0);
        if constexpr (HasDepthFactor<Law>) factor = law.depth_factor(depth);
        const Jet q = -(factor * law.velocity(Jet(slope), v_vib)) * sign;
        for (std::size_t k = 0; k < K; ++k) out[k] = q.v[k];
      }
    } else {
      TransportModel::face_flux_parameter_derivatives(parameters, left, right, spacing, v_vib, dq_dparameters);
    }
  }
  const Law& law() const { return law_; }

 private:
  template <class L>
  static void point_fluxes_of(const L& law, std::span<const double> h, std::span<const double> slope, double v_vib, std::span<double> q) {
    for (std::size_t i = 0; i < q.size(); ++i) {  // the law inlined, in doubles
      const double depth = std::max(h[i], 0.0);
      double factor = Law::kDepthWeighted ? depth : 1.0;
      if constexpr (HasDepthFactor<Law>) factor = law.depth_factor(depth);
      q[i] = factor * law.velocity(slope[i], v_vib);
    }
  }

  Law law_;
  double margin_;
};

// The `singular_margin` parameter δ every singular law declares.
inline void add_singular_margin(Schema& s) {
  s.real("singular_margin", "1",
         "δ: above S* = (1 − δ)·S_c the law is continued linearly (C¹) so slopes at or beyond S_c relax fast but finitely")
      .defaults(1e-3).greater_than(0).less_than(0.5);
}

}  // namespace vibroheap
