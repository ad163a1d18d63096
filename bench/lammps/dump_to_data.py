#!/usr/bin/python3
"""Writes a LAMMPS data file (atom_style sphere) from the last snapshot of a `dump custom` file of
the free grains, adding the thesis's base: 2D, grains of d = 1 touching on y = 0 over -R..R;
3D, grains of d = 1 on the integer grid inside radius R at z = 0. Free grains are type 1, base 2.
usage: dump_to_data.py DUMP R OUT"""
import math
import sys

dump, R, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
lines = open(dump).read().split('\n')
starts = [k for k, l in enumerate(lines) if l.startswith('ITEM: TIMESTEP')]
k = starts[-1]
n = int(lines[k + 3])
bounds = [list(map(float, lines[k + 5 + a].split()[:2])) for a in range(3)]
cols = lines[k + 8].split()[2:]
rows = [dict(zip(cols, map(float, l.split()))) for l in lines[k + 9:k + 9 + n]]
dim = 3 if 'z' in cols else 2
base = []
if dim == 2:
    x = -R + 0.5
    while x < R:
        base.append((x, 0.0, 0.0))
        x += 1.0
else:
    m = int(math.floor(R))
    base = [(i, j, 0.0) for i in range(-m, m + 1) for j in range(-m, m + 1) if i * i + j * j <= R * R]
with open(out, 'w') as f:
    f.write(f'vibroheap bench heap from {dump}\n\n{len(rows) + len(base)} atoms\n2 atom types\n\n')
    for a, name in enumerate('xyz'):
        f.write(f'{bounds[a][0]} {bounds[a][1]} {name}lo {name}hi\n')
    f.write('\nAtoms # sphere\n\n')
    density = 4 / math.pi if dim == 2 else 6 / math.pi  # re-set by the deck in 2D (density/disc)
    for r in rows:
        f.write(f"{int(r['id'])} 1 {2 * r['radius']:.9g} {density:.9g} {r['x']:.9g} {r['y']:.9g} {r.get('z', 0.0):.9g}\n")
    for b, (x, y, z) in enumerate(base):
        f.write(f'{1000000 + b} 2 1 {density:.9g} {x:.9g} {y:.9g} {z:.9g}\n')
    if any('vx' in r for r in rows):
        f.write('\nVelocities\n\n')
        for r in rows:
            f.write(f"{int(r['id'])} {r.get('vx', 0.0):.9g} {r.get('vy', 0.0):.9g} {r.get('vz', 0.0):.9g} 0 0 0\n")
        for b in range(len(base)):
            f.write(f'{1000000 + b} 0 0 0 0 0 0\n')
