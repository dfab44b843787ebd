#!/usr/bin/python3
"""scripts/track_drift.py on a made-up truth (a sliding plane) and run with known drifts."""
import os
import subprocess
import sys
import tempfile

import cv2
import numpy as np

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "track_drift.py")


def make_sequence(seq):
    gt = os.path.join(seq, "groundtruth")
    for d in ("depth", "mesh"):
        os.makedirs(os.path.join(gt, d))
    with open(os.path.join(seq, "calib.yaml"), "w") as f:
        f.write("%YAML:1.0\n---\nCamera.fx: 100.\nCamera.fy: 100.\nCamera.cx: 50.\n"
                "Camera.cy: 50.\n")
    # A 3 x 3 grid of vertices on the plane z = 1 before the camera (identity poses), sliding
    # 0.01 m (1 px) right per frame.
    xs = np.linspace(-0.5, 0.5, 3)
    rest = np.array([[x, y, 1.0] for y in xs for x in xs])
    faces = []
    for j in range(2):
        for i in range(2):
            v = j * 3 + i
            faces += [(v, v + 1, v + 4), (v, v + 4, v + 3)]
    with open(os.path.join(gt, "mesh", "rest.ply"), "w") as f:
        f.write("ply\nformat ascii 1.0\nelement vertex 9\nproperty float x\nproperty float y\n"
                "property float z\nelement face 8\nproperty list uchar int vertex_indices\n"
                "end_header\n")
        for p in rest:
            f.write("%g %g %g\n" % tuple(p))
        for t in faces:
            f.write("3 %d %d %d\n" % t)
    frames = np.stack([rest + [0.01 * k, 0, 0] for k in range(3)]).astype("<f4")
    frames.tofile(os.path.join(gt, "mesh", "vertices.bin"))
    with open(os.path.join(gt, "poses.txt"), "w") as f:
        f.write("# T_world_cam per frame: timestamp tx ty tz qx qy qz qw (metres)\n")
        for k in range(3):
            f.write("%g 0 0 0 0 0 0 1\n" % (k / 30))
    depth = np.ones((100, 100), np.float32)
    depth[:10, :10] = 0  # nothing seen there
    for k in range(3):
        cv2.imwrite(os.path.join(gt, "depth", "%06d.tiff" % k), depth)


def main():
    with tempfile.TemporaryDirectory() as tmp:
        run, seq = os.path.join(tmp, "run"), os.path.join(tmp, "seq")
        os.makedirs(run)
        make_sequence(seq)
        # Point 0 starts at the centre in frame 0: on its surface point in frame 1 (u 51),
        # 3 px off it in frame 2 (u 52 true), re-found and rejected. Point 1 starts in frame 1
        # at (40, 60) and is on its point in frame 2 (u 41). Point 2 starts where nothing is
        # seen.
        rows = [(0, 0, 50, 50, 1, 1), (0, 2, 5, 5, 1, 1), (1, 0, 51, 50, 1, 1),
                (1, 1, 40, 60, 1, 1), (2, 0, 55, 50, 2, 0), (2, 1, 41, 60, 1, 1),
                (2, 2, 7, 5, 1, 1)]
        with open(os.path.join(run, "associations.csv"), "w") as f:
            f.write("frame,point_id,u,v,step,inlier\n")
            for r in rows:
                f.write("%d,%d,%.3f,%.3f,%d,%d\n" % r)
        out = subprocess.run([sys.executable, SCRIPT, run, seq, "--last", "2"], check=True,
                             capture_output=True, text=True).stdout
        assert "2 tracks followed, 1 started off the surface" in out, out
        assert "| 1 | yes | 0-9 | 2 | 0.00 | 0.00 |" in out, out
        assert "| 2 | no | 0-9 | 1 | 3.00 | 1.00 |" in out, out
        # The plane faces the camera: both step-1 observations after a first one (points 0 and
        # 1, 0.6 and 8 deg off the ray) in the first bin, on their points, kept.
        out = subprocess.run([sys.executable, SCRIPT, run, seq, "--last", "2", "--by-view-angle"],
                             check=True, capture_output=True, text=True).stdout
        assert "| 0-20 | 2 | 0.00 | 0.00 | 0.00 |" in out, out
        assert "| 20-35 |" not in out, out
        out = subprocess.run([sys.executable, SCRIPT, run, seq, "--first", "2", "--last", "2"],
                             check=True, capture_output=True, text=True).stdout
        assert "| 1 | yes | 0-9 | 1 | 0.00 | 0.00 |" in out, out
        r = subprocess.run([sys.executable, SCRIPT, tmp, seq], capture_output=True, text=True)
        assert r.returncode != 0 and "associations.csv" in r.stderr, r.stderr
        r = subprocess.run([sys.executable, SCRIPT, run, tmp], capture_output=True, text=True)
        assert r.returncode != 0 and "calib.yaml" in r.stderr, r.stderr
    print("track_drift_test: ok")


if __name__ == "__main__":
    main()
