#!/usr/bin/python3
"""Seeded fuzzing of vibroheap's inputs (issue 13): no input crashes vibroheap or passes as a result.

Mutates every shipped study file, the shipped lab CSV, a table CSV, a small run file, a DEM
checkpoint, a finished sweep directory (sweep.json, point.json, the points' run files), LAMMPS
dumps and the output tables of a LAMMPS run (bytes flipped, lines dropped, duplicated or swapped,
keys renamed, numbers replaced by 0, -1, 1e308, inf, nan and beyond 64 bits, huge strings, strings
with control characters, deep nesting, truncation, damaged HDF5 datasets) and feeds each mutant to
`validate`, `export lammps`, `analyze`, `fit`, `plot`, `resume`, `collect`, `import lammps` or
`run --engine lammps` (a stand-in `lmp` that hands back the mutated tables).

The property, for every case: the process exits by itself within the time bound with a code that
docs/errors.md documents (0, 2, 3, 4, 5), never by a signal; it says nothing "internal" (an
exception vibroheap did not expect); it leaves no `*.partial` file; and a failed command leaves
no run.h5 in its fresh output directory; no command of a study string runs (no file PWNED appears,
no line of an exported deck starts with `shell`); a `collect` that exits 0 lists a point as done
only when its run file is there.

usage: fuzz.py --binary build/vibroheap [--runner build/tests/fuzz_runner] [--cases N] [--seed S] [--jobs J]
               [--work DIR] [--timeout T]
Prints one line per finding and a summary; exits 1 when any case breaks the property.
"""
import argparse
import concurrent.futures
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

DOCUMENTED = {0, 2, 3, 4, 5}
WEIRD_NUMBERS = ["0", "-1", "1e308", "-1e308", "inf", "-inf", "nan", "1e-320", "99999999999999999999", "0.0", "1e5"]
# TOML strings that would run `touch PWNED` if they reached a shell or a LAMMPS deck unescaped.
CONTROL_STRINGS = ["a\\nshell touch PWNED\\n#", "x\\r\\nshell touch PWNED", "\\u0000\\u0001\\u001b[31m", "$(touch PWNED)",
                   "; touch PWNED", "`touch PWNED`", "a&\\nshell touch PWNED", "../../PWNED", "/tmp/PWNED_abs"]
SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


# ---------------------------------------------------------------- text mutations
def mutate_lines(lines, kind, rng, max_char):
    """The mutations every text input gets; returns the new lines, or None for another kind."""
    if kind == "flip":
        s = "\n".join(lines)
        if s:
            i = rng.randrange(len(s))
            s = s[:i] + chr(rng.randrange(1, max_char)) + s[i + 1:]
        return s.split("\n")
    if kind == "drop":
        if lines:
            del lines[rng.randrange(len(lines))]
        return lines
    if kind == "dup":
        if lines:
            i = rng.randrange(len(lines))
            lines.insert(i, lines[i])
        return lines
    if kind == "swap":
        if len(lines) > 1:
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        return lines
    if kind == "truncate":
        s = "\n".join(lines)
        return s[:rng.randrange(len(s) + 1)].split("\n")
    return None


