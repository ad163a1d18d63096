// _vibroheap — the C++ side of `import vibroheap` (python/vibroheap/__init__.py is the API users
// see; docs/python.md). It binds the framework's own entry points, the same ones the command line
// calls, so that a number from Python is the CLI's number: the registry and its descriptions, study
// files (load, --set, validate, run), run files (datasets as numpy arrays that keep the C++ buffer,
// without a copy), the analysis of profile arrays and the fits of tables.
//
// Long work releases the GIL. A run installs vibroheap's SIGINT/SIGTERM handlers for its duration
// (Ctrl-C in a notebook then stops it as on the command line: partial files removed, a DEM
// checkpoint kept) and restores Python's afterwards; the interruption reaches Python as
// KeyboardInterrupt. Errors reach Python as the classes of vibroheap.errors, by exit code.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <optional>
#include <span>
#include <filesystem>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "vibroheap/analysis/analysis.hpp"
#include "vibroheap/analysis/data_table.hpp"
#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/continuum/transport_law.hpp"
#include "vibroheap/core/error.hpp"
#include "vibroheap/core/progress.hpp"
#include "vibroheap/core/version.hpp"
#include "vibroheap/ensemble/runner.hpp"
#include "vibroheap/ensemble/sweep.hpp"
#include "vibroheap/fitting/fitting_model.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace py = pybind11;
using namespace vibroheap;

