"""A study run from Python against the same study run by the command line (issue 39: within 5 %).

The default study (and the reduced 2D DEM heap of the CLI tests), best of 5 wall times each:
`vibroheap run STUDY --out DIR --no-plot --quiet` as a process, and vibroheap.run(STUDY, out=DIR,
plot=False, quiet=True) in this process, alternating.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_vs_cli.py
"""

import subprocess
import tempfile
import time
import tomllib
from pathlib import Path

import vibroheap

ROOT = Path(__file__).resolve().parents[1]
CLI = ROOT / "build" / "vibroheap"
DEM = ["radius=8", "settle_time=40", "vibration_time=0.6", "excitation.ramp_time=0.05", "snapshot_interval=0.02",
       "positions=[2.0,4.0,6.0]", "analysis.slope_window=3.0", "threads=1", "fits.0.fix_friction=true", "fits.0.friction=1.0"]
CASES = [("default continuum study", ROOT / "studies/continuum_relaxation/study.toml", []),
         ("reduced 2D DEM heap", ROOT / "studies/dem_heap_2d/study.toml", DEM)]

for name, study_file, sets in CASES:
    cli_times, python_times = [], []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(5):
            command = [CLI, "run", study_file, "--out", f"{out}/cli", "--no-plot", "--quiet", "--overwrite"]
            for s in sets:
                command += ["--set", s]
            t0 = time.perf_counter()
            subprocess.run(command, check=True, capture_output=True)
            cli_times.append(time.perf_counter() - t0)
            study = vibroheap.Study.load(study_file)
            for s in sets:
                key, value = s.split("=", 1)
                study.set(key, tomllib.loads(f"v = {value}")["v"])
            t0 = time.perf_counter()
            study.run(out=f"{out}/py", plot=False, quiet=True, progress=None, overwrite=True)
            python_times.append(time.perf_counter() - t0)
    cli, py = min(cli_times), min(python_times)
    print(f"{name:26s} CLI {cli * 1e3:8.1f} ms   Python {py * 1e3:8.1f} ms   Python/CLI {py / cli:.3f}")
