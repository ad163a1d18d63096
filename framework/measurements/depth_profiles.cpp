// depth_profiles — v_t(z′) and φ(z′) below the local surface at the study's analysis positions
// (thesis §5.3, figs 5.5 and 5.7): sampled `samples_per_period` times a period, averaged over each
// profile_interval, and handed to the shear-band stage of the [analysis] (5.5)–(5.6).
#include <algorithm>
#include <cmath>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/checkpoint.hpp"
#include "vibroheap/dem/heap.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class DepthProfilesMeasurement final : public Measurement {
 public:
  explicit DepthProfilesMeasurement(int samples_per_period) : samples_per_period_(samples_per_period) {}

  void start(const MeasurementSetup& setup, FrameStore& frames) override {
    setup_ = setup;
    frames_ = &frames;
    const std::size_t np = setup.positions.size();
    frames.define("depth/time", {}, "s");
    frames.define("depth/velocity", {np, setup.depth_bins}, "m/s");
    frames.define("depth/packing_fraction", {np, setup.depth_bins}, "1");
    frames.define("depth/surface", {np}, "m");
  }
  int grain_samples_per_period() const override { return samples_per_period_; }
  void on_grain_sample(const GrainFrame<2>& f) override { sample(f); }
  void on_grain_sample(const GrainFrame<3>& f) override { sample(f); }
  void on_profile_frame(const GrainFrame<2>& f) override { record(f); }
  void on_profile_frame(const GrainFrame<3>& f) override { record(f); }

  void state(dem::NamedState& s) override {
    s.field("samples", samples_);
    reset();
    for (std::size_t p = 0; p < setup_.positions.size(); ++p) {
      DepthProfileSums& sum = sums_[p];
      const std::string at = "_" + std::to_string(p);
      s.field("count" + at, sum.count);
      s.field("velocity" + at, sum.velocity);
      s.field("volume" + at, sum.volume);
      for (const auto* v : {&sum.count, &sum.velocity, &sum.volume})
        if (v->size() != setup_.depth_bins)
          throw Error(ErrorCategory::kIo, "checkpoint is damaged: depth profile sums of " + std::to_string(v->size()) + " bins, the study has " +
                                              std::to_string(setup_.depth_bins));
    }
  }

  void finish(MeasurementOutput& o) override {
    if (!o.end.vibrated) return;
    const FrameStore& all = o.frames;
    const std::size_t np = setup_.positions.size(), nb = setup_.depth_bins;
    const double L = setup_.units.length;
    o.out.write_series("/observables/velocity_profile", all["depth/time"].data, all["depth/velocity"].data, "m/s", {np, nb});
    o.out.write_series("/observables/packing_fraction_profile", all["depth/time"].data, all["depth/packing_fraction"].data, "1", {np, nb});
    o.out.write_series("/observables/profile_surface", all["depth/time"].data, all["depth/surface"].data, "m", {np});
    std::vector<double> depth(nb), positions(np);
    for (std::size_t b = 0; b < nb; ++b) depth[b] = (static_cast<double>(b) + 0.5) * L;
    for (std::size_t p = 0; p < np; ++p) positions[p] = setup_.positions[p] * L;
    o.out.write("/observables/velocity_profile/depth", std::span<const double>(depth), "m");
    o.out.write("/observables/velocity_profile/positions", std::span<const double>(positions), "m");
    // The same per analysis position, [time × depth], for plotting and for fitting (5.5).
    const std::size_t frames = all["depth/time"].rows;
    for (std::size_t p = 0; p < np; ++p) {
      std::vector<double> v(frames * nb), phi(frames * nb);
      for (std::size_t f = 0; f < frames; ++f)
        for (std::size_t b = 0; b < nb; ++b) {
          v[f * nb + b] = all["depth/velocity"].data[(f * np + p) * nb + b];
          phi[f * nb + b] = all["depth/packing_fraction"].data[(f * np + p) * nb + b];
        }
      const std::string suffix = "/position_" + std::to_string(p);
      o.out.write("/observables/velocity_profile" + suffix, std::span<const double>(v), "m/s", {frames, nb});
      o.out.write("/observables/packing_fraction_profile" + suffix, std::span<const double>(phi), "1", {frames, nb});
    }
    if (!setup_.source.velocities) {
      o.not_measured.insert("velocity_profile");
      return;
    }
    if (np == 0) return;
    // The depth profiles go on to the shear-band stage of the [analysis] (study/shear_band.hpp).
    o.ctx.publish_depth_profiles("h", DepthProfiles{positions, depth, L, all["depth/time"].data, all["depth/velocity"].data,
                                                     all["depth/packing_fraction"].data});
    if (frames == 0) return;
    // The thesis's fig 5.5 and 5.7(a): profiles at the middle analysis position, several times.
    const std::size_t pos = np / 2;
    const std::string where = "r = " + std::to_string(positions[pos] * 1e3).substr(0, 4) + " mm";
    Figure& figure = o.figure("dem_heap_depth_profiles", "Velocity and packing fraction below the surface, " + where);
    Panel vp{.title = "", .xlabel = "", .ylabel = "v_t [mm/s]"}, pp{.title = "", .xlabel = "z' [mm]", .ylabel = "φ"};
    for (std::size_t f = 0; f < frames; f += std::max<std::size_t>(1, frames / 5)) {
      const std::string label = "t = " + std::to_string(all["depth/time"].data[f]).substr(0, 5) + " s";
      vp.series.push_back({.x = "/observables/velocity_profile/depth", .y = "/observables/velocity_profile/position_" + std::to_string(pos),
                           .label = label, .row = static_cast<int>(f), .x_scale = 1e3, .y_scale = 1e3});
      pp.series.push_back({.x = "/observables/velocity_profile/depth", .y = "/observables/packing_fraction_profile/position_" + std::to_string(pos),
                           .label = label, .row = static_cast<int>(f), .x_scale = 1e3});
    }
    figure.panels = {vp, pp};
    figure.share_x = true;
  }

 private:
  using DepthProfileSums = dem::DepthProfileSums;
  static double interpolate(const std::vector<double>& h, double r) {
    const double x = std::clamp(r - 0.5, 0.0, static_cast<double>(h.size() - 1));
    const auto n = std::min(static_cast<std::size_t>(x), h.size() - 2);
    return h[n] + (x - static_cast<double>(n)) * (h[n + 1] - h[n]);
  }
  void reset() {
    if (sums_.size() == setup_.positions.size()) return;
    sums_.assign(setup_.positions.size(), {});
    for (auto& d : sums_) d.resize(setup_.depth_bins);
  }
  void clear() {
    sums_.clear();
    reset();
    samples_ = 0;
  }
  template <int D>
  void sample(const GrainFrame<D>& f) {
    if (setup_.positions.empty()) return;
    reset();
    const std::vector<double> h = dem::surface_profile(f.grains, setup_.radius, f.base_top);
    for (std::size_t p = 0; p < setup_.positions.size(); ++p)
      dem::accumulate_depth_profile(f.grains, setup_.positions[p], setup_.window, interpolate(h, setup_.positions[p]), f.base_top, sums_[p]);
    samples_ += 1;
  }
  // The profiles averaged over the window that ends at this frame (the first opens the first window).
  template <int D>
  void record(const GrainFrame<D>& f) {
    if (f.first) return clear();
    reset();
    const std::vector<double> h = dem::surface_profile(f.grains, setup_.radius, f.base_top);
    const std::size_t np = setup_.positions.size(), nb = setup_.depth_bins;
    const double L = setup_.units.length, V = setup_.units.velocity();
    std::vector<double> v(np * nb, std::nan("")), phi(np * nb, std::nan("")), surface(np);
    for (std::size_t p = 0; p < np; ++p) {
      const double local = interpolate(h, setup_.positions[p]);
      surface[p] = local * L;
      const double volume = dem::depth_bin_volume<D>(setup_.positions[p], setup_.window) * std::max(1.0, samples_);
      for (std::size_t b = 0; b < nb; ++b) {
        const DepthProfileSums& sum = sums_[p];
        if (sum.count[b] > 0 && setup_.source.velocities) v[p * nb + b] = sum.velocity[b] / sum.count[b] * V;
        // Bins below the base are not part of the heap: no packing fraction there.
        if (static_cast<double>(b) < local + 1) phi[p * nb + b] = sum.volume[b] / volume;
      }
    }
    frames_->append("depth/time", f.seconds);
    frames_->append("depth/velocity", v);
    frames_->append("depth/packing_fraction", phi);
    frames_->append("depth/surface", surface);
    clear();
  }

  int samples_per_period_;
  MeasurementSetup setup_;
  FrameStore* frames_ = nullptr;
  std::vector<DepthProfileSums> sums_;
  double samples_ = 0;
};

}  // namespace