namespace {

// Never destroyed: it holds the Python laws' functions, which must not be released after the
// interpreter has finalised.
Registry& registry() {
  static Registry* const r = new Registry(make_registry());
  return *r;
}

// A C++ vector handed to numpy without a copy: the array's base owns the vector.
py::array_t<double> to_numpy(std::vector<double> values, std::vector<std::size_t> shape = {}) {
  if (shape.empty()) shape = {values.size()};
  auto* owned = new std::vector<double>(std::move(values));
  py::capsule base(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  std::vector<py::ssize_t> dims(shape.begin(), shape.end()), strides(shape.size());
  py::ssize_t stride = sizeof(double);
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = stride;
    stride *= dims[k];
  }
  return py::array_t<double>(dims, strides, owned->data(), base);
}

std::vector<double> from_numpy(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  return std::vector<double>(a.data(), a.data() + a.size());
}

// The study's Ctrl-C: vibroheap's handlers while C++ works, Python's before and after.
class InterruptScope {
 public:
  InterruptScope() {
    clear_interrupt();
    ::sigaction(SIGINT, nullptr, &saved_int_);
    ::sigaction(SIGTERM, nullptr, &saved_term_);
    install_interrupt_handlers();
  }
  ~InterruptScope() {
    ::sigaction(SIGINT, &saved_int_, nullptr);
    ::sigaction(SIGTERM, &saved_term_, nullptr);
    clear_interrupt();
  }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  struct sigaction saved_int_ {};
  struct sigaction saved_term_ {};
};

// A Python function (a progress callback, a transport law) that raised: unwinds the run, which
// removes its partial files, and is raised again as itself. Not a vibroheap::Error, so that no
// solver or fit takes it for an infeasible trial step.
struct CallbackFailed : std::exception {
  explicit CallbackFailed(py::error_already_set e) : python(std::move(e)) {}
  const char* what() const noexcept override { return python.what(); }
  py::error_already_set python;
};

ProgressObserver observer_for(const py::object& callback) {
  if (callback.is_none()) return {};
  return [callback](const ProgressReport& r) {
    py::gil_scoped_acquire gil;
    try {
      py::dict report;
      report["label"] = r.label;
      report["fraction"] = r.fraction;
      report["elapsed_seconds"] = r.elapsed_seconds;
      report["eta_seconds"] = r.eta_seconds;
      report["finished"] = r.finished;
      callback(report);
    } catch (py::error_already_set& e) {
      throw CallbackFailed(std::move(e));
    }
  };
}

// run_study as `run` and `resume` call it: vibroheap's signal handlers and no GIL while it works.
std::filesystem::path run_from_python(const StudyFile& file, RunOptions options, const py::object& progress) {
  options.progress = observer_for(progress);
  RunResult result;
  {
    const InterruptScope interrupts;
    py::gil_scoped_release release;
    result = run_study(file, registry(), options);
  }
  return result.data_file;
}

ParameterSet resolve_text(const std::string& toml, PluginKind kind, const std::string& what) {
  Diagnostics d;
  const ParameterSet p = resolve_plugin(parse_study_text(toml, what).root, kind, "", registry(), d);
  if (!d.empty()) throw ConfigError(d);
  return p;
}

py::dict table_dict(const DataTable& table) {
  py::dict columns, units;
  for (const auto& [name, values] : table.columns) columns[py::str(name)] = to_numpy(values);
  for (const auto& [name, unit] : table.units) units[py::str(name)] = unit;
  py::dict out;
  out["columns"] = columns;
  out["units"] = units;
  return out;
}

py::dict fit_dict(const FitResult& r) {
  const std::size_t n = r.names.size();
  py::dict d;
  d["model"] = r.model;
  d["names"] = r.names;
  d["units"] = r.units;
  d["value"] = to_numpy(r.value);
  d["stddev"] = to_numpy(r.stddev);
  d["fixed"] = std::vector<bool>(r.fixed.begin(), r.fixed.end());
  d["covariance"] = to_numpy(r.covariance, {n, n});
  d["correlation"] = to_numpy(r.correlation, {n, n});
  const std::pair<const char*, const std::vector<double>*> data[] = {
      {"x", &r.x}, {"y", &r.y}, {"fitted", &r.fitted}, {"residuals", &r.residuals}, {"curve_x", &r.curve_x}, {"curve_y", &r.curve_y}};
  for (const auto& [key, values] : data) d[key] = to_numpy(*values);
  d["x_name"] = r.x_name;
  d["y_name"] = r.y_name;
  d["x_unit"] = r.x_unit;
  d["y_unit"] = r.y_unit;
  d["cost"] = r.cost;
  d["residual_variance"] = r.residual_variance;
  d["iterations"] = r.iterations;
  d["termination"] = r.termination;
  d["solver_summary"] = r.summary;
  d["extras"] = r.extras;
  d["table"] = r.table();
  const FitStatistics s = fit_statistics(r);
  py::dict stats;
  stats["points"] = s.points;
  stats["free"] = s.free;
  stats["chi_square"] = s.chi_square;
  stats["reduced_chi_square"] = s.reduced_chi_square;
  stats["aic"] = s.aic;
  stats["bic"] = s.bic;
  stats["t95"] = s.t95;
  d["statistics"] = stats;
  return d;
}

// Errors by exit code (docs/errors.md) as vibroheap.errors' classes; an interruption as
// KeyboardInterrupt; a progress callback's own exception as itself.
void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (CallbackFailed& e) {
    e.python.restore();
  } catch (const Error& e) {
    const int code = static_cast<int>(e.category());
    if (e.category() == ErrorCategory::kInterrupted || e.category() == ErrorCategory::kTerminated) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
      return;
    }
    const py::object errors = py::module_::import("vibroheap.errors");
    const py::object type = errors.attr("error_class")(code);
    const py::object instance = type(std::string(e.what()));
    instance.attr("exit_code") = code;
    PyErr_SetObject(type.ptr(), instance.ptr());
  }
}

// --- transport laws written in Python --------------------------------------------------------

// A Python law's functions, released under the GIL whoever drops the last reference.
struct PythonLawCode {
  std::string name;
  py::object velocity;          // V(S, v_vib, **p), vectorised over S
  py::object slope_derivative;  // dV/dS(S, v_vib, **p), or None: central differences
  py::object depth_factor;      // D(h, **p), or None: h (depth-weighted) or 1
  bool depth_weighted = true;
  ~PythonLawCode() {
    py::gil_scoped_acquire gil;
    for (py::object* o : {&velocity, &slope_derivative, &depth_factor}) o->release().dec_ref();
  }
};

py::array_t<double> as_array(std::span<const double> v) { return py::array_t<double>(py::ssize_t(v.size()), v.data()); }

// f(x, *args, **params) of a Python function into `out` (the same length as x), under the GIL.
void call_python(const py::object& f, const std::string& law, const char* what, std::span<const double> x, py::tuple args,
                 const py::dict& params, std::span<double> out) {
  try {
    py::tuple all(args.size() + 1);
    all[0] = as_array(x);
    for (std::size_t k = 0; k < args.size(); ++k) all[k + 1] = args[k];
    const auto y = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(f(*all, **params));
    if (!y || std::size_t(y.size()) != x.size())
      throw Error(ErrorCategory::kRuntime, "transport law '" + law + "': its " + what + " returned " +
                                               (y ? std::to_string(y.size()) + " values" : std::string("no array of numbers")) + " for " +
                                               std::to_string(x.size()) + " inputs; return one number per input (numpy arithmetic does)");
    std::copy(y.data(), y.data() + y.size(), out.begin());
  } catch (py::error_already_set& e) {
    throw CallbackFailed(std::move(e));
  }
}

