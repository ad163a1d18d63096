#include "vibroheap/dem/heap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <unordered_map>

namespace vibroheap::dem {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFillFloor = 1.1;  // lowest fill centre: d/2 + 0.1 d above the base grains' top

// Placed fill grains bucketed in unit cells, to find the neighbours a new grain must not overlap.
template <int D>
class PlacedGrains {
 public:
  // The largest diameter ≤ wanted that overlaps no placed grain at x.
  double fit(const Vec<D>& x, double wanted, const Grains<D>& g) const {
    double d = wanted;
    std::array<std::int64_t, D> c = cell(x);
    std::array<std::int64_t, D> o{};
    for (int a = 0; a < D; ++a) o[a] = -1;
    for (;;) {
      std::array<std::int64_t, D> n = c;
      for (int a = 0; a < D; ++a) n[a] += o[a];
      if (auto it = cells_.find(key(n)); it != cells_.end())
        for (std::size_t k : it->second) d = std::min(d, 2 * norm(x - g.position[k]) - 2 * g.radius[k]);
      int a = D - 1;
      while (a >= 0 && o[a] == 1) o[a--] = -1;
      if (a < 0) break;
      ++o[a];
    }
    return d;
  }
  void add(const Vec<D>& x, std::size_t index) { cells_[key(cell(x))].push_back(index); }

 private:
  static std::array<std::int64_t, D> cell(const Vec<D>& x) {
    std::array<std::int64_t, D> c{};
    for (int a = 0; a < D; ++a) c[a] = static_cast<std::int64_t>(std::floor(x[a]));
    return c;
  }
  static std::int64_t key(const std::array<std::int64_t, D>& c) {
    std::int64_t k = 0;
    for (int a = 0; a < D; ++a) k = k * 100003 + (c[a] + 50000);
    return k;
  }
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

template <int D>
std::int64_t add_base_grains(double R, Grains<D>& g) {
  std::int64_t next_id = 0;
  if constexpr (D == 2) {
    for (double x = -R + 0.5; x < R; x += 1.0) g.add_prescribed(Vec<2>{{x, 0.0}}, 0.5, next_id++);
  } else {
    const auto n = static_cast<int>(std::floor(R));
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j)
        if (i * i + j * j <= R * R) g.add_prescribed(Vec<3>{{double(i), double(j), 0.0}}, 0.5, next_id++);
  }
  return next_id;
}
template std::int64_t add_base_grains<2>(double, Grains<2>&);
template std::int64_t add_base_grains<3>(double, Grains<3>&);

namespace {

template <int D>
FillReport fill_at_spacing(const HeapShape& shape, double a, Grains<D>& g) {
  const double R = shape.radius, H = shape.fill_slope * R, m = shape.min_diameter;
  std::int64_t next_id = add_base_grains(R, g);
  FillReport report;
  report.lattice_spacing = a;
  std::mt19937_64 rng(shape.seed);
  std::uniform_real_distribution<double> diameter(m, 1.0);
  PlacedGrains<D> placed;
  double filled = 0;
  auto try_site = [&](const Vec<D>& x) {
    double rho = std::fabs(x[0]);
    if constexpr (D == 3) rho = std::hypot(x[0], x[1]);
    if (rho > R * (1 - (x[D - 1] - kFillFloor) / H) - 0.5) return;
    const double d = placed.fit(x, diameter(rng), g);
    if (d < m) {
      ++report.skipped_sites;
      return;
    }
    placed.add(x, g.size());
    g.add_free(x, d / 2, {}, next_id++);
    filled += D == 2 ? kPi * d * d / 4 : kPi * d * d * d / 6;
  };
  if constexpr (D == 2) {
    const double row = a * std::sqrt(3.0) / 2;
    for (int k = 0; kFillFloor + k * row <= kFillFloor + H; ++k) {
      const double y = kFillFloor + k * row, shift = (k % 2) * a / 2;
      const auto columns = static_cast<int>(std::ceil(R / a)) + 1;
      for (int c = -columns; c <= columns; ++c) try_site(Vec<2>{{shift + c * a, y}});
    }
    report.packing_fraction = filled / (R * H);
  } else {
    const double L = a * std::sqrt(2.0);
    const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    const auto n = static_cast<int>(std::ceil(R / L)) + 1;
    for (int k = 0; kFillFloor + k * L <= kFillFloor + H; ++k)
      for (int b : {0, 1, 2, 3})
        for (int i = -n; i <= n; ++i)
          for (int j = -n; j <= n; ++j)
            try_site(Vec<3>{{L * (i + basis[b][0]), L * (j + basis[b][1]), kFillFloor + L * (k + basis[b][2])}});
    report.packing_fraction = filled / (kPi * R * R * H / 3);
  }
  report.grains = g.free_count();
  return report;
}

}  // namespace

template <int D>
FillReport build_heap(const HeapShape& shape, Grains<D>& g) {
  // First guess: the lattice spacing at which the mean grain of the size distribution fills the
  // aimed fraction. Shrinking diameters to avoid overlaps lowers the fraction reached, so the
  // spacing is then corrected a few times (same seed each time: the fill stays deterministic).
  const double m = shape.min_diameter;
  double a;
  if constexpr (D == 2) {
    a = std::sqrt(kPi / (2 * std::sqrt(3.0)) * (1 - m * m * m) / (3 * (1 - m)) / shape.packing_fraction);
  } else {
    a = std::cbrt(kPi * std::sqrt(2.0) / 6 * (1 - m * m * m * m) / (4 * (1 - m)) / shape.packing_fraction);
  }
  FillReport report;
  Grains<D> filled;
  for (int attempt = 0; attempt < 8; ++attempt) {
    filled = Grains<D>{};
    report = fill_at_spacing(shape, std::max(a, m), filled);
    if (std::fabs(report.packing_fraction - shape.packing_fraction) < 0.003 || a <= m) break;
    a *= std::pow(report.packing_fraction / shape.packing_fraction, 1.0 / D);
  }
  g = std::move(filled);
  return report;
}

template <int D>
std::vector<double> surface_profile(const Grains<D>& g, double radius, double base_top) {
  const auto bins = static_cast<std::size_t>(std::ceil(radius));
  std::vector<double> left(bins, 0.0), right(bins, 0.0);
  for (std::size_t k = g.prescribed; k < g.size(); ++k) {
    const Vec<D>& x = g.position[k];
    double rho = std::fabs(x[0]);
    if constexpr (D == 3) rho = std::hypot(x[0], x[1]);
    const auto n = static_cast<std::size_t>(rho);
    if (n >= bins) continue;
    const double top = x[D - 1] + g.radius[k] - base_top;
    auto& side = (D == 2 && x[0] < 0) ? left : right;
    side[n] = std::max(side[n], top);
  }
  std::vector<double> raw(bins);
  for (std::size_t n = 0; n < bins; ++n) raw[n] = D == 2 ? 0.5 * (left[n] + right[n]) : right[n];
  std::vector<double> h(bins);
  for (std::size_t n = 0; n < bins; ++n) {
    double sum = 0;
    for (int k = -2; k <= 2; ++k) {
      std::int64_t m = static_cast<std::int64_t>(n) + k;
      if (m < 0) m = -m - 1;  // mirrored at r = 0
      if (m < static_cast<std::int64_t>(bins)) sum += raw[static_cast<std::size_t>(m)];
    }
    h[n] = sum / 5;
  }
  return h;
}

double repose_slope(const std::vector<double>& h, double radius) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double r = static_cast<double>(k) + 0.5;
    if (r < 0.25 * radius || r > 0.75 * radius) continue;
    sx += r;
    sy += h[k];
    sxx += r * r;
    sxy += r * h[k];
    ++n;
  }
  if (n < 2) return std::nan("");
  return -(n * sxy - sx * sy) / (n * sxx - sx * sx);
}

