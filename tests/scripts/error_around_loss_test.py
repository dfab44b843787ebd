#!/usr/bin/python3
"""scripts/error_around_loss.py on two made-up sweeps whose per-frame errors are known."""
import os
import subprocess
import sys
import tempfile

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "error_around_loss.py")


def write_run(root, cell, states, errors_mm):
    # The sweep's results.csv row (the columns the script reads), then the cell's run folder.
    parts = cell.split("_")
    scene, level, seed, mode = parts[0], parts[1][1:], parts[2][1:], parts[-1]
    variant = "_".join(parts[3:-1])
    results = os.path.join(root, "results.csv")
    new = not os.path.exists(results)
    os.makedirs(root, exist_ok=True)
    with open(results, "a") as f:
        if new:
            f.write("cell,name,scene,level,seed,variant,mode\n")
        f.write("0,%s,%s,%s,%s,%s,%s\n" % (cell, scene, level, seed, variant, mode))
    run = os.path.join(root, "cells", cell, "run")
    os.makedirs(run)
    with open(os.path.join(run, "frames.csv"), "w") as f:
        f.write("frame,timestamp,state,keyframe,n_tracked,n_inliers,n_map_points,ms_total\n")
        for i, s in enumerate(states):
            f.write("%d,%f,%s,0,10,10,10,1.0\n" % (i, i / 30.0, s))
    with open(os.path.join(run, "frames_eval.csv"), "w") as f:
        f.write("frame,n_points,n_usable,evaluated,scale_rmse,error_rmse_m\n")
        for i, (s, e) in enumerate(zip(states, errors_mm)):
            ok = s != "LOST"
            f.write("%d,10,10,%d,1.0,%s\n" % (i, ok, e / 1000.0 if ok else "nan"))


def main():
    with tempfile.TemporaryDirectory() as d:
        a, b = os.path.join(d, "a"), os.path.join(d, "b")
        # Seed 1: B is LOST at frames 3-4; A never. Before frame 3: A 3 mm, B 4 mm; after it
        # A 6 mm, B 1 mm (B's frames 3-4 are not evaluated).
        write_run(a, "mandala_l4_s1_default_sd", ["OK"] * 6, [3, 3, 3, 6, 6, 6])
        write_run(b, "mandala_l4_s1_defer_sd", ["OK", "OK", "OK", "LOST", "LOST", "OK"],
                  [4, 4, 4, 0, 0, 1])
        # Seed 2: neither is lost; RMS of (3, 4) is sqrt(12.5).
        write_run(a, "mandala_l4_s2_default_sd", ["OK"] * 2, [3, 4])
        write_run(b, "mandala_l4_s2_defer_sd", ["OK"] * 2, [1, 1])
        # Another level, filtered out by --level; a medical scene's level is "default".
        write_run(a, "mandala_l3_s1_default_sd", ["OK"], [9])
        write_run(b, "mandala_l3_s1_defer_sd", ["OK"], [9])
        write_run(a, "organ_ldefault_s1_default_sd", ["OK"], [2])
        write_run(b, "organ_ldefault_s1_defer_sd", ["LOST", "OK"], [0, 1])
        out = subprocess.run([sys.executable, SCRIPT, a, "default", b, "defer", "--level", "4"],
                             check=True, capture_output=True, text=True).stdout
        rows = [l for l in out.splitlines() if l.startswith("| mandala")]
        assert rows == ["| mandala | 4 | 1 | sd | 3 | 3.0 | 4.0 | 6.0 | 1.0 |",
                        "| mandala | 4 | 2 | sd | none | 3.5 | 1.0 | - | - |"], out
        out = subprocess.run([sys.executable, SCRIPT, a, "default", b, "defer", "--scene", "organ"],
                             check=True, capture_output=True, text=True).stdout
        rows = [l for l in out.splitlines() if l.startswith("| organ")]
        assert rows == ["| organ | default | 1 | sd | 0 | - | - | 2.0 | 1.0 |"], out
        # Nothing to pair is an error, not an empty table.
        r = subprocess.run([sys.executable, SCRIPT, a, "default", b, "nothing"],
                           capture_output=True, text=True)
        assert r.returncode != 0 and "no run of default" in r.stderr, r.stderr
        r = subprocess.run([sys.executable, SCRIPT, os.path.join(d, "missing"), "default", b,
                            "defer"], capture_output=True, text=True)
        assert r.returncode != 0 and "not a sweep's output" in r.stderr, r.stderr
    print("error_around_loss_test: ok")


if __name__ == "__main__":
    main()
