#!/usr/bin/env python3
"""The accuracy issue's bars from a sweep's results.csv (experiments/configs/accuracy*.yaml):
for the mandala rows, per level and variant, rmse_mm median and worst over the seeds against
half the paper's Table I, the seeds under it, scale_drift's range and the seeds within
[0.8, 1.25], the worst tracked_fraction, and the per-frame error's trend (median of the
last 50 frames' error over the median of frames 25-75, from each cell's
run/frames_eval.csv: the issue asks for at most 1.5); for the organ rows, rmse_mm against 1.5 mm and
camera_surface_rot_deg against 5 deg on every run. When the sweep has a `default` variant and
others, also each other variant against it seed by seed (the stability bar of
accuracy.yaml, banded against Ceres: rmse_mm within 20 % of the default's on every run). Prints markdown
tables.

  scripts/accuracy_bars.py OUT/results.csv [--before OLD/results.csv] [--pair A:B ...]

With --before (the same sweep at an earlier commit), also the `default` rows before and now,
per level: median and worst, the seeds under the bar, and each seed's rmse_mm. With --pair A:B
(repeatable), also variant B against variant A seed by seed, as the other variants against
`default` (final_solve.yaml: `--pair f15:f15c`, the stability bar with the last solve
continued).
"""
import csv
import os
import statistics
import sys

# Half of SD-DefSLAM's Table I (mm) at mandala levels 0-4.
HALF_TABLE_I = {0: 11.6, 1: 10.7, 2: 8.1, 3: 20.9, 4: 24.1}


def read_rows(path):
    try:
        return list(csv.DictReader(open(path, newline="")))
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")


