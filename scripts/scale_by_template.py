#!/usr/bin/python3
"""Where a run's scale drifts: while a template is tracked, or when a new one is made.

Reads an evaluated run folder (frames_eval.csv: the fitted scale of each frame, `scale_rmse`;
mapping.log: the frames templates were made at) and prints the product of the scale's changes
within each template's interval (from the frame after it was made to the frame before the next)
and across the switches (the frame before a template's frame to the frame after it):

  scripts/scale_by_template.py RUN
"""
import csv
import os
import re
import sys


def templates_made(mapping_log):
    """The frames a run made templates at, from the text of its mapping.log."""
    return sorted({int(m) for m in re.findall(r"\(frame (\d+)\): template by", mapping_log)})


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip().splitlines()[-1].strip())
    run = sys.argv[1]
    for name in ("frames_eval.csv", "mapping.log"):
        if not os.path.exists(os.path.join(run, name)):
            sys.exit("scale_by_template: %s: missing (an evaluated sdslam run folder?)" %
                     os.path.join(run, name))
    with open(os.path.join(run, "frames_eval.csv")) as f:
        scale = {int(r["frame"]): float(r["scale_rmse"]) for r in csv.DictReader(f)
                 if r["evaluated"] == "1"}
    with open(os.path.join(run, "mapping.log")) as f:
        made = templates_made(f.read())
    if len(scale) < 2 or not made:
        sys.exit("scale_by_template: %s: fewer than 2 evaluated frames or no template made" % run)
    last = max(scale)
    within = across = 1.0
    for a, b in zip(made, made[1:] + [last + 1]):
        frames = [k for k in scale if a < k < b]
        if len(frames) >= 2:
            within *= scale[max(frames)] / scale[min(frames)]
    for t in made:
        if t - 1 in scale and t + 1 in scale:
            across *= scale[t + 1] / scale[t - 1]
    first, end = scale[min(scale)], scale[last]
    print("templates made at frames %s" % " ".join(str(t) for t in made))
    print("scale %.3f (frame %d) -> %.3f (frame %d): x%.3f" % (first, min(scale), end, last,
                                                               end / first))
    print("within the templates' intervals x%.3f, across the switches x%.3f" % (within, across))


if __name__ == "__main__":
    main()
