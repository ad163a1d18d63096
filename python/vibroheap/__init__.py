"""vibroheap from Python: the same registry, studies, runs, analyses and fits as the command line.

    import vibroheap
    study = vibroheap.Study.load("studies/continuum_relaxation/study.toml")
    study.set("output_times", [0.0, 0.5, 1.0])
    run = study.run(out="runs/python")          # the run file, opened
    t, r, h = run.profiles("h_ndt")             # numpy arrays (SI: s, m, m)
    run.fit("h_ndt", "ndt")["efficiency"]       # (value, 1σ)

Words are the CLI's and the TOML's: plugin kinds and names, dotted keys as in ``--set``, exit
codes as exception classes (vibroheap.errors). Numbers in arrays and tables are SI; a table's
units are in ``DataFrame.attrs["units"]``. docs/python.md has the whole tour.
"""

import json as _json
import os as _os
import sys as _sys
from collections import namedtuple as _namedtuple
from pathlib import Path as _Path

import numpy as _np

from . import _toml
from . import _vibroheap as _core
from .errors import Error, FileError, PhysicsError, RunError, StudyError

__version__ = _core.version
__all__ = ["Error", "StudyError", "PhysicsError", "RunError", "FileError", "plugins", "describe", "Study", "Run", "Fit",
           "open", "run", "resume", "analyze", "fit", "fit_law", "transport_law", "Ensemble", "collect"]

_DESCRIPTIONS = None


def _descriptions():
    global _DESCRIPTIONS
    if _DESCRIPTIONS is None:
        _DESCRIPTIONS = _json.loads(_core.plugins_json())["plugins"]
    return _DESCRIPTIONS


def plugins(kind=None):
    """Registered plugins: ``{kind: [names]}``, or the names of one kind (``plugins("transport_law")``)."""
    by_kind = {}
    for p in _descriptions():
        by_kind.setdefault(p["kind"], []).append(p["name"])
    if kind is None:
        return by_kind
    if kind not in by_kind:
        raise StudyError(f"unknown plugin kind '{kind}'; kinds: {', '.join(sorted(by_kind))}")
    return by_kind[kind]


def describe(kind, name=None):
    """One plugin as a dict (what ``vibroheap describe --json KIND/NAME`` prints): summary, doc, source
    and each parameter's type, unit, SI factor, default, constraint and doc. ``describe("transport_law/ndt")``
    or ``describe("transport_law", "ndt")``."""
    if name is None:
        if "/" not in kind:
            raise StudyError(f"expected KIND/NAME, got '{kind}' (example: describe('excitation/sinusoidal'))")
        kind, name = kind.split("/", 1)
    for p in _descriptions():
        if p["kind"] == kind and p["name"] == name:
            return p
    names = plugins(kind)
    raise StudyError(f"unknown {kind} '{name}'; available: {', '.join(names)}")


# --- transport laws written in Python -------------------------------------------------------


def transport_law(name, parameters, *, depth_weighted=True, depth_factor=None, critical_slope=None, slope_derivative=None,
                  summary=None, doc=None):
    """Registers the decorated function as the transport law ``name``: the continuum solver and the
    fits use it like a built-in law (``[[laws]] type = name``, ``fit_law(name, ...)``).

        @vibroheap.transport_law("my_ndt", {"efficiency": {"default": 0.068, "doc": "c", "greater_than": 0},
                                            "friction": {"default": 0.45, "doc": "μ", "greater_than": 0}},
                                 critical_slope="friction")
        def my_ndt(S, v_vib, efficiency, friction):      # V(S): numpy arrays in, numpy arrays out, SI
            return efficiency * v_vib / friction**2 * S / (1 - (S / friction)**2)

    The flux is q = D(h)·V(S): ``depth_weighted`` (D = h, the NDT family's v̄) or not (D = 1, q
    itself), or ``depth_factor(h, **parameters)``. ``parameters``: name → ``{"default", "unit"
    (a vibroheap unit, "1" if left out), "doc", "greater_than" | "at_least", "less_than"}``; the
    function gets them in SI as keyword arguments. ``critical_slope``: where V diverges (a
    parameter's name or a function of the parameters), above (1 − singular_margin) of which the law
    is continued linearly as every built-in law is; None for a law that never diverges.
    ``slope_derivative(S, v_vib, **parameters)``: dV/dS, if known; otherwise central differences
    (step 1e-6·max(S, 10⁻³), one-sided at S below it), computed in the same call as V. Registering a
    name again replaces the Python law (a notebook cell run twice); a built-in name is refused."""

    def register(velocity):
        specs = []
        for pname, spec in parameters.items():
            if not isinstance(spec, dict):
                spec = {"default": spec}
            if "default" not in spec:
                raise StudyError(f"transport law '{name}': parameter '{pname}' needs a default")
            specs.append(_core.LawParameter(pname, spec.get("unit", "1"), spec.get("doc", ""), float(spec["default"]),
                                            spec.get("greater_than"), spec.get("at_least"), spec.get("less_than")))
        critical = critical_slope
        if isinstance(critical, str):
            if critical not in parameters:
                raise StudyError(f"transport law '{name}': critical_slope '{critical}' is none of its parameters "
                                 f"({', '.join(parameters)})")
            critical = (lambda key: lambda **p: p[key])(critical)
        source = f"{getattr(velocity, '__module__', '?')}.{getattr(velocity, '__qualname__', name)}"
        text = (velocity.__doc__ or "").strip()
        _core.register_transport_law(name, summary or text.split("\n")[0] or f"transport law {name} (Python)", doc or text or name, source,
                                     specs, depth_weighted, velocity, slope_derivative, depth_factor, critical)
        global _DESCRIPTIONS
        _DESCRIPTIONS = None  # describe() sees the new law
        return velocity

    return register


