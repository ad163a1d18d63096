#!/usr/bin/python3
"""Check the numbers a study README quotes against the run that produces them (issue 17).

usage: check_readme_numbers.py VIBROHEAP_BINARY README.md [WORK_DIR]

A README's results are tables introduced by a line

    Measured by `build/vibroheap run studies/<study>/study.toml [--set ...]` (seed 1, commit abc1234):

whose columns include `vibroheap` (the value as printed: "0.0693 ± 0.0003", "3.75 mm",
"5.70×10⁻² m/s") and `/summary` (the name of the run file's /summary entry, or
`ensemble.csv:<row>:<column>` for a sweep's results table). The command is run as printed (with
--out, --no-plot, -q added) and every value must equal the run's at the printed precision: half a
unit in the last printed digit. Exit 1 and a list of differences otherwise.
"""
import csv
import os
import re
import shlex
import subprocess
import sys
import tempfile

import h5py
import numpy as np

SUPERSCRIPT = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺", "0123456789-+")
NUMBER = re.compile(r"([-+−]?\d+(?:\.\d+)?)(?:\s*×\s*10([⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺]+)|[eE]([-+]?\d+))?")


def parse(text):
    """(value, half-unit of its last digit) of the first number in `text`, or None."""
    m = NUMBER.search(text)
    if not m:
        return None
    mantissa = m.group(1).replace("−", "-")
    exponent = int(m.group(2).translate(SUPERSCRIPT)) if m.group(2) else int(m.group(3)) if m.group(3) else 0
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return float(mantissa) * 10.0 ** exponent, 0.5 * 10.0 ** (exponent - decimals), m.end()


def summary_of(out_dir):
    values = {}
    path = os.path.join(out_dir, "run.h5") if os.path.exists(os.path.join(out_dir, "run.h5")) else os.path.join(out_dir, "ensemble.h5")
    with h5py.File(path, "r") as f:
        if "summary" in f:
            for name, value, sigma in zip(f["summary/name"].asstr()[()], f["summary/value"][()], f["summary/sigma"][()]):
                values[name] = (value, sigma)
    csv_path = os.path.join(out_dir, "ensemble.csv")
    if os.path.exists(csv_path):
        rows = list(csv.DictReader(line for line in open(csv_path) if not line.startswith("#")))
        for i, row in enumerate(rows):
            for column, cell in row.items():
                try:
                    values["ensemble.csv:%d:%s" % (i, column)] = (float(cell), float(row.get(column + "_sigma", "nan")))
                except ValueError:
                    pass
    return values


def cells(line):
    """The cells of a markdown table row; `\\|` inside a cell (|∇h|) does not split it."""
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]


def tables(lines):
    """(command, header cells, rows of cells, line number) for each measured table."""
    i = 0
    while i < len(lines):
        m = re.match(r"\s*Measured by `([^`]+)`", lines[i])
        if not m:
            i += 1
            continue
        command, start = m.group(1), i
        i += 1
        while i < len(lines) and not lines[i].lstrip().startswith("|"):
            i += 1
        header = cells(lines[i])
        rows = []
        i += 2
        while i < len(lines) and lines[i].lstrip().startswith("|"):
            rows.append((i + 1, cells(lines[i])))
            i += 1
        yield command, header, rows, start + 1


def main(binary, readme, work):
    lines = open(readme, encoding="utf-8").read().split("\n")
    problems, checked = [], 0
    for n, (command, header, rows, where) in enumerate(tables(lines)):
        if "vibroheap" not in header or "/summary" not in header:
            problems.append("%s:%d: a measured table needs the columns 'vibroheap' and '/summary'" % (readme, where))
            continue
        args = shlex.split(command)
        if args[0] != "build/vibroheap":
            problems.append("%s:%d: the command must start with build/vibroheap" % (readme, where))
            continue
        out = os.path.join(work, "table%d" % n)
        run = [binary] + args[1:] + ["--out", out, "--no-plot", "-q"]
        done = subprocess.run(run, cwd=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(readme)))),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            problems.append("%s:%d: `%s` failed (exit %d): %s" % (readme, where, command, done.returncode, done.stderr.strip()[-300:]))
            continue
        summary = summary_of(out)
        vi, si = header.index("vibroheap"), header.index("/summary")
        for line, cells in rows:
            key, shown = cells[si].strip("`"), cells[vi]
            if key not in summary:
                problems.append("%s:%d: no /summary entry '%s' in the run" % (readme, line, key))
                continue
            printed = parse(shown)
            if printed is None:
                problems.append("%s:%d: no number in '%s'" % (readme, line, shown))
                continue
            value, sigma = summary[key]
            quoted, half, end = printed
            if not abs(value - quoted) <= half * (1 + 1e-9):
                problems.append("%s:%d: %s says %s, the run gives %.6g" % (readme, line, key, shown, value))
            rest = shown[end:]
            if "±" in rest:
                s = parse(rest[rest.index("±") + 1:])
                if s and not abs(sigma - s[0]) <= s[1] * (1 + 1e-9):
                    problems.append("%s:%d: %s says 1σ = %s, the run gives %.3g" % (readme, line, key, rest.strip(), sigma))
            checked += 1
    for p in problems:
        print(p)
    print("%s: %d numbers checked, %d problems" % (readme, checked, len(problems)))
    return 1 if problems or checked == 0 else 0


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as work:
        sys.exit(main(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else work))
