#!/usr/bin/python3
"""scripts/train_tool_segmenter.py --stem: the U-Net behind a full-resolution stem and head keeps
the input's size, and its ONNX export (opset 11, as the script writes it) runs in OpenCV's dnn
module (the path of `sdslam run --mask cnn`) with the outputs torch gives. Needs Debian's
python3-torch (training only); without it the test says so and is skipped (exit 77).

  segmenter_stem_test.py
"""
import os
import sys
import tempfile

try:
    import torch
except ImportError:
    print("segmenter_stem_test: skipped: python3-torch is not installed (only training needs it)")
    sys.exit(77)
import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
import train_tool_segmenter as train  # noqa: E402


def main():
    torch.manual_seed(3)
    net = train.StemUNet((8, 16, 32), 4)
    # Non-trivial batch-norm statistics, so that the export's folded layers are checked too.
    with torch.no_grad():
        for m in net.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.running_mean.uniform_(-0.2, 0.2)
                m.running_var.uniform_(0.5, 1.5)
    net.eval()
    x = torch.rand(1, 3, 48, 64)
    with torch.no_grad():
        y = net(x)
    assert tuple(y.shape) == (1, 1, 48, 64), y.shape
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "stem.onnx")
        torch.onnx.export(net, x, path, opset_version=11, input_names=["image"],
                          output_names=["logits"])
        dnn = cv2.dnn.readNetFromONNX(path)
        dnn.setInput(x.numpy())
        out = dnn.forward()
    err = float(np.abs(out - y.numpy()).max())
    scale = float(np.abs(y.numpy()).max())
    assert err <= 1e-4 * max(1.0, scale), "OpenCV dnn differs from torch by %g" % err
    print("segmenter_stem_test: ok (dnn against torch %.2g, output %dx%d)" % (err, 64, 48))


if __name__ == "__main__":
    main()
