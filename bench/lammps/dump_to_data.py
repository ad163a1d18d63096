#!/usr/bin/python3
"""Writes a LAMMPS data file (atom_style sphere) from the last snapshot of a `dump custom` file of
the free grains (plain or gzipped), adding the thesis's base: 2D, grains of d = 1 touching on y = 0
over -R..R; 3D, grains of d = 1 on the integer grid inside radius R at z = 0. Free grains are
type 1, base 2. Both codes of the DEM benches read the file, so they start from the same grains.

--tile NXxNY (3D) repeats the heap and its base NX x NY times on a square grid of spacing
2R + 2 d, side by side without touching: heaps of 10^5 and 10^6 grains whose every grain sees
exactly the settled neighbourhood of the reference heap (dem_scaling.sh).

usage: dump_to_data.py DUMP R OUT [--tile NXxNY]"""
import gzip
import math
import sys

args = sys.argv[1:]
tile = (1, 1)
if '--tile' in args:
    k = args.index('--tile')
    tile = tuple(int(v) for v in args[k + 1].split('x'))
    del args[k:k + 2]
dump, R, out = args[0], float(args[1]), args[2]
opener = gzip.open if dump.endswith('.gz') else open
with opener(dump, 'rt') as f:
    lines = f.read().split('\n')
starts = [k for k, l in enumerate(lines) if l.startswith('ITEM: TIMESTEP')]
k = starts[-1]
n = int(lines[k + 3])
bounds = [list(map(float, lines[k + 5 + a].split()[:2])) for a in range(3)]
cols = lines[k + 8].split()[2:]
rows = [dict(zip(cols, map(float, l.split()))) for l in lines[k + 9:k + 9 + n]]
dim = 3 if 'z' in cols else 2
if dim == 2 and tile != (1, 1):
    sys.exit('dump_to_data.py: --tile is for 3D heaps')
base = []
if dim == 2:
    x = -R + 0.5
    while x < R:
        base.append((x, 0.0, 0.0))
        x += 1.0
else:
    m = int(math.floor(R))
    base = [(i, j, 0.0) for i in range(-m, m + 1) for j in range(-m, m + 1) if i * i + j * j <= R * R]
spacing = 2 * R + 2
shifts = [((a - (tile[0] - 1) / 2) * spacing, (b - (tile[1] - 1) / 2) * spacing)
          for a in range(tile[0]) for b in range(tile[1])]
if tile != (1, 1):
    bounds[0] = [bounds[0][0] + shifts[0][0], bounds[0][1] + shifts[-1][0]]
    bounds[1] = [bounds[1][0] + shifts[0][1], bounds[1][1] + shifts[-1][1]]
stride = 1 + max(int(r['id']) for r in rows)  # ids of the copies: id + t * stride
base_id = max(1000000, stride * len(shifts))
density = 4 / math.pi if dim == 2 else 6 / math.pi  # re-set by the deck in 2D (density/disc)
with open(out, 'w') as f:
    f.write(f'vibroheap bench heap from {dump} (tiles {tile[0]}x{tile[1]})\n\n')
    f.write(f'{(len(rows) + len(base)) * len(shifts)} atoms\n2 atom types\n\n')
    for a, name in enumerate('xyz'):
        f.write(f'{bounds[a][0]} {bounds[a][1]} {name}lo {name}hi\n')
    f.write('\nAtoms # sphere\n\n')
    for t, (sx, sy) in enumerate(shifts):
        for r in rows:
            f.write(f"{int(r['id']) + t * stride} 1 {2 * r['radius']:.9g} {density:.9g} {r['x'] + sx:.9g} "
                    f"{r['y'] + sy:.9g} {r.get('z', 0.0):.9g}\n")
    for t, (sx, sy) in enumerate(shifts):
        for b, (x, y, z) in enumerate(base):
            f.write(f'{base_id + t * len(base) + b} 2 1 {density:.9g} {x + sx:.9g} {y + sy:.9g} {z:.9g}\n')
    if any('vx' in r for r in rows):
        f.write('\nVelocities\n\n')
        for t in range(len(shifts)):
            for r in rows:
                f.write(f"{int(r['id']) + t * stride} {r.get('vx', 0.0):.9g} {r.get('vy', 0.0):.9g} {r.get('vz', 0.0):.9g} 0 0 0\n")
        for t in range(len(shifts)):
            for b in range(len(base)):
                f.write(f'{base_id + t * len(base) + b} 0 0 0 0 0 0\n')
