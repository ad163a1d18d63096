// synthetic_profiler — what a laser profiler would record above a heap relaxing under the NDT law:
// the continuum profile, plus grain-scale surface texture carried by the surface grains at
// v_t0(S) = (c₀ v_vib/μ²) S/(1 − (S/μ)²) (3.10), plus measurement noise; saved as /profiles/h and
// as a lab profile CSV (docs/profile-csv.md). It makes the sample that fit_lab_data ships, and
// lets a user test the analysis and fitting pipeline against known c and c₀.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "ndt.hpp"
#include "vibroheap/continuum/initial_profile.hpp"
#include "vibroheap/continuum/setup.hpp"
#include "vibroheap/continuum/solver.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/io/paths.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class SyntheticProfiler final : public Study {
 public:
  SyntheticProfiler(const ParameterSet& p, std::unique_ptr<Excitation> excitation, std::unique_ptr<InitialProfile> initial)
      : p_(p), excitation_(std::move(excitation)), initial_(std::move(initial)) {}

  void run(RunContext& ctx) override {
    const double c = p_.real("efficiency"), c0 = p_.real("surface_efficiency"), mu = p_.real("friction");
    const TransportOperator<Ndt> ndt(Ndt{c, mu}, 1e-3);
    const ContinuumSetup s = continuum_grid(p_);
    ContinuumSolver solver(s, ndt, *excitation_);
    const std::vector<double>& r = solver.centres();
    std::vector<double> h(r.size());
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = initial_->height(r[i], {s.radius, s.edge_height});

    // Grain texture: random-phase modes with wavelengths between one and four grain diameters,
    // frozen into the surface grains, whose positions ξ follow dξ/dt = v_t0 (semi-Lagrangian).
    std::mt19937_64 rng(ctx.seed);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const double d = p_.si("grain_diameter"), roughness = p_.si("roughness");
    const int modes = 24;
    std::vector<double> k(modes), phase(modes);
    for (int m = 0; m < modes; ++m) {
      k[m] = 2 * kPi / (d * (1 + 3 * uniform(rng)));
      phase[m] = 2 * kPi * uniform(rng);
    }
    const double amplitude = roughness * std::sqrt(2.0 / modes);  // RMS = roughness
    auto texture = [&](double xi) {
      double z = 0;
      for (int m = 0; m < modes; ++m) z += amplitude * std::sin(k[m] * xi + phase[m]);
      return z;
    };
    std::vector<double> xi = r, next(r.size());
    const double v_vib = excitation_->vibration_velocity(0.0), dt = p_.real("frame_interval");
    const double noise = p_.si("noise");
    ProfileSequence seq{.geometry = s.geometry, .r = r, .times = {}, .h = {}};
    const auto frames = static_cast<int>(std::lround(p_.real("duration") / dt));
    ctx.progress.start("synthetic_profiler", double(frames));
    double t = 0;
    std::vector<double> measured(r.size());
    for (int f = 0; f <= frames; ++f) {
      if (f > 0) {
        // Carry the grains over one frame with the surface velocity of the profile at its start.
        for (std::size_t i = 0; i < r.size(); ++i) {
          const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == r.size() ? i : i + 1;
          const double slope = std::abs(h[b] - h[a]) / (r[b] - r[a]), sr = std::min(slope / mu, 0.999);
          const double v = c0 * v_vib / (mu * mu) * slope / (1 - sr * sr);
          const double from = std::max(r[i] - v * dt, 0.0);  // the grain now at r[i] was at `from`
          const auto j = static_cast<std::size_t>(std::min<double>(std::max(0.0, (from - r.front()) / (r[1] - r[0])), double(r.size() - 2)));
          const double w = std::clamp((from - r[j]) / (r[j + 1] - r[j]), 0.0, 1.0);
          next[i] = (1 - w) * xi[j] + w * xi[j + 1];
        }
        std::swap(xi, next);
        solver.advance(h, t, f * dt);
      }
      for (std::size_t i = 0; i < r.size(); ++i) measured[i] = std::max(0.0, h[i] + texture(xi[i]) + noise * gauss(rng));
      seq.add_frame(f * dt, measured);
      ctx.progress.update(double(f));
    }
    ctx.progress.finish();
    ctx.out.set_attribute("/profiles", "truth",
                          "{\"efficiency\": " + value_str(Value{c}) + ", \"surface_efficiency\": " + value_str(Value{c0}) +
                              ", \"friction\": " + value_str(Value{mu}) + ", \"vibration_velocity\": " + value_str(Value{v_vib}) + "}");
    if (p_.has("csv")) {
      // Laser-profiler precision: micrometres, in mm, wide form.
      std::string out = "# synthetic laser-profiler data made by vibroheap's synthetic_profiler study\n# geometry: " +
                        geometry_name(s.geometry) + "\n# units: time=s, r=mm, h=mm\ntime";
      char cell[32];
      for (double x : r) {
        std::snprintf(cell, sizeof cell, ",%.2f", x * 1e3);
        out += cell;
      }
      out += "\n";
      for (std::size_t f = 0; f < seq.frames(); ++f) {
        std::snprintf(cell, sizeof cell, "%.2f", seq.times[f]);
        out += cell;
        for (double x : seq.frame(f)) {
          std::snprintf(cell, sizeof cell, ",%.3f", x * 1e3);
          out += cell;
        }
        out += "\n";
      }
      // Under --out like every output: a study file names the CSV, never where outside it goes.
      const std::string path = output_path(ctx.out_dir, p_.text("csv"), "csv").string();
      write_file_atomically(path, out);
      std::printf("wrote %s (%zu frames × %zu samples)\n", path.c_str(), seq.frames(), r.size());
    }
    ctx.publish_profiles("h", std::move(seq));
  }

 private:
  ParameterSet p_;
  std::unique_ptr<Excitation> excitation_;
  std::unique_ptr<InitialProfile> initial_;
};

}  // namespace

