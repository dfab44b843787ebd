#!/usr/bin/python3
"""The NRSfM bench over seeds: `sdslam nrsfm` on mandala levels x seeds, exact and noisy.

Generates each sequence once (`sdslam simulate --scene mandala --level L --seed S`, as many
frames as the keyframes need) in --work, runs `sdslam nrsfm` with exact correspondences and
with --noise-px, and prints a markdown table per level: median and worst over the seeds of the
median normal error and the depth RMS, and how many seeds meet the thresholds (the accuracy
issue's: <= 5 deg / 2 % exact, <= 8 deg / 4 % noisy). Extra arguments after `--` go to every
`sdslam nrsfm` (e.g. `-- --refine-tilt-starts 0`). Exit status 0 whatever the figures.

  scripts/nrsfm_seeds.py --work DIR [--levels 1,2,3] [--seeds 1-5] [--keyframes 0,15,30,45,60]

--keyframes takes several sets separated by ';' (a row per level and set).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def seeds_of(text):
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        extra = argv[argv.index("--") + 1:]
        argv = argv[:argv.index("--")]
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sdslam", default=os.path.join(ROOT, "build", "bin", "sdslam"))
    ap.add_argument("--work", required=True, help="folder for the sequences and the outputs")
    ap.add_argument("--levels", default="1,2,3")
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("--keyframes", default="0,15,30,45,60", help="sets separated by ';'")
    ap.add_argument("--noise-px", type=float, default=0.5)
    ap.add_argument("--exact-limits", default="5,2", help="deg,percent")
    ap.add_argument("--noisy-limits", default="8,4", help="deg,percent")
    a = ap.parse_args(argv)
    levels = [int(x) for x in a.levels.split(",")]
    seeds = seeds_of(a.seeds)
    sets = [k for k in a.keyframes.split(";") if k]
    frames = max(int(k) for ks in sets for k in ks.split(",")) + 1
    limits = {0.0: [float(x) for x in a.exact_limits.split(",")],
              a.noise_px: [float(x) for x in a.noisy_limits.split(",")]}
    os.makedirs(a.work, exist_ok=True)
    # Runs with other options get their own output folders.
    tag = ("_" + "".join(c if c.isalnum() or c in ".-" else "_" for c in "_".join(extra))
           if extra else "")
    rows = {}
    total = len(levels) * len(seeds) * len(sets) * 2
    done = 0
    for level in levels:
        for seed in seeds:
            seq = os.path.join(a.work, "mandala%d_seed%d_%df" % (level, seed, frames))
            if not os.path.isdir(seq):
                subprocess.run([a.sdslam, "simulate", "--scene", "mandala", "--level", str(level),
                                "--seed", str(seed), "--frames", str(frames), "--quiet",
                                "--out", seq], check=True, stdout=subprocess.DEVNULL)
            for ks, noise in [(ks, n) for ks in sets for n in (0.0, a.noise_px)]:
                out = os.path.join(a.work, "nrsfm_l%d_s%d_k%s_n%g%s" %
                                   (level, seed, ks.replace(",", "-"), noise, tag))
                subprocess.run([a.sdslam, "nrsfm", "--sequence", seq, "--keyframes", ks,
                                "--noise-px", str(noise), "--out", out] + extra,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                path = os.path.join(out, "metrics.json")
                m = json.load(open(path)) if os.path.exists(path) else {"ok": False}
                rows.setdefault((level, ks, noise), []).append((seed, m))
                done += 1
                print("nrsfm_seeds: %d/%d (level %d, seed %d, keyframes %s, noise %g px): %s" %
                      (done, total, level, seed, ks, noise,
                       "%.2f deg / %.2f %%" % (m["median_normal_error_deg"],
                                               m["depth_rmse_percent"]) if m.get("ok")
                       else "failed: " + m.get("message", "no metrics.json")),
                      file=sys.stderr, flush=True)
    print("| level | keyframes | correspondences | normal error deg, median [worst] | depth RMS %, "
          "median [worst] | points solved, median | seeds within the limits | failing seeds |")
    print("|---|---|---|---|---|---|---|---|")
    for ks, level, noise in [(ks, lv, n) for ks in sets for lv in levels
                             for n in (0.0, a.noise_px)]:
        r = rows[(level, ks, noise)]
        ok = [(s, m) for s, m in r if m.get("ok")]
        deg = [m["median_normal_error_deg"] for _, m in ok]
        dep = [m["depth_rmse_percent"] for _, m in ok]
        lim = limits[noise]
        bad = [s for s, m in r if not m.get("ok") or m["median_normal_error_deg"] > lim[0]
               or m["depth_rmse_percent"] > lim[1]]
        fmt = (lambda v: "%.2f [%.2f]" % (statistics.median(v), max(v))) if ok else \
            (lambda v: "-")
        solved = ("%d of %d" % (statistics.median([m["solved"] for _, m in ok]),
                                statistics.median([m["points"] for _, m in ok])) if ok else "-")
        print("| %d | %s | %s | %s | %s | %s | %d/%d | %s |" %
              (level, ks, "exact" if noise == 0 else "%g px" % noise, fmt(deg), fmt(dep),
               solved, len(r) - len(bad), len(r), ", ".join(str(s) for s in bad) or "none"))


if __name__ == "__main__":
    main()
