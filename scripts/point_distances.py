#!/usr/bin/python3
"""Whether a run's reconstruction keeps the distances between the points it tracks.

A deforming surface tracked isometrically keeps the geodesic distances between its points, and
the distances in space change only as much as the surface bends. This compares, over frame
intervals of `--lag` frames, how the estimate's distances between the same points change with
how the truth's change: for the points a run reports (points.csv) in both frames of an
interval, the median over the far pairs (farther apart than the median pair in the truth at
the interval's start) of d(end) / d(start), for the estimate (points.csv, the camera frame)
and for the truth (each point's pixel back-projected with the ground-truth depth, nearest
pixel; points on tool pixels or without depth are left out). Their quotient is 1 when the
estimate changes its distances as the truth does; below 1 it shrinks against the truth. The
product over the intervals says how much over the run, split into the intervals where no
template was made (mapping.log) and those holding a switch:

  scripts/point_distances.py RUN SEQ [--lag 5] [--quiet]
"""
import argparse
import collections
import csv
import os
import sys

import cv2
import numpy as np

import scale_by_template  # beside this script
import sequence_files


def die(msg):
    sys.exit("point_distances: " + msg)


def read_calib(seq):
    return sequence_files.read_calib(seq, die)


def read_points(run):
    path = os.path.join(run, "points.csv")
    pts = collections.defaultdict(dict)
    try:
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                pts[int(r["frame"])][int(r["point_id"])] = tuple(
                    float(r[k]) for k in ("u", "v", "x", "y", "z"))
    except OSError as e:
        die("%s: %s (an sdslam run folder?)" % (path, e.strerror))
    except (KeyError, ValueError) as e:
        die("%s: not points.csv's columns frame,point_id,u,v,x,y,z (%s)" % (path, e))
    return pts


def templates_made(run):
    path = os.path.join(run, "mapping.log")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return scale_by_template.templates_made(f.read())


_IMAGES = {}


def truth_images(seq, frame):
    """The frame's ground-truth depth and tool mask (None without masks), read once."""
    if frame not in _IMAGES:
        path = os.path.join(seq, "groundtruth", "depth", "%06d.tiff" % frame)
        depth = cv2.imread(path, cv2.IMREAD_UNCHANGED)
        if depth is None:
            die("%s: missing or unreadable" % path)
        mask = cv2.imread(os.path.join(seq, "groundtruth", "masks", "%06d.png" % frame),
                          cv2.IMREAD_GRAYSCALE)
        _IMAGES.clear()  # intervals share only their end frames: keep the last one
        _IMAGES[frame] = (depth, mask)
    return _IMAGES[frame]


def truth_points(seq, frame, rows, calib):
    """Back-projected ground truth of rows (u, v, ...), and a mask of the usable ones."""
    fx, fy, cx, cy = calib
    depth, mask = truth_images(seq, frame)
    a = np.asarray(rows)
    h, w = depth.shape[:2]
    ui = np.rint(a[:, 0]).astype(int)
    vi = np.rint(a[:, 1]).astype(int)
    inside = (ui >= 0) & (ui < w) & (vi >= 0) & (vi < h)
    ui, vi = np.clip(ui, 0, w - 1), np.clip(vi, 0, h - 1)
    z = depth[vi, ui].astype(np.float64)
    ok = inside & (z > 0) & np.isfinite(z)
    if mask is not None and mask.shape == depth.shape[:2]:
        ok &= mask[vi, ui] < 128
    q = np.stack([(a[:, 0] - cx) / fx * z, (a[:, 1] - cy) / fy * z, z], 1)
    return q, ok


def pair_distances(x):
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    return d[np.triu_indices(len(x), 1)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("seq")
    ap.add_argument("--lag", type=int, default=5, help="frames per interval")
    ap.add_argument("--min-points", type=int, default=10,
                    help="intervals with fewer points seen at both ends are skipped")
    ap.add_argument("--quiet", action="store_true", help="the summary lines only")
    a = ap.parse_args()
    if a.lag < 1:
        die("--lag must be >= 1")
    calib = read_calib(a.seq)
    pts = read_points(a.run)
    if not pts:
        die("%s: no points" % os.path.join(a.run, "points.csv"))
    made = templates_made(a.run)
    last = max(pts)
    prod = {"all": 1.0, "within": 1.0, "switch": 1.0}
    used = {"all": 0, "within": 0, "switch": 0}
    if not a.quiet:
        print("| frames | points | estimate | truth | estimate / truth | product | template made (applied the next frame) |")
        print("|---|---|---|---|---|---|---|")
    for f0 in range(min(pts), last - a.lag + 1, a.lag):
        f1 = f0 + a.lag
        if f0 not in pts or f1 not in pts:
            continue
        ids = sorted(set(pts[f0]) & set(pts[f1]))
        if len(ids) < a.min_points:
            continue
        r0 = [pts[f0][i] for i in ids]
        r1 = [pts[f1][i] for i in ids]
        q0, ok0 = truth_points(a.seq, f0, r0, calib)
        q1, ok1 = truth_points(a.seq, f1, r1, calib)
        ok = ok0 & ok1
        if ok.sum() < a.min_points:
            continue
        p0 = np.asarray(r0)[ok][:, 2:5]
        p1 = np.asarray(r1)[ok][:, 2:5]
        dq0, dq1 = pair_distances(q0[ok]), pair_distances(q1[ok])
        dp0, dp1 = pair_distances(p0), pair_distances(p1)
        far = (dq0 > np.median(dq0)) & (dp0 > 0) & (dq0 > 0)
        if far.sum() < 1:
            continue
        est = float(np.median(dp1[far] / dp0[far]))
        tru = float(np.median(dq1[far] / dq0[far]))
        ratio = est / tru
        # A template made at frame t is applied at t + 1: the interval's end is under it.
        # The first template (the start, at the first frame with points) is no switch.
        switch = [t for t in made if f0 <= t < f1 and t > min(pts)]
        prod["all"] *= ratio
        used["all"] += 1
        kind = "switch" if switch else "within"
        prod[kind] *= ratio
        used[kind] += 1
        if not a.quiet:
            print("| %d-%d | %d | %.3f | %.3f | %.3f | %.3f | %s |" %
                  (f0, f1, int(ok.sum()), est, tru, ratio, prod["all"],
                   " ".join(str(t) for t in switch)))
    if used["all"] == 0:
        die("%s: no interval of %d frames with %d points seen at both ends" %
            (a.run, a.lag, a.min_points))
    print("estimate / truth over %d intervals of %d frames: x%.3f" %
          (used["all"], a.lag, prod["all"]))
    print("intervals without a new template (%d): x%.3f; with one (%d): x%.3f" %
          (used["within"], prod["within"], used["switch"], prod["switch"]))


if __name__ == "__main__":
    main()
