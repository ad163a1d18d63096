// excitation_trace — samples a base excitation's z, ż, z̈, v_vib(t) and Γ(t) into /observables and
// plots them, so a user can see the plate motion a DEM or continuum study will get.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/excitation/excitation.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class ExcitationTrace final : public Study {
 public:
  ExcitationTrace(std::unique_ptr<Excitation> excitation, std::string type, double t0, double t1, double rate)
      : excitation_(std::move(excitation)), type_(std::move(type)), t0_(t0), t1_(t1), rate_(rate) {}

  void run(RunContext& ctx) override {
    const auto n = static_cast<std::size_t>(std::floor((t1_ - t0_) * rate_)) + 1;
    std::vector<double> t(n), z(n), v(n), a(n), vvib(n), gamma(n);
    ctx.progress.start("excitation_trace", double(n));
    for (std::size_t i = 0; i < n; ++i) {
      t[i] = t0_ + double(i) / rate_;
      const BaseMotion m = excitation_->motion(t[i]);
      z[i] = m.position;
      v[i] = m.velocity;
      a[i] = m.acceleration;
      vvib[i] = excitation_->vibration_velocity(t[i]);
      gamma[i] = excitation_->gamma(t[i]);
      if (i % 65536 == 0) ctx.progress.update(double(i), i);
    }
    ctx.progress.finish();
    ctx.out.write_series("/observables/base_position", t, z, "m");
    ctx.out.write_series("/observables/base_velocity", t, v, "m/s");
    ctx.out.write_series("/observables/base_acceleration", t, a, "m/s^2");
    ctx.out.write_series("/observables/vibration_velocity", t, vvib, "m/s");
    ctx.out.write_series("/observables/gamma", t, gamma, "1");
    ctx.out.set_attribute("/observables", "excitation", type_);

    // Summary over steady vibration (t >= 0): what the thesis quotes for a condition.
    double sum_a2 = 0, peak_gamma = 0;
    std::size_t steady = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (t[i] < 0) continue;
      sum_a2 += a[i] * a[i];
      peak_gamma = std::max(peak_gamma, std::abs(a[i]) / excitation_->gravity());
      ++steady;
    }
    const double rms_a = steady ? std::sqrt(sum_a2 / double(steady)) : 0.0;
    ctx.summarize("vibration_velocity_at_0", excitation_->vibration_velocity(0.0) * 1e3, std::nan(""), "mm/s", std::nan(""),
                  "v_vib(0) (the thesis's standard A = 0.04 mm, f = 200 Hz: 50.3 mm/s)");
    ctx.summarize("gamma_at_0", excitation_->gamma(0.0), std::nan(""), "1", std::nan(""), "Γ(0) = peak acceleration / g (1.43)");
    ctx.summarize("measured_rms_acceleration", rms_a, std::nan(""), "m/s^2", std::nan(""), "RMS z̈ sampled over t >= 0");
    ctx.summarize("peak_gamma", peak_gamma, std::nan(""), "1", std::nan(""), "largest sampled |z̈|/g");
    ctx.out.set_attribute("/observables", "vibration_velocity_at_0", excitation_->vibration_velocity(0.0));
    ctx.out.set_attribute("/observables", "gamma_at_0", excitation_->gamma(0.0));
    ctx.out.set_attribute("/observables", "measured_rms_acceleration", rms_a);
    std::printf("%s: v_vib(0) = %.4g m/s, Γ(0) = %.4g; sampled t ≥ 0: RMS z̈ = %.4g m/s², peak |z̈|/g = %.4g\n",
                type_.c_str(), excitation_->vibration_velocity(0.0), excitation_->gamma(0.0), rms_a, peak_gamma);

    Figure fig{.name = "excitation", .title = "Base excitation: " + type_, .share_x = true};
    fig.panels.push_back({.xlabel = "", .ylabel = "z [µm]",
                          .series = {{.x = "/observables/base_position/time", .y = "/observables/base_position/value",
                                      .label = "z(t)", .y_scale = 1e6}}});
    fig.panels.push_back(
        {.xlabel = "", .ylabel = "ż [mm/s]",
         .series = {{.x = "/observables/base_velocity/time", .y = "/observables/base_velocity/value", .label = "ż(t)", .y_scale = 1e3},
                    {.x = "/observables/vibration_velocity/time", .y = "/observables/vibration_velocity/value",
                     .label = "±v_vib(t)", .y_scale = 1e3, .style = "dashed", .color = "black"},
                    {.x = "/observables/vibration_velocity/time", .y = "/observables/vibration_velocity/value",
                     .label = "", .y_scale = -1e3, .style = "dashed", .color = "black"}}});
    const double g = excitation_->gravity();
    fig.panels.push_back(
        {.xlabel = "t [s]", .ylabel = "z̈ / g",
         .series = {{.x = "/observables/base_acceleration/time", .y = "/observables/base_acceleration/value",
                     .label = "z̈(t)/g", .y_scale = 1 / g},
                    {.x = "/observables/gamma/time", .y = "/observables/gamma/value", .label = "±Γ(t)",
                     .style = "dashed", .color = "black"},
                    {.x = "/observables/gamma/time", .y = "/observables/gamma/value", .label = "", .y_scale = -1,
                     .style = "dashed", .color = "black"}}});
    ctx.figures.push_back(std::move(fig));
  }

 private:
  std::unique_ptr<Excitation> excitation_;
  std::string type_;
  double t0_, t1_, rate_;
};

}  // namespace

