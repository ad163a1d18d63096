"""Requirement (issue 39): `import vibroheap` — the registry, studies, runs, results, analyses and
fits from Python give the command line's numbers, arrays come without a copy, errors are classes by
exit code, Ctrl-C stops a run as SIGINT does and leaves Python's own handler in place.

Run by ctest (Python.Api) with PYTHONPATH=build/python; VIBROHEAP_SOURCE_DIR and VIBROHEAP_BINARY
point at the checkout and the CLI."""

import math
import os
import signal
import subprocess
import threading
import tomllib
from pathlib import Path

import numpy as np
import pytest

import vibroheap

SOURCE = Path(os.environ.get("VIBROHEAP_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BINARY = Path(os.environ.get("VIBROHEAP_BINARY", SOURCE / "build" / "vibroheap"))
DEFAULT = SOURCE / "studies" / "continuum_relaxation" / "study.toml"
SHORT = [0.0, 0.26, 0.5, 1.0]  # output times: the default study, shorter


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("default")
    study = vibroheap.Study.load(DEFAULT).set("output_times", SHORT)
    return study.run(out=out, plot=False, quiet=True, progress=None)


def test_the_registry_lists_and_describes_plugins_as_describe_json_does():
    laws = vibroheap.plugins("transport_law")
    assert {"ndt", "roering1999", "ndt_shear_band"} <= set(laws)
    ndt = vibroheap.describe("transport_law/ndt")
    assert ndt == vibroheap.describe("transport_law", "ndt")
    efficiency = next(p for p in ndt["parameters"] if p["name"] == "efficiency")
    assert efficiency["default"] == 0.068 and efficiency["type"] == "real"
    roering = next(p for p in vibroheap.describe("transport_law/roering1999")["parameters"] if p["name"] == "diffusivity")
    assert roering["unit"] == "mm^2/s" and roering["si_factor"] == pytest.approx(1e-6)
    with pytest.raises(vibroheap.StudyError, match="available: .*ndt"):
        vibroheap.describe("transport_law/ndtt")
    # The same descriptions as the CLI prints.
    import json
    cli = json.loads(subprocess.run([BINARY, "describe", "--json", "transport_law/ndt"], check=True, capture_output=True).stdout)
    assert cli == ndt


def test_a_study_from_a_dict_is_the_study_from_its_file():
    with open(DEFAULT, "rb") as f:
        as_dict = tomllib.load(f)
    assert vibroheap.Study.from_dict(as_dict).validate() == vibroheap.Study.load(DEFAULT).validate()


def test_set_takes_the_dotted_keys_of_set_and_refuses_as_it_does():
    study = vibroheap.Study.load(DEFAULT).set("output_times", [0.0, 0.5]).set("excitation.amplitude", 0.05)
    resolved = study.validate()
    assert resolved["output_times"] == [0.0, 0.5]
    assert resolved["excitation"]["amplitude"] == 0.05
    with pytest.raises(vibroheap.StudyError) as error:
        vibroheap.Study.load(DEFAULT).set("excitation.amplitud", 0.05).validate()
    assert "amplitud" in str(error.value) and "did you mean 'amplitude'" in str(error.value)
    assert error.value.exit_code == 2


def test_validate_raises_one_error_listing_every_problem_with_its_location():
    study = vibroheap.Study.from_dict({"type": "continuum_relaxation", "radius": -40.0, "cell_sise": 0.5}, name="mine.toml")
    with pytest.raises(vibroheap.StudyError) as error:
        study.validate()
    text = str(error.value)
    assert "mine.toml:2:10: radius = -40.0 violates radius > 0" in text
    assert "mine.toml:3" in text and "cell_sise" in text and "did you mean 'cell_size'" in text


def test_a_run_returns_its_file_and_arrays_keep_the_cpp_buffer(default_run):
    t, r, h = default_run.profiles("h_ndt")
    assert h.shape == (len(t), len(r)) and t[0] == 0.0 and t[-1] == pytest.approx(1.0)
    assert math.isclose(h[0].max(), 10.0e-3, rel_tol=0.05)
    # No copy: numpy's array views the vector the C++ reader filled, owned through its base.
    assert not h.flags.owndata and type(h.base).__name__ == "PyCapsule"
    assert "fits/h_ndt/ndt/efficiency" in default_run.summary().index
    fit = default_run.fits()["h_ndt"]["ndt"]
    c, sigma = fit["efficiency"]
    assert 0.05 < c < 0.09 and sigma > 0
    assert default_run.fit("h_ndt", "ndt").to_frame().loc["friction", "unit"] == "1"


def test_analyze_on_arrays_is_vibroheap_analyze(default_run, tmp_path):
    t, r, h = default_run.profiles("h_ndt")
    ours = vibroheap.analyze(t, r, h, positions=[5.0, 15.0, 25.0, 35.0], slope_window=10.0, surface_velocity=False)
    subprocess.run([BINARY, "analyze", default_run.path, "--group", "/profiles/h_ndt", "--out", tmp_path, "--no-plot", "--quiet",
                    "--set", "positions=[5.0, 15.0, 25.0, 35.0]", "--set", "slope_window=10.0", "--set", "surface_velocity=false"],
                   check=True)
    cli = vibroheap.open(tmp_path).analysis("h")
    for column in ("slope", "height", "flux", "mean_velocity", "position"):
        np.testing.assert_array_equal(ours[column].to_numpy(), cli[column].to_numpy(), err_msg=column)
    assert ours.attrs["units"]["flux"] == "m^2/s"
    # The run's own analysis of the same profiles (its [analysis] table) is the same too.
    np.testing.assert_array_equal(ours["flux"].to_numpy(), default_run.analysis("h_ndt")["flux"].to_numpy())


def test_fit_of_a_table_is_the_runs_fit_to_the_last_digit(default_run):
    v_vib = 0.04 * 2 * math.pi * 200  # mm/s: what the run's fit follows from its excitation
    table = default_run.analysis("h_ndt")
    ours = vibroheap.fit("ndt", table, fix_friction=False, missing="drop", vibration_velocity=v_vib)
    theirs = default_run.fit("h_ndt", "ndt")
    np.testing.assert_allclose(ours.value, theirs.value, rtol=1e-12)
    np.testing.assert_allclose(ours.stddev, theirs.stddev, rtol=1e-9)
    assert ours.statistics["aic"] == pytest.approx(theirs.statistics["aic"], rel=1e-9)
    # The generic law fit of the same table with μ fixed is the ndt model with μ fixed.
    fixed = vibroheap.fit("ndt", table, missing="drop", vibration_velocity=v_vib, friction=0.45)
    generic = vibroheap.fit_law("ndt", table, free=["efficiency"], fix={"friction": 0.45}, missing="drop", vibration_velocity=v_vib)
    assert generic["efficiency"][0] == pytest.approx(fixed["efficiency"][0], rel=1e-6)
    assert generic.names == ["efficiency"]


def test_run_is_the_cli_run_and_its_fit_the_clis_numbers(tmp_path):
    run = vibroheap.run(DEFAULT, out=tmp_path / "py", plot=False, quiet=True, progress=None)
    subprocess.run([BINARY, "run", DEFAULT, "--out", tmp_path / "cli", "--no-plot", "--quiet"], check=True, capture_output=True)
    cli = vibroheap.open(tmp_path / "cli")
    np.testing.assert_array_equal(run.fit("h_ndt", "ndt").value, cli.fit("h_ndt", "ndt").value)
    np.testing.assert_array_equal(run.fit("h_ndt", "ndt").stddev, cli.fit("h_ndt", "ndt").stddev)


def test_errors_are_classes_by_exit_code(tmp_path):
    with pytest.raises(vibroheap.FileError) as error:
        vibroheap.open(tmp_path / "no_such_run.h5")
    assert error.value.exit_code == 5
    with pytest.raises(vibroheap.StudyError):
        vibroheap.fit("ndt", {"slope": [0.1, 0.2]}, vibration_velocity=50.0)  # no mean_velocity column
    with pytest.raises(vibroheap.StudyError):
        vibroheap.analyze([0.0, 1.0], [0.0, 1e-3], [[1e-3, 1e-3]])  # h of the wrong shape
    # 3: slopes at or beyond a fixed μ (a valid table, a physically unsound fit).
    steep = {"slope": [0.1, 0.3, 0.5], "mean_velocity": [1e-3, 4e-3, 9e-3]}
    with pytest.raises(vibroheap.PhysicsError) as physics:
        vibroheap.fit("ndt", steep, vibration_velocity=50.0, friction=0.45)
    assert physics.value.exit_code == 3 and isinstance(physics.value, vibroheap.StudyError)
    # 4: a fit that is no result (one iteration allowed, far from the minimum: not converged).
    S = np.linspace(0.05, 0.4, 12)
    ndt = {"slope": S, "mean_velocity": 0.068 * 0.05 / 0.45**2 * S / (1 - (S / 0.45)**2)}
    with pytest.raises(vibroheap.RunError, match="did not converge") as failed:
        vibroheap.fit_law("ndt", ndt, free=["efficiency", "friction"], start={"friction": 0.9}, max_iterations=1, vibration_velocity=50.0)
    assert failed.value.exit_code == 4 and isinstance(failed.value, vibroheap.Error)


def _long_study():
    # The default heap on a fine grid for a long time: several seconds of work.
    return vibroheap.Study.load(DEFAULT).set("cell_size", 0.1).set("output_times", [0.0, 50.0]).set("frame_interval", 0.01).set(
        "rtol", 1e-9)


def test_ctrl_c_stops_a_run_as_sigint_does_and_python_keeps_its_handler(tmp_path):
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt, match="interrupted by SIGINT"):  # vibroheap's, not Python's after the run
        _long_study().run(out=tmp_path, plot=False, quiet=True, progress=None)
    timer.join()
    assert not list(tmp_path.glob("run.h5*")), "partial files are removed"
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    # The session goes on: the next run is not taken for interrupted.
    vibroheap.Study.load(DEFAULT).set("output_times", [0.0, 0.1]).run(out=tmp_path / "next", plot=False, quiet=True, progress=None)


def test_progress_reaches_a_callback_and_its_exception_stops_the_run(tmp_path):
    reports = []
    vibroheap.Study.load(DEFAULT).set("output_times", [0.0, 0.5]).run(out=tmp_path / "a", plot=False, progress=reports.append)
    assert reports and reports[-1]["finished"] and reports[-1]["fraction"] == 1.0

    def fail(report):
        raise ValueError("stop here")

    with pytest.raises(ValueError, match="stop here"):
        _long_study().run(out=tmp_path / "b", plot=False, progress=fail)
    assert not list((tmp_path / "b").glob("run.h5*"))


# --- transport laws written in Python ----------------------------------------------------------

NDT_PARAMETERS = {"efficiency": {"default": 0.068, "doc": "c", "greater_than": 0},
                  "friction": {"default": 0.45, "doc": "μ", "greater_than": 0}}


def ndt_velocity(S, v_vib, efficiency, friction):
    """NDT (3.8) written in Python: v̄ = (c v_vib/μ²) S/(1 − (S/μ)²)"""
    return efficiency * v_vib / friction**2 * S / (1 - (S / friction)**2)


def ndt_slope_derivative(S, v_vib, efficiency, friction):
    x = (S / friction)**2
    return efficiency * v_vib / friction**2 * (1 + x) / (1 - x)**2


vibroheap.transport_law("python_ndt", NDT_PARAMETERS, critical_slope="friction")(ndt_velocity)
vibroheap.transport_law("python_ndt_exact", NDT_PARAMETERS, critical_slope="friction", slope_derivative=ndt_slope_derivative)(ndt_velocity)

FITS = [{"type": "law", "analyses": "LAW", "free": ["efficiency", "friction"], "data": "mean_velocity", "missing": "drop",
         "law": {"type": "LAW"}},
        {"type": "law", "analyses": "LAW", "free": ["efficiency", "friction"], "data": "profiles",
         "law": {"type": "LAW", "efficiency": 0.06, "friction": 0.5}}]


def _run_law(law, out, relaxation=True):
    fits = [dict(f, analyses=law, law=dict(f["law"], type=law)) for f in (FITS if relaxation else FITS[:1])]
    # The default heap on a 1 mm grid to 0.5 s: the relaxation fit through a Python law differences
    # 1 + 2N solver runs an iteration, each calling Python at every evaluation of the law.
    study = (vibroheap.Study.load(DEFAULT).set("cell_size", 1.0).set("output_times", [0.0, 0.5]).set("frame_interval", 0.05)
             .set("laws", [{"type": law}]).set("fits", fits))
    return study.run(out=out, plot=False, quiet=True, progress=None)


def test_a_law_written_in_python_runs_and_fits_as_the_builtin_law(tmp_path):
    builtin = _run_law("ndt", tmp_path / "builtin")
    h_builtin = builtin.profiles("h").h
    for law in ("python_ndt", "python_ndt_exact"):  # dV/dS by central differences, and given
        relaxation = law == "python_ndt"  # differenced through the solver: 1 + 2N runs calling Python, once is enough
        run = _run_law(law, tmp_path / law, relaxation)
        h = run.profiles("h").h
        assert np.max(np.abs(h - h_builtin)) <= 1e-10 * np.max(h_builtin), law
        for form in ["law_" + law] + (["law_" + law + "_1"] if relaxation else []):  # the curve, then the relaxation
            ours = run.fit(f"h_{law}", form)
            theirs = builtin.fit("h_ndt", form.replace(law, "ndt"))
            assert np.all(np.abs(ours.value - theirs.value) <= theirs.stddev / 100), (law, form, ours.value, theirs.value)
    assert vibroheap.describe("transport_law/python_ndt")["summary"].startswith("NDT (3.8) written in Python")


def test_a_python_law_that_raises_stops_the_run_with_its_exception(tmp_path):
    @vibroheap.transport_law("python_broken", {"k": {"default": 1.0, "unit": "mm^2/s"}}, depth_weighted=False)
    def broken(S, v_vib, k):
        raise ZeroDivisionError("the law's own bug")

    with pytest.raises(ZeroDivisionError, match="the law's own bug"):
        vibroheap.Study.load(DEFAULT).set("laws", [{"type": "python_broken"}]).run(out=tmp_path, plot=False, quiet=True)
    assert not list(tmp_path.glob("run.h5*"))

    @vibroheap.transport_law("python_broken", {"k": {"default": 1.0, "unit": "mm^2/s"}}, depth_weighted=False)  # replaced
    def scalar(S, v_vib, k):
        return 1.0

    with pytest.raises(vibroheap.RunError, match="returned 1 values for"):
        vibroheap.Study.load(DEFAULT).set("laws", [{"type": "python_broken"}]).run(out=tmp_path, plot=False, quiet=True)
    with pytest.raises(vibroheap.StudyError, match="built in"):
        vibroheap.transport_law("ndt", NDT_PARAMETERS)(ndt_velocity)


# --- sweeps ------------------------------------------------------------------------------------


def test_a_sweep_from_python_runs_resumes_and_returns_the_ensemble_table(tmp_path):
    study = vibroheap.Study.load(DEFAULT).set("output_times", [0.0, 0.5, 1.0])
    amplitudes = [0.03, 0.04, 0.05]
    ensemble = study.sweep(tmp_path, {"excitation.amplitude": amplitudes}, jobs=2, plot=False, quiet=True)
    table = ensemble.table()
    assert list(table["excitation.amplitude"]) == amplitudes and table.attrs["units"]["excitation.amplitude"] == "mm"
    efficiency = table["fits/h_ndt/ndt/efficiency"].to_numpy()
    assert np.all(np.isfinite(efficiency)) and np.all(table["fits/h_ndt/ndt/efficiency_sigma"] > 0)
    # The points' run files are the ones the table came from (each fit its v_vib from its amplitude).
    assert ensemble.run(1).fit("h_ndt", "ndt")["efficiency"][0] == pytest.approx(efficiency[1], rel=1e-6)
    # Run again: every point is finished, none runs again.
    stamps = [(p / "run.h5").stat().st_mtime_ns for p in ensemble.points]
    study.sweep(tmp_path, {"excitation.amplitude": amplitudes}, jobs=2, plot=False, quiet=True)
    assert stamps == [(p / "run.h5").stat().st_mtime_ns for p in ensemble.points]


def test_a_sweep_of_a_python_law_is_refused_with_what_to_do_instead(tmp_path):
    study = vibroheap.Study.load(DEFAULT).set("laws", [{"type": "python_ndt"}])
    with pytest.raises(vibroheap.StudyError, match="laws defined in Python .*python_ndt.* do not exist"):
        study.sweep(tmp_path, {"seed": [1, 2]}, plot=False, quiet=True)


# --- a DEM run from Python ---------------------------------------------------------------------


def _reduced_dem_heap():
    # The reduced 2D heap of the CLI tests (tests/cli/cli_fixture.hpp), vibrated long enough to be
    # interrupted after its first checkpoint.
    study = vibroheap.Study.load(SOURCE / "studies/dem_heap_2d/study.toml")
    for key, value in {"radius": 8.0, "settle_time": 40.0, "vibration_time": 0.6, "excitation.ramp_time": 0.05,
                       "snapshot_interval": 0.02, "positions": [2.0, 4.0, 6.0], "analysis.slope_window": 3.0, "threads": 1,
                       "fits.0.fix_friction": True, "fits.0.friction": 1.0, "checkpoint_steps": 2500}.items():
        study.set(key, value)
    return study


def _interrupt_after_the_first_checkpoint(out):
    def interrupt():
        for _ in range(600):
            if (out / "checkpoint.h5").exists():
                break
            threading.Event().wait(0.05)
        os.kill(os.getpid(), signal.SIGINT)

    watcher = threading.Thread(target=interrupt)
    watcher.start()
    with pytest.raises(KeyboardInterrupt, match="(?s)checkpoint written to .*continue with: vibroheap resume"):
        _reduced_dem_heap().run(out=out, plot=False, quiet=True, progress=None)
    watcher.join()
    assert (out / "checkpoint.h5").exists() and not (out / "run.h5").exists()


def test_ctrl_c_during_a_dem_run_leaves_a_checkpoint_that_python_resumes(tmp_path):
    out = tmp_path / "dem"
    _interrupt_after_the_first_checkpoint(out)
    run = vibroheap.resume(out, plot=False, quiet=True, progress=None)
    assert run.path == out / "run.h5" and run.fits()["h"]["ndt"].fixed == [False, True]
    with pytest.raises(vibroheap.FileError, match="no checkpoint"):
        vibroheap.resume(tmp_path / "nothing_here", plot=False, quiet=True)


def test_ctrl_c_during_a_dem_run_keeps_its_checkpoint_and_the_cli_resumes_it(tmp_path):
    out = tmp_path / "dem"

    _interrupt_after_the_first_checkpoint(out)
    subprocess.run([BINARY, "resume", out, "--quiet", "--no-plot"], check=True, capture_output=True)
    run = vibroheap.open(out)
    positions = run.read("/particles/grains/position/value")
    assert positions.ndim == 3 and not positions.flags.owndata
    assert run.fits()["h"]["ndt"].fixed == [False, True]
