#!/usr/bin/python3
"""scripts/track_life.py on a made-up run and truth whose fates and errors are known."""
import os
import subprocess
import sys
import tempfile

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "track_life.py")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        run, seq = os.path.join(tmp, "run"), os.path.join(tmp, "seq")
        os.makedirs(run)
        os.makedirs(os.path.join(seq, "groundtruth"))
        # The truth: a 5 x 5 grid of tracks moving 2 px right per frame; track 24 hidden from
        # frame 2 on.
        with open(os.path.join(seq, "groundtruth", "tracks.csv"), "w") as f:
            f.write("frame,track_id,u,v,visible,x,y,z\n")
            for fr in range(4):
                for t in range(25):
                    vis = 0 if (t == 24 and fr >= 2) else 1
                    f.write("%d,%d,%g,%g,%d,0,0,1\n" % (fr, t, 100 + 20 * (t % 5) + 2 * fr,
                                                        100 + 20 * (t // 5), vis))
        # The run: 5 points kept in frame 0; in frame 1 point 0 tracked and kept (on the flow),
        # 1 re-found and kept (on the flow), 2 tracked 5 px off and rejected, 3 not found, 4
        # tracked 4 px off and rejected, then re-found by step 2 on the flow and kept.
        rows = [(0, p, 130 + p, 130, 1, 1) for p in range(5)]
        rows += [(1, 0, 132, 130, 1, 1), (1, 1, 133, 130, 2, 1), (1, 2, 139, 130, 1, 0),
                 (1, 4, 140, 130, 1, 0), (1, 4, 136, 130, 2, 1)]
        with open(os.path.join(run, "associations.csv"), "w") as f:
            f.write("frame,point_id,u,v,step,inlier\n")
            for r in rows:
                f.write("%d,%d,%.3f,%.3f,%d,%d\n" % r)
        out = subprocess.run([sys.executable, SCRIPT, run, seq, "--first", "1", "--last", "1"],
                             check=True, capture_output=True, text=True).stdout
        assert "(frames 1-1, 5)" in out, out
        assert "| tracked by step 1, kept | 0.200 | 0.00 | 0.00 |" in out, out
        assert "| re-found by step 2, kept | 0.400 | 0.00 | 0.00 |" in out, out
        assert "| tracked by step 1, rejected | 0.200 | 5.00 | 1.00 |" in out, out
        assert "| re-found by step 2, rejected | 0.000 | - | - |" in out, out
        assert "| not found | 0.200 | - | - |" in out, out
        assert "then re-found or not | 0.400 | 4.50 | 1.00 |" in out, out
        assert "lost per frame: 0.400" in out, out
        assert "tracked and kept: median 2.00 px a frame" in out, out
        out = subprocess.run([sys.executable, SCRIPT, run, seq, "--first", "1", "--last", "3"],
                             check=True, capture_output=True, text=True).stdout
        assert "(25) still visible without a break at frame 3: 0.96" in out, out
        r = subprocess.run([sys.executable, SCRIPT, tmp], capture_output=True, text=True)
        assert r.returncode != 0 and "associations.csv" in r.stderr, r.stderr
    print("track_life_test: ok")


if __name__ == "__main__":
    main()
