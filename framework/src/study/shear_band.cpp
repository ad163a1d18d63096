// The shear-band stage (thesis §5.3, §6.1); what each step does is in study/shear_band.hpp.
#include "vibroheap/study/shear_band.hpp"

#include <cmath>
#include <cstdio>
#include <optional>
#include <variant>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/core/units.hpp"
#include "vibroheap/fitting/fitting_model.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

const char* const kWho = "the shear-band stage";

// A fitting model's parameters as a study file would give them, with the study's derived values
// (v_vib of its excitation) linked in as for the study's own [[fits]].
ParameterSet model_parameters(const std::string& toml, const std::vector<DerivedValue>& derived, const Registry& registry) {
  const StudyFile f = parse_study_text(toml, "shear-band stage");
  Diagnostics problems;
  ParameterSet p = resolve_plugin(f.root, PluginKind::kFittingModel, "shear_band", registry, problems);
  if (problems.empty()) link_derived_values(p, derived, registry, problems);
  if (!problems.empty()) throw ConfigError(std::move(problems));
  return p;
}

double vibration_velocity(const std::vector<DerivedValue>& derived) {
  for (const DerivedValue& v : derived)
    if (v.name == "vibration_velocity")
      if (const auto* x = std::get_if<double>(&v.value))
        if (const auto factor = unit_si_factor(v.unit)) return *x * *factor;
  return std::nan("");
}

// A number for a legend or a message: `digits` significant digits.
std::string shown(double x, int digits = 3) {
  char s[32];
  std::snprintf(s, sizeof s, "%.*g", digits, x);
  return s;
}

// One fit of the stage: the fitted result, or why there is none (too few points, a data problem).
struct StageFit {
  std::optional<FitResult> result;
  std::string not_fitted;
  double value(std::size_t k) const { return result ? result->value[k] : std::nan(""); }
  double sigma(std::size_t k) const { return result ? result->stddev[k] : std::nan(""); }
};

StageFit stage_fit(const std::string& toml, const DataTable& table, const std::vector<DerivedValue>& derived,
                   const Registry& registry, OutputFile& out, std::vector<SummaryEntry>& summary) {
  StageFit f;
  const std::size_t points = table.columns.empty() ? 0 : table.columns.begin()->second.size();
  if (points < 3) {
    f.not_fitted = std::to_string(points) + " points (at least 3 are needed)";
    return f;
  }
  std::vector<Figure> generic;  // the stage draws its own figures of these fits
  try {
    f.result = run_fits({model_parameters(toml, derived, registry)}, FitData{&table}, "shear_band", registry, out, generic, &summary).at(0);
  } catch (const ConfigError& e) {
    f.not_fitted = e.what();
  }
  return f;
}

void set_thesis(std::vector<SummaryEntry>& summary, const std::string& name, double thesis, const std::string& description) {
  for (SummaryEntry& e : summary)
    if (e.name == name) {
      e.thesis = thesis;
      e.description = description;
    }
}

}  // namespace