def main():
    usage = "usage: accuracy_bars.py RESULTS_CSV [--before OLD_RESULTS_CSV] [--pair A:B ...]"
    args, before, extra_pairs, positional = sys.argv[1:], None, [], []
    i = 0
    while i < len(args):
        if args[i] in ("--before", "--pair"):
            if i + 1 >= len(args):
                sys.exit(usage)
            if args[i] == "--before":
                before = read_rows(args[i + 1])
            else:
                a, sep, b = args[i + 1].partition(":")
                if not sep or not a or not b:
                    sys.exit(f"--pair {args[i + 1]}: expected A:B (two variant names)")
                extra_pairs.append((a, b))
            i += 2
        else:
            positional.append(args[i])
            i += 1
    args = positional
    if len(args) != 1:
        sys.exit(usage)
    rows = read_rows(args[0])
    groups, organ = {}, {}
    for r in rows:
        if r.get("scene") == "mandala":
            groups.setdefault((int(r["level"]), r["variant"]), []).append(r)
        elif r.get("scene") == "organ":
            organ.setdefault((int(r["level"]), r["variant"]), []).append(r)
    if not groups and not organ:
        sys.exit(f"{args[0]}: no mandala or organ rows")
    variants = {v for (_, v) in groups} | {v for (_, v) in organ}
    for a, b in extra_pairs:
        for v in (a, b):
            if v not in variants:
                sys.exit(f"--pair {a}:{b}: {args[0]} has no variant {v} "
                         f"(it has {', '.join(sorted(variants))})")
    if organ:
        print_organ(organ)
    if not groups:
        return
    print("| level | variant | seeds | rmse_mm median | worst | bar (half Table I) | seeds under it "
          "| scale_drift range | seeds in [0.8, 1.25] | worst tracked | error trend, worst "
          "| seeds with trend <= 1.5 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    cells = os.path.join(os.path.dirname(os.path.abspath(args[0])), "cells")
    for (level, variant), rs in sorted(groups.items()):
        ok, e, d, t = ok_values(rs, "scale_drift", "tracked_fraction")
        bar = HALF_TABLE_I.get(level)
        if not e:
            print(f"| {level} | {variant} | 0/{len(rs)} | | | | | | | | | |")
            continue
        under = sum(x <= bar for x in e) if bar else 0
        in_range = sum(0.8 <= x <= 1.25 for x in d)
        trends = [x for x in (trend(os.path.join(cells, r["name"], "run", "frames_eval.csv"),
                                    int(r["frames"])) for r in ok) if x is not None]
        trend_worst = f"{max(trends):.2f}" if trends else ""
        trend_ok = f"{sum(x <= 1.5 for x in trends)}/{len(trends)}" if trends else ""
        print(f"| {level} | {variant} | {len(ok)}/{len(rs)} | {statistics.median(e):.2f} | "
              f"{max(e):.2f} | {bar} | {under}/{len(ok)} | [{min(d):.3f}, {max(d):.3f}] | "
              f"{in_range}/{len(ok)} | {min(t):.3f} | {trend_worst} | {trend_ok} |")
    print_paired(groups)
    for a, b in extra_pairs:
        print_paired(groups, base=a, only=[b])
    if before is not None:
        print_before(before, rows)


def default_rmse(rows):
    """{level: {seed: rmse_mm}} of the mandala `default` rows that ran."""
    out = {}
    for r in rows:
        if (r.get("scene") == "mandala" and r.get("variant") == "default" and
                r["status"] == "ok" and r.get("rmse_mm")):
            out.setdefault(int(r["level"]), {})[int(r["seed"])] = float(r["rmse_mm"])
    return out


def print_before(before_rows, rows):
    old, new = default_rmse(before_rows), default_rmse(rows)
    print()
    print("| level | before: median [worst] | now: median [worst] | bar | seeds under it, "
          "before -> now | better / worse (2 %) | per seed, before > now (mm) |")
    print("|---|---|---|---|---|---|---|")
    for level in sorted(set(old) & set(new)):
        seeds = sorted(set(old[level]) & set(new[level]))
        if not seeds:
            continue
        b = [old[level][s] for s in seeds]
        n = [new[level][s] for s in seeds]
        bar = HALF_TABLE_I.get(level, 0)
        better = sum(y < 0.98 * x for x, y in zip(b, n))
        worse = sum(y > 1.02 * x for x, y in zip(b, n))
        per = " ".join(f"{x:.1f}>{y:.1f}" for x, y in zip(b, n))
        print(f"| {level} | {statistics.median(b):.2f} [{max(b):.2f}] | "
              f"{statistics.median(n):.2f} [{max(n):.2f}] | {bar} | "
              f"{sum(x <= bar for x in b)}/{len(b)} -> {sum(x <= bar for x in n)}/{len(n)} | "
              f"{better} / {worse} | {per} |")


def print_paired(groups, base="default", only=None):
    """Every variant other than `base` (or those in `only`) against it on the same (level,
    seed): the ratio of rmse_mm, its range, and the seeds within 20 %."""
    pairs = {}
    for (level, variant), rs in groups.items():
        for r in rs:
            if r["status"] == "ok" and r.get("rmse_mm"):
                pairs.setdefault(level, {}).setdefault(r["seed"], {})[variant] = float(r["rmse_mm"])
    others = only if only is not None else sorted({v for (_, v) in groups} - {base})
    if not others or not any(v == base for (_, v) in groups):
        return
    print()
    print(f"| level | variant | seeds paired | rmse_mm ratio to {base}, median | range "
          "| seeds within 20 % | largest difference, mm |")
    print("|---|---|---|---|---|---|---|")
    for variant in others:
        for level in sorted(pairs):
            both = [(s[variant], s[base]) for s in pairs[level].values()
                    if variant in s and base in s and s[base] > 0]
            if not both:
                continue
            ratio = [a / b for a, b in both]
            within = sum(abs(x - 1) < 0.2 for x in ratio)
            diff = max(abs(a - b) for a, b in both)
            print(f"| {level} | {variant} | {len(both)} | {statistics.median(ratio):.3f} | "
                  f"[{min(ratio):.3f}, {max(ratio):.3f}] | {within}/{len(both)} | {diff:.2f} |")


def trend(path, frames):
    """Median per-frame error over the last 50 frames over that of frames 25-75 (None when the
    cell's frames_eval.csv is absent or either window has no evaluated frame)."""
    try:
        rows = list(csv.DictReader(open(path, newline="")))
    except OSError:
        return None
    err = {int(r["frame"]): float(r["error_rmse_m"]) for r in rows
           if r.get("evaluated") == "1" and r.get("error_rmse_m")}
    early = [v for f, v in err.items() if 25 <= f <= 75]
    late = [v for f, v in err.items() if f >= frames - 50]
    if not early or not late or statistics.median(early) <= 0:
        return None
    return statistics.median(late) / statistics.median(early)


def ok_values(rs, *keys):
    """The rows that ran, their rmse_mm and each of `keys` (empty cells left out)."""
    ok = [r for r in rs if r["status"] == "ok"]
    return (ok, [float(r["rmse_mm"]) for r in ok],
            *[[float(r[k]) for r in ok if r.get(k)] for k in keys])


def print_organ(groups):
    print("| level | variant | seeds | rmse_mm median | worst | runs <= 1.5 mm | "
          "camera_surface_rot_deg worst | runs under 5 deg |")
    print("|---|---|---|---|---|---|---|---|")
    for (level, variant), rs in sorted(groups.items()):
        ok, e, rot = ok_values(rs, "camera_surface_rot_deg")
        if not e:
            print(f"| {level} | {variant} | 0/{len(rs)} | | | | | |")
            continue
        rot_worst = f"{max(rot):.1f}" if rot else ""
        rot_under = f"{sum(x < 5 for x in rot)}/{len(rs)}" if rot else ""
        print(f"| {level} | {variant} | {len(ok)}/{len(rs)} | {statistics.median(e):.2f} | "
              f"{max(e):.2f} | {sum(x <= 1.5 for x in e)}/{len(rs)} | {rot_worst} | {rot_under} |")
    print()


if __name__ == "__main__":
    main()