# --- progress ---------------------------------------------------------------------------------


def _in_notebook():
    shell = _sys.modules.get("IPython")
    try:
        return shell is not None and shell.get_ipython() is not None and "IPKernelApp" in shell.get_ipython().config
    except Exception:
        return False


def _text_progress(report):
    """One line of progress on sys.stderr (a notebook shows it under the cell)."""
    end = "\n" if report["finished"] else ""
    if report["finished"]:
        line = f"{report['label']}: done in {report['elapsed_seconds']:.1f} s"
    else:
        line = (f"{report['label']}: {100 * report['fraction']:5.1f}%  elapsed {report['elapsed_seconds']:.1f} s  "
                f"ETA {report['eta_seconds']:.1f} s")
    _sys.stderr.write("\r" + line + " " * 8 + end)
    _sys.stderr.flush()


def _bar_progress():
    """A notebook progress bar where tqdm (with its widgets) is installed; None otherwise."""
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    bars = {}

    def update(report):
        bar = bars.get(report["label"])
        if bar is None:
            bar = bars[report["label"]] = tqdm(total=1000, desc=report["label"], leave=True)
        bar.n = int(1000 * report["fraction"])
        bar.refresh()
        if report["finished"]:
            bar.close()

    return update


def _progress_callback(progress):
    if callable(progress) or progress is None:
        return progress
    if progress == "auto":
        # A notebook does not show the C++ core's stderr line: draw the progress from Python there.
        return (_bar_progress() or _text_progress) if _in_notebook() else None
    if progress == "text":
        return _text_progress
    if progress == "bar":
        return _bar_progress() or _text_progress
    raise StudyError(f"progress must be 'auto', 'text', 'bar', None or a callable taking a report dict, got {progress!r}")


# --- studies ----------------------------------------------------------------------------------