ExponentialProfileEstimate fit_exponential_profile(const std::vector<double>& depth, const std::vector<double>& velocity,
                                                   double height, double grain_diameter, const Registry& registry) {
  ExponentialProfileEstimate e;
  e.surface_velocity = e.surface_velocity_sigma = e.thickness = e.thickness_sigma = std::nan("");
  if (!(height > 5 * grain_diameter)) {
    e.no_estimate = "layer thinner than 5 d";
    return e;
  }
  DataTable t;
  t.units = {{"depth", "m"}, {"velocity", "m/s"}};
  for (std::size_t b = 0; b < depth.size() && b < velocity.size(); ++b) {
    if (!std::isfinite(velocity[b]) || depth[b] > 0.5 * height) continue;
    t.columns["depth"].push_back(depth[b]);
    t.columns["velocity"].push_back(velocity[b]);
    ++e.points;
  }
  if (e.points < 3) {
    e.no_estimate = "fewer than 3 depth bins with grains in the upper half";
    return e;
  }
  try {
    const ParameterSet p = model_parameters("type = \"exponential_profile\"\nheight = " + exact_number_str(height * 1e3) +
                                                "\ngrain_diameter = " + exact_number_str(grain_diameter * 1e3) + "\n",
                                            {}, registry);
    const FitResult r = registry.create<FittingModel>(p, 1)->fit(FitData{&t});
    check_fit_result(r);
    if (!(r.value[0] > 0 && r.value[1] > 0)) {
      e.no_estimate = "the fit gave v_t0 or h_s <= 0 (no decay with depth)";
      return e;
    }
    // The model's parameters are in mm/s and mm.
    e.surface_velocity = r.value[0] * 1e-3;
    e.surface_velocity_sigma = r.stddev[0] * 1e-3;
    e.thickness = r.value[1] * 1e-3;
    e.thickness_sigma = r.stddev[1] * 1e-3;
  } catch (const Error& err) {
    if (err.category() == interrupt_category()) throw;  // Ctrl-C stops the stage, it is no failed fit
    e.no_estimate = std::string("the fit failed: ") + err.what();
  }
  return e;
}

