#include "vibroheap/analysis/profile_analysis.hpp"
#include "vibroheap/core/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vibroheap/core/error.hpp"

namespace vibroheap {

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::size_t nearest_frame(const std::vector<double>& times, double t) {
  const auto it = std::lower_bound(times.begin(), times.end(), t);
  if (it == times.begin()) return 0;
  if (it == times.end()) return times.size() - 1;
  const std::size_t j = static_cast<std::size_t>(it - times.begin());
  return (t - times[j - 1] <= times[j] - t) ? j - 1 : j;
}

std::vector<std::pair<std::size_t, std::size_t>> bins_from_edges(const std::vector<double>& times,
                                                                 const std::vector<double>& edges) {
  std::vector<std::pair<std::size_t, std::size_t>> bins;
  std::size_t previous = nearest_frame(times, edges.front());
  for (std::size_t e = 1; e < edges.size(); ++e) {
    const std::size_t k = nearest_frame(times, edges[e]);
    if (k > previous) {
      bins.emplace_back(previous, k);
      previous = k;
    }
  }
  return bins;
}

// Sample i stands for [edge_i, edge_{i+1}].
double cell_edge(const std::vector<double>& r, std::size_t i) {
  if (i == 0) return 0.0;
  if (i == r.size()) return r.back() + (r.back() - cell_edge(r, r.size() - 1));
  return 0.5 * (r[i - 1] + r[i]);
}
}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> log_time_bins(const std::vector<double>& times, double start_time,
                                                               double first_bin, double growth) {
  if (times.empty()) return {};
  std::vector<double> edges{start_time};
  for (double dt = first_bin; edges.back() < times.back(); dt *= growth) edges.push_back(edges.back() + dt);
  return bins_from_edges(times, edges);
}

std::vector<std::pair<std::size_t, std::size_t>> edge_time_bins(const std::vector<double>& times,
                                                                const std::vector<double>& edges) {
  if (times.empty() || edges.size() < 2) return {};
  return bins_from_edges(times, edges);
}

double flux_estimate(const ProfileSequence& seq, std::size_t first, std::size_t last, double position) {
  const auto a = seq.frame(first), b = seq.frame(last);
  const bool axisymmetric = seq.geometry == Geometry::kAxisymmetric;
  double volume_change = 0;  // ∫₀^{r′} Δh r dr, or ∫₀^{x′} Δh dx
  for (std::size_t i = 0; i < seq.r.size(); ++i) {
    const double lo = cell_edge(seq.r, i), hi = std::min(cell_edge(seq.r, i + 1), position);
    if (hi <= lo) break;
    const double measure = axisymmetric ? 0.5 * (hi * hi - lo * lo) : hi - lo;
    volume_change += (b[i] - a[i]) * measure;
  }
  const double dt = seq.times[last] - seq.times[first];
  return -volume_change / ((axisymmetric ? position : 1.0) * dt);
}

WindowFit window_fit(const std::vector<double>& r, std::span<const double> h, double centre, double width) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (std::abs(r[i] - centre) > 0.5 * width * (1 + 1e-12)) continue;
    const double x = r[i] - centre;  // centred: the intercept is the height at the centre
    n += 1;
    sx += x;
    sy += h[i];
    sxx += x * x;
    sxy += x * h[i];
  }
  WindowFit fit;
  fit.samples = static_cast<int>(n);
  const double det = n * sxx - sx * sx;
  if (n < 2 || det <= 0) return fit;
  fit.slope = (n * sxy - sx * sy) / det;
  fit.height = (sy - fit.slope * sx) / n;
  return fit;
}

std::vector<double> characteristic_height(const ProfileSequence& seq) {
  std::vector<double> out;
  const double r0 = cell_edge(seq.r, seq.r.size());
  for (std::size_t k = 0; k < seq.frames(); ++k) {
    const auto h = seq.frame(k);
    double integral = 0;
    for (std::size_t i = 0; i < seq.r.size(); ++i) integral += h[i] * (cell_edge(seq.r, i + 1) - cell_edge(seq.r, i));
    out.push_back(integral / r0);
  }
  return out;
}

std::vector<double> relaxation_time(const ProfileSequence& seq) {
  const std::vector<double> H = characteristic_height(seq);
  std::vector<double> tau(H.size(), kNaN);
  for (std::size_t k = 0; k < H.size() && H.size() > 1; ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == H.size() ? k : k + 1;
    const double rate = (H[b] - H[a]) / (seq.times[b] - seq.times[a]);
    tau[k] = rate != 0 ? H[k] / std::abs(rate) : kNaN;
  }
  return tau;
}