def mutate_toml(text, rng):
    lines = text.split("\n")
    for _ in range(rng.randint(1, 3)):
        kind = rng.choice(["flip", "drop", "dup", "swap", "rename", "number", "number", "string", "deep",
                           "truncate", "bom", "crlf", "table", "control"])
        common = mutate_lines(lines, kind, rng, 256)
        if common is not None:
            lines = common
        elif kind == "rename":
            keyed = [i for i, l in enumerate(lines) if "=" in l and not l.lstrip().startswith("#")]
            if keyed:
                i = rng.choice(keyed)
                key, rest = lines[i].split("=", 1)
                key = key.rstrip()
                if key:
                    j = rng.randrange(len(key))
                    key = key[:j] + rng.choice("abcxyz_") + key[j + 1:]
                lines[i] = key + " =" + rest
        elif kind == "number":
            numeric = [i for i, l in enumerate(lines) if re.search(r"=\s*[-+0-9.]", l)]
            if numeric:
                i = rng.choice(numeric)
                lines[i] = re.sub(r"(=\s*)[-+0-9.eE_]+", lambda m: m.group(1) + rng.choice(WEIRD_NUMBERS), lines[i], count=1)
        elif kind == "string":
            keyed = [i for i, l in enumerate(lines) if "=" in l]
            if keyed:
                i = rng.choice(keyed)
                lines[i] = lines[i].split("=", 1)[0] + '= "' + "x" * rng.choice([1000, 100000]) + '"'
        elif kind == "control":
            # A string with control characters and a LAMMPS command after a newline, in any key.
            keyed = [i for i, l in enumerate(lines) if "=" in l and not l.lstrip().startswith("[")]
            if keyed:
                i = rng.choice(keyed)
                lines[i] = lines[i].split("=", 1)[0] + '= "' + rng.choice(CONTROL_STRINGS) + '"'
        elif kind == "deep":
            depth = rng.choice([70, 1000, 20000])
            opener, closer = rng.choice([("[", "]"), ("{a = ", "}")])
            lines.insert(rng.randrange(len(lines) + 1), "deep = " + opener * depth + "1" + closer * depth)
        elif kind == "bom":
            lines[0] = "\ufeff" + lines[0]
        elif kind == "crlf":
            lines = [l + "\r" for l in lines]
        elif kind == "table":
            lines.insert(rng.randrange(len(lines) + 1), rng.choice(["[excitation]", "[[fits]]", "[contact]", "[analysis]",
                                                                    "type = 3", "[x.y.z]", "seed = -5"]))
    return "\n".join(lines)


def mutate_csv(text, rng):
    lines = text.split("\n")
    for _ in range(rng.randint(1, 3)):
        kind = rng.choice(["flip", "drop", "dup", "swap", "cell", "cell", "cell", "truncate", "header", "column"])
        common = mutate_lines(lines, kind, rng, 128)
        if common is not None:
            lines = common
        elif kind == "cell":
            data = [i for i, l in enumerate(lines) if "," in l and not l.startswith("#")]
            if data:
                i = rng.choice(data)
                cells = lines[i].split(",")
                cells[rng.randrange(len(cells))] = rng.choice(WEIRD_NUMBERS + ["", "NA", "abc", "1,2", " 3 "])
                lines[i] = ",".join(cells)
        elif kind == "header":
            heads = [i for i, l in enumerate(lines) if l.startswith("#")]
            if heads:
                i = rng.choice(heads)
                lines[i] = rng.choice(["# units: time=s, r=furlong, h=mm", "# geometry: spherical", "# units:", "#",
                                       "# units: time=s, r=mm"])
        elif kind == "column":
            data = [i for i, l in enumerate(lines) if "," in l]
            if data:
                i = rng.choice(data)
                lines[i] += ",1"
    return "\n".join(lines)


