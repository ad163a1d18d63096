"""What a transport law written in Python costs against the same law in C++ (issue 39).

The default study's heap (thesis grid, 80 cells, to 5 s) relaxed under the built-in NDT law and
under the same law written in Python (dV/dS by the module's central differences, and given), with
no analysis or fit: the best of 5 of the solver's own wall time (the run file's /profiles/h
attribute `wall_time`), and of the whole Study.run (files and frames included).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_law_bench.py [cell_size_mm, default 0.5]
"""

import sys
import tempfile
import time
import tomllib
from pathlib import Path

import vibroheap

ROOT = Path(__file__).resolve().parents[1]
CELL = float(sys.argv[1]) if len(sys.argv) > 1 else 0.5


@vibroheap.transport_law("bench_python_ndt", {"efficiency": {"default": 0.068}, "friction": {"default": 0.45}}, critical_slope="friction")
def ndt(S, v_vib, efficiency, friction):
    return efficiency * v_vib / friction**2 * S / (1 - (S / friction)**2)


def slope_derivative(S, v_vib, efficiency, friction):
    x = (S / friction)**2
    return efficiency * v_vib / friction**2 * (1 + x) / (1 - x)**2


vibroheap.transport_law("bench_python_ndt_exact", {"efficiency": {"default": 0.068}, "friction": {"default": 0.45}},
                        critical_slope="friction", slope_derivative=slope_derivative)(ndt)

with open(ROOT / "studies/continuum_relaxation/study.toml", "rb") as f:
    base = tomllib.load(f)
for key in ("analysis", "fits"):
    base.pop(key)
base.update(cell_size=CELL, output_times=[0.0, 5.0])


def best_run(law):
    solver, whole = [], []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(5):
            study = vibroheap.Study.from_dict(dict(base, laws=[{"type": law}]))
            t0 = time.perf_counter()
            run = study.run(out=out, plot=False, quiet=True, progress=None, overwrite=True)
            whole.append(time.perf_counter() - t0)
            solver.append(run.attributes("/profiles/h")["wall_time"])
        h = run.profiles("h").h.copy()
    return min(solver), min(whole), h


solver_ref, whole_ref, h_ref = best_run("ndt")
print(f"default heap, {round(40 / CELL)} cells, to 5 s, best of 5: the solver | the whole Study.run (no analysis or fits)")
print(f"  ndt (C++)                   {solver_ref * 1e3:7.1f} ms           | {whole_ref * 1e3:7.1f} ms")
for law, what in (("bench_python_ndt", "Python, dV/dS differenced"), ("bench_python_ndt_exact", "Python, dV/dS given")):
    solver, whole, h = best_run(law)
    difference = abs(h - h_ref).max() / abs(h_ref).max()
    print(f"  {what:27s} {solver * 1e3:7.1f} ms ({solver / solver_ref:4.1f}×)   | {whole * 1e3:7.1f} ms ({whole / whole_ref:4.1f}×)"
          f"   profiles differ by {difference:.1e}")