// The law with its parameters (SI, as keyword arguments): q = D(h)·V(S), continued linearly
// above S* = (1 − δ)S_c as every built-in law is. Derivatives: the user's dV/dS, or central
// differences (step 1e-6·max(S, 1e-3), one-sided below it) evaluated in the same call as V;
// dD/dh likewise. No parameter list: fits through it difference the law numerically.
class PythonLaw final : public TransportModel {
 public:
  PythonLaw(std::shared_ptr<const PythonLawCode> code, py::dict params, double critical, double margin)
      : code_(std::move(code)), params_(std::move(params)), critical_(critical), margin_(margin) {}
  ~PythonLaw() override {
    py::gil_scoped_acquire gil;
    params_.release().dec_ref();  // the dict goes under the GIL; the member is left empty
  }

  FaceStats fluxes(std::span<const double> left, std::span<const double> right, double spacing, double v_vib, std::span<double> q,
                   std::span<double> dq_dleft, std::span<double> dq_dright) const override {
    const std::size_t n = q.size();
    FaceStats stats;
    slope_.resize(n);
    mean_.resize(n);
    for (std::size_t f = 0; f < n; ++f) {
      slope_[f] = std::abs(right[f] - left[f]) / spacing;
      mean_[f] = std::max(0.5 * (left[f] + right[f]), 0.0);
    }
    const bool derivatives = !dq_dleft.empty();
    v_.resize(n);
    dv_.resize(n);
    d_.resize(n);
    dd_.resize(n);
    {
      py::gil_scoped_acquire gil;
      // Slopes beyond S* take the continuation: the law is evaluated at min(S, S*).
      clipped_.resize(n);
      const double s_star = std::isfinite(critical_) ? (1 - margin_) * critical_ : INFINITY;
      for (std::size_t f = 0; f < n; ++f) clipped_[f] = std::min(slope_[f], s_star);
      velocities(clipped_, v_vib, v_, dv_, derivatives || std::isfinite(critical_));
      depths(mean_, d_, dd_, derivatives);
      for (std::size_t f = 0; f < n; ++f)
        if (slope_[f] > s_star) {
          v_[f] += dv_[f] * (slope_[f] - s_star);
          ++stats.continued_faces;
        }
    }
    for (std::size_t f = 0; f < n; ++f) {
      const double g = right[f] - left[f], sign = g > 0 ? 1.0 : (g < 0 ? -1.0 : 0.0);
      if (std::isfinite(critical_)) stats.max_slope_ratio = std::max(stats.max_slope_ratio, slope_[f] / critical_);
      q[f] = -d_[f] * v_[f] * sign;
      if (derivatives) {
        const double diffusive = d_[f] * dv_[f] / spacing;
        const double dd = mean_[f] > 0 ? 0.5 * dd_[f] : 0.0;  // ∂h_f/∂left = ∂h_f/∂right = 1/2
        dq_dleft[f] = -dd * v_[f] * sign + diffusive;
        dq_dright[f] = -dd * v_[f] * sign - diffusive;
      }
    }
    return stats;
  }
  double flux(double h, double slope, double v_vib) const override { return depth_of(std::max(h, 0.0)) * velocity(slope, v_vib); }
  // V(S) with the continuation above S*, as fluxes() takes it.
  double velocity(double slope, double v_vib) const override {
    py::gil_scoped_acquire gil;
    std::vector<double> v(1), d(1);
    const double s_star = std::isfinite(critical_) ? (1 - margin_) * critical_ : INFINITY;
    const double at = std::min(slope, s_star);
    velocities({&at, 1}, v_vib, v, d, slope > s_star);
    return slope > s_star ? v[0] + d[0] * (slope - s_star) : v[0];
  }
  double critical_slope() const override { return critical_; }
  bool depth_weighted() const override { return code_->depth_weighted || !code_->depth_factor.is_none(); }
  FaceStats slope_factors(std::span<const double> slope, double v_vib, std::span<double> v, std::span<double> dv) const override {
    FaceStats stats;
    const double s_star = std::isfinite(critical_) ? (1 - margin_) * critical_ : INFINITY;
    std::vector<double> at(slope.size());
    for (std::size_t i = 0; i < slope.size(); ++i) at[i] = std::min(slope[i], s_star);
    py::gil_scoped_acquire gil;
    velocities(at, v_vib, v, dv, true);
    for (std::size_t i = 0; i < slope.size(); ++i) {
      if (std::isfinite(critical_)) stats.max_slope_ratio = std::max(stats.max_slope_ratio, slope[i] / critical_);
      if (slope[i] > s_star) {
        v[i] += dv[i] * (slope[i] - s_star);
        ++stats.continued_faces;
      }
    }
    return stats;
  }
  void depth_factors(std::span<const double> h, std::span<double> d, std::span<double> dd) const override {
    std::vector<double> depth(h.begin(), h.end());
    for (double& x : depth) x = std::max(x, 0.0);
    py::gil_scoped_acquire gil;
    depths(depth, d, dd, true);
  }
  void point_fluxes(std::span<const double> h, std::span<const double> slope, double v_vib, std::span<double> q) const override {
    py::gil_scoped_acquire gil;
    std::vector<double> v(q.size()), dv(q.size()), d(q.size()), dd(q.size()), depth(h.begin(), h.end());
    for (double& x : depth) x = std::max(x, 0.0);
    velocities(slope, v_vib, v, dv, false);
    depths(depth, d, dd, false);
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = d[i] * v[i];
  }

