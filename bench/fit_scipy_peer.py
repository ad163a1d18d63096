#!/usr/bin/python3
"""scipy peer of bench/fit_bench.cpp: curve_fit of c (mu fixed) to the CSV it writes.
Prints the best of 7 wall times [s], c and its 1-sigma."""
import sys
import time

import numpy as np
from scipy.optimize import curve_fit

V = 0.04e-3 * 2 * np.pi * 200
MU = 0.45


def ndt(S, c):
    return c * V / MU**2 * S / (1 - (S / MU) ** 2)


d = np.loadtxt(sys.argv[1], delimiter=",")
best = float("inf")
for _ in range(7):
    t0 = time.perf_counter()
    p, C = curve_fit(ndt, d[:, 0], d[:, 1], p0=[0.05])
    best = min(best, time.perf_counter() - t0)
print(best, p[0], np.sqrt(C[0, 0]))