VIBROHEAP_PLUGIN(measurement, depth_profiles) {
  Schema s;
  s.integer("samples_per_period", "1", "instantaneous samples a period, averaged over each profile_interval (LAMMPS and "
                                        "imported dumps: one per profile frame)").defaults(std::int64_t{8}).at_least(1);
  registry.add<Measurement>(
      PluginInfo{.name = "depth_profiles",
                 .summary = "v_t(z′) and φ(z′) below the surface at the analysis positions (§5.3), for the shear-band stage",
                 .doc = "At each of the study's positions, grains whose centre lies within 2.5 d of r are binned by depth\n"
                        "z′ = h(r) − z below the local surface (1 d per bin, depth_bins bins): the mean outward horizontal\n"
                        "velocity v_t and the packing fraction φ (grain volume over bin volume). Sampled samples_per_period\n"
                        "times a period and averaged over each profile_interval (the thesis's are instantaneous at 50 Hz;\n"
                        "docs/analysis.md says why the average). Writes /observables/velocity_profile,\n"
                        "/observables/packing_fraction_profile (also per position, [time × depth]) and profile_surface, and\n"
                        "hands them to the shear-band stage (5.5)–(5.6).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<Measurement>([](const ParameterSet& p, const PluginContext&) {
        return std::make_unique<DepthProfilesMeasurement>(static_cast<int>(p.integer("samples_per_period")));
      }));
}

}  // namespace vibroheap