def mutate_dump(text, rng):
    """A LAMMPS dump: its lines, and numbers of its atom lines replaced."""
    lines = text.split("\n")
    for _ in range(rng.randint(1, 3)):
        kind = rng.choice(["flip", "drop", "dup", "swap", "truncate", "atom", "atom", "atom", "count", "columns"])
        common = mutate_lines(lines, kind, rng, 128)
        if common is not None:
            lines = common
        elif kind == "atom":
            atoms = [i for i, l in enumerate(lines) if l and l[0].isdigit() and len(l.split()) >= 5]
            if atoms:
                i = rng.choice(atoms)
                cells = lines[i].split()
                cells[rng.randrange(len(cells))] = rng.choice(WEIRD_NUMBERS + ["1e300", "-0.5", "abc", "0x10"])
                lines[i] = " ".join(cells)
        elif kind == "count":
            counts = [i + 1 for i, l in enumerate(lines) if l.startswith("ITEM: NUMBER OF ATOMS") and i + 1 < len(lines)]
            if counts:
                lines[rng.choice(counts)] = rng.choice(["0", "-1", "1e12", "nan", "99999999", "3"])
        elif kind == "columns":
            heads = [i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")]
            if heads:
                lines[rng.choice(heads)] = rng.choice(["ITEM: ATOMS id type x y", "ITEM: ATOMS id type x y z radius",
                                                       "ITEM: ATOMS radius id type x y", "ITEM: ATOMS"])
    return "\n".join(lines)


def mutate_table(text, rng):
    """A LAMMPS output table (# comments, rows of space-separated numbers)."""
    lines = text.split("\n")
    kind = rng.choice(["flip", "drop", "dup", "truncate", "cell", "cell", "cell"])
    common = mutate_lines(lines, kind, rng, 128)
    if common is not None:
        return "\n".join(common)
    rows = [i for i, l in enumerate(lines) if l and not l.startswith("#")]
    if rows:
        i = rng.choice(rows)
        cells = lines[i].split()
        if cells:
            cells[rng.randrange(len(cells))] = rng.choice(WEIRD_NUMBERS + ["-nan", "1e300", "x"])
            lines[i] = " ".join(cells)
    return "\n".join(lines)


def mutate_json(text, rng):
    """sweep.json or point.json: a value replaced, a key dropped, or the text damaged."""
    import json
    try:
        data = json.loads(text)
    except ValueError:
        return text[:rng.randrange(len(text) + 1)]
    kind = rng.choice(["value", "value", "drop", "text", "point"])
    if kind == "text":
        return text[:rng.randrange(len(text) + 1)]
    if not isinstance(data, dict) or not data:
        return text
    key = rng.choice(sorted(data))
    if kind == "drop":
        del data[key]
    elif kind == "point" and isinstance(data.get("points"), list) and data["points"]:
        p = rng.choice(data["points"])
        p[rng.choice(["name", "index", "values"])] = rng.choice(["../../escape", "/", 7, None, {"a": 1}, "a" * 300])
    else:
        data[key] = rng.choice([None, 1e308, -1, "", "nan", [], {}, "x\nshell touch PWNED", "../../PWNED", True,
                                "type = \"continuum_relaxation\"\nradius = 1e300\n"])
    return json.dumps(data)


def mutate_bytes(data, rng):
    data = bytearray(data)
    kind = rng.choice(["flip", "flip", "zero", "truncate"])
    if kind == "flip":
        for _ in range(rng.choice([1, 4, 32])):
            data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
    elif kind == "zero":
        start = rng.randrange(len(data))
        length = rng.choice([8, 64, 1024])
        data[start:start + length] = bytes(min(length, len(data) - start))
    else:
        data = data[:rng.randrange(len(data))]
    return bytes(data)


def mutate_checkpoint(path, out, rng):
    """Semantic damage of a checkpoint (h5py): a value replaced, a dataset dropped or resized."""
    import h5py
    import numpy as np
    shutil.copy(path, out)
    with h5py.File(out, "r+") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        name = rng.choice(names)
        values = f[name][()]
        kind = rng.choice(["value", "value", "value", "drop", "resize", "phase"])
        if kind == "value" and np.size(values) > 0:
            flat = np.array(values, dtype=float).reshape(-1)
            flat[rng.randrange(flat.size)] = rng.choice([np.nan, np.inf, -1.0, 1e308, 4e9, 0.5, -1e9, 1e15])
            del f[name]
            f[name] = flat.reshape(np.shape(values))
        elif kind == "drop":
            del f[name]
        elif kind == "resize":
            flat = np.array(values, dtype=float).reshape(-1)
            del f[name]
            f[name] = flat[:max(0, flat.size - rng.randint(1, 3))] if rng.random() < 0.5 else np.concatenate([flat, flat[:3]])
        elif kind == "phase":
            f["study/texts"].attrs["phase"] = rng.choice(["vibrate", "settle", "boiling", ""])


# ---------------------------------------------------------------- the corpus
# The CLI tests' reduced 2D heap (cli_fixture.hpp), with μ fixed: three points after 0.1 s often
# do not curve enough for a free fit, which then refuses them (exit 4).
REDUCED_DEM = [os.path.join(SOURCE, "studies", "dem_heap_2d", "study.toml"), "--quiet", "--no-plot",
               "--set", "radius=8", "--set", "settle_time=40", "--set", "vibration_time=0.1",
               "--set", "excitation.ramp_time=0.05", "--set", "snapshot_interval=0.02", "--set", "positions=[2.0,4.0,6.0]",
               "--set", "analysis.positions=[2.0,4.0,6.0]", "--set", "analysis.slope_window=3.0", "--set", "threads=1",
               "--set", "fits.0.fix_friction=true", "--set", "fits.0.friction=1.0"]

# The stand-in lmp of `run --engine lammps` cases: it runs in CASE/out/lammps and hands back the
# outputs the case left in CASE/lammps_outputs (a real run's, one file mutated).
STAND_IN_LMP = """#!/bin/sh
cp ../../lammps_outputs/* . 2>/dev/null
echo 'LAMMPS (stand-in)'
exit 0
"""


def make_corpus(binary, work):
    corpus = {"study": [], "csv": [], "table": [], "run": [], "checkpoint": []}
    studies = os.path.join(SOURCE, "studies")
    for name in sorted(os.listdir(studies)):
        folder = os.path.join(studies, name)
        if os.path.exists(os.path.join(folder, "study.toml")):
            copy = os.path.join(work, "studies", name)
            shutil.copytree(folder, copy, ignore=shutil.ignore_patterns("*.md", "*.cpp"))
            corpus["study"].append((copy, open(os.path.join(copy, "study.toml")).read()))
    corpus["csv"].append(open(os.path.join(studies, "fit_lab_data", "sample_profiles.csv")).read())
    rows = ["# units: slope=1, mean_velocity=mm/s", "slope,mean_velocity"]
    for i in range(1, 21):
        s = 0.02 * i
        rows.append(f"{s:.6g},{0.068 * 50.265 / 0.2025 * s / (1 - s * s / 0.2025):.6g}")
    corpus["table"].append("\n".join(rows) + "\n")
    # A small run file with profiles, an analysis and fits; a small DEM run with its checkpoint.
    seed_dir = os.path.join(work, "seed")
    subprocess.run([binary, "run", os.path.join(studies, "continuum_relaxation", "study.toml"), "--out",
                    os.path.join(seed_dir, "relax"), "--quiet", "--no-plot", "--set", "cell_size=2.0",
                    "--set", "output_times=[0.0, 0.5, 1.0]"], check=True, stdout=subprocess.DEVNULL)
    corpus["run"].append(open(os.path.join(seed_dir, "relax", "run.h5"), "rb").read())
    subprocess.run([binary, "run", *REDUCED_DEM, "--out", os.path.join(seed_dir, "dem")], check=True, stdout=subprocess.DEVNULL)
    corpus["checkpoint"].append(os.path.join(seed_dir, "dem"))
    # A finished sweep of two points (the small relaxation), to tamper with and collect.
    subprocess.run([binary, "run", os.path.join(studies, "continuum_relaxation", "study.toml"), "--out",
                    os.path.join(seed_dir, "sweep"), "--quiet", "--no-plot", "--set", "cell_size=2.0",
                    "--set", "output_times=[0.0, 0.5, 1.0]", "--sweep", "excitation.amplitude=0.04,0.05"],
                   check=True, stdout=subprocess.DEVNULL)
    corpus["sweep"] = os.path.join(seed_dir, "sweep")
    # LAMMPS dumps: two frames of three layers of grains on a base, as `import lammps` reads them.
    frames = []
    for frame in range(2):
        atoms = [f"{i + 1} 2 {-9.5 + i} 0 0.5 0 0" for i in range(20)]
        atoms += [f"{len(atoms) + 20 * (layer - 1) + i + 1} 1 {-9.5 + i} {layer + 0.01 * frame} 0.5 0.001 -0.002"
                  for layer in (1, 2, 3) for i in range(20)]
        frames.append(f"ITEM: TIME\n{0.5 * frame}\nITEM: TIMESTEP\n{1000 * frame}\nITEM: NUMBER OF ATOMS\n{len(atoms)}\n"
                      "ITEM: BOX BOUNDS ff ff pp\n-10 10\n-4 10\n-0.5 0.5\nITEM: ATOMS id type x y radius vx vy\n" + "\n".join(atoms))
    corpus["dump"] = "\n".join(frames) + "\n"
    # A LAMMPS run of the reduced heap: its outputs are what the stand-in lmp hands back, mutated.
    corpus["lammps"] = None
    if shutil.which("lmp"):
        subprocess.run([binary, "run", *REDUCED_DEM, "--out", os.path.join(seed_dir, "lammps"), "--engine", "lammps"],
                       check=True, stdout=subprocess.DEVNULL)
        ldir = os.path.join(seed_dir, "lammps", "lammps")
        corpus["lammps"] = {f: open(os.path.join(ldir, f), "rb").read() for f in sorted(os.listdir(ldir))
                            if f.endswith((".txt", ".dump")) and not f.startswith("log")}
    return corpus


def make_case(index, rng, corpus, work):
    """One case: (description, argv, cwd, out_dir)."""
    case_dir = os.path.join(work, "cases", str(index))
    os.makedirs(case_dir)
    out = os.path.join(case_dir, "out")
    kinds, weights = ["study", "csv", "table", "run", "checkpoint", "sweep", "dump", "lammps"], [70, 5, 9, 5, 2, 4, 4, 1]
    if corpus["lammps"] is None:
        weights[-1] = 0
    kind = rng.choices(kinds, weights=weights)[0]
    if kind == "study":
        folder, text = rng.choice(corpus["study"])
        mutant = mutate_toml(text, rng)
        if "dem_heap" in os.path.basename(folder) and "initial_state" not in text and rng.random() < 0.2:
            # Exported as a LAMMPS deck from a folder whose name holds a newline and a command; the
            # study itself valid, or with one string made of control characters and commands.
            mutant = text
            if rng.random() < 0.5:
                keyed = [l for l in text.split("\n") if re.match(r'\s*\w+\s*=\s*"', l)]
                if keyed:
                    line = rng.choice(keyed)
                    mutant = text.replace(line, line.split("=", 1)[0] + '= "' + rng.choice(CONTROL_STRINGS) + '"', 1)
            evil = os.path.join(case_dir, "x\nshell touch PWNED\n#")
            shutil.copytree(folder, evil, ignore=shutil.ignore_patterns("fuzz_*"))
            path = os.path.join(evil, "study.toml")
            with open(path, "w", encoding="utf-8", errors="surrogateescape") as f:
                f.write(mutant)
            return (f"export lammps {os.path.basename(folder)} mutant", ["export", "lammps", path, "--out", out],
                    case_dir, out, None)
        path = os.path.join(folder, f"fuzz_{index}.toml")
        with open(path, "w", encoding="utf-8", errors="surrogateescape") as f:
            f.write(mutant)
        return f"validate {os.path.basename(folder)} mutant", ["validate", path], case_dir, out, path
    if kind == "sweep":
        # A copy of the finished sweep with its record, a point's record or a point's run file damaged.
        shutil.copytree(corpus["sweep"], out)
        points = sorted(os.listdir(os.path.join(out, "points")))
        target = rng.choice(["sweep.json", "sweep.json", "point.json", "run.h5", "swap", "delete"])
        point = os.path.join(out, "points", rng.choice(points))
        if target == "sweep.json" or target == "point.json":
            path = os.path.join(out, "sweep.json") if target == "sweep.json" else os.path.join(point, "point.json")
            text = open(path).read()
            with open(path, "w") as f:
                f.write(mutate_json(text, rng))
        elif target == "run.h5":
            path = os.path.join(point, "run.h5")
            data = open(path, "rb").read()
            with open(path, "wb") as f:
                f.write(mutate_bytes(data, rng))
        elif target == "swap":  # another point's run file in its place
            other = [p for p in points if os.path.join(out, "points", p) != point][0]
            shutil.copy(os.path.join(out, "points", other, "run.h5"), os.path.join(point, "run.h5"))
        else:
            os.remove(os.path.join(point, "run.h5"))
        return f"collect sweep mutant ({target})", ["collect", out, "--no-plot", "--quiet"], case_dir, out, None
    if kind == "dump":
        path = os.path.join(case_dir, "frames.dump")
        with open(path, "w") as f:
            f.write(mutate_dump(corpus["dump"], rng))
        return "import lammps dump mutant", ["import", "lammps", path, "--out", out, "--no-plot", "--quiet"], case_dir, out, None
    if kind == "lammps":
        outputs = os.path.join(case_dir, "lammps_outputs")
        os.makedirs(outputs)
        files = corpus["lammps"]
        victim = rng.choice(sorted(files))
        for name, data in files.items():
            if name == victim:
                text = data.decode("utf-8", "replace")
                data = (mutate_dump(text, rng) if name.endswith(".dump") else mutate_table(text, rng)).encode("utf-8", "surrogateescape")
            with open(os.path.join(outputs, name), "wb") as f:
                f.write(data)
        return (f"run --engine lammps output mutant ({victim})", ["run", *REDUCED_DEM, "--out", out, "--engine", "lammps"],
                case_dir, out, None)
    if kind == "csv":
        path = os.path.join(case_dir, "profiles.csv")
        with open(path, "w") as f:
            f.write(mutate_csv(corpus["csv"][0], rng))
        return "analyze lab CSV mutant", ["analyze", path, "--out", out, "--no-plot", "--quiet"], case_dir, out, None
    if kind == "table":
        path = os.path.join(case_dir, "table.csv")
        with open(path, "w") as f:
            f.write(mutate_csv(corpus["table"][0], rng))
        model = rng.choice(["ndt", "ndt_surface", "roering1999", "aggregate --set column=slope"])
        return f"fit {model} table mutant", ["fit", *model.split(), path, "--out", out, "--no-plot", "--quiet"], case_dir, out, None
    if kind == "run":
        path = os.path.join(case_dir, "run.h5")
        with open(path, "wb") as f:
            f.write(mutate_bytes(corpus["run"][0], rng))
        verb = rng.choices(["analyze", "fit", "plot"], weights=[45, 45, 10])[0]  # plot starts matplotlib: ~1 s
        if verb == "analyze":
            return "analyze run-file mutant", ["analyze", path, "--group", "/profiles/h_ndt", "--out", out, "--no-plot", "--quiet"], case_dir, out, None
        if verb == "fit":
            return "fit run-file mutant", ["fit", "ndt", path, "--label", "h_ndt", "--out", out, "--no-plot", "--quiet"], case_dir, out, None
        return "plot run-file mutant", ["plot", case_dir, "--quiet"], case_dir, out, None
    # A copy of the finished DEM run with a damaged checkpoint, resumed.
    shutil.copytree(corpus["checkpoint"][0], out)
    checkpoint = os.path.join(out, "checkpoint.h5")
    if rng.random() < 0.5:
        data = open(checkpoint, "rb").read()
        with open(checkpoint, "wb") as f:
            f.write(mutate_bytes(data, rng))
        what = "bytes"
    else:
        mutate_checkpoint(os.path.join(corpus["checkpoint"][0], "checkpoint.h5"), checkpoint, rng)
        what = "values"
    os.remove(os.path.join(out, "run.h5"))
    return f"resume checkpoint mutant ({what})", ["resume", out, "--no-plot", "--quiet", "--threads", "1"], case_dir, out, None


def run_processes(binary, cases, jobs, timeout):
    """Each case as its own `vibroheap` process: (outcome, seconds, stderr) per case."""
    def one(case):
        _, args, cwd, _, _ = case
        started = time.monotonic()
        try:
            p = subprocess.run([binary, *args], cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, timeout=timeout)
        except subprocess.TimeoutExpired:
            return ("timeout", timeout, "")
        outcome = ("signal", -p.returncode) if p.returncode < 0 else ("exit", p.returncode)
        return (outcome, time.monotonic() - started, p.stderr.decode("utf-8", "replace"))
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(one, cases))


