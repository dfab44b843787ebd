#!/usr/bin/python3
"""The tool segmenter on held-out sequences: the table of docs/masking.md.

Renders each held-out sequence once into --work (`sdslam simulate`, 40 frames at 640x480,
seeds the training never used, textures it never saw), runs `sdslam segment` on it and prints
a markdown table of pixel IoU, precision and recall over all frames, and, for the sequences
without tools and two real videos without tools (python3-imageio's samples), the share of
pixels masked. Extra arguments after `--` go to every
`sdslam segment` (e.g. `-- --model OTHER_MODEL_DIR`).

  scripts/segmenter_heldout.py --work DIR [--sdslam build/bin/sdslam]
"""
import argparse
import json
import os
import subprocess
import sys

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
MPL = "/usr/share/matplotlib/mpl-data/sample_data"
SKI = "/usr/lib/python3/dist-packages/skimage/data"

# (label, simulate options); every texture here is outside the training set
# (scripts/train_tool_segmenter.py: HELD_OUT_PHOTOS and grace_hopper are never printed there).
ROWS = [
    ("heart, 2 tools, `--tool-size 1.8 --tool-textured`, seed 4001",
     "--scene heart --tools 2 --tool-size 1.8 --tool-textured --seed 4001"),
    ("organ, 2 tools, `--tool-size 1.2`, seed 4002",
     "--scene organ --tools 2 --tool-size 1.2 --seed 4002"),
    ("mandala level 2, 2 tools, `--tool-size 0.6`, seed 4004",
     "--scene mandala --level 2 --tools 2 --tool-size 0.6 --seed 4004"),
    ("heart, 2 tools, `--tool-size 1.5 --tool-textured`, grace_hopper.jpg printed, seed 4003",
     "--scene heart --tools 2 --tool-size 1.5 --tool-textured --seed 4003 --texture " +
     os.path.join(MPL, "grace_hopper.jpg")),
    ("organ, 2 tools, `--tool-size 1.2`, skimage coffee.png printed, seed 4006",
     "--scene organ --tools 2 --tool-size 1.2 --seed 4006 --texture " +
     os.path.join(SKI, "coffee.png")),
    ("heart, 2 tools, `--tool-size 1.5`, skimage chelsea.png printed, seed 4007",
     "--scene heart --tools 2 --tool-size 1.5 --seed 4007 --texture " +
     os.path.join(SKI, "chelsea.png")),
    # Thin tools where training never had them: the exploration scene, and a held-out
    # photograph.
    ("exploration, 2 tools, `--tool-size 0.6 --tool-textured`, seed 4009",
     "--scene exploration --tools 2 --tool-size 0.6 --tool-textured --seed 4009"),
    ("organ, 2 tools, `--tool-size 0.6`, skimage coffee.png printed, seed 4010",
     "--scene organ --tools 2 --tool-size 0.6 --seed 4010 --texture " +
     os.path.join(SKI, "coffee.png")),
]
TOOL_FREE = [
    ("organ, no tools, grace_hopper.jpg printed, seed 4005",
     "--scene organ --tools 0 --seed 4005 --texture " + os.path.join(MPL, "grace_hopper.jpg")),
    ("heart, no tools, skimage chelsea.png printed, seed 4008",
     "--scene heart --tools 0 --seed 4008 --texture " + os.path.join(SKI, "chelsea.png")),
]
# Real footage with no tool in it (Debian's python3-imageio ships these two sample videos;
# never used in training): what is masked there is noise.
IMAGEIO = "/usr/lib/python3/dist-packages/imageio/resources/images"
VIDEOS = [
    ("imageio's cockatoo.mp4 (a bird indoors, 280 frames, 1280x720)",
     os.path.join(IMAGEIO, "cockatoo.mp4")),
    ("imageio's realshort.mp4 (an office window, 36 frames, 320x240)",
     os.path.join(IMAGEIO, "realshort.mp4")),
]


def segment(sdslam, source, seg, extra):
    """`sdslam segment` of `source` (["--sequence", SEQ] or ["--video", FILE]) into a fresh
    `seg`; returns the share of pixels masked in each frame."""
    if os.path.isdir(seg):
        subprocess.run(["rm", "-rf", seg], check=True)
    subprocess.run([sdslam, "segment"] + source + ["--out", seg] + extra,
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return [(cv2.imread(os.path.join(seg, "masks", f), 0) > 127).mean()
            for f in sorted(os.listdir(os.path.join(seg, "masks")))]


def main():
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    argv = argv[:argv.index("--")] if "--" in argv else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sdslam", default=os.path.join(ROOT, "build", "bin", "sdslam"))
    ap.add_argument("--work", required=True)
    ap.add_argument("--frames", type=int, default=40)
    a = ap.parse_args(argv)
    os.makedirs(a.work, exist_ok=True)
    results = []
    for i, (label, opts) in enumerate(ROWS + TOOL_FREE):
        seq = os.path.join(a.work, "seq%d" % i)
        seg = os.path.join(a.work, "seg%d" % i)
        if any(not os.path.exists(p) for p in opts.split() if p.startswith("/")):
            print("segmenter_heldout: %s: texture missing (install python3-skimage); skipped" %
                  label, file=sys.stderr)
            continue
        if not os.path.isdir(seq):
            subprocess.run([a.sdslam, "simulate"] + opts.split() +
                           ["--tool-span", "0.9", "--frames", str(a.frames), "--quiet", "--out",
                            seq], check=True, stdout=subprocess.DEVNULL)
        masked = np.mean(segment(a.sdslam, ["--sequence", seq], seg, extra))
        m = json.load(open(os.path.join(seg, "metrics.json")))
        results.append((label, m, masked, i >= len(ROWS)))
        print("segmenter_heldout: %d/%d %s" % (i + 1, len(ROWS) + len(TOOL_FREE), label),
              file=sys.stderr, flush=True)
    print("| sequence | IoU | precision | recall |")
    print("|---|---|---|---|")
    for label, m, masked, free in results:
        if not free:
            print("| %s | %.3f | %.3f | %.3f |" % (label, m["iou"], m["precision"], m["recall"]))
    print()
    print("| sequence without tools | pixels masked |")
    print("|---|---|")
    for label, m, masked, free in results:
        if free:
            print("| %s | %.1f %% |" % (label, 100 * masked))
    videos = []
    for i, (label, path) in enumerate(VIDEOS):
        if not os.path.exists(path):
            print("segmenter_heldout: %s: missing (install python3-imageio); skipped" % label,
                  file=sys.stderr)
            continue
        shares = segment(a.sdslam, ["--video", path], os.path.join(a.work, "video%d" % i), extra)
        videos.append((label, float(np.mean(shares)), float(np.median(shares)),
                       float(np.max(shares))))
        print("segmenter_heldout: video %d/%d %s" % (i + 1, len(VIDEOS), label), file=sys.stderr,
              flush=True)
    if videos:
        print()
        print("| real video without tools | pixels masked, mean | median frame | worst frame |")
        print("|---|---|---|---|")
        for label, mean, median, worst in videos:
            print("| %s | %.1f %% | %.1f %% | %.1f %% |" % (label, 100 * mean, 100 * median,
                                                        100 * worst))


if __name__ == "__main__":
    main()