 private:
  double depth_of(double h) const {
    py::gil_scoped_acquire gil;
    std::vector<double> d(1), dd(1);
    depths({&h, 1}, d, dd, false);
    return d[0];
  }
  // V and (where asked) dV/dS at slopes s; the caller holds the GIL.
  void velocities(std::span<const double> s, double v_vib, std::span<double> v, std::span<double> dv, bool derivative) const {
    const std::size_t n = s.size();
    if (!derivative) {
      call_python(code_->velocity, code_->name, "velocity", s, py::make_tuple(v_vib), params_, v);
      return;
    }
    if (!code_->slope_derivative.is_none()) {
      call_python(code_->velocity, code_->name, "velocity", s, py::make_tuple(v_vib), params_, v);
      call_python(code_->slope_derivative, code_->name, "slope derivative", s, py::make_tuple(v_vib), params_, dv);
      return;
    }
    // One call for S, S + ε and S − ε (or S itself where S < ε: a one-sided difference).
    std::vector<double> x(3 * n), y(3 * n), eps(n);
    for (std::size_t i = 0; i < n; ++i) {
      eps[i] = 1e-6 * std::max(s[i], 1e-3);
      x[i] = s[i];
      x[n + i] = s[i] + eps[i];
      x[2 * n + i] = s[i] >= eps[i] ? s[i] - eps[i] : s[i];
    }
    call_python(code_->velocity, code_->name, "velocity", x, py::make_tuple(v_vib), params_, y);
    for (std::size_t i = 0; i < n; ++i) {
      v[i] = y[i];
      dv[i] = (y[n + i] - y[2 * n + i]) / (x[n + i] - x[2 * n + i]);
    }
  }
  void depths(std::span<const double> h, std::span<double> d, std::span<double> dd, bool derivative) const {
    const std::size_t n = h.size();
    if (code_->depth_factor.is_none()) {
      for (std::size_t i = 0; i < n; ++i) {
        d[i] = code_->depth_weighted ? h[i] : 1.0;
        dd[i] = code_->depth_weighted ? 1.0 : 0.0;
      }
      return;
    }
    if (!derivative) {
      call_python(code_->depth_factor, code_->name, "depth factor", h, py::tuple(), params_, d);
      return;
    }
    std::vector<double> x(3 * n), y(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const double eps = 1e-6 * std::max(h[i], 1e-6);
      x[i] = h[i];
      x[n + i] = h[i] + eps;
      x[2 * n + i] = h[i] >= eps ? h[i] - eps : h[i];
    }
    call_python(code_->depth_factor, code_->name, "depth factor", x, py::tuple(), params_, y);
    for (std::size_t i = 0; i < n; ++i) {
      d[i] = y[i];
      dd[i] = (y[n + i] - y[2 * n + i]) / (x[n + i] - x[2 * n + i]);
    }
  }

