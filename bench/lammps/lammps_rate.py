#!/usr/bin/python3
"""Particle-steps per second of all runs in a LAMMPS log together: the atom count is integrated
over the thermo lines (column Atoms, trapezoidally in the step; grains leave through the outflow)
and divided by the runs' "Loop time". The method of ../shared/bench/lammps/throughput.py.
usage: lammps_rate.py LOG"""
import re
import sys


def runs(path):
    header, rows, out = None, [], []
    for line in open(path, errors='replace'):
        w = line.split()
        if w and w[0] == 'Step' and any(c.lower() == 'atoms' for c in w):
            header, rows = [c.lower() for c in w], []
            continue
        if header is not None and w and re.match(r'^-?\d+$', w[0]) and len(w) == len(header):
            try:
                rows.append((int(w[0]), float(w[header.index('atoms')])))
            except ValueError:
                pass
            continue
        m = re.match(r'Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms', line)
        if m and header is not None:
            loop, steps, atoms = float(m[1]), int(m[3]), int(m[4])
            particle_steps = sum(0.5 * (a0 + a1) * (s1 - s0) for (s0, a0), (s1, a1) in zip(rows[:-1], rows[1:]))
            if len(rows) < 2:
                particle_steps = atoms * steps
            out.append((particle_steps, loop))
            header = None
    return out


if __name__ == '__main__':
    rr = runs(sys.argv[1])
    if not rr:
        sys.exit(f'lammps_rate.py: no finished run in {sys.argv[1]}')
    print(f"{sum(p for p, _ in rr) / sum(t for _, t in rr):.4g}")
