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
#include <csignal>
#include <filesystem>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "vibroheap/analysis/analysis.hpp"
#include "vibroheap/analysis/data_table.hpp"
#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/core/error.hpp"
#include "vibroheap/core/progress.hpp"
#include "vibroheap/core/version.hpp"
#include "vibroheap/fitting/fitting_model.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace py = pybind11;
using namespace vibroheap;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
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

// A Python progress callback that raised: unwinds the run like an interruption, then re-raised.
struct CallbackFailed : Error {
  explicit CallbackFailed(py::error_already_set e)
      : Error(ErrorCategory::kInterrupted, "the progress callback raised"), python(std::move(e)) {}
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
  for (const char* key : {"x", "y", "fitted", "residuals", "curve_x", "curve_y"}) {
    const std::vector<double>& v = key == std::string("x")           ? r.x
                                   : key == std::string("y")         ? r.y
                                   : key == std::string("fitted")    ? r.fitted
                                   : key == std::string("residuals") ? r.residuals
                                   : key == std::string("curve_x")   ? r.curve_x
                                                                     : r.curve_y;
    d[key] = to_numpy(v);
  }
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

}  // namespace

PYBIND11_MODULE(_vibroheap, m) {
  m.doc() = "vibroheap's C++ core (use the vibroheap package)";
  m.attr("version") = std::string(kVersion);
  py::register_exception_translator(translate);

  m.def("plugins_json", [] { return plugins_json(registry()).dump(); }, "every plugin's description, as `describe --json` prints it");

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
            options.progress = observer_for(progress);
            RunResult result;
            {
              const InterruptScope interrupts;
              py::gil_scoped_release release;
              result = run_study(f, registry(), options);
            }
            return result.data_file;
          },
          py::arg("out"), py::arg("threads") = 0, py::arg("quiet") = false, py::arg("plot") = true, py::arg("overwrite") = false,
          py::arg("progress") = py::none());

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
