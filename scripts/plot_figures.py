#!/usr/bin/python3
"""Draw every figure a vibroheap run describes.

The one plotting path of vibroheap: each study stores its figures as data (panels of series that
name datasets of the same run file) in the `spec` attribute of /figures; this script draws them as
PNG and SVG. Studies carry no plotting code of their own.

usage: plot_figures.py RUN.h5 OUT_DIR [--quiet] [--jobs N]

Figures are drawn by up to N processes at once (default: every core this process may use); a
study's dozen figures take ~10 s of matplotlib on one core.
"""
import json
import multiprocessing
import os
import sys

# Exit codes read by `vibroheap plot` (framework/src/study/run.cpp): 3 a Python module is missing,
# 4 the run file cannot be read, 5 a figure names data the file does not hold, 6 a figure's name
# is not a plain file name (a run file may come from someone else: docs/errors.md, "Security").
try:
    import matplotlib

    matplotlib.use("Agg")
    import h5py  # noqa: E402
    import matplotlib.pyplot as plt  # noqa: E402
    import numpy as np  # noqa: E402
except ImportError as e:
    print(f"plot_figures.py: {e} (this Python is {sys.executable})", file=sys.stderr)
    sys.exit(3)

import re  # noqa: E402

# The rule of framework/src/io/output_paths.cpp: a name, never a path, so every figure lands in OUT_DIR.
PLAIN_NAME = re.compile(r"[A-Za-z0-9_\-+=,~][A-Za-z0-9._\-+=,~]{0,119}")

STYLES = {"line": dict(linestyle="-"), "dashed": dict(linestyle="--", linewidth=0.9),
          "points": dict(linestyle="none", marker="o", markersize=3)}


def draw_field(fig, ax, h5, s):
    """A terrain field z[ny, nx] (a frame of z[frame, ny, nx]) over x [nx], y [ny]."""
    x = np.asarray(h5[s["x"]][()], dtype=float) * s["x_scale"]
    y = np.asarray(h5[s["y"]][()], dtype=float) * s["y_scale"]
    z = np.asarray(h5[s["z"]][()], dtype=float)
    if s["row"] >= 0:
        z = z[s["row"]]
    z = z * s.get("z_scale", 1.0)
    extent = (x[0] - 0.5 * (x[1] - x[0]), x[-1] + 0.5 * (x[1] - x[0]), y[0] - 0.5 * (y[1] - y[0]), y[-1] + 0.5 * (y[1] - y[0]))
    if s["style"] == "hillshade":
        # Lambertian relief, light from the north-west 45° up, not rescaled (a plane stays one grey).
        filled = np.where(np.isfinite(z), z, np.nanmean(z))
        dzdy, dzdx = np.gradient(filled, y[1] - y[0], x[1] - x[0])
        azimuth, altitude = np.radians(315.0), np.radians(45.0)
        relief = (np.sin(altitude) - np.cos(altitude) * (dzdx * np.sin(azimuth) + dzdy * np.cos(azimuth))) / np.sqrt(1 + dzdx**2 + dzdy**2)
        ax.imshow(np.where(np.isfinite(z), relief, np.nan), cmap="gray", vmin=0, vmax=1, origin="lower", extent=extent, aspect="equal")
        levels = ax.contour(x, y, z, levels=12, colors=s["color"] or "k", linewidths=0.5)
        ax.clabel(levels, fontsize=6, fmt="%.3g")
    else:
        limit = np.nanmax(np.abs(z)) or 1.0
        image = ax.imshow(z, cmap="RdBu_r", vmin=-limit, vmax=limit, origin="lower", extent=extent, aspect="equal")
        fig.colorbar(image, ax=ax, label=s.get("z_label", ""), shrink=0.85)