double default_lag_offset(double position) { return std::max(0.0, 0.14 - 4.0 * position); }

namespace {

// Samples [i0, i1) minus their least-squares line (C.1).
void detrend(const std::vector<double>& r, std::span<const double> h, std::size_t i0, std::size_t i1,
             std::vector<double>& out) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    n += 1;
    sx += r[i];
    sy += h[i];
    sxx += r[i] * r[i];
    sxy += r[i] * h[i];
  }
  const double det = n * sxx - sx * sx;
  const double a1 = det > 0 ? (n * sxy - sx * sy) / det : 0.0, a0 = (sy - a1 * sx) / n;
  out.resize(i1 - i0);
  for (std::size_t i = i0; i < i1; ++i) out[i - i0] = h[i] - (a0 + a1 * r[i]);
}

}  // namespace

SurfaceVelocity surface_velocity(const ProfileSequence& seq, std::size_t frame, double position,
                                 const SurfaceVelocityOptions& o) {
  SurfaceVelocity result;
  const std::vector<double>& r = seq.r;
  if (r.size() < 3) return result;
  const double dr = (r.back() - r.front()) / double(r.size() - 1);
  for (std::size_t i = 1; i < r.size(); ++i)
    if (std::abs(r[i] - r[i - 1] - dr) > 1e-6 * dr)
      throw Error(ErrorCategory::kUsage, "profile pattern matching needs equally spaced r samples");
  // Window samples: |r − position| <= window/2.
  std::size_t i0 = r.size(), i1 = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (std::abs(r[i] - position) <= 0.5 * o.window * (1 + 1e-12)) {
      i0 = std::min(i0, i);
      i1 = i + 1;
    }
  if (i1 <= i0 + 2) return result;
  std::vector<double> first, second;
  detrend(r, seq.frame(frame), i0, i1, first);
  double energy = 0, scale = 0;
  for (double x : first) energy += x * x;
  for (double x : seq.frame(frame)) scale = std::max(scale, std::abs(x));
  if (energy <= 1e-24 * scale * scale * double(first.size())) return result;  // no pattern to follow

  const long max_shift = static_cast<long>(std::floor(o.max_shift / dr + 1e-9));
  const long n = static_cast<long>(r.size()), window = static_cast<long>(i1 - i0);
  double weighted = 0, weights = 0, correlation = 0;
  for (int k = 1; k <= o.lag_count; ++k) {
    const double lag = o.lag_offset + k * o.lag_step;
    const std::size_t other = nearest_frame(seq.times, seq.times[frame] + lag);
    if (other <= frame || std::abs(seq.times[other] - seq.times[frame] - lag) > 1e-3 * o.lag_step) continue;
    // f_cc(m·dr) for every shift whose shifted window overlaps the data by at least half a window
    // (at r′ = 35 mm the ±5 mm window reaches the plate edge: outward shifts leave the data). Over
    // the overlap, the second window is detrended on its own and the sum normalised by H′ of the
    // same samples of the first, so a perfect match is f_cc = 1 whatever the overlap.
    const long lo = std::max(-max_shift, -static_cast<long>(i0) - window / 2);
    const long hi = std::min(max_shift, n - static_cast<long>(i0) - window / 2 - 1);
    std::vector<double> f;
    for (long m = lo; m <= hi; ++m) {
      const long a = std::max(static_cast<long>(i0), -m), b = std::min(static_cast<long>(i1), n - m);
      if (b - a < window / 2 + 1) {
        f.push_back(-1.0);
        continue;
      }
      std::vector<double> part;
      detrend(r, seq.frame(frame), static_cast<std::size_t>(a), static_cast<std::size_t>(b), part);
      detrend(r, seq.frame(other), static_cast<std::size_t>(a + m), static_cast<std::size_t>(b + m), second);
      // Normalised by both windows, √(H′(t) H′(t + Δt)): (C.3) divides by H′(t) alone, which equals
      // this for a texture that keeps its amplitude and exceeds 1 for one that grows; a
      // correlation stays in [−1, 1].
      double cross = 0, norm = 0, norm_other = 0;
      for (std::size_t j = 0; j < part.size(); ++j) {
        cross += part[j] * second[j];
        norm += part[j] * part[j];
        norm_other += second[j] * second[j];
      }
      f.push_back(norm > 0 && norm_other > 0 ? std::clamp(cross / std::sqrt(norm * norm_other), -1.0, 1.0) : -1.0);
    }
    if (f.empty()) continue;
    const std::size_t best = static_cast<std::size_t>(std::max_element(f.begin(), f.end()) - f.begin());
    // A maximum on the edge of the searched shifts is no peak: the pattern moved further, or there
    // is no pattern (a smooth profile changing shape correlates best at the largest shift).
    if (best == 0 || best + 1 == f.size()) continue;
    // Texture is what makes a peak: grain-scale bumps decorrelate within a few grain diameters, so
    // at most shifts f_cc is that of unrelated windows (median ≈ 0) and a match stands far above
    // it. A smooth profile (a continuum solution, the same frame twice) matches itself at every
    // shift, f_cc ≈ 1 everywhere; unrelated textures reach 0.4 at one shift by chance. Neither
    // stands `min_contrast` above the median: no lag.
    std::vector<double> sorted = f;
    std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
    if (f[best] - sorted[sorted.size() / 2] < o.min_contrast) continue;
    const double fm = f[best - 1], f0 = f[best], fp = f[best + 1], curvature = fm - 2 * f0 + fp;
    double offset = 0, peak = f0;
    if (curvature < 0) {  // parabola through the best shift and its neighbours
      offset = 0.5 * (fm - fp) / curvature;
      peak = std::min(1.0, f0 - 0.25 * (fm - fp) * offset);  // the parabola may overshoot a perfect match
    }
    if (peak <= o.threshold) continue;
    const double shift = (double(lo + long(best)) + offset) * dr;
    weighted += shift / lag * peak * peak;
    weights += peak * peak;
    correlation += peak * peak * peak;
    ++result.lags_used;
  }
  if (result.lags_used > 0) {
    result.velocity = weighted / weights;
    result.correlation = correlation / weights;
  }
  return result;
}

