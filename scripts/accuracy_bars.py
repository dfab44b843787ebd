#!/usr/bin/env python3
"""The accuracy issue's bars from a sweep's results.csv (experiments/configs/accuracy*.yaml):
for the mandala rows, per level and variant, rmse_mm median and worst over the seeds against
half the paper's Table I, the seeds under it, scale_drift's range and the seeds within
[0.8, 1.25], the worst tracked_fraction; for the organ rows, rmse_mm against 1.5 mm and
camera_surface_rot_deg against 5 deg on every run. Prints markdown tables.

  scripts/accuracy_bars.py OUT/results.csv
"""
import csv
import statistics
import sys

# Half of SD-DefSLAM's Table I (mm) at mandala levels 0-4.
HALF_TABLE_I = {0: 11.6, 1: 10.7, 2: 8.1, 3: 20.9, 4: 24.1}


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: accuracy_bars.py RESULTS_CSV")
    try:
        rows = list(csv.DictReader(open(sys.argv[1], newline="")))
    except OSError as e:
        sys.exit(f"{sys.argv[1]}: {e.strerror}")
    groups, organ = {}, {}
    for r in rows:
        if r.get("scene") == "mandala":
            groups.setdefault((int(r["level"]), r["variant"]), []).append(r)
        elif r.get("scene") == "organ":
            organ.setdefault((int(r["level"]), r["variant"]), []).append(r)
    if not groups and not organ:
        sys.exit(f"{sys.argv[1]}: no mandala or organ rows")
    if organ:
        print_organ(organ)
    if not groups:
        return
    print("| level | variant | seeds | rmse_mm median | worst | bar (half Table I) | seeds under it "
          "| scale_drift range | seeds in [0.8, 1.25] | worst tracked |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (level, variant), rs in sorted(groups.items()):
        ok, e, d, t = ok_values(rs, "scale_drift", "tracked_fraction")
        bar = HALF_TABLE_I.get(level)
        if not e:
            print(f"| {level} | {variant} | 0/{len(rs)} | | | | | | | |")
            continue
        under = sum(x <= bar for x in e) if bar else 0
        in_range = sum(0.8 <= x <= 1.25 for x in d)
        print(f"| {level} | {variant} | {len(ok)}/{len(rs)} | {statistics.median(e):.2f} | "
              f"{max(e):.2f} | {bar} | {under}/{len(ok)} | [{min(d):.3f}, {max(d):.3f}] | "
              f"{in_range}/{len(ok)} | {min(t):.3f} |")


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