def draw(h5, fig_spec, out_dir):
    panels = fig_spec["panels"]
    crowded = max(sum(1 for s in p["series"] if s["label"]) for p in panels) > 6
    height = 2.6 * len(panels) + 0.6 if len(panels) > 1 else 4.2
    fig, axes = plt.subplots(len(panels), 1, figsize=(9.5 if crowded else 7.0, height),
                             sharex=fig_spec.get("share_x", False), squeeze=False)
    shared = fig_spec.get("share_x", False)
    for k, (ax, panel) in enumerate(zip(axes[:, 0], panels)):
        for s in panel["series"]:
            if s.get("z"):  # a field over the raster: shaded relief or colours
                draw_field(fig, ax, h5, s)
                continue
            x = np.asarray(h5[s["x"]][()], dtype=float)
            y = np.asarray(h5[s["y"]][()], dtype=float)
            if s["row"] >= 0:  # one row of a 2-D dataset: a profile in time, or a position's bins
                y = y[s["row"]]
                if x.ndim == 2:
                    x = x[s["row"]]
            x = x * s["x_scale"]
            y = y * s["y_scale"]
            style = s["style"]
            err = None
            if s.get("yerr"):
                err = np.asarray(h5[s["yerr"]][()], dtype=float)
                if s["row"] >= 0:
                    err = err[s["row"]]
                err = err * s["y_scale"]
            colour = {"color": s["color"]} if s["color"] else {}
            if style == "errorbar":  # seed means ± 1σ
                ax.errorbar(x, y, yerr=err, fmt="o", capsize=3, markersize=4, label=s["label"] or None, **colour)
            elif style == "band":  # a reference value ± 1σ (e.g. the thesis's c = 0.068 ± 0.014)
                ax.fill_between(x, y - err, y + err, alpha=0.2, label=s["label"] or None, **colour)
                ax.plot(x, y, linestyle=":", linewidth=0.9, **colour)
            else:
                kwargs = dict(STYLES.get(style, STYLES["line"]))
                kwargs.update(colour)
                ax.plot(x, y, label=s["label"] or None, **kwargs)
        if panel["logx"]:
            ax.set_xscale("log")
        if panel["logy"]:
            ax.set_yscale("log")
        ax.set_title(panel["title"], fontsize=10)
        if not shared or k == len(panels) - 1:  # a shared axis is labelled once, under the last panel
            ax.set_xlabel(panel["xlabel"])
        ax.set_ylabel(panel["ylabel"])
        if not any(s.get("z") for s in panel["series"]):
            ax.grid(alpha=0.3)
        if any(s["label"] and not s.get("z") for s in panel["series"]):
            if crowded:  # many curves: keep the legend beside the axes, not on the data
                ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), ncol=1 + len(panel["series"]) // 16)
            else:
                ax.legend(fontsize=8, loc="best")
    fig.suptitle(fig_spec["title"])
    fig.tight_layout()
    paths = []
    for ext in ("png", "svg"):
        path = os.path.join(out_dir, fig_spec["name"] + "." + ext)
        if os.path.islink(path):  # a planted link would have savefig write through it, outside OUT_DIR
            os.remove(path)
        fig.savefig(path, dpi=130)
        paths.append(path)
    plt.close(fig)
    return paths


_worker_file = None


def _open_in_worker(run_file):
    global _worker_file
    _worker_file = h5py.File(run_file, "r")


def _draw_in_worker(fig_spec_and_dir):
    return draw(_worker_file, *fig_spec_and_dir)


def draw_all(run_file, specs, out_dir, jobs):
    """Draws every figure, by `jobs` processes forked once matplotlib is imported."""
    if jobs <= 1 or len(specs) <= 1:
        with h5py.File(run_file, "r") as h5:
            for fig_spec in specs:
                draw(h5, fig_spec, out_dir)
        return
    with multiprocessing.get_context("fork").Pool(jobs, _open_in_worker, (run_file,)) as pool:
        for _ in pool.imap_unordered(_draw_in_worker, [(f, out_dir) for f in specs]):
            pass


def main(argv):
    args = [a for a in argv[1:] if a != "--quiet"]
    jobs = len(os.sched_getaffinity(0))
    if "--jobs" in args:
        k = args.index("--jobs")
        jobs = int(args[k + 1]) if k + 1 < len(args) and args[k + 1].isdigit() else 0
        del args[k:k + 2]
        if jobs < 1:
            print("plot_figures.py: --jobs needs a whole number of at least 1", file=sys.stderr)
            return 2
    if len(args) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    run_file, out_dir = args
    os.makedirs(out_dir, exist_ok=True)
    try:
        with h5py.File(run_file, "r") as h5:
            if "figures" not in h5 or "spec" not in h5["figures"].attrs:
                print(f"{run_file}: this run describes no figures", file=sys.stderr)
                return 0
            spec = h5["figures"].attrs["spec"]
    except OSError as e:
        print(f"{run_file} cannot be read: {e}", file=sys.stderr)
        return 4
    try:
        specs = json.loads(spec.decode() if isinstance(spec, bytes) else spec)
        if not isinstance(specs, list) or not all(isinstance(f, dict) for f in specs):
            raise ValueError("/figures@spec is not a list of figures")
        for f in specs:
            name = f.get("name")
            if not isinstance(name, str) or not PLAIN_NAME.fullmatch(name):
                shown = ascii(name)[:80]
                print(f"{run_file}: a figure's name {shown} is not a plain file name (letters, digits and . _ - + = , ~; "
                      "no '/', no leading '.'): nothing is drawn", file=sys.stderr)
                return 6
        draw_all(run_file, specs, out_dir, min(jobs, len(specs)))
    except KeyError as e:
        print(f"{run_file}: a figure names data the file does not hold ({e})", file=sys.stderr)
        return 5
    except (OSError, ValueError, TypeError, IndexError) as e:
        print(f"{run_file}: its data cannot be read ({e})", file=sys.stderr)
        return 4
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
