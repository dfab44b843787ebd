#!/usr/bin/python3
"""Per-frame error before and after a run's first LOST frame, for two sweep variants.

A LOST stretch that ends in a new map starts its error again from the new map's first frame
(rmse_mm aligns the scale frame by frame, docs/metrics.md), so a variant that loses the map
can score better without tracking better. This splits each pair of runs (the same scene, level
and seed in two sweeps' cells) at the first frame either of them is LOST and prints the RMS of
the per-frame error (frames_eval.csv, error_rmse_m) on each side:

  scripts/error_around_loss.py A_OUT default B_OUT defer_new_points [--level 4] [--scene mandala]
"""
import argparse
import csv
import math
import os
import sys

def cells(sweep, variant):
    """The runs of one variant, by (scene, level, seed, mode), from the sweep's results.csv."""
    path = os.path.join(sweep, "results.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit("error_around_loss: %s: %s (not a sweep's output)" % (path, e.strerror))
    return {(r["scene"], r["level"], r["seed"], r["mode"]):
            os.path.join(sweep, "cells", r["name"], "run") for r in rows if r["variant"] == variant}


def read_run(run):
    states, errors = {}, {}
    for path in ("frames.csv", "frames_eval.csv"):
        if not os.path.exists(os.path.join(run, path)):
            sys.exit("error_around_loss: %s: missing (run not evaluated?)" % os.path.join(run, path))
    with open(os.path.join(run, "frames.csv")) as f:
        for r in csv.DictReader(f):
            states[int(r["frame"])] = r["state"]
    with open(os.path.join(run, "frames_eval.csv")) as f:
        for r in csv.DictReader(f):
            if r["evaluated"] == "1":
                errors[int(r["frame"])] = 1000 * float(r["error_rmse_m"])
    return states, errors


def rms(v):
    return math.sqrt(sum(x * x for x in v) / len(v)) if v else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sweep_a")
    ap.add_argument("variant_a")
    ap.add_argument("sweep_b")
    ap.add_argument("variant_b")
    ap.add_argument("--level", default=None, help="a level as results.csv writes it (4, default)")
    ap.add_argument("--scene", default=None)
    a = ap.parse_args()
    A, B = cells(a.sweep_a, a.variant_a), cells(a.sweep_b, a.variant_b)
    keys = [k for k in sorted(A) if k in B and (a.level is None or k[1] == a.level)
            and (a.scene is None or k[0] == a.scene)]
    keys.sort(key=lambda k: (k[0], k[1], int(k[2]), k[3]))
    if not keys:
        sys.exit("error_around_loss: no run of %s in %s pairs with one of %s in %s" %
                 (a.variant_a, a.sweep_a, a.variant_b, a.sweep_b))
    print("| scene | level | seed | mode | first LOST | %s before | %s before | %s after | %s after |" %
          (a.variant_a, a.variant_b, a.variant_a, a.variant_b))
    print("|---|---|---|---|---|---|---|---|---|")
    for k in keys:
        ra, rb = read_run(A[k]), read_run(B[k])
        lost = [f for states, _ in (ra, rb) for f, s in states.items() if s == "LOST"]
        split = min(lost) if lost else None
        row = []
        for side in ("before", "after"):
            for _, err in (ra, rb):
                if split is None and side == "after":
                    row.append("-")
                    continue
                v = [e for f, e in err.items()
                     if split is None or (f < split if side == "before" else f >= split)]
                row.append("%.1f" % rms(v) if v else "-")
        print("| %s | %s | %s | %s | %s | %s |" % (k[0], k[1], k[2], k[3],
                                                   split if split is not None else "none",
                                                   " | ".join(row)))


if __name__ == "__main__":
    main()