VIBROHEAP_PLUGIN(study, synthetic_profiler) {
  Schema s = study_schema();
  s.plugin("excitation", PluginKind::kExcitation, "the vibration (constant v_vib after t = 0)").default_plugin = "sinusoidal";
  s.plugin("initial", PluginKind::kInitialProfile, "initial heap").default_plugin = "power_law";
  s.real("efficiency", "1", "c of the NDT law that relaxes the heap").defaults(0.068).greater_than(0);
  s.real("surface_efficiency", "1", "c₀ of the surface grains' velocity (3.10)").defaults(0.11).greater_than(0);
  s.real("friction", "1", "μ").defaults(0.45).greater_than(0);
  add_continuum_grid(s, {.radius = 40.0, .cell_size = 0.1, .edge_height = 1.0, .rtol = 1e-7});  // dr: the profiler's resolution
  s.real("frame_interval", "s", "the profiler's frame interval").defaults(0.02).greater_than(0);
  s.real("duration", "s", "recording time from t = 0").defaults(3.0).greater_than(0);
  s.real("grain_diameter", "mm", "d: sets the texture's wavelengths (d to 4d)").defaults(0.5).greater_than(0);
  s.real("roughness", "mm", "RMS height of the grain texture").defaults(0.05).at_least(0);
  s.real("noise", "mm", "RMS measurement noise per sample and frame").defaults(0.005).at_least(0);
  s.text("csv", "also write the profiles as a lab CSV of this name in the output directory (--out)").unset_by_default();
  registry.add<Study>(
      PluginInfo{.name = "synthetic_profiler",
                 .summary = "emulate a laser profiler over an NDT relaxation: profiles with advected grain texture and noise",
                 .doc = "h_measured(r, t) = h_NDT(r, t) + texture(ξ(r, t)) + noise, ξ the grains' positions carried at v_t0 (3.10).\n"
                        "Known c, c₀ and μ (stored in /profiles attribute `truth`) to test the analysis and fits against;\n"
                        "optionally exports the wide-form lab CSV.",
                 .source_file = __FILE__,
                 .parameters = std::move(s),
                 .check = check_continuum_grid},
      Factory<Study>([](const ParameterSet& p, const PluginContext& ctx) {
        // The CSV lands in --out under this name (docs/errors.md, "Security"): refused before the run.
        if (p.has("csv"))
          if (const std::string problem = output_name_problem(p.text("csv")); !problem.empty()) {
            Diagnostics problems;
            problems.add(value_problem(p, "csv", "csv = \"" + p.text("csv") + "\" " + problem + "; it names a file in the output directory "
                                                 "(--out), e.g. csv = \"sample_profiles.csv\""));
            throw ConfigError(problems);
          }
        return std::make_unique<SyntheticProfiler>(p, ctx.registry.create<Excitation>(p.plugin("excitation"), ctx.seed),
                                                   ctx.registry.create<InitialProfile>(p.plugin("initial"), ctx.seed));
      }));
}

}  // namespace vibroheap