def run_in_process(runner, cases, timeout, work):
    """All cases through fuzz_runner, one loaded vibroheap running them in turn (~1 ms a start). A
    case that kills the runner or hangs is recorded and the runner restarts after it."""
    manifest, results = os.path.join(work, "manifest.tsv"), os.path.join(work, "results.txt")
    with open(manifest, "w", encoding="utf-8", errors="surrogateescape") as f:
        for _, args, cwd, _, _ in cases:
            f.write("\t".join(x.replace("\\", "\\\\").replace("\n", "\\n") for x in [cwd, *args]) + "\n")
    open(results, "w").close()
    outcomes, first = {}, 0
    while first < len(cases):
        p = subprocess.run([runner, manifest, results, str(first), str(timeout)], stdin=subprocess.DEVNULL)
        started = None
        for line in open(results).read().split("\n"):
            fields = line.split()
            if not fields:
                continue
            k = int(fields[0])
            if fields[1] == "start":
                started = k
            elif fields[1] == "exit":
                outcomes[k] = (("exit", int(fields[2])), float(fields[3]))
                started = None
            elif fields[1] == "timeout":
                outcomes[k] = ("timeout", float(fields[2]))
                started = None
        if started is not None and started not in outcomes:  # the runner ended in this case
            outcomes[started] = (("signal", -p.returncode) if p.returncode < 0 else ("exit", p.returncode), 0.0)
        first = max(outcomes) + 1 if outcomes else len(cases)
    out = []
    for k, case in enumerate(cases):
        err = open(os.path.join(case[2], "stderr.txt"), encoding="utf-8", errors="replace").read()
        outcome, seconds = outcomes[k]
        out.append((outcome, seconds, err))
    return out