class Study:
    """A study file: loaded from TOML, built from a dict, changed by dotted keys as ``--set`` does."""

    def __init__(self, core):
        self._core = core

    @classmethod
    def load(cls, path):
        """A study file from disk (``vibroheap run PATH``)."""
        return cls(_core.StudyFile.load(_os.fspath(path)))

    @classmethod
    def from_text(cls, text, name="<text>"):
        """A study from TOML text; ``name`` is where its error messages point."""
        return cls(_core.StudyFile.parse(text, name))

    @classmethod
    def from_dict(cls, d, name="<dict>"):
        """A study from a dict of the TOML's keys: ``{"type": "continuum_relaxation",
        "excitation": {"type": "sinusoidal", "amplitude": 0.04}, "laws": [{"type": "ndt"}]}``."""
        return cls.from_text(_toml.document(d), name)

    def set(self, key, value):
        """``key.path = value`` exactly as ``--set key.path=value`` (a list, dict, number or string);
        returns the study, so that calls chain."""
        self._core.set(f"{key}={_toml.value(value)}")
        return self

    @property
    def text(self):
        """The study as TOML (with every ``set`` applied)."""
        return self._core.text()

    @property
    def path(self):
        return self._core.path

    def validate(self):
        """Resolves and builds the study without running it; returns its resolved parameters (every
        default filled in, every derived value linked) as a dict. Raises StudyError listing every
        problem with its location, as ``vibroheap validate`` prints them."""
        return _json.loads(self._core.validate())

    def run(self, out, threads=0, progress="auto", plot=True, quiet=False, overwrite=False):
        """Runs the study into directory ``out`` (run.h5 and figures/, as ``vibroheap run --out``) and
        returns the run file, opened. ``threads``: the DEM team (0: the study's or all cores).
        ``progress``: "auto" (a bar or line in a notebook, the CLI's stderr line elsewhere), "text",
        "bar", None, or a callable taking ``{label, fraction, elapsed_seconds, eta_seconds,
        finished}``. The GIL is released while it runs; Ctrl-C stops it as on the command line and
        raises KeyboardInterrupt."""
        path = self._core.run(_os.fspath(out), threads, quiet, plot, overwrite, _progress_callback(progress))
        return Run(path)

    def sweep(self, out, values=None, jobs=0, threads=0, plot=True, quiet=False, overwrite=False):
        """Runs the study over a sweep into directory ``out``, as ``vibroheap run --sweep``: the
        study's own ``[sweep]`` table and/or ``values``, ``{key: [v1, v2, ...]}`` (dotted keys, one
        axis each: ``{"seed": [1, 2, 3], "excitation.amplitude": [0.03, 0.04]}``). Each point is its
        own ``vibroheap`` process in ``out/points/<name>/``, ``jobs`` at a time (0: one per core);
        run again, it skips finished points and resumes interrupted DEM points. Returns the
        collected ensemble; raises RunError if a point failed (the others are kept)."""
        sweeps = [f"{k}={','.join(_toml.value(v) for v in vs)}" for k, vs in (values or {}).items()]
        code = self._core.sweep(_os.fspath(out), sweeps, jobs, threads, quiet, plot, overwrite)
        if code != 0:
            raise RunError(f"sweep {out}: not every point finished (exit {code}); each point's log is out/points/<name>/log.txt, "
                           "and running the same sweep again retries the unfinished points")
        return Ensemble(out)

    def __repr__(self):
        return f"<vibroheap.Study {self.path!r}>"


class Ensemble:
    """A sweep's directory: the results table (one row per point), its points' run files, and the
    ensemble fits."""

    def __init__(self, path):
        self.path = _Path(path)

    def table(self):
        """ensemble.csv as a DataFrame: a row per point, a column per swept key (``excitation.amplitude``),
        result (``fits/h/ndt/efficiency``, its ``_sigma``) and status; units in ``.attrs["units"]``."""
        import pandas as pd

        csv = self.path / "ensemble.csv"
        if not csv.exists():
            raise FileError(f"{csv} does not exist: collect the sweep first (vibroheap.collect or `vibroheap collect`)")
        units = {}
        with csv.open() as f:
            for line in f:
                if not line.startswith("#"):
                    break
                if line.startswith("# units:"):
                    for item in line[len("# units:"):].split(","):
                        if "=" in item:
                            k, v = item.strip().split("=", 1)
                            units[k] = v
        frame = pd.read_csv(csv, comment="#")
        frame.attrs["units"] = units
        return frame

    @property
    def points(self):
        """The points' directories (``points/<index>-<key=value,...>``)."""
        return sorted(p for p in (self.path / "points").iterdir() if p.is_dir()) if (self.path / "points").exists() else []

    def run(self, point):
        """A point's run file, by its directory name or index."""
        if isinstance(point, int):
            matches = [p for p in self.points if p.name.split("-", 1)[0].isdigit() and int(p.name.split("-", 1)[0]) == point]
            if not matches:
                raise StudyError(f"{self.path} has no point {point}")
            point = matches[0].name
        return open(self.path / "points" / point)

    def fits(self):
        """The ensemble fits of ensemble.h5 (``{label: {model: Fit}}``)."""
        return Run(self.path / "ensemble.h5").fits()

    def __repr__(self):
        return f"<vibroheap.Ensemble {str(self.path)!r}>"


def collect(path, plot=True, quiet=False):
    """``vibroheap collect DIR``: the results table, ensemble fits and figures from the points that
    finished; returns the Ensemble."""
    _core.collect(_os.fspath(path), quiet, plot)
    return Ensemble(path)


# --- results ----------------------------------------------------------------------------------

Profiles = _namedtuple("Profiles", ["t", "r", "h"])
Profiles.__doc__ = "A profile sequence h(r, t): t [s], r [m], h [m] with shape (len(t), len(r))."