  std::shared_ptr<const PythonLawCode> code_;
  py::dict params_;
  double critical_, margin_;
  mutable std::vector<double> slope_, mean_, clipped_, v_, dv_, d_, dd_;  // one evaluation's scratch (the solver is one thread)
};

// The Python laws a resolved study uses (plugins registered from Python), by key path.
void python_plugins(const ParameterSet& p, std::vector<std::string>& out) {
  if (const PluginInfo* info = registry().find(p.kind(), p.type()); info && info->source_file.rfind("python:", 0) == 0)
    out.push_back((p.path().empty() ? "" : p.path() + " = ") + "\"" + p.type() + "\"");
  for (const auto& [name, child] : p.children()) python_plugins(child, out);
  for (const auto& [name, children] : p.lists())
    for (const ParameterSet& child : children) python_plugins(child, out);
}

// The `vibroheap` executable that runs a sweep's points: $VIBROHEAP_BINARY, else the one built
// beside this module.
std::filesystem::path cli_executable() {
  if (const char* env = std::getenv("VIBROHEAP_BINARY"); env && *env) return env;
  return VIBROHEAP_CLI_PATH;
}

struct PythonParameter {
  std::string name, unit, doc;
  double default_value;
  std::optional<double> greater_than, at_least, less_than;
};

void register_python_law(const std::string& name, const std::string& summary, const std::string& doc, const std::string& source,
                         const std::vector<PythonParameter>& parameters, bool depth_weighted, py::object velocity,
                         py::object slope_derivative, py::object depth_factor, py::object critical_slope) {
  const PluginInfo* existing = registry().find(PluginKind::kTransportLaw, name);
  if (existing && existing->source_file.rfind("python:", 0) != 0)
    throw Error(ErrorCategory::kUsage, "transport law '" + name + "' is built in (" + existing->source_file +
                                           "); give the Python law another name");
  Schema s;
  for (const PythonParameter& p : parameters) {
    ParameterSpec& spec = s.real(p.name, p.unit.empty() ? "1" : p.unit, p.doc).defaults(p.default_value);
    if (p.greater_than) spec.greater_than(*p.greater_than);
    if (p.at_least) spec.at_least(*p.at_least);
    if (p.less_than) spec.less_than(*p.less_than);
  }
  const bool singular = !critical_slope.is_none();
  if (singular) add_singular_margin(s);
  auto code = std::make_shared<PythonLawCode>();
  code->name = name;
  code->velocity = std::move(velocity);
  code->slope_derivative = std::move(slope_derivative);
  code->depth_factor = std::move(depth_factor);
  code->depth_weighted = depth_weighted;
  auto critical = std::make_shared<PythonLawCode>();  // holds the critical-slope function under the same GIL rule
  critical->velocity = std::move(critical_slope);
  std::vector<std::string> names;
  for (const PythonParameter& p : parameters) names.push_back(p.name);
  if (existing) registry().remove(PluginKind::kTransportLaw, name);
  registry().add<TransportModel>(
      PluginInfo{.name = name, .summary = summary, .doc = doc, .source_file = "python:" + source, .parameters = std::move(s)},
      Factory<TransportModel>([code, critical, names, singular](const ParameterSet& p, const PluginContext&) -> std::unique_ptr<TransportModel> {
        py::gil_scoped_acquire gil;
        py::dict params;
        for (const std::string& n : names) params[py::str(n)] = p.si(n);
        double s_c = INFINITY;
        if (singular) {
          try {
            s_c = py::cast<double>(critical->velocity(**params));
          } catch (py::error_already_set& e) {
            throw CallbackFailed(std::move(e));
          }
          if (!(s_c > 0))
            throw Error(ErrorCategory::kPhysics, "transport law '" + code->name + "': its critical slope is " + std::to_string(s_c) +
                                                     " for these parameters; it must be > 0");
        }
        return std::make_unique<PythonLaw>(code, std::move(params), s_c, singular ? p.real("singular_margin") : 0.0);
      }));
}

}  // namespace

