#!/usr/bin/env python3
"""Figures of an `sdslam sweep` folder (docs/experiments.md), from its results.csv and the
cells' run folders, into DIR/figures/:

  rmse_vs_level.png    rmse_mm against the deformation level, per mode (median, min-max over seeds)
  drift_vs_level.png   scale_drift against the level, likewise
  fractions.png        per-frame matched and inlier fractions of both modes on one sequence
                       (the paper's Figs. 5/6 analogue, from timing.csv)
  error_over_time.png  per-frame 3D error of both modes on that sequence (frames_eval.csv)
  latency_hist.png     milliseconds per tracked frame, every cell, per mode (frames.csv)

Usage: python3 scripts/plot_sweep.py SWEEP_DIR   (needs python3-matplotlib)
"""
import csv
import os
import statistics
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"sd": "#1f77b4", "defslam": "#d62728"}


def num(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if v == v else None


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def series_label(mode, variant, variants):
    return mode if len(variants) == 1 else f"{mode} / {variant}"


def plot_vs_level(rows, key, ylabel, path, log=False):
    groups = defaultdict(lambda: defaultdict(list))  # (scene, mode, variant) -> level -> values
    for r in rows:
        v = num(r.get(key))
        lvl = num(r.get("level"))
        if r.get("status") == "ok" and v is not None and lvl is not None:
            groups[(r["scene"], r["mode"], r["variant"])][int(lvl)].append(v)
    if not groups:
        return False
    scenes = sorted({k[0] for k in groups})
    variants = sorted({k[2] for k in groups})
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.5 * len(scenes), 4), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        keys = sorted(k for k in groups if k[0] == scene)
        for i, k in enumerate(keys):
            levels = sorted(groups[k])
            med = [statistics.median(groups[k][lv]) for lv in levels]
            lo = [m - min(groups[k][lv]) for m, lv in zip(med, levels)]
            hi = [max(groups[k][lv]) - m for m, lv in zip(med, levels)]
            x = [lv + 0.06 * (i - (len(keys) - 1) / 2) for lv in levels]
            ax.errorbar(x, med, yerr=[lo, hi], marker="o", capsize=3,
                        color=COLOURS.get(k[1]) if len(variants) == 1 else None,
                        label=series_label(k[1], k[2], variants))
        ax.set_title(scene)
        ax.set_xlabel("deformation level")
        ax.set_ylabel(ylabel)
        if log:
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(f"{ylabel}: median and range over seeds")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def pick_pair(rows):
    """The sequence shown per frame: both modes ok, the highest level, the first seed."""
    by_seq = defaultdict(dict)
    for r in rows:
        if r.get("status") == "ok" and r.get("variant") == rows[0].get("variant"):
            by_seq[(r["scene"], r["level"], r["seed"])][r["mode"]] = r
    pairs = [(k, v) for k, v in by_seq.items() if "sd" in v and "defslam" in v]
    if not pairs:
        pairs = [(k, v) for k, v in by_seq.items() if v]
    if not pairs:
        return None, None
    pairs.sort(key=lambda kv: (-(num(kv[0][1]) or 0), num(kv[0][2]) or 0))
    return pairs[0]


def plot_per_frame(out, rows, figures):
    key, cells = pick_pair(rows)
    if key is None:
        return []
    made = []
    title = f"{key[0]} level {key[1]}, seed {key[2]}"
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for mode, r in sorted(cells.items()):
        t = os.path.join(out, "cells", r["name"], "run", "timing.csv")
        if not os.path.exists(t):
            continue
        tr = [x for x in read_csv(t) if (num(x.get("local_map")) or 0) > 0]
        f = [int(x["frame"]) for x in tr]
        axes[0].plot(f, [num(x["matched_fraction"]) for x in tr], color=COLOURS.get(mode),
                     label=mode)
        axes[1].plot(f, [num(x["inlier_fraction"]) for x in tr], color=COLOURS.get(mode),
                     label=mode)
    axes[0].set_ylabel("matched fraction")
    axes[1].set_ylabel("inlier fraction")
    axes[1].set_xlabel("frame")
    for ax in axes:
        ax.set_ylim(0, 1.05)
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(f"Local map matched / inlier fractions per frame ({title})")
    fig.tight_layout()
    path = os.path.join(figures, "fractions.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    made.append(path)

    fig, ax = plt.subplots(figsize=(9, 3.5))
    for mode, r in sorted(cells.items()):
        e = os.path.join(out, "cells", r["name"], "run", "frames_eval.csv")
        if not os.path.exists(e):
            continue
        ev = [x for x in read_csv(e) if x.get("evaluated") == "1"]
        ax.plot([int(x["frame"]) for x in ev], [1000 * num(x["error_rmse_m"]) for x in ev],
                color=COLOURS.get(mode), label=f"{mode} (rmse_mm {r.get('rmse_mm', '')})")
    ax.set_xlabel("frame")
    ax.set_ylabel("3D error, mm (per-frame scale)")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"Per-frame error ({title})")
    fig.tight_layout()
    path = os.path.join(figures, "error_over_time.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    made.append(path)
    return made


def plot_latency(out, rows, path):
    ms = defaultdict(list)
    for r in rows:
        f = os.path.join(out, "cells", r["name"], "run", "frames.csv")
        if r.get("status") != "ok" or not os.path.exists(f):
            continue
        for x in read_csv(f):
            v = num(x.get("ms_total"))
            if x.get("state") != "NOT_INITIALIZED" and v is not None:
                ms[r["mode"]].append(v)
    if not ms:
        return False
    fig, ax = plt.subplots(figsize=(7, 4))
    top = max(statistics.quantiles(v, n=100)[98] if len(v) > 100 else max(v)
              for v in ms.values())
    for mode, v in sorted(ms.items()):
        ax.hist(v, bins=60, range=(0, top), alpha=0.55, color=COLOURS.get(mode),
                label=f"{mode}: median {statistics.median(v):.1f} ms, {len(v)} frames")
    ax.set_xlabel("ms per frame (tracking; up to the 99th percentile)")
    ax.set_ylabel("frames")
    ax.legend()
    ax.set_title("Per-frame latency, every cell")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    results = os.path.join(out, "results.csv")
    if not os.path.exists(results):
        sys.exit(f"plot_sweep.py: {results}: no such file (run `sdslam sweep` first)")
    rows = read_csv(results)
    if not rows:
        sys.exit(f"plot_sweep.py: {results}: no cells")
    figures = os.path.join(out, "figures")
    os.makedirs(figures, exist_ok=True)
    made = []
    for key, label, name, log in [("rmse_mm", "rmse_mm", "rmse_vs_level.png", False),
                                  ("scale_drift", "scale_drift", "drift_vs_level.png", False)]:
        path = os.path.join(figures, name)
        if plot_vs_level(rows, key, label, path, log):
            made.append(path)
    made += plot_per_frame(out, rows, figures)
    path = os.path.join(figures, "latency_hist.png")
    if plot_latency(out, rows, path):
        made.append(path)
    print("plot_sweep.py: wrote " + ", ".join(os.path.basename(p) for p in made) +
          f" in {figures}")


if __name__ == "__main__":
    main()