class Fit:
    """A fit's result: parameters (value, 1σ, unit, fixed), correlation, statistics, data and curve."""

    def __init__(self, d):
        self._d = d
        self.model = d.get("model", "")
        self.names = list(d["names"])
        self.units = list(d["units"])
        self.value = d["value"]
        self.stddev = d["stddev"]
        self.fixed = [bool(f) for f in d["fixed"]]
        self.correlation = d["correlation"]
        self.covariance = d["covariance"]
        self.statistics = d.get("statistics", {})
        for k in ("x", "y", "fitted", "residuals", "curve_x", "curve_y"):
            setattr(self, k, d.get(k))

    def __getitem__(self, name):
        """``fit["efficiency"]`` → (value, 1σ) in the parameter's unit."""
        try:
            k = self.names.index(name)
        except ValueError:
            raise KeyError(f"'{name}' is not a parameter of this fit; its parameters: {', '.join(self.names)}") from None
        return float(self.value[k]), float(self.stddev[k])

    def to_frame(self):
        """The parameters as a pandas DataFrame (index: name; value, stddev, unit, fixed)."""
        import pandas as pd

        return pd.DataFrame({"value": self.value, "stddev": self.stddev, "unit": self.units, "fixed": self.fixed},
                            index=pd.Index(self.names, name="parameter"))

    def __repr__(self):
        return self._d.get("table") or "\n".join(
            f"{n} = {v:.6g} ± {s:.3g} {u}" for n, v, s, u in zip(self.names, self.value, self.stddev, self.units))


def _frame(table):
    import pandas as pd

    frame = pd.DataFrame(dict(table["columns"]))
    frame.attrs["units"] = dict(table["units"])
    return frame


class Run:
    """A run file (ours, or one imported from LAMMPS): datasets as numpy arrays without a copy, and
    the profiles, analyses, fits and /summary as arrays and pandas tables."""

    def __init__(self, path):
        self.path = _Path(path)
        self._file = _core.InputFile(_os.fspath(self.path))

    def read(self, dataset):
        """A dataset as a numpy array that keeps the C++ buffer (no copy)."""
        return self._file.read(dataset)

    def unit(self, dataset):
        return self._file.string_attribute(dataset, "unit")

    def members(self, group="/"):
        return self._file.members(group)

    def attributes(self, path):
        """The numeric attributes of a group or dataset, as a dict."""
        return dict(self._file.numeric_attributes(path))

    @property
    def profile_labels(self):
        return [m for m in self.members("/profiles")] if self._file.exists("/profiles") else []

    def profiles(self, label="h"):
        """h(r, t) of /profiles/<label>: Profiles(t, r, h), SI."""
        group = f"/profiles/{label}"
        if not self._file.exists(group):
            raise StudyError(f"{self.path} has no {group}; its profile sequences: {', '.join(self.profile_labels) or 'none'}")
        return Profiles(self.read(group + "/time"), self.read(group + "/r"), self.read(group + "/value"))

    def analysis(self, label):
        """/analysis/<label> as the fits read it: one row per position and time bin, columns slope,
        height, flux, mean_velocity, ... and position (SI; units in ``.attrs["units"]``)."""
        return _frame(_core.analysis_table(_os.fspath(self.path), label))

    def fits(self):
        """Every fit of the run: ``{label: {model: Fit}}``."""
        out = {}
        if not self._file.exists("/fits"):
            return out
        for label in self.members("/fits"):
            for model in self.members(f"/fits/{label}"):
                if self._file.is_group(f"/fits/{label}/{model}"):
                    out.setdefault(label, {})[model] = self.fit(label, model)
        return out

    def fit(self, label, model):
        """The fit /fits/<label>/<model> (``run.fit("h_ndt", "ndt")``)."""
        g = f"/fits/{label}/{model}"
        if not self._file.exists(g):
            raise StudyError(f"{self.path} has no {g}")
        d = {k: self.read(f"{g}/{k}") for k in ("value", "stddev", "covariance", "correlation", "x", "y", "fitted", "residuals",
                                                   "curve_x", "curve_y", "fixed")}
        n = len(d["value"])
        d["covariance"] = d["covariance"].reshape(n, n)
        d["correlation"] = d["correlation"].reshape(n, n)
        d["names"] = self._file.read_strings(f"{g}/names")
        d["units"] = self._file.read_strings(f"{g}/units")
        d["model"] = model
        d["statistics"] = self.attributes(g)
        d["table"] = None
        return Fit(d)

    def summary(self):
        """/summary: the run's headline numbers (name, value, sigma, unit, thesis, description)."""
        import pandas as pd

        if not self._file.exists("/summary/name"):
            return pd.DataFrame(columns=["value", "sigma", "unit", "thesis", "description"])
        return pd.DataFrame({"value": self.read("/summary/value"), "sigma": self.read("/summary/sigma"),
                             "unit": self._file.read_strings("/summary/unit"), "thesis": self.read("/summary/thesis"),
                             "description": self._file.read_strings("/summary/description")},
                            index=pd.Index(self._file.read_strings("/summary/name"), name="name"))

    def observables(self):
        """/observables: ``{name: (time, value)}`` of each time series (SI)."""
        out = {}
        if self._file.exists("/observables"):
            for name in self.members("/observables"):
                g = f"/observables/{name}"
                if self._file.exists(g + "/time"):
                    out[name] = (self.read(g + "/time"), self.read(g + "/value"))
        return out

    def __repr__(self):
        return f"<vibroheap.Run {str(self.path)!r}>"