ProfileAnalysisResult analyze_profiles(const ProfileSequence& seq, const ProfileAnalysisOptions& o) {
  check_profiles(seq, "profile analysis input", ErrorCategory::kUsage);
  if (seq.frames() < 2) throw Error(ErrorCategory::kUsage, "profile analysis: needs at least two profiles, the data have one");
  for (double x : o.positions)
    if (!(x >= seq.r.front() && x <= seq.r.back())) {
      char range[160];
      std::snprintf(range, sizeof range, "analysis position %.4g mm lies outside the data's r range [%.4g, %.4g] mm", x * 1e3,
                    seq.r.front() * 1e3, seq.r.back() * 1e3);
      throw Error(ErrorCategory::kUsage, std::string(range) + "\n  choose positions inside the measured profiles (`positions` of the analysis, or --positions)");
    }
  ProfileAnalysisResult out;
  out.positions = o.positions;
  const auto bins = o.bin_edges.empty() ? log_time_bins(seq.times, o.start_time, o.first_bin, o.bin_growth)
                                        : edge_time_bins(seq.times, o.bin_edges);
  for (const auto& [a, b] : bins) {
    out.bin_start.push_back(seq.times[a]);
    out.bin_length.push_back(seq.times[b] - seq.times[a]);
  }
  const std::size_t nb = bins.size(), np = o.positions.size();
  for (auto* v : {&out.slope, &out.height, &out.flux, &out.mean_velocity, &out.surface_velocity, &out.correlation})
    v->assign(np * nb, kNaN);
  std::vector<double> mean(seq.r.size());
  for (std::size_t b = 0; b < nb; ++b) {
    throw_if_interrupted("the profile analysis");
    const auto [first, last] = bins[b];
    // Slope and height from the profile averaged over the bin's two ends.
    for (std::size_t i = 0; i < mean.size(); ++i) mean[i] = 0.5 * (seq.frame(first)[i] + seq.frame(last)[i]);
    for (std::size_t p = 0; p < np; ++p) {
      const double x = o.positions[p];
      const std::size_t at = p * nb + b;
      const WindowFit fit = window_fit(seq.r, mean, x, o.slope_window);
      out.slope[at] = std::abs(fit.slope);
      out.height[at] = fit.height;
      out.flux[at] = flux_estimate(seq, first, last, x);
      out.mean_velocity[at] = out.flux[at] / fit.height;
      if (o.surface_velocity) {
        SurfaceVelocityOptions pattern = o.pattern;
        pattern.lag_offset = p < o.lag_offsets.size() ? o.lag_offsets[p] : default_lag_offset(x);
        const SurfaceVelocity v = surface_velocity(seq, first, x, pattern);
        out.surface_velocity[at] = v.velocity;
        out.correlation[at] = v.correlation;
      }
    }
  }
  out.tau = relaxation_time(seq);
  return out;
}

}  // namespace vibroheap
