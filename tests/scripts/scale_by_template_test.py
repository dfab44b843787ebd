#!/usr/bin/python3
"""scripts/scale_by_template.py on a made-up run whose scale changes are known."""
import os
import subprocess
import sys
import tempfile

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "scale_by_template.py")


def main():
    with tempfile.TemporaryDirectory() as run:
        # Templates at frames 0 and 4 of 8; the scale doubles within [1, 3], x1.5 across frame
        # 4 (3 -> 5), x1.25 within [5, 7].
        scale = [1.0, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 3.75]
        with open(os.path.join(run, "frames_eval.csv"), "w") as f:
            f.write("frame,evaluated,scale_rmse\n")
            for i, s in enumerate(scale):
                f.write("%d,1,%g\n" % (i, s))
        with open(os.path.join(run, "mapping.log"), "w") as f:
            f.write("keyframe 0 (frame 0): template by plane, nrsfm 0/0 points\n")
            f.write("keyframe 2 (frame 4): template by map-fit, nrsfm 0/0 points\n")
            f.write("keyframe 3 (frame 6): failed, nrsfm 0/0 points\n")
        out = subprocess.run([sys.executable, SCRIPT, run], check=True, capture_output=True,
                             text=True).stdout
        assert "templates made at frames 0 4\n" in out, out
        assert "x3.750" in out, out  # 1.0 -> 3.75 over the run
        # within: (2.0 / 1.0) x (3.75 / 3.0) = 2.5; across frame 4: 3.0 / 2.0 = 1.5
        assert "within the templates' intervals x2.500, across the switches x1.500" in out, out
        os.remove(os.path.join(run, "mapping.log"))
        r = subprocess.run([sys.executable, SCRIPT, run], capture_output=True, text=True)
        assert r.returncode != 0 and "mapping.log: missing" in r.stderr, r.stderr
    print("scale_by_template_test: ok")


if __name__ == "__main__":
    main()
