#!/usr/bin/python3
"""Every numeric option of `sdslam run` at extreme values: no crash, no hang.

Generates a small sequence (4 frames of mandala at 160x120) in --work, lists the options with
`sdslam run --help-options`, and runs `sdslam run --sequential --set PATH=VALUE` on it for every
int option at 2147483647, -2147483648 and 1000000 and every double option at 1e300, -1e300,
1e-300, inf and -inf, in both modes (SD and the DefSLAM baseline). A run may succeed or refuse
the value (exit status 1 or 2, with a message); it must not die of a signal or an uncaught
exception (status > 2) or take longer than --timeout seconds. Prints each failure and a
summary, exits 1 when there is any. `cmake --build build --target option_extremes` runs it
(docs/testing.md; about ten minutes on the 2-core machine, outside the suite).

  scripts/option_extremes.py --work DIR [--sdslam build/bin/sdslam] [--timeout 60] [--only SUBSTR]
"""
import argparse
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
INT_VALUES = ["2147483647", "-2147483648", "1000000"]
DOUBLE_VALUES = ["1e300", "-1e300", "1e-300", "inf", "-inf"]


def options(sdslam):
    """(path, type) of every int and double option of `sdslam run`."""
    out = subprocess.run([sdslam, "run", "--help-options"], check=True, capture_output=True,
                         text=True).stdout
    found = []
    for line in out.splitlines():
        words = line.split()
        # "  path = value   type   help": the type is the first word after the value.
        if len(words) >= 3 and words[1] == "=":
            for w in words[2:4]:
                if w in ("int", "double"):
                    found.append((words[0], w))
                    break
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sdslam", default=os.path.join(ROOT, "build", "bin", "sdslam"))
    ap.add_argument("--work", required=True, help="folder for the sequence and the runs")
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--only", default="", help="only options whose path contains this")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    seq = os.path.join(a.work, "seq")
    if not os.path.isdir(seq):
        subprocess.run([a.sdslam, "simulate", "--scene", "mandala", "--frames", "4", "--width",
                        "160", "--height", "120", "--quiet", "--out", seq], check=True,
                       stdout=subprocess.DEVNULL)
    opts = [(p, t) for p, t in options(a.sdslam) if a.only in p]
    if not opts:
        print("option_extremes: no numeric options listed by `sdslam run --help-options`",
              file=sys.stderr)
        return 1
    cases = [(m, p, v) for m in ("sd", "defslam") for p, t in opts
             for v in (INT_VALUES if t == "int" else DOUBLE_VALUES)]
    run = os.path.join(a.work, "run")
    failures, refused = [], 0
    for k, (mode, path, value) in enumerate(cases):
        shutil.rmtree(run, ignore_errors=True)
        cmd = [a.sdslam, "run", "--sequence", seq, "--out", run, "--quiet", "--sequential",
               "--mode", mode, "--set", "%s=%s" % (path, value)]
        try:
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=a.timeout)
        except subprocess.TimeoutExpired:
            failures.append("%s %s=%s: no end after %g s" % (mode, path, value, a.timeout))
            continue
        if r.returncode > 2 or r.returncode < 0:
            last = (r.stderr.strip().splitlines() or [""])[-1]
            failures.append("%s %s=%s: exit status %d (%s)" % (mode, path, value, r.returncode,
                                                               last[:160]))
        elif r.returncode != 0:
            refused += 1
        if (k + 1) % 50 == 0 or k + 1 == len(cases):
            print("option_extremes: %d/%d runs, %d failures" % (k + 1, len(cases), len(failures)),
                  file=sys.stderr, flush=True)
    shutil.rmtree(run, ignore_errors=True)
    for f in failures:
        print("FAILED " + f)
    print("option_extremes: %d options, %d runs: %d refused with a message, %d ran, %d failed"
          % (len(opts), len(cases), refused, len(cases) - refused - len(failures), len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
