#!/usr/bin/python3
"""scripts/accuracy_bars.py on a made-up results.csv whose bars and pairings are known."""
import os
import subprocess
import sys
import tempfile

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "accuracy_bars.py")
FIELDS = ["name", "scene", "level", "seed", "variant", "frames", "status", "rmse_mm",
          "scale_drift", "tracked_fraction"]


def main():
    # Level 4, seeds 1-4: `default` and `ceres` far apart on seeds 1-2, `f15` and `f15c` within
    # 20 % on seeds 1-3 (ratios 1.1, 0.9, 1.19) and not on seed 4 (1.5).
    rmse = {"default": [10, 40, 12, 20], "ceres": [20, 20, 12.5, 21],
            "f15": [10, 30, 10, 20], "f15c": [11, 27, 11.9, 30]}
    with tempfile.TemporaryDirectory() as out:
        path = os.path.join(out, "results.csv")
        with open(path, "w") as f:
            f.write(",".join(FIELDS) + "\n")
            for variant, values in rmse.items():
                for seed, e in enumerate(values, 1):
                    name = "mandala_l4_s%d_%s_sd" % (seed, variant)
                    f.write("%s,mandala,4,%d,%s,300,ok,%g,1.0,1.0\n" % (name, seed, variant, e))
        run = lambda *extra: subprocess.run([sys.executable, SCRIPT, path, *extra],
                                            capture_output=True, text=True)
        r = run()
        assert r.returncode == 0, r.stderr
        # 3 of default's 4 seeds under the level-4 bar (24.1), worst 40.
        assert "| 4 | default | 4/4 | 16.00 | 40.00 | 24.1 | 3/4 |" in r.stdout, r.stdout
        # ceres against default: ratios 2.0, 0.5, 1.042, 1.05 -> 2 of 4 within 20 %, 20 mm apart.
        assert "| 4 | ceres | 4 | 1.046 | [0.500, 2.000] | 2/4 | 20.00 |" in r.stdout, r.stdout
        assert "ratio to f15" not in r.stdout, r.stdout
        r = run("--pair", "f15:f15c")
        assert r.returncode == 0, r.stderr
        assert "rmse_mm ratio to f15, median" in r.stdout, r.stdout
        assert "| 4 | f15c | 4 | 1.145 | [0.900, 1.500] | 3/4 | 10.00 |" in r.stdout, r.stdout
        r = run("--pair", "f15:f10c")
        assert r.returncode != 0 and "has no variant f10c" in r.stderr, r.stderr
        assert r.stdout == "", r.stdout  # refused before any table
        r = run("--pair", "f15")
        assert r.returncode != 0 and "expected A:B" in r.stderr, r.stderr
    print("accuracy_bars_test: ok")


if __name__ == "__main__":
    main()