VIBROHEAP_PLUGIN(study, excitation_trace) {
  Schema s = study_schema();
  s.plugin("excitation", PluginKind::kExcitation, "the base excitation to sample").default_plugin = "sinusoidal";
  s.real("start_time", "s", "first sample (unset: the excitation's own start, e.g. −T_a)").unset_by_default();
  s.real("end_time", "s", "last sample (no default: 50 ms suits a 200 Hz plate, minutes an asteroid)");
  s.real("sample_rate", "Hz", "samples per second (unset: 50 × the highest frequency of the excitation)")
      .unset_by_default().greater_than(0);
  registry.add<Study>(
      PluginInfo{.name = "excitation_trace",
                 .summary = "sample an excitation's z, ż, z̈, v_vib(t), Γ(t) into HDF5 and plot them",
                 .doc = "Writes /observables/{base_position, base_velocity, base_acceleration, vibration_velocity, gamma}\n"
                        "as H5MD time series and the figure figures/excitation.png.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<Study>([](const ParameterSet& p, const PluginContext& ctx) {
        const ParameterSet& e = p.plugin("excitation");
        auto excitation = ctx.registry.create<Excitation>(e, ctx.seed);
        const double t0 = p.has("start_time") ? p.real("start_time") : excitation->start_time();
        const double t1 = p.real("end_time");
        const double rate = p.has("sample_rate") ? p.real("sample_rate") : 50 * excitation->max_frequency();
        Diagnostics problems;
        if (t1 <= t0)
          problems.add(value_problem(p, "end_time", "must be later than the start time " + value_str(Value{t0}) + " s"));
        if (rate < 2 * excitation->max_frequency())
          problems.add(value_problem(p, "sample_rate",
                                     "cannot resolve the excitation: it contains " + value_str(Value{excitation->max_frequency()}) +
                                         " Hz and needs sample_rate >= 2 × that (Nyquist); 50 × is the default",
                                     ErrorCategory::kPhysics));
        if ((t1 - t0) * rate > 5e7)
          problems.add(value_problem(p, "end_time", "asks for " + value_str(Value{(t1 - t0) * rate}) +
                                                        " samples; at most 5e7 (lower sample_rate or shorten the window)"));
        if (!problems.empty()) throw ConfigError(std::move(problems));
        return std::make_unique<ExcitationTrace>(std::move(excitation), e.type(), t0, t1, rate);
      }));
}

}  // namespace vibroheap
