#!/usr/bin/python3
"""How far a run's observations drift from the surface point each track started on.

Every point of a run (a point_id of associations.csv) is first observed at some pixel of some
frame; the ground truth says which point of the surface that is (the ray through the pixel
meets the deformed mesh of that frame: groundtruth/mesh/rest.ply's triangles, the frame's
vertices from groundtruth/mesh/vertices.bin, the pose from groundtruth/poses.txt). Each later
observation of the point is compared with the true projection of that same surface point in
its frame, in pixels: a track that slid along the texture, or a re-found point that locked
onto the wrong stripe, shows here while frame-to-frame flow errors stay small. Split by step
(1: tracked from the previous frame, 2: re-found in the local map), by whether the
optimisation kept it, and by the track's age (frames since its first observation); median and
share beyond 2 px, over the observations of frames --first to --last:

  scripts/track_drift.py RUN SEQ [--first 0] [--last 120] [--by-view-angle] [--by-rejoin]

--by-rejoin adds a table of the observations the optimisation kept after step 1, split by
whether the point had been rejected in an earlier frame (and followed on, `sdslam run
--lasting-tracks`) and by the length of its last rejected stretch: on mandala level 4 the wrong
observations inside the optimisation are mostly such rejoined points (docs/results.md).

--by-view-angle adds a table of the step-1 observations by the angle between the true
surface's normal at the point and the camera's ray to it (0: the surface faces the camera).

First observations on a tool pixel or off the surface are not followed.
"""
import argparse
import collections
import csv
import os
import sys

import cv2
import numpy as np

import sequence_files  # beside this script

AGES = [(0, 9, "0-9"), (10, 29, "10-29"), (30, 10**9, "30+")]
ANGLES = [0, 20, 35, 50, 65, 90]
# The last rejected stretch of a kept observation's point (0: never rejected before).
GAPS = [(0, 0, "never rejected"), (1, 1, "1"), (2, 3, "2-3"), (4, 7, "4-7"), (8, 15, "8-15"),
        (16, 10**9, "16+")]


def die(msg):
    sys.exit("track_drift: " + msg)


def read_calib(seq):
    return sequence_files.read_calib(seq, die)


def read_mesh(seq):
    path = os.path.join(seq, "groundtruth", "mesh", "rest.ply")
    try:
        with open(path) as f:
            lines = f.read().split("\n")
    except OSError as e:
        die("%s: %s" % (path, e.strerror))
    try:
        nv = int(next(l for l in lines if l.startswith("element vertex")).split()[-1])
        nf = int(next(l for l in lines if l.startswith("element face")).split()[-1])
        h = lines.index("end_header") + 1
        faces = np.array([[int(x) for x in l.split()[1:4]] for l in lines[h + nv:h + nv + nf]])
    except (StopIteration, ValueError, IndexError):
        die("%s: not an ascii PLY with vertices and triangles" % path)
    path = os.path.join(seq, "groundtruth", "mesh", "vertices.bin")
    if not os.path.exists(path):
        die("%s: missing" % path)
    v = np.memmap(path, dtype="<f4", mode="r")
    if v.size % (nv * 3):
        die("%s: %d floats, not a whole number of frames of %d vertices" % (path, v.size, nv))
    return faces, v.reshape(-1, nv, 3)


