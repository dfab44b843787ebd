#!/usr/bin/python3
"""scripts/segmenter_path.py (the path the training script calibrates the threshold on) against
`sdslam segment` (the C++ path of `--mask cnn`): the same masks, pixel for pixel, with the
shipped model (colour guide), a copy refined with the grey guide, and one without refinement,
each with the edge rule (only the mask's components that reach the frame's edge).

  segmenter_path_test.py SDSLAM_BINARY
"""
import os
import shutil
import subprocess
import sys
import tempfile

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import segmenter_path  # noqa: E402

MODEL = os.path.join(ROOT, "assets", "models", "tool_segmenter")


def read_yaml(path):
    values = {}
    for line in open(path):
        key, sep, value = line.partition(":")
        if sep and not line.startswith((" ", "#")):
            values[key.strip()] = value.strip().strip('"')
    return values


def main():
    sdslam = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        seq = os.path.join(tmp, "seq")
        subprocess.run([sdslam, "simulate", "--scene", "heart", "--tools", "2", "--tool-size",
                        "1.5", "--tool-span", "0.9", "--frames", "12", "--seed", "77", "--quiet",
                        "--out", seq], check=True, stdout=subprocess.DEVNULL)
        grey = os.path.join(tmp, "grey")
        shutil.copytree(MODEL, grey)
        lines = [l for l in open(os.path.join(MODEL, "model.yaml"))
                 if not l.startswith(("refine_guide:", "refine_radius:", "refine_eps:"))]
        with open(os.path.join(grey, "model.yaml"), "w") as f:
            f.writelines(lines)
            f.write("refine_radius: 4\nrefine_eps: 0.0001\nrefine_guide: grey\n")
        cases = [(MODEL, []), (grey, []), (MODEL, ["--refine-radius", "0"])]
        masks = []
        for model, extra in cases:
            out = os.path.join(tmp, "seg")
            if os.path.isdir(out):
                shutil.rmtree(out)
            subprocess.run([sdslam, "segment", "--sequence", seq, "--out", out, "--model", model]
                           + extra, check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
            y = read_yaml(os.path.join(model, "model.yaml"))
            radius = int(extra[1]) if extra else int(y["refine_radius"])
            net = cv2.dnn.readNetFromONNX(os.path.join(model, "model.onnx"))
            names = sorted(os.listdir(os.path.join(out, "masks")))
            assert len(names) == 12, names
            differing = pixels = tool = 0
            masks.append([])
            for n in names:
                img = cv2.imread(os.path.join(seq, "images", n), cv2.IMREAD_COLOR)
                p = segmenter_path.probability(net, img, int(y["input_width"]),
                                               int(y["input_height"]), radius,
                                               float(y["refine_eps"]), y["refine_guide"])
                ours = segmenter_path.tool_mask(p, float(y["threshold"]))
                theirs = cv2.imread(os.path.join(out, "masks", n), cv2.IMREAD_GRAYSCALE) > 127
                differing += np.count_nonzero(ours != theirs)
                pixels += ours.size
                tool += np.count_nonzero(theirs)
                masks[-1].append(theirs)
            print("%s, radius %d, %s guide: %d of %d pixels differ (%d masked)" %
                  (os.path.basename(model), radius, y["refine_guide"], differing, pixels, tool))
            assert tool > 0.01 * pixels, "the tools should be found"
            # Float sums in another order (OpenCV's SIMD, numpy) may flip a pixel on the
            # threshold; a path that differs differs in thousands.
            assert differing <= 1e-5 * pixels, (model, extra, differing)
        # The three refinements give different masks: agreement above is not by accident.
        for i, j in [(0, 1), (0, 2), (1, 2)]:
            apart = sum(np.count_nonzero(a != b) for a, b in zip(masks[i], masks[j]))
            assert apart > 2000, (i, j, apart)
    print("segmenter_path_test: ok")


if __name__ == "__main__":
    main()
