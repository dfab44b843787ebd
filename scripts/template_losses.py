#!/usr/bin/python3
"""Where tracking breaks on a sweep's runs: per cell, the new templates and how many are
followed by a LOST frame within 3 frames, and step 1's rigid rescues and how many come within
10 frames of a new template or a new map (docs/system.md).

  scripts/template_losses.py OUT        # OUT: a sweep's folder (OUT/cells/*/run)
"""
import csv
import glob
import os
import sys


def main():
    if len(sys.argv) != 2 or not os.path.isdir(os.path.join(sys.argv[1], "cells")):
        sys.exit("usage: scripts/template_losses.py SWEEP_OUT (a folder with cells/*/run)")
    cells = sorted(glob.glob(os.path.join(sys.argv[1], "cells", "*", "run")))
    if not cells:
        sys.exit("template_losses: no run folder under %s/cells" % sys.argv[1])
    print("| cell | templates | followed by LOST within 3 frames | rescues | within 10 frames of a new template or map |")
    print("|---|---|---|---|---|")
    totals = [0, 0, 0, 0]
    for run in cells:
        timing = os.path.join(run, "timing.csv")
        frames = os.path.join(run, "frames.csv")
        if not (os.path.isfile(timing) and os.path.isfile(frames)):
            print("template_losses: %s has no timing.csv / frames.csv, skipped" % run, file=sys.stderr)
            continue
        state = {int(r["frame"]): r["state"] for r in csv.DictReader(open(frames))}
        rows = list(csv.DictReader(open(timing)))
        templates = [int(r["frame"]) for r in rows if r["new_template"] == "1"]
        events = templates + [int(r["frame"]) for r in rows if "new map" in r["reason"]]
        rescues = [int(r["frame"]) for r in rows if "rescued by PnP" in r["reason"]]
        lost = sum(1 for t in templates if any(state.get(f) == "LOST" for f in range(t, t + 3)))
        near = sum(1 for f in rescues if any(0 <= f - e <= 10 for e in events))
        counts = [len(templates), lost, len(rescues), near]
        totals = [a + b for a, b in zip(totals, counts)]
        print("| %s | %d | %d | %d | %d |" % ((os.path.basename(os.path.dirname(run)),) + tuple(counts)))
    print("| all | %d | %d | %d | %d |" % tuple(totals))


if __name__ == "__main__":
    main()