def check(case, result, timeout):
    description, args, cwd, out, _ = case
    outcome, seconds, err = result
    if outcome == "timeout":
        return f"{description}: still running after {timeout} s\n  command: vibroheap {' '.join(args)}"
    kind, code = outcome
    problems = []
    if kind == "signal":
        problems.append(f"killed by signal {code}")
    elif code not in DOCUMENTED:
        problems.append(f"exit {code}, not a documented code")
    if "internal:" in err:
        problems.append("an internal error")
    partial = [os.path.join(d, f) for d, _, fs in os.walk(cwd) for f in fs if f.endswith(".partial")]
    if partial:
        problems.append(f"left {partial[0]}")
    if code != 0 and args[0] in ("analyze", "fit", "import") and os.path.exists(os.path.join(out, "run.h5")):
        problems.append("failed but left run.h5")
    if code != 0 and args[0] == "run" and os.path.exists(os.path.join(out, "run.h5")) and "fit" not in err:
        problems.append("failed but left run.h5")
    pwned = [os.path.join(d, f) for d, _, fs in os.walk(cwd) for f in fs if "PWNED" in f]
    if pwned or os.path.exists("/tmp/PWNED_abs"):
        problems.append(f"a command from data ran or a file landed outside --out ({(pwned or ['/tmp/PWNED_abs'])[0]})")
    deck = os.path.join(out, "lammps", "in.vibroheap")
    if os.path.exists(deck):
        for path in (deck, os.path.join(out, "lammps", "heap.data")):
            if os.path.exists(path) and any(l.startswith("shell") for l in open(path, encoding="utf-8", errors="replace")):
                problems.append(f"{path} holds a shell line")
    if code == 0 and args[0] == "collect":
        csv = os.path.join(out, "ensemble.csv")
        rows = [l.split(",") for l in open(csv).read().split("\n") if l and not l.startswith("#")] if os.path.exists(csv) else []
        if rows:
            header, names = rows[0], sorted(os.listdir(os.path.join(out, "points")))
            status = header.index("status") if "status" in header else None
            for k, row in enumerate(rows[1:]):
                if status is not None and status < len(row) and row[status] == "done" and k < len(names) and \
                        not os.path.exists(os.path.join(out, "points", names[k], "run.h5")):
                    problems.append(f"point {names[k]} listed as done without its run.h5")
    if problems:
        return f"{description}: {', '.join(problems)} after {seconds:.1f} s\n  command: vibroheap {' '.join(args)}\n  stderr: {err.strip()[:400]}"
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", required=True)
    ap.add_argument("--runner", default=None, help="tests' fuzz_runner: run the cases inside one process (fast)")
    ap.add_argument("--cases", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--work", default=None, help="working folder (default: a temporary one, removed when no case failed)")
    a = ap.parse_args()
    binary = os.path.abspath(a.binary)
    # A damaged HDF5 file can make the library loop; vibroheap abandons such a read after this bound
    # (exit 5, docs/errors.md), and the harness should not wait the default minute for it.
    os.environ.setdefault("VIBROHEAP_READ_TIMEOUT", "5")
    work = a.work or tempfile.mkdtemp(prefix="vibroheap_fuzz_")
    os.makedirs(work, exist_ok=True)
    started = time.monotonic()
    corpus = make_corpus(binary, work)
    stand_in = os.path.join(work, "stand_in_lmp")
    with open(stand_in, "w") as f:
        f.write(STAND_IN_LMP)
    os.chmod(stand_in, 0o755)
    os.environ["VIBROHEAP_LMP"] = stand_in  # the `run --engine lammps` cases' lmp (after the corpus's real run)
    rng = random.Random(a.seed)
    cases = [make_case(i, rng, corpus, work) for i in range(a.cases)]
    if a.runner:
        results = run_in_process(os.path.abspath(a.runner), cases, a.timeout, work)
    else:
        results = run_processes(binary, cases, a.jobs, a.timeout)
    findings = []
    for case, result in zip(cases, results):
        finding = check(case, result, a.timeout)
        if case[4]:
            os.remove(case[4])
        if finding:
            findings.append(finding)
            print(finding, flush=True)
    kinds = {}
    for c in cases:
        kinds[c[0].split(" mutant")[0]] = kinds.get(c[0].split(" mutant")[0], 0) + 1
    print(f"fuzz: {len(cases)} cases (seed {a.seed}) in {time.monotonic() - started:.1f} s: " +
          ", ".join(f"{n} {k}" for k, n in sorted(kinds.items())))
    print(f"fuzz: {len(cases) - len(findings)} passed, {len(findings)} failed")
    if not findings and not a.work:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