template <int D>
void accumulate_depth_profile(const Grains<D>& g, double r, double half_width, double surface, double base_top,
                              DepthProfileSums& sums) {
  const std::size_t bins = sums.count.size();
  for (std::size_t k = g.prescribed; k < g.size(); ++k) {
    const Vec<D>& x = g.position[k];
    double rho = std::fabs(x[0]), outward = x[0] < 0 ? -g.velocity[k][0] : g.velocity[k][0];
    if constexpr (D == 3) {
      rho = std::hypot(x[0], x[1]);
      outward = rho > 0 ? (x[0] * g.velocity[k][0] + x[1] * g.velocity[k][1]) / rho : 0.0;
    }
    if (std::fabs(rho - r) > half_width) continue;
    const double depth = surface - (x[D - 1] - base_top);
    if (depth < -0.5) continue;  // saltating above the averaged surface
    const auto bin = static_cast<std::size_t>(std::max(0.0, depth));
    if (bin >= bins) continue;
    sums.count[bin] += 1;
    sums.velocity[bin] += outward;
    const double rk = g.radius[k];
    sums.volume[bin] += D == 2 ? kPi * rk * rk : 4.0 / 3.0 * kPi * rk * rk * rk;
  }
}

template <int D>
double depth_bin_volume(double r, double half_width) {
  if constexpr (D == 2) {
    (void)r;
    return 4 * half_width;  // both flanks, 2·half_width wide, 1 d deep
  } else {
    return 4 * kPi * r * half_width;
  }
}

template FillReport build_heap<2>(const HeapShape&, Grains<2>&);
template FillReport build_heap<3>(const HeapShape&, Grains<3>&);
template std::vector<double> surface_profile<2>(const Grains<2>&, double, double);
template std::vector<double> surface_profile<3>(const Grains<3>&, double, double);
template void accumulate_depth_profile<2>(const Grains<2>&, double, double, double, double, DepthProfileSums&);
template void accumulate_depth_profile<3>(const Grains<3>&, double, double, double, double, DepthProfileSums&);
template double depth_bin_volume<2>(double, double);
template double depth_bin_volume<3>(double, double);

}  // namespace vibroheap::dem
