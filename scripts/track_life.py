#!/usr/bin/python3
"""How long a run's correspondences last, and whether the ones it drops were right.

For every point a frame kept (an inlier row of associations.csv), what became of it in the
next frame: tracked by step 1 and kept, re-found by step 2 and kept, rejected by the
optimisation after step 1 or after step 2, or not found at all; as shares, over the frames
from --first to --last. With the sequence, each of those (but the last) is also compared with
the ground-truth flow: the point's position in the earlier frame moved by a local affine fit
of the true tracks (groundtruth/tracks.csv, the 8 nearest visible in both frames, within
60 px), and the distance to where the run observed it, in pixels (median, and the share beyond
2 px). And, from the truth alone, the share of the tracks visible at --first that stay visible
without a break to each later frame checked:

  scripts/track_life.py RUN [SEQ] [--first 31] [--last 120]
"""
import argparse
import collections
import csv
import os
import sys

import numpy as np

KINDS = [("step1_kept", "tracked by step 1, kept"), ("step2_kept", "re-found by step 2, kept"),
         ("step1_rejected", "tracked by step 1, rejected"),
         ("step2_rejected", "re-found by step 2, rejected"), ("lost", "not found")]


def die(msg):
    sys.exit("track_life: " + msg)


def read_csv(path, what):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        die("%s: %s (%s)" % (path, e.strerror, what))


def main():
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("seq", nargs="?")
    ap.add_argument("--first", type=int, default=31, help="first frame whose fate is counted")
    ap.add_argument("--last", type=int, default=120, help="last frame whose fate is counted")
    a = ap.parse_args()
    if a.last < a.first or a.first < 1:
        die("need 1 <= --first <= --last")
    path = os.path.join(a.run, "associations.csv")
    obs = collections.defaultdict(dict)
    first_rejected = collections.defaultdict(dict)
    try:
        for r in read_csv(path, "an sdslam run folder?"):
            f = int(r["frame"])
            if a.first - 1 <= f <= a.last:
                # A point step 1 tracked and the optimisation rejected may be re-found by step 2
                # in the same frame: its last row is its fate, its step-1 row is kept aside.
                row = (float(r["u"]), float(r["v"]), int(r["step"]), int(r["inlier"]))
                pid = int(r["point_id"])
                if row[2] == 1 and not row[3]:
                    first_rejected[f][pid] = row
                obs[f][pid] = row
    except (KeyError, ValueError) as e:
        die("%s: not associations.csv's columns frame,point_id,u,v,step,inlier (%s)" % (path, e))
    truth = collections.defaultdict(dict)
    if a.seq:
        tpath = os.path.join(a.seq, "groundtruth", "tracks.csv")
        for r in read_csv(tpath, "a sequence folder?"):
            f = int(r["frame"])
            if a.first - 1 <= f <= a.last and r["visible"] == "1":
                truth[f][int(r["track_id"])] = (float(r["u"]), float(r["v"]))
        if not truth:
            die("%s: no visible track in frames %d-%d" % (tpath, a.first - 1, a.last))

    pairs = {}  # frame f: the true tracks visible in f - 1 and f, their positions in both

    def true_flow(f, u, v):
        if f not in pairs:
            ids = [t for t in truth[f - 1] if t in truth[f]]
            pairs[f] = (np.array([truth[f - 1][t] for t in ids]),
                        np.array([truth[f][t] for t in ids]))
        p0, p1 = pairs[f]
        if len(p0) < 8:
            return None
        d = np.hypot(p0[:, 0] - u, p0[:, 1] - v)
        k = np.argsort(d)[:8]
        if d[k[-1]] > 60:
            return None
        c = np.linalg.lstsq(np.c_[p0[k], np.ones(8)], p1[k], rcond=None)[0]
        return np.array([u, v, 1.0]) @ c

    count = collections.Counter()
    err = collections.defaultdict(list)
    motion = []
    for f in range(a.first, a.last + 1):
        for pid, (u0, v0, _, kept) in obs[f - 1].items():
            if not kept:
                continue
            if pid not in obs[f]:
                count["lost"] += 1
                continue
            u, v, step, inlier = obs[f][pid]
            kind = "step%d_%s" % (1 if step == 1 else 2, "kept" if inlier else "rejected")
            count[kind] += 1
            if kind == "step1_kept":
                motion.append(float(np.hypot(u - u0, v - v0)))
            g = true_flow(f, u0, v0) if a.seq else None
            if g is not None:
                err[kind].append(float(np.hypot(u - g[0], v - g[1])))
            if pid in first_rejected[f]:
                count["step1_any_rejected"] += 1
                if g is not None:
                    ur, vr = first_rejected[f][pid][:2]
                    err["step1_any_rejected"].append(float(np.hypot(ur - g[0], vr - g[1])))
    total = sum(count[k] for k, _ in KINDS)
    if total == 0:
        die("%s: no inlier in frames %d-%d" % (path, a.first - 1, a.last - 1))
    print("points kept by a frame, and what the next frame did with them (frames %d-%d, %d):" %
          (a.first, a.last, total))
    print("| fate | share |" + (" against the true flow: median px | beyond 2 px |" if a.seq
                                else ""))
    print("|---|---|" + ("---|---|" if a.seq else ""))
    for key, label in KINDS:
        row = "| %s | %.3f |" % (label, count[key] / total)
        if a.seq:
            e = np.array(err[key])
            row += (" %.2f | %.2f |" % (np.median(e), (e > 2).mean()) if len(e) else " - | - |")
        print(row)
    row = "| of which tracked by step 1 and rejected, then re-found or not | %.3f |" % (
        count["step1_any_rejected"] / total)
    if a.seq:
        e = np.array(err["step1_any_rejected"])
        row += (" %.2f | %.2f |" % (np.median(e), (e > 2).mean()) if len(e) else " - | - |")
    print(row)
    lost = total - count["step1_kept"] - count["step2_kept"]
    print("lost per frame: %.3f" % (lost / total))
    if motion:
        print("image motion of the points step 1 tracked and kept: median %.2f px a frame" %
              float(np.median(motion)))
    if a.seq:
        alive = set(truth[a.first - 1])
        n0 = len(alive)
        shares = []
        for f in range(a.first, a.last + 1):
            alive &= set(truth[f])
            if (f - a.first + 1) % 30 == 0 or f == a.last:
                shares.append("%d: %.2f" % (f, len(alive) / n0 if n0 else 0))
        print("true tracks visible at frame %d (%d) still visible without a break at frame %s" %
              (a.first - 1, n0, ", ".join(shares)))


if __name__ == "__main__":
    main()