void run_shear_band(const DataTable& analysis, const DepthProfiles& depth, const ShearBandOptions& options,
                    const std::vector<DerivedValue>& derived, const Registry& registry, OutputFile& out,
                    std::vector<Figure>& figures, std::vector<SummaryEntry>& summary) {
  const auto& slope = analysis.column("slope", kWho);
  const auto& height = analysis.column("height", kWho);
  const auto& mean_velocity = analysis.column("mean_velocity", kWho);
  const auto& position = analysis.column("position", kWho);
  const auto& bin_start = analysis.column("bin_start", kWho);
  const auto& bin_length = analysis.column("bin_length", kWho);
  const std::size_t np = depth.positions.size(), nz = depth.depth.size(), rows = slope.size();
  const std::string g = "/analysis/shear_band";
  if (np == 0 || rows % np != 0) {
    std::printf("shear band: not measured (the analysis has %zu rows for %zu depth-profile positions)\n", rows, np);
    return;
  }
  const std::size_t nb = rows / np;
  for (std::size_t p = 0; p < np; ++p)
    if (std::fabs(position[p * nb] - depth.positions[p]) > 1e-9) {
      std::string at;
      for (double r : depth.positions) at += (at.empty() ? "" : ", ") + shown(r * 1e3);
      std::printf("shear band: not measured (the analysis positions are not the depth profiles' %s mm; analyse at those: "
                  "`--positions` of vibroheap analyze, or leave a study's analysis positions unset)\n", at.c_str());
      out.set_attribute(g, "not_measured", std::string("the analysis positions differ from the depth profiles' positions"));
      return;
    }

  // Step 1: (5.5) on each position and time bin.
  std::vector<double> v0(rows), v0_sigma(rows), hs(rows), hs_sigma(rows), ratio(rows), ratio_sigma(rows), points(rows);
  std::vector<std::vector<double>> mean_v(np), mean_phi(np);  // [bin × depth] per position
  std::int64_t thin = 0, sparse = 0, failed = 0, estimates = 0;
  std::string first_failure;
  for (std::size_t p = 0; p < np; ++p) {
    mean_v[p].assign(nb * nz, std::nan(""));
    mean_phi[p].assign(nb * nz, std::nan(""));
    for (std::size_t k = 0; k < nb; ++k) {
      const std::size_t i = p * nb + k;
      const DepthProfiles::Mean m = depth.mean(p, bin_start[i], bin_start[i] + bin_length[i]);
      std::copy(m.velocity.begin(), m.velocity.end(), mean_v[p].begin() + k * nz);
      std::copy(m.packing_fraction.begin(), m.packing_fraction.end(), mean_phi[p].begin() + k * nz);
      ExponentialProfileEstimate e;
      if (m.frames == 0 || !std::isfinite(height[i])) {
        e = ExponentialProfileEstimate{std::nan(""), std::nan(""), std::nan(""), std::nan(""), 0, "no frames or height"};
      } else {
        e = fit_exponential_profile(depth.depth, m.velocity, height[i], depth.grain_diameter, registry);
      }
      v0[i] = e.surface_velocity;
      v0_sigma[i] = e.surface_velocity_sigma;
      hs[i] = e.thickness;
      hs_sigma[i] = e.thickness_sigma;
      ratio[i] = e.thickness / height[i];
      ratio_sigma[i] = e.thickness_sigma / height[i];
      points[i] = e.points;
      if (e.no_estimate.empty()) {
        ++estimates;
      } else if (e.no_estimate.rfind("layer thinner", 0) == 0 || e.no_estimate.rfind("no frames", 0) == 0) {
        ++thin;
      } else if (e.no_estimate.rfind("fewer than", 0) == 0) {
        ++sparse;
      } else {
        ++failed;
        if (first_failure.empty()) first_failure = e.no_estimate;
      }
    }
  }
  const std::vector<std::size_t> shape{np, nb};
  out.write(g + "/positions", std::span<const double>(depth.positions), "m");
  out.write(g + "/depth", std::span<const double>(depth.depth), "m");
  out.write(g + "/slope", std::span<const double>(slope), "1", shape);
  out.write(g + "/height", std::span<const double>(height), "m", shape);
  out.write(g + "/surface_velocity", std::span<const double>(v0), "m/s", shape);
  out.write(g + "/surface_velocity_sigma", std::span<const double>(v0_sigma), "m/s", shape);
  out.write(g + "/thickness", std::span<const double>(hs), "m", shape);
  out.write(g + "/thickness_sigma", std::span<const double>(hs_sigma), "m", shape);
  out.write(g + "/ratio", std::span<const double>(ratio), "1", shape);
  out.write(g + "/ratio_sigma", std::span<const double>(ratio_sigma), "1", shape);
  out.write(g + "/points", std::span<const double>(points), "1", shape);
  for (std::size_t p = 0; p < np; ++p) {
    out.write(g + "/velocity_profile/position_" + std::to_string(p), std::span<const double>(mean_v[p]), "m/s", {nb, nz});
    out.write(g + "/packing_fraction_profile/position_" + std::to_string(p), std::span<const double>(mean_phi[p]), "1", {nb, nz});
  }
  out.set_attribute(g, "layout", std::string("[position, bin]: the profile analysis's positions and time bins"));
  out.set_attribute(g, "time_averaging", std::string("depth-profile frames with bin_start < t <= bin_start + bin_length, equally weighted"));
  out.set_attribute(g, "rules", std::string("(5.5) on z' <= h/2 where h > 5 d, at least 3 depth bins (thesis 5.3.1)"));
  out.set_attribute(g, "estimates", estimates);
  out.set_attribute(g, "no_estimate_thin_layer", thin);
  out.set_attribute(g, "no_estimate_too_few_points", sparse);
  out.set_attribute(g, "no_estimate_fit_failed", failed);
  for (const char* n : {"estimates", "no_estimate_thin_layer", "no_estimate_too_few_points", "no_estimate_fit_failed"})
    out.set_attribute(g, std::string(n) + ".unit", std::string("1"));
  std::printf("shear band: (5.5) fitted in %lld of %zu bins; no estimate: %lld thinner than 5 d, %lld with fewer than 3 points "
              "in the upper half, %lld failed fits%s%s\n",
              static_cast<long long>(estimates), rows, static_cast<long long>(thin), static_cast<long long>(sparse),
              static_cast<long long>(failed), first_failure.empty() ? "" : " (first: ", first_failure.empty() ? "" : (first_failure + ")").c_str());

  // The scaled collapse (figs 5.6, 5.7(b)): every depth bin of every estimate, per position.
  for (std::size_t p = 0; p < np; ++p) {
    std::vector<double> zs, vs, phis;
    for (std::size_t k = 0; k < nb; ++k) {
      const std::size_t i = p * nb + k;
      if (!std::isfinite(hs[i])) continue;
      for (std::size_t b = 0; b < nz; ++b) {
        const double v = mean_v[p][k * nz + b], phi = mean_phi[p][k * nz + b];
        if (depth.depth[b] > height[i] || !std::isfinite(v) || !std::isfinite(phi)) continue;
        zs.push_back(depth.depth[b] / hs[i]);
        vs.push_back(v / v0[i]);
        phis.push_back(phi);
      }
    }
    const std::string s = g + "/scaled/position_" + std::to_string(p);
    out.write(s + "/depth", std::span<const double>(zs), "1");
    out.write(s + "/velocity", std::span<const double>(vs), "1");
    out.write(s + "/packing_fraction", std::span<const double>(phis), "1");
  }
  std::vector<double> unit_x, unit_y;
  for (int k = 0; k <= 60; ++k) {
    unit_x.push_back(0.1 * k);
    unit_y.push_back(std::exp(-0.1 * k));
  }
  out.write(g + "/scaled/exponential/x", std::span<const double>(unit_x), "1");
  out.write(g + "/scaled/exponential/y", std::span<const double>(unit_y), "1");

  // Steps 2–5: tables of the bins with an estimate (and |∇h| < μ where the law diverges at μ).
  const double mu = options.friction;
  DataTable ratio_table, surface_table, mean_table;
  ratio_table.units = {{"slope", "1"}, {"shear_band_ratio", "1"}};
  surface_table.units = {{"slope", "1"}, {"surface_velocity", "m/s"}};
  mean_table.units = {{"slope", "1"}, {"mean_velocity", "m/s"}};
  std::int64_t above_mu = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    if (std::isfinite(ratio[i]) && std::isfinite(slope[i])) {
      ratio_table.columns["slope"].push_back(slope[i]);
      ratio_table.columns["shear_band_ratio"].push_back(ratio[i]);
    }
    if (!std::isfinite(slope[i])) continue;
    const bool below = slope[i] < mu;
    if (!below && (std::isfinite(v0[i]) || std::isfinite(mean_velocity[i]))) ++above_mu;
    if (below && std::isfinite(v0[i])) {
      surface_table.columns["slope"].push_back(slope[i]);
      surface_table.columns["surface_velocity"].push_back(v0[i]);
    }
    if (below && std::isfinite(mean_velocity[i]) && slope[i] > 0) {
      mean_table.columns["slope"].push_back(slope[i]);
      mean_table.columns["mean_velocity"].push_back(mean_velocity[i]);
    }
  }
  out.set_attribute(g, "bins_at_or_above_friction", above_mu);
  out.set_attribute(g, "bins_at_or_above_friction.unit", std::string("1"));
  out.set_attribute(g, "friction", mu);
  const std::string m = exact_number_str(mu);
  const StageFit a = stage_fit("type = \"shear_band_ratio\"\n", ratio_table, derived, registry, out, summary);
  const StageFit c0 = stage_fit("type = \"ndt_surface\"\nfriction = " + m + "\n", surface_table, derived, registry, out, summary);
  const StageFit c = stage_fit("type = \"ndt\"\nfriction = " + m + "\n", mean_table, derived, registry, out, summary);
  StageFit chi;
  if (a.result)
    chi = stage_fit("type = \"ndt_shear_band\"\nfriction = " + m + "\nshear_band = " + exact_number_str(a.value(0)) +
                        "\nfix_shear_band = true\nfix_surface_efficiency = false\n",
                    mean_table, derived, registry, out, summary);
  else
    chi.not_fitted = "a of (5.6) was not measured";
  const std::pair<const char*, const StageFit*> stage[] = {
      {"shear_band_ratio", &a}, {"ndt_surface", &c0}, {"ndt", &c}, {"ndt_shear_band", &chi}};
  for (const auto& [name, fit] : stage)
    if (!fit->result) {
      std::printf("shear band: %s not fitted: %s\n", name, fit->not_fitted.c_str());
      out.set_attribute("/fits/shear_band", std::string("not_fitted.") + name, fit->not_fitted);
    }
  set_thesis(summary, "fits/shear_band/shear_band_ratio/shear_band", 2.2, "a of h_s/h = a|∇h| (5.6) from the (5.5) fits (thesis fig 5.10: 2.2)");
  set_thesis(summary, "fits/shear_band/ndt_surface/surface_efficiency", 0.12,
             "c₀ of (3.10) from the (5.5) surface velocities, μ = " + shown(mu) + " fixed (thesis fig 5.8: 0.12)");
  set_thesis(summary, "fits/shear_band/ndt/efficiency", 0.053, "c of the NDT law (3.8), μ = " + shown(mu) + " fixed (thesis fig 5.2: 0.053)");
  set_thesis(summary, "fits/shear_band/ndt_shear_band/surface_efficiency", std::nan(""),
             "c₀ of χ-NDT (6.1) fitted to v̄(|∇h|) with the measured a and μ = " + shown(mu) + " fixed");

  // Step 6: (3.12) c₀ ≈ 2c, and what (6.4) predicts with the measured a: c₀/c = 1/χ(μ).
  if (c0.result && c.result) {
    const double q = c0.value(0) / c.value(0);
    const double q_sigma = q * std::hypot(c0.sigma(0) / c0.value(0), c.sigma(0) / c.value(0));
    out.set_attribute(g, "c0_over_c", q, "1");
    out.set_attribute(g, "c0_over_c_sigma", q_sigma, "1");
    summary.push_back({"shear_band/c0_over_c", q, q_sigma, "1", 2.0, "c₀/c: (3.12) says ≈ 2 (thesis DEM: 0.12/0.053 = 2.3)"});
  }
  if (a.result) {
    const double am = a.value(0) * mu, inverse_chi = 1 / (am * (1 - std::exp(-1 / am)));
    out.set_attribute(g, "inverse_chi_at_friction", inverse_chi, "1");
    summary.push_back({"shear_band/inverse_chi_at_friction", inverse_chi, std::nan(""), "1", 1.98,
                       "1/χ(μ) of (6.2) with the measured a: the c₀/c that (6.4)–(6.5) predict (thesis a = 2.2, μ = 0.29: 1.98)"});
  }

  // Reference curves of the thesis's values, for the figures.
  const double v_vib = vibration_velocity(derived);
  std::vector<double> sx, thesis_ratio, thesis_surface;
  for (int k = 1; k <= 80; ++k) {
    const double s = (k / 80.0) * (std::isfinite(mu) ? 0.97 * mu : 0.3);
    sx.push_back(s);
    thesis_ratio.push_back(2.2 * s);
    // (3.10) with the thesis's c₀ = 0.12
    thesis_surface.push_back(0.12 * v_vib / (mu * mu) * s / (1 - (s / mu) * (s / mu)));
  }
  out.write(g + "/thesis/slope", std::span<const double>(sx), "1");
  out.write(g + "/thesis/ratio", std::span<const double>(thesis_ratio), "1");
  if (std::isfinite(v_vib)) out.write(g + "/thesis/surface_velocity", std::span<const double>(thesis_surface), "m/s");

  // Figures of §5.3 (5.5–5.10) and the χ-NDT fit.
  auto where = [&](std::size_t p) { return "r = " + shown(depth.positions[p] * 1e3) + " mm"; };
  auto pm = [](double v, double s, double scale = 1, int digits = 2) {
    return shown(v * scale, digits + 1) + " ± " + shown(s * scale, digits);
  };
  const std::string F = "/fits/shear_band/";
  {
    const std::size_t p = np / 2;
    Figure f{.name = "shear_band_profiles", .title = "Velocity profiles v_t(z′) at " + where(p) + " (thesis fig 5.5)"};
    Panel all{.xlabel = "", .ylabel = "v_t [mm/s]"}, semilog{.xlabel = "z′ [mm]", .ylabel = "v_t [mm/s]", .logy = true};
    std::vector<std::size_t> with;
    for (std::size_t k = 0; k < nb; ++k)
      if (std::isfinite(hs[p * nb + k])) with.push_back(k);
    const std::string prof = g + "/velocity_profile/position_" + std::to_string(p);
    for (std::size_t j = 0; j < with.size(); j += std::max<std::size_t>(1, with.size() / 5)) {
      const std::size_t k = with[j], i = p * nb + k;
      all.series.push_back({.x = g + "/depth", .y = prof, .label = "t = " + shown(bin_start[i] + 0.5 * bin_length[i], 2) + " s",
                            .row = int(k), .x_scale = 1e3, .y_scale = 1e3});
    }
    if (!with.empty()) {
      // The inset: the first bin with an estimate in semi-log, with its (5.5) fit.
      const std::size_t k = with.front(), i = p * nb + k;
      std::vector<double> fx, fy;
      for (std::size_t b = 0; b < nz; ++b)
        if (depth.depth[b] <= 0.5 * height[i]) {
          fx.push_back(depth.depth[b]);
          fy.push_back(v0[i] * std::exp(-depth.depth[b] / hs[i]));
        }
      out.write(g + "/example/depth", std::span<const double>(fx), "m");
      out.write(g + "/example/velocity", std::span<const double>(fy), "m/s");
      semilog.series.push_back({.x = g + "/depth", .y = prof, .label = "t = " + shown(bin_start[i] + 0.5 * bin_length[i], 2) + " s",
                                .row = int(k), .x_scale = 1e3, .y_scale = 1e3, .style = "points"});
      semilog.series.push_back({.x = g + "/example/depth", .y = g + "/example/velocity",
                                .label = "(5.5) on z′ ≤ h/2: v_t0 = " + pm(v0[i], v0_sigma[i], 1e3) + " mm/s, h_s = " +
                                         pm(hs[i], hs_sigma[i], 1e3) + " mm",
                                .x_scale = 1e3, .y_scale = 1e3, .color = "black"});
      f.panels = {all, semilog};
      f.share_x = true;
      figures.push_back(f);
    }
  }
  Figure collapse{.name = "shear_band_collapse", .title = "Scaled velocity profiles (thesis fig 5.6)"};
  Panel linear_collapse{.xlabel = "", .ylabel = "v_t / v_t0"}, log_collapse{.xlabel = "z′ / h_s", .ylabel = "v_t / v_t0", .logy = true};
  Figure packing{.name = "shear_band_packing", .title = "Packing fraction against scaled depth (thesis fig 5.7(b))",
                 .panels = {Panel{.xlabel = "z′ / h_s", .ylabel = "φ"}}};
  Figure surface{.name = "shear_band_surface_velocity", .title = "Surface velocity of the (5.5) fits against slope (thesis fig 5.8)",
                 .panels = {Panel{.xlabel = "|∇h|", .ylabel = "v_t0 [mm/s]"}}};
  Figure thickness{.name = "shear_band_thickness", .title = "Shear-band thickness against slope (thesis fig 5.9)",
                   .panels = {Panel{.xlabel = "|∇h|", .ylabel = "h_s [mm]"}}};
  Figure ratio_fig{.name = "shear_band_ratio", .title = "h_s/h against slope (thesis fig 5.10, (5.6))",
                   .panels = {Panel{.xlabel = "|∇h|", .ylabel = "h_s / h"}}};
  for (std::size_t p = 0; p < np; ++p) {
    const std::string s = g + "/scaled/position_" + std::to_string(p);
    linear_collapse.series.push_back({.x = s + "/depth", .y = s + "/velocity", .label = where(p), .style = "points"});
    log_collapse.series.push_back({.x = s + "/depth", .y = s + "/velocity", .label = where(p), .style = "points"});
    packing.panels[0].series.push_back({.x = s + "/depth", .y = s + "/packing_fraction", .label = where(p), .style = "points"});
    surface.panels[0].series.push_back({.x = g + "/slope", .y = g + "/surface_velocity", .label = where(p), .row = int(p),
                                        .y_scale = 1e3, .style = "errorbar", .yerr = g + "/surface_velocity_sigma"});
    thickness.panels[0].series.push_back({.x = g + "/slope", .y = g + "/thickness", .label = where(p), .row = int(p), .y_scale = 1e3,
                                          .style = "errorbar", .yerr = g + "/thickness_sigma"});
    ratio_fig.panels[0].series.push_back({.x = g + "/slope", .y = g + "/ratio", .label = where(p), .row = int(p),
                                          .style = "errorbar", .yerr = g + "/ratio_sigma"});
  }
  for (Panel* panel : {&linear_collapse, &log_collapse})
    panel->series.push_back({.x = g + "/scaled/exponential/x", .y = g + "/scaled/exponential/y", .label = "exp(−z′/h_s) (5.5)",
                             .color = "black"});
  collapse.panels = {linear_collapse, log_collapse};
  collapse.share_x = true;
  if (c0.result)
    surface.panels[0].series.push_back({.x = F + "ndt_surface/curve_x", .y = F + "ndt_surface/curve_y",
                                        .label = "(3.10): c₀ = " + pm(c0.value(0), c0.sigma(0)) + ", μ = " + shown(mu) + " fixed",
                                        .y_scale = 1e3, .color = "black"});
  if (std::isfinite(v_vib))
    surface.panels[0].series.push_back({.x = g + "/thesis/slope", .y = g + "/thesis/surface_velocity", .label = "thesis: c₀ = 0.12",
                                        .y_scale = 1e3, .style = "dashed", .color = "red"});
  if (a.result)
    ratio_fig.panels[0].series.push_back({.x = F + "shear_band_ratio/curve_x", .y = F + "shear_band_ratio/curve_y",
                                          .label = "(5.6): a = " + pm(a.value(0), a.sigma(0)), .color = "black"});
  ratio_fig.panels[0].series.push_back({.x = g + "/thesis/slope", .y = g + "/thesis/ratio", .label = "thesis: a = 2.2",
                                        .style = "dashed", .color = "red"});
  Figure chi_fig{.name = "shear_band_mean_velocity", .title = "Depth-averaged velocity: NDT (3.8) and χ-NDT (6.1) with the measured a",
                 .panels = {Panel{.xlabel = "|∇h|", .ylabel = "v̄ [mm/s]"}}};
  if (c.result) {
    chi_fig.panels[0].series.push_back({.x = F + "ndt/x", .y = F + "ndt/y", .label = "DEM (|∇h| < μ)", .y_scale = 1e3, .style = "points"});
    chi_fig.panels[0].series.push_back({.x = F + "ndt/curve_x", .y = F + "ndt/curve_y",
                                        .label = "NDT (3.8): c = " + pm(c.value(0), c.sigma(0), 1, 2) + ", μ = " + shown(mu) + " fixed",
                                        .y_scale = 1e3, .color = "black"});
  }
  if (chi.result)
    chi_fig.panels[0].series.push_back({.x = F + "ndt_shear_band/curve_x", .y = F + "ndt_shear_band/curve_y",
                                        .label = "χ-NDT (6.1): c₀ = " + pm(chi.value(1), chi.sigma(1)) + ", a = " + shown(a.value(0)) + " (5.6)",
                                        .y_scale = 1e3, .style = "dashed", .color = "blue"});
  if (estimates > 0) {
    figures.push_back(collapse);
    figures.push_back(packing);
    figures.push_back(surface);
    figures.push_back(thickness);
    figures.push_back(ratio_fig);
  }
  if (c.result) figures.push_back(chi_fig);
}

}  // namespace vibroheap
