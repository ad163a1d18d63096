#!/usr/bin/python3
"""Exit 0 when two vibroheap run files hold bitwise-equal datasets (NaN equal to NaN) and every
time axis is strictly increasing (no frame measured twice); print what differs otherwise.
Datasets only in B are allowed (a newer run may measure more); `--ignore PREFIX` skips A's
datasets under PREFIX (e.g. /summary, a table that grows with every new headline number).
usage: h5_compare.py A.h5 B.h5 [--ignore PREFIX ...]"""
import sys

import h5py
import numpy as np

a, b = h5py.File(sys.argv[1], 'r'), h5py.File(sys.argv[2], 'r')
ignored = [sys.argv[k + 1].strip('/') for k in range(3, len(sys.argv) - 1) if sys.argv[k] == '--ignore']
problems = []


def check(name, obj):
    if not isinstance(obj, h5py.Dataset) or any(name == p or name.startswith(p + '/') for p in ignored):
        return
    if name not in b:
        problems.append(f'{name}: missing from {sys.argv[2]}')
        return
    x, y = obj[()], b[name][()]
    if getattr(x, 'shape', None) != getattr(y, 'shape', None):
        problems.append(f'{name}: shape {x.shape} vs {y.shape}')
    elif isinstance(x, np.ndarray) and x.dtype.kind == 'f':
        if not np.array_equal(x, y, equal_nan=True):
            problems.append(f'{name}: values differ (max |Δ| = {np.nanmax(np.abs(x - y))})')
    elif not np.array_equal(x, y):
        problems.append(f'{name}: values differ')
    if name.endswith('/time') and x.ndim == 1 and x.size > 1 and not np.all(np.diff(y) > 0):
        problems.append(f'{name}: times in {sys.argv[2]} are not strictly increasing (a frame was written twice)')


a.visititems(check)
print('\n'.join(problems) if problems else 'equal')
sys.exit(1 if problems else 0)