def read_poses(seq):
    """T_world_cam per frame (R, t), TUM lines in frame order."""
    path = os.path.join(seq, "groundtruth", "poses.txt")
    poses = []
    try:
        with open(path) as f:
            for line in f:
                if line.startswith("#") or not line.strip():
                    continue
                p = [float(x) for x in line.split()]
                x, y, z, w = p[4:8]
                R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                              [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                              [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
                poses.append((R / np.cbrt(np.linalg.det(R)), np.array(p[1:4])))
    except OSError as e:
        die("%s: %s" % (path, e.strerror))
    except (ValueError, IndexError):
        die("%s: not TUM lines (timestamp tx ty tz qx qy qz qw)" % path)
    return poses


class Truth:
    def __init__(self, seq):
        self.seq = seq
        self.calib = read_calib(seq)
        self.faces, self.vertices = read_mesh(seq)
        self.poses = read_poses(seq)
        n = self.vertices.shape[1]
        around = [[] for _ in range(n)]
        for i, f in enumerate(self.faces):
            for v in f:
                around[v].append(i)
        self.around = around

    def frames(self):
        return min(len(self.poses), self.vertices.shape[0])

    def surface_point(self, frame, uv):
        """(face, barycentric) of the surface point seen at pixel uv, or None."""
        fx, fy, cx, cy = self.calib
        path = os.path.join(self.seq, "groundtruth", "depth", "%06d.tiff" % frame)
        depth = cv2.imread(path, cv2.IMREAD_UNCHANGED)
        if depth is None:
            die("%s: missing or unreadable" % path)
        mask = cv2.imread(os.path.join(self.seq, "groundtruth", "masks", "%06d.png" % frame),
                          cv2.IMREAD_GRAYSCALE)
        ui, vi = int(round(uv[0])), int(round(uv[1]))
        if not (0 <= ui < depth.shape[1] and 0 <= vi < depth.shape[0]):
            return None
        if mask is not None and mask.shape == depth.shape[:2] and mask[vi, ui] >= 128:
            return None
        z = float(depth[vi, ui])
        if not z > 0:
            return None
        R, t = self.poses[frame]
        ray = R @ np.array([(uv[0] - cx) / fx, (uv[1] - cy) / fy, 1.0])
        near = t + z * ray / (R.T @ ray)[2]  # the depth map's point on that ray
        V = np.asarray(self.vertices[frame], dtype=np.float64)
        closest = int(np.argmin(((V - near) ** 2).sum(1)))
        ring = {closest}
        for fi in self.around[closest]:
            ring.update(self.faces[fi])
        best = None
        for fi in {fi for v in ring for fi in self.around[v]}:
            a, b, c = V[self.faces[fi]]
            # The ray t + s * ray against the triangle: a + u (b - a) + w (c - a).
            M = np.stack([b - a, c - a, -ray], 1)
            if abs(np.linalg.det(M)) < 1e-15:
                continue
            u, w, s = np.linalg.solve(M, t - a)
            bary = np.array([1 - u - w, u, w])
            outside = -min(bary.min(), 0.0)
            key = (outside, abs(s - np.linalg.norm(near - t)))
            if s > 0 and (best is None or key < best[0]):
                best = (key, fi, bary)
        if best is None or best[0][0] > 1e-6:
            return None
        return best[1], best[2]

    def view_angle(self, frame, point):
        """Degrees between the surface normal at the point and the ray from the camera."""
        fi, bary = point
        a, b, c = np.asarray(self.vertices[frame][self.faces[fi]], dtype=np.float64)
        n = np.cross(b - a, c - a)
        ray = bary @ np.stack([a, b, c]) - self.poses[frame][1]
        den = np.linalg.norm(n) * np.linalg.norm(ray)
        if not den > 0:
            return None
        return float(np.degrees(np.arccos(min(1.0, abs(n @ ray) / den))))

    def project(self, frame, point):
        fi, bary = point
        fx, fy, cx, cy = self.calib
        X = bary @ np.asarray(self.vertices[frame][self.faces[fi]], dtype=np.float64)
        R, t = self.poses[frame]
        p = R.T @ (X - t)
        if not p[2] > 0:
            return None
        return np.array([fx * p[0] / p[2] + cx, fy * p[1] / p[2] + cy])


def main():
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("seq")
    ap.add_argument("--first", type=int, default=0, help="first frame whose observations count")
    ap.add_argument("--last", type=int, default=120, help="last frame whose observations count")
    ap.add_argument("--by-view-angle", action="store_true",
                    help="also split the step-1 observations by the surface's angle to the ray")
    ap.add_argument("--by-rejoin", action="store_true",
                    help="also split the kept step-1 observations by an earlier rejection")
    a = ap.parse_args()
    if a.last < a.first or a.first < 0:
        die("need 0 <= --first <= --last")
    truth = Truth(a.seq)
    path = os.path.join(a.run, "associations.csv")
    try:
        f = open(path, newline="")
    except OSError as e:
        die("%s: %s (an sdslam run folder?)" % (path, e.strerror))
    start = {}
    errors = collections.defaultdict(list)
    followed = unfollowed = 0
    by_angle = []
    gap = collections.defaultdict(int)       # the point's current rejected stretch, frames
    last_gap = collections.defaultdict(int)  # its last one before it was kept again (0: never)
    by_rejoin = collections.defaultdict(list)
    with f:
        for r in csv.DictReader(f):
            try:
                frame, pid = int(r["frame"]), int(r["point_id"])
                uv = np.array([float(r["u"]), float(r["v"])])
                step, inlier = int(r["step"]), int(r["inlier"])
            except (KeyError, ValueError) as e:
                die("%s: not associations.csv's columns frame,point_id,u,v,step,inlier (%s)" %
                    (path, e))
            if frame > a.last:
                break
            if frame >= truth.frames():
                die("%s: frame %d, but the truth has %d frames" % (path, frame, truth.frames()))
            if inlier:
                if gap[pid]:
                    last_gap[pid] = gap[pid]
                gap[pid] = 0
            else:
                gap[pid] += 1
            if pid not in start:
                start[pid] = (frame, truth.surface_point(frame, uv))
                if start[pid][1] is None:
                    unfollowed += 1
                else:
                    followed += 1
                continue
            f0, point = start[pid]
            if point is None or frame < a.first:
                continue
            q = truth.project(frame, point)
            if q is None:
                continue
            age = frame - f0
            label = next(l for lo, hi, l in AGES if lo <= age <= hi)
            err = float(np.linalg.norm(q - uv))
            errors[(step, inlier, label)].append(err)
            if a.by_rejoin and step == 1 and inlier:
                g = last_gap[pid]
                label = next(l for lo, hi, l in GAPS if lo <= g <= hi)
                by_rejoin[label].append(err)
            if a.by_view_angle and step == 1:
                angle = truth.view_angle(frame, point)
                if angle is not None:
                    by_angle.append((angle, err, inlier))
    if not errors:
        die("%s: no observation after a first one in frames %d-%d" % (path, a.first, a.last))
    print("Observations against the surface point each track started on (frames %d-%d; %d "
          "tracks followed, %d started off the surface or on a tool):" %
          (a.first, a.last, followed, unfollowed))
    print("| step | kept by the optimisation | age, frames | observations | median px | beyond 2 px |")
    print("|---|---|---|---|---|---|")
    for step in (1, 2):
        for inlier in (1, 0):
            for _, _, label in AGES:
                e = np.array(errors.get((step, inlier, label), []))
                if e.size == 0:
                    continue
                print("| %d | %s | %s | %d | %.2f | %.2f |" %
                      (step, "yes" if inlier else "no", label, e.size, np.median(e),
                       (e > 2).mean()))
    if a.by_rejoin and by_rejoin:
        print()
        print("Step-1 observations the optimisation kept, by the point's last rejected stretch:")
        print("| last rejected stretch, frames | observations | median px | beyond 2 px | beyond 4 px |")
        print("|---|---|---|---|---|")
        for _, _, label in GAPS:
            e = np.array(by_rejoin.get(label, []))
            if e.size:
                print("| %s | %d | %.2f | %.3f | %.3f |" %
                      (label, e.size, np.median(e), (e > 2).mean(), (e > 4).mean()))
    if a.by_view_angle and by_angle:
        g = np.array(by_angle)
        print()
        print("Step-1 observations by the angle between the surface and the ray:")
        print("| view angle, deg | observations | median px | beyond 2 px | rejected by the optimisation |")
        print("|---|---|---|---|---|")
        for lo, hi in zip(ANGLES[:-1], ANGLES[1:]):
            m = (g[:, 0] >= lo) & (g[:, 0] < hi if hi < 90 else g[:, 0] <= hi)
            if not m.any():
                continue
            print("| %d-%d | %d | %.2f | %.2f | %.2f |" %
                  (lo, hi, m.sum(), np.median(g[m, 1]), (g[m, 1] > 2).mean(),
                   (g[m, 2] == 0).mean()))


if __name__ == "__main__":
    main()
