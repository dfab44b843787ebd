#!/usr/bin/python3
"""scripts/point_distances.py on a made-up run and sequence whose distances are known."""
import os
import subprocess
import sys
import tempfile

import cv2
import numpy as np

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "point_distances.py")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        seq, run = os.path.join(tmp, "seq"), os.path.join(tmp, "run")
        os.makedirs(os.path.join(seq, "groundtruth", "depth"))
        os.makedirs(run)
        with open(os.path.join(seq, "calib.yaml"), "w") as f:
            f.write("%YAML:1.0\n---\nCamera.fx: 400.0\nCamera.fy: 400.0\nCamera.cx: 80.0\n"
                    "Camera.cy: 60.0\nCamera.width: 160\nCamera.height: 120\n")
        # The truth: a fronto-parallel plane at depth 2 for frames 0-10, at 2.5 from frame 10 on
        # (the points' pixels stay, so their distances grow by 1.25 between frames 5 and 10).
        for fr in range(16):
            z = 2.0 if fr < 10 else 2.5
            cv2.imwrite(os.path.join(seq, "groundtruth", "depth", "%06d.tiff" % fr),
                        np.full((120, 160), z, np.float32))
        # The estimate: the truth's points at depth 1, shrinking to 0.9 of that from frame 10
        # on: estimate / truth is 1 over 0-5, 0.9 / 1.25 = 0.72 over 5-10, 1 over 10-15.
        rng = np.random.default_rng(3)
        uv = rng.uniform([10, 10], [150, 110], (30, 2))
        with open(os.path.join(run, "points.csv"), "w") as f:
            f.write("frame,point_id,u,v,x,y,z\n")
            for fr in range(16):
                s = 1.0 if fr < 10 else 0.9
                for i, (u, v) in enumerate(uv):
                    x, y = (u - 80) / 400 * s, (v - 60) / 400 * s
                    f.write("%d,%d,%.4f,%.4f,%.9f,%.9f,%.9f\n" % (fr, i, u, v, x, y, s))
        with open(os.path.join(run, "mapping.log"), "w") as f:
            f.write("keyframe 0 (frame 0): template by plane, nrsfm 0/0 points\n")
            f.write("keyframe 1 (frame 7): template by map-fit, nrsfm 0/0 points\n")
        out = subprocess.run([sys.executable, SCRIPT, run, seq], check=True, capture_output=True,
                             text=True).stdout
        assert "| 0-5 | 30 | 1.000 | 1.000 | 1.000 | 1.000 |  |" in out, out
        assert "| 5-10 | 30 | 0.900 | 1.250 | 0.720 | 0.720 | 7 |" in out, out
        assert "estimate / truth over 3 intervals of 5 frames: x0.720" in out, out
        assert "without a new template (2): x1.000; with one (1): x0.720" in out, out
        # Errors name the file.
        os.remove(os.path.join(seq, "groundtruth", "depth", "000010.tiff"))
        r = subprocess.run([sys.executable, SCRIPT, run, seq], capture_output=True, text=True)
        assert r.returncode != 0 and "000010.tiff: missing" in r.stderr, r.stderr
        r = subprocess.run([sys.executable, SCRIPT, tmp, seq], capture_output=True, text=True)
        assert r.returncode != 0 and "points.csv" in r.stderr, r.stderr
    print("point_distances_test: ok")


if __name__ == "__main__":
    main()