PYBIND11_MODULE(_vibroheap, m) {
  m.doc() = "vibroheap's C++ core (use the vibroheap package)";
  m.attr("version") = std::string(kVersion);
  py::register_exception_translator(translate);

  m.def("plugins_json", [] { return plugins_json(registry()).dump(); }, "every plugin's description, as `describe --json` prints it");

  py::class_<PythonParameter>(m, "LawParameter")
      .def(py::init<std::string, std::string, std::string, double, std::optional<double>, std::optional<double>, std::optional<double>>(),
           py::arg("name"), py::arg("unit"), py::arg("doc"), py::arg("default"), py::arg("greater_than") = py::none(),
           py::arg("at_least") = py::none(), py::arg("less_than") = py::none());
  m.def("register_transport_law", &register_python_law, py::arg("name"), py::arg("summary"), py::arg("doc"), py::arg("source"),
        py::arg("parameters"), py::arg("depth_weighted"), py::arg("velocity"), py::arg("slope_derivative"), py::arg("depth_factor"),
        py::arg("critical_slope"));

  py::class_<StudyFile>(m, "StudyFile")
      .def_static("load", [](const std::filesystem::path& path) { return load_study_file(path); }, py::arg("path"))
      .def_static("parse", &parse_study_text, py::arg("text"), py::arg("name"))
      .def_readonly("path", &StudyFile::path)
      .def_readonly("overrides", &StudyFile::overrides)
      .def("set", [](StudyFile& f, const std::string& assignment) { apply_override(f, assignment); }, py::arg("assignment"),
           "key.path=value, exactly as --set")
      .def("text", [](const StudyFile& f) { return toml_text(f.root); })
      .def("validate", [](const StudyFile& f) { return validate_study(f, registry()).to_json(); },
           "resolves and builds the study (every factory's physics check); returns the resolved parameters as JSON")
      .def(
          "run",
          [](const StudyFile& f, const std::filesystem::path& out, int threads, bool quiet, bool plot, bool overwrite,
             const py::object& progress) {
            RunOptions options;
            options.out_dir = out;
            options.threads = threads;
            options.quiet = quiet;
            options.plot = plot;
            options.overwrite = overwrite;
            return run_from_python(f, options, progress);
          },
          py::arg("out"), py::arg("threads") = 0, py::arg("quiet") = false, py::arg("plot") = true, py::arg("overwrite") = false,
          py::arg("progress") = py::none())
      .def(
          "sweep",
          [](StudyFile f, const std::filesystem::path& out, const std::vector<std::string>& sweeps, int jobs, int threads, bool quiet,
             bool plot, bool overwrite) {
            const EnsembleSpec spec = take_ensemble(f, sweeps);
            if (!spec.sweeps())
              throw Error(ErrorCategory::kUsage, "sweep: the study has no [sweep] table and no values were given\n  example: "
                                                 "study.sweep(out, {\"seed\": [1, 2, 3]})");
            std::vector<std::string> python;
            python_plugins(resolve_study(f, registry()), python);
            if (!python.empty())
              throw Error(ErrorCategory::kUsage, "sweep: its points run as `vibroheap` processes, where the laws defined in Python (" +
                                                     join(python) + ") do not exist; run the points in a loop of Study.run, or port the "
                                                     "law to C++ (docs/writing-plugins.md)");
            SweepOptions options;
            options.out_dir = out;
            options.study_path = f.path;
            options.overrides = f.overrides;
            options.sweeps = sweeps;
            options.jobs = jobs;
            options.threads = threads;
            options.quiet = quiet;
            options.plot = plot;
            options.overwrite = overwrite;
            options.executable = cli_executable();
            const InterruptScope interrupts;
            py::gil_scoped_release release;
            return run_sweep(f, spec, options, registry());
          },
          py::arg("out"), py::arg("sweeps"), py::arg("jobs") = 0, py::arg("threads") = 0, py::arg("quiet") = false, py::arg("plot") = true,
          py::arg("overwrite") = false, "runs the sweep (as `vibroheap run --sweep`); returns its exit code");

  m.def(
      "collect",
      [](const std::filesystem::path& dir, bool quiet, bool plot) {
        const InterruptScope interrupts;
        py::gil_scoped_release release;
        return collect_ensemble(dir, registry(), quiet, plot);
      },
      py::arg("dir"), py::arg("quiet") = false, py::arg("plot") = true, "`vibroheap collect DIR`: the files written");

  m.def(
      "resume",
      [](const std::filesystem::path& dir, std::optional<double> until, int threads, bool quiet, bool plot, const py::object& progress) {
        RunOptions options;
        options.out_dir = dir;
        options.resume = true;
        options.threads = threads;
        options.quiet = quiet;
        options.plot = plot;
        return run_from_python(checkpointed_study(dir, until, registry()), options, progress);
      },
      py::arg("dir"), py::arg("until") = py::none(), py::arg("threads") = 0, py::arg("quiet") = false, py::arg("plot") = true,
      py::arg("progress") = py::none(), "`vibroheap resume DIR [--until T]`");

  py::class_<InputFile>(m, "InputFile")
      .def(py::init<const std::filesystem::path&>(), py::arg("path"))
      .def("exists", &InputFile::exists)
      .def("is_group", &InputFile::is_group)
      .def("members", &InputFile::members)
      .def("read", [](const InputFile& f, const std::string& path) {
        std::vector<std::size_t> shape;
        std::vector<double> values = f.read_reals(path, &shape);
        return to_numpy(std::move(values), shape);
      })
      .def("read_strings", &InputFile::read_strings)
      .def("string_attribute",
           [](const InputFile& f, const std::string& object, const std::string& name) -> py::object {
             try {
               return py::str(f.string_attribute(object, name));
             } catch (const Error&) {
               return py::none();
             }
           })
      .def("numeric_attributes", &InputFile::numeric_attributes);

  m.def(
      "analysis_table", [](const std::filesystem::path& file, const std::string& label) { return table_dict(read_analysis_table(file, label)); },
      py::arg("file"), py::arg("label"), "a run file's /analysis/<label> as the fits read it (one row per position and bin)");

  m.def(
      "analyze",
      [](const py::array_t<double>& t, const py::array_t<double>& r, const py::array_t<double, py::array::c_style | py::array::forcecast>& h,
         const std::string& geometry, const std::string& analysis_toml) {
        ProfileSequence seq;
        seq.geometry = geometry == "planar" ? Geometry::kPlanar : Geometry::kAxisymmetric;
        seq.times = from_numpy(t);
        seq.r = from_numpy(r);
        if (h.ndim() != 2 || std::size_t(h.shape(0)) != seq.times.size() || std::size_t(h.shape(1)) != seq.r.size())
          throw Error(ErrorCategory::kUsage, "analyze: h must have shape (len(t), len(r)) = (" + std::to_string(seq.times.size()) + ", " +
                                                 std::to_string(seq.r.size()) + ")");
        seq.h = from_numpy(h);
        check_profiles(seq, "analyze(t, r, h)", ErrorCategory::kUsage);
        const auto analyzer = registry().create<Analysis>(resolve_text(analysis_toml, PluginKind::kAnalysis, "analysis"), 1);
        // The analysis writes its datasets as it goes: into a file that is never committed.
        static std::atomic<int> count{0};
        const auto scratch = std::filesystem::temp_directory_path() /
                             ("vibroheap_python_" + std::to_string(::getpid()) + "_" + std::to_string(count++) + ".h5");
        DataTable table;
        {
          const InterruptScope interrupts;  // the analysis checks for Ctrl-C at every time bin
          py::gil_scoped_release release;
          OutputFile out(scratch);
          std::vector<Figure> figures;
          table = analyzer->analyze(seq, "h", out, figures);
        }
        return table_dict(table);
      },
      py::arg("t"), py::arg("r"), py::arg("h"), py::arg("geometry"), py::arg("analysis_toml"));

  m.def(
      "fit",
      [](const std::string& model_toml, const py::dict& columns, const py::dict& units) {
        DataTable table;
        for (const auto& [name, values] : columns)
          table.columns[py::cast<std::string>(name)] = from_numpy(py::cast<py::array_t<double, py::array::c_style | py::array::forcecast>>(values));
        for (const auto& [name, unit] : units) table.units[py::cast<std::string>(name)] = py::cast<std::string>(unit);
        const auto model = registry().create<FittingModel>(resolve_text(model_toml, PluginKind::kFittingModel, "fit"), 1);
        FitResult r;
        {
          const InterruptScope interrupts;
          py::gil_scoped_release release;
          r = model->fit(FitData{&table});
        }
        return fit_dict(r);
      },
      py::arg("model_toml"), py::arg("columns"), py::arg("units"));
}
