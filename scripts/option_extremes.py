#!/usr/bin/python3
"""Every numeric option of every sdslam command at extreme values: no crash, no hang.

Generates two small sequences in --work (4 and 16 frames of mandala at 160x120) and a run of
the first, lists each command's options with `sdslam COMMAND --help-options`, and runs the
command on them with `--set PATH=VALUE` for every int option at 2147483647, -2147483648 and
1000000, every uint64 option at 18446744073709551615, 0 and -1, and every double option (and
list of doubles) at 1e300, -1e300, 1e-300, inf and -inf; `sdslam run` in both modes (SD and
the DefSLAM baseline). A run may succeed or refuse the value (exit status 1 or 2, with a
message); it must not die of a signal or an uncaught exception (status > 2) or take longer
than --timeout seconds. Prints each failure and a summary per command, exits 1 when there is
any. `cmake --build build --target option_extremes` runs it (docs/testing.md; about twenty
minutes on the 2-core machine, outside the suite).

  scripts/option_extremes.py --work DIR [--sdslam build/bin/sdslam] [--timeout 60]
                             [--commands run,simulate,...] [--only SUBSTR]
"""
import argparse
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
VALUES = {
    "int": ["2147483647", "-2147483648", "1000000"],
    "uint64": ["18446744073709551615", "0", "-1"],
    "double": ["1e300", "-1e300", "1e-300", "inf", "-inf"],
    "doubles": ["1e300", "-1e300", "1e-300", "inf", "-inf"],
}
# Values that are a long job by design, not a hang: `simulate --frames` takes up to 1 000 000.
LONG_BY_DESIGN = {("simulate", "frames", "1000000")}


def options(sdslam, command):
    """(path, type) of every numeric option of `sdslam COMMAND`."""
    out = subprocess.run([sdslam, command, "--help-options"], check=True, capture_output=True,
                         text=True).stdout
    found = []
    for line in out.splitlines():
        words = line.split()
        # "  path = value   type   help": the type is the first word after the value.
        if len(words) >= 3 and words[1] == "=":
            for w in words[2:4]:
                if w in VALUES:
                    found.append((words[0], w))
                    break
    return found


def commands(sdslam, work):
    """Per command: (name, its invocation writing into OUT, the --set pairs it always takes,
    the modes to run it in)."""
    seq4, seq16, run = (os.path.join(work, n) for n in ("seq4", "seq16", "run0"))
    for seq, frames in ((seq4, 4), (seq16, 16)):
        if not os.path.isdir(seq):
            subprocess.run([sdslam, "simulate", "--scene", "mandala", "--level", "1", "--frames",
                            str(frames), "--width", "160", "--height", "120", "--quiet", "--out",
                            seq], check=True, stdout=subprocess.DEVNULL)
    if not os.path.isdir(run):
        subprocess.run([sdslam, "run", "--sequence", seq4, "--out", run, "--quiet",
                        "--sequential"], check=True, stdout=subprocess.DEVNULL)
    return [
        ("run", ["run", "--sequence", seq4, "--out", "OUT", "--quiet", "--sequential"], {},
         ["sd", "defslam"]),
        ("simulate", ["simulate", "--scene", "mandala", "--quiet", "--out", "OUT"],
         {"frames": "2", "width": "160", "height": "120"}, [None]),
        ("evaluate", ["evaluate", "--run", "OUT", "--sequence", seq4, "--quiet",
                      "--allow-empty"], {}, [None]),
        ("track", ["track", "--sequence", seq4, "--out", "OUT", "--quiet"], {}, [None]),
        ("sft", ["sft", "--sequence", seq16, "--out", "OUT", "--quiet"], {}, [None]),
        ("nrsfm", ["nrsfm", "--sequence", seq16, "--keyframes", "0,5,10,15", "--out", "OUT"],
         {}, [None]),
        ("segment", ["segment", "--sequence", seq4, "--out", "OUT", "--quiet"], {}, [None]),
        ("vocabulary", ["vocabulary", "--sequences", seq4, "--out", "OUT", "--quiet"], {},
         [None]),
    ], run


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sdslam", default=os.path.join(ROOT, "build", "bin", "sdslam"))
    ap.add_argument("--work", required=True, help="folder for the sequences and the runs")
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--commands", default="", help="comma-separated (default: all)")
    ap.add_argument("--only", default="", help="only options whose path contains this")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    table, run0 = commands(a.sdslam, a.work)
    wanted = [c for c in a.commands.split(",") if c]
    unknown = [c for c in wanted if c not in [t[0] for t in table]]
    if unknown:
        print("option_extremes: unknown command(s) %s" % ", ".join(unknown), file=sys.stderr)
        return 2
    out = os.path.join(a.work, "out")
    failures, summary, total = [], [], 0
    for name, argv, base, modes in table:
        if wanted and name not in wanted:
            continue
        opts = [(p, t) for p, t in options(a.sdslam, name) if a.only in p]
        if not opts:
            print("option_extremes: %s: no numeric options listed" % name, file=sys.stderr)
            if name in ("run", "simulate", "sft"):
                return 1  # these have dozens: the listing itself broke
            continue
        cases = [(m, p, v) for m in modes for p, t in opts for v in VALUES[t]
                 if (name, p, v) not in LONG_BY_DESIGN]
        refused = failed = 0
        for k, (mode, path, value) in enumerate(cases):
            shutil.rmtree(out, ignore_errors=True)
            if name == "evaluate":
                shutil.copytree(run0, out)
            sets = dict(base)
            sets[path] = value
            cmd = [a.sdslam] + [out if w == "OUT" else w for w in argv]
            if mode:
                cmd += ["--mode", mode]
            for kv in sets.items():
                cmd += ["--set", "%s=%s" % kv]
            label = "%s%s %s=%s" % (name, " --mode " + mode if mode else "", path, value)
            try:
                r = subprocess.run(cmd, capture_output=True, text=True, timeout=a.timeout)
            except subprocess.TimeoutExpired:
                failures.append("%s: no end after %g s" % (label, a.timeout))
                failed += 1
                continue
            if r.returncode > 2 or r.returncode < 0:
                last = (r.stderr.strip().splitlines() or [""])[-1]
                failures.append("%s: exit status %d (%s)" % (label, r.returncode, last[:160]))
                failed += 1
            elif r.returncode != 0:
                refused += 1
            if (k + 1) % 50 == 0 or k + 1 == len(cases):
                print("option_extremes: %s %d/%d runs, %d failures" % (name, k + 1, len(cases),
                                                                      failed),
                      file=sys.stderr, flush=True)
        total += len(cases)
        summary.append("%s: %d options, %d runs: %d refused with a message, %d ran, %d failed"
                       % (name, len(opts), len(cases), refused, len(cases) - refused - failed,
                          failed))
    shutil.rmtree(out, ignore_errors=True)
    for f in failures:
        print("FAILED " + f)
    for line in summary:
        print("option_extremes: " + line)
    print("option_extremes: %d runs, %d failed" % (total, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