def run(study, out, **options):
    """``vibroheap run STUDY --out OUT``: a study file's path (or a Study) run into ``out``; the
    options are Study.run's. Returns the run file, opened."""
    return (study if isinstance(study, Study) else Study.load(study)).run(out, **options)


def resume(out, until=None, threads=0, progress="auto", plot=True, quiet=False):
    """``vibroheap resume OUT [--until T]``: continues the checkpointed (DEM) run in ``out`` from
    its checkpoint.h5, with the study and --set assignments it started with; ``until`` lengthens
    its vibration to T seconds. Returns the run file, opened."""
    return Run(_core.resume(_os.fspath(out), until, threads, quiet, plot, _progress_callback(progress)))


def open(path):  # noqa: A001 - vibroheap.open, like tarfile.open
    """A run file (``runs/x/run.h5``, or the run directory) for reading."""
    path = _Path(path)
    if path.is_dir():
        path = path / "run.h5"
    return Run(path)


# --- analysis and fits of arrays --------------------------------------------------------------


def analyze(t, r, h, geometry="axisymmetric", analysis="profile_analysis", **options):
    """The analysis of a profile sequence held in arrays — the numbers ``vibroheap analyze`` gives:
    t [s], r [m], h [m] of shape (len(t), len(r)); ``options`` are the analysis's keys
    (``positions=[5.0, 15.0]`` in mm, ``slope_window=4.0``, ...). Returns one row per position and
    time bin (SI; units in ``.attrs["units"]``)."""
    if geometry not in ("axisymmetric", "planar"):
        raise StudyError(f"geometry must be 'axisymmetric' or 'planar', got {geometry!r}")
    toml = _toml.document({"type": analysis, **options})
    return _frame(_core.analyze(_np.asarray(t, float), _np.asarray(r, float), _np.asarray(h, float), geometry, toml))


def _table(data):
    """A DataFrame or a dict of arrays as (columns, units): SI columns, units from .attrs["units"]."""
    units = dict(getattr(data, "attrs", {}).get("units", {}))
    if hasattr(data, "columns"):
        columns = {str(c): _np.asarray(data[c], float) for c in data.columns}
    else:
        columns = {str(k): _np.asarray(v, float) for k, v in dict(data).items()}
    return columns, units


def fit(model, data, **options):
    """A fitting model on a table, as ``vibroheap fit MODEL``: ``model`` a fitting model's name
    (``"ndt"``, ``"roering1999"``, ...) with its keys as ``options`` (``fix_friction=False``), or a
    dict with its ``type``. ``data``: a DataFrame or dict of SI columns (slope, mean_velocity, flux,
    height, sigma, ...). Data without a study give no v_vib: pass ``vibration_velocity`` (mm/s)."""
    table = dict(model) if isinstance(model, dict) else {"type": model}
    table.update(options)
    columns, units = _table(data)
    return Fit(_core.fit(_toml.document(table), columns, units))


def fit_law(law, data, free=None, fix=None, start=None, form="auto", **options):
    """The generic fit of any transport law (fitting model ``law``): ``law`` a law's name or dict
    (``{"type": "roering1999", "critical_slope": 0.45}``), ``free`` the parameters to fit (default:
    every number parameter not in ``fix``), ``fix``/``start`` values by name (in the law's units),
    ``form`` "auto", "mean_velocity", "flux" or "steady_slope"."""
    law_table = dict(law) if isinstance(law, dict) else {"type": law}
    law_table.update(start or {})
    law_table.update(fix or {})
    if free is None:
        free = [p["name"] for p in describe("transport_law", law_table["type"])["parameters"]
                if p["type"] == "real" and p["name"] != "singular_margin" and p["name"] not in (fix or {})]
    return fit({"type": "law", "law": law_table, "free": list(free), "data": form, **options}, data)
