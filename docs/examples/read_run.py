#!/usr/bin/python3
"""Read every group of a vibroheap run file with h5py, into numpy and pandas (docs/python.md).

usage: read_run.py RUN.h5

Run by the test `Cli.ThePythonReadingExampleRuns` on a reduced DEM heap, so this file cannot rot.
Every dataset is SI and carries its unit in the `unit` attribute.
"""
import json
import sys

import h5py
import numpy as np
import pandas as pd

run = h5py.File(sys.argv[1], "r")


def unit(dataset):
    return dataset.attrs["unit"]


# Provenance: the resolved study as JSON, the seed, the version, and what the study implied.
params = run["parameters"].attrs
config = json.loads(params["config"])
print("study:", params["study"], "seed", params["seed"], "vibroheap", params["vibroheap_version"])
if "derived.vibration_velocity" in params:
    print("v_vib = %.4g %s" % (params["derived.vibration_velocity"], params["derived.vibration_velocity.unit"]))

# Surface profiles h(r, t): /profiles/<label>/{time, r, value[time, r]}.
h = run["profiles/h"]
t, r, value = h["time"][()], h["r"][()], h["value"][()]
print("profiles: %d times x %d radii, h(0) %.3g -> %.3g %s" % (len(t), len(r), value[0, 0], value[-1, 0], unit(h["value"])))
profiles = pd.DataFrame(value, index=pd.Index(t, name="time [s]"), columns=pd.Index(r, name="r [m]"))

# The profile analysis: [position, time bin] tables, one row per analysis position.
a = run["analysis/h"]
positions = a["positions"][()]
analysis = pd.concat(
    [pd.DataFrame({name: a[name][p] for name in ("slope", "height", "flux", "mean_velocity")}).assign(position=x)
     for p, x in enumerate(positions)], ignore_index=True)
print("analysis: %d bins at r = %s m" % (len(analysis), ", ".join("%.3g" % x for x in positions)))
print("  bins without v̄:", a.attrs["bins_without_mean_velocity"])

# Fits: /fits/<label>/<model>/{names, value, stddev, units, covariance, correlation, x, y, fitted}.
for label in run["fits"]:
    for model in run["fits"][label]:
        f = run["fits"][label][model]
        table = pd.DataFrame({"value": f["value"][()], "stddev": f["stddev"][()], "unit": f["units"].asstr()[()]},
                             index=f["names"].asstr()[()])
        print("fit %s/%s:" % (label, model))
        for name, row in table.iterrows():
            print("  %-12s %.4g ± %.2g %s" % (name, row.value, row.stddev, row.unit))
        covariance = f["covariance"][()]  # N x N, in the units above
        assert np.allclose(np.sqrt(np.diag(covariance)), f["stddev"][()])

# Observables: H5MD time series /observables/<name>/{step, time, value}.
for name in run["observables"]:
    o = run["observables"][name]
    if "time" in o:
        series = pd.Series(o["value"][()].reshape(len(o["time"]), -1)[:, 0], index=o["time"][()], name=name)
print("observables:", ", ".join(sorted(run["observables"])))

# Particles (DEM runs): H5MD /particles/grains/<field>/value[frame, grain, ...], NaN past `count`.
if "particles" in run:
    g = run["particles/grains"]
    n = int(g["count/value"][0])
    first = pd.DataFrame(g["position/value"][0, :n], columns=["x", "y", "z"][: g["position/value"].shape[2]])
    first["radius"] = g["radius/value"][0, :n]
    print("particles: %d snapshots, %d grains in the first, mean radius %.3g %s"
          % (g["count/value"].shape[0], n, first.radius.mean(), unit(g["radius/value"])))
    heap = dict(run["heap"].attrs)
    print("heap: tan(theta_c) = %.3f" % heap["tan_repose"])
