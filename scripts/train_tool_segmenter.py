#!/usr/bin/python3
"""Trains the surgical-tool segmenter of `sdslam run --mask cnn` (paper III-D).

A small U-Net (three levels, 8-16-32 channels) on frames rendered by `sdslam simulate` with
tools (heart, organ, mandala, exploration; tool size, time in view and texture varied; seeds
1000-1083, 30 frames each at 320x240, every second kept), at 192 x 144, each target pixel the
share of tool in it (thin tools are a pixel or two wide there), trained with Debian's
python3-torch on the CPU and exported to ONNX (opset 11) for OpenCV's dnn module. The surface
is the scene's own procedural texture or one of a pool of textures: random ones the script
makes (seeded: colour noise at several scales, blobs, vessel-like curves, stripes, 1/f noise,
shaded polygons, matplotlib's sample elevation maps under random colour maps) alternating with
crops of the photographs Debian's python3-skimage ships (TRAIN_PHOTOS; without the package,
made-up textures only); a third of the sequences have no tool at all, so that the network
learns the tools and not a palette; and 80 tool-free frames cut straight from those photographs
(--photo-frames), not rendered on a surface: what a camera shows of a real scene with nothing
in it to mask. Held out: other seeds (2000-2004), matplotlib's
grace_hopper.jpg and skimage's coffee.png and chelsea.png printed on the surface, never used in
training; the script prints the held-out IoU and writes it to model.yaml with the command that
made it. Seeded: the same command gives the same model.

  scripts/train_tool_segmenter.py [--sdslam build/bin/sdslam] [--out assets/models/tool_segmenter]
      [--cache DIR] [--input-width 192 --input-height 144] [--channels 8,16,32]
      [--refine-radius 12] [--refine-guide colour] [--binary-targets] [--no-thin-tools] [--calibrate-only]
      [--photo-frames 80] [--thin-mandala] [--stem 4] [--own-texture-seeds 3]
      (--thin-mandala, --stem: tried, not the shipped model's; docs/masking.md)
"""
import argparse
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import time

import cv2
import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import segmenter_path

W, H = 192, 144
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PHOTO = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg"

SAMPLE_DATA = "/usr/share/matplotlib/mpl-data/sample_data"
# Photographs shipped with Debian's python3-skimage (its sample data): printed on the surface
# in training so that the network sees real images' statistics, not only made-up ones. Two of
# them (coffee, chelsea) are held out with grace_hopper and never used in training.
SKIMAGE_DATA = "/usr/lib/python3/dist-packages/skimage/data"
TRAIN_PHOTOS = ["astronaut.png", "brick.png", "camera.png", "cell.png", "coins.png",
                "grass.png", "gravel.png", "hubble_deep_field.jpg", "ihc.png", "moon.png",
                "motorcycle_left.png", "retina.jpg", "rocket.jpg"]
HELD_OUT_PHOTOS = ["coffee.png", "chelsea.png"]


def make_photo_textures(out_dir, n, seed):
    """n surface textures (512 x 512 PNG) cut from the training photographs: a random crop of
    a third to all of the image, turned by a multiple of 90 deg, sometimes desaturated or
    colour-shifted; seeded. Returns their paths ([] when python3-skimage is missing)."""
    photos = [os.path.join(SKIMAGE_DATA, f) for f in TRAIN_PHOTOS
              if os.path.exists(os.path.join(SKIMAGE_DATA, f))]
    if not photos:
        print("train_tool_segmenter: no photographs (install python3-skimage for them); "
              "training on made-up textures only", flush=True)
        return []
    rng = np.random.default_rng(seed + 7919)
    paths = []
    for j in range(n):
        img = cv2.imread(photos[j % len(photos)], cv2.IMREAD_COLOR).astype(np.float32) / 255
        h, w = img.shape[:2]
        side = int(min(h, w) * rng.uniform(0.35, 1.0))
        y0, x0 = int(rng.integers(0, h - side + 1)), int(rng.integers(0, w - side + 1))
        img = cv2.resize(img[y0:y0 + side, x0:x0 + side], (512, 512),
                         interpolation=cv2.INTER_AREA if side > 512 else cv2.INTER_CUBIC)
        img = np.ascontiguousarray(np.rot90(img, int(rng.integers(4))))
        if rng.random() < 0.3:
            grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)[..., None]
            a = float(rng.uniform(0.5, 1.0))
            img = img * (1 - a) + grey * a
        elif rng.random() < 0.5:
            img = img * (0.7 + 0.6 * rng.random(3)).astype(np.float32)
        path = os.path.join(out_dir, "photo_%03d.png" % j)
        cv2.imwrite(path, (np.clip(img, 0, 1) * 255).astype(np.uint8))
        paths.append(path)
    return paths


# Tool-free photographs seen as they are (--photo-frames): the training photographs and a few
# more of skimage's sample images, none of the held-out ones.
FRAME_PHOTOS = TRAIN_PHOTOS + ["clock_motion.png", "motorcycle_right.png", "microaneurysms.png"]


def make_photo_frames(n, seed):
    """n tool-free input frames (RGB uint8 at the network's input size) cut straight from the
    photographs, not rendered on a surface: what a camera shows of a real scene with nothing
    in it to mask. A random crop (a quarter to all of the image, its aspect between 4:3 and
    16:9 squeezed to the input's, as a video frame is), turned by a multiple of 90 deg,
    sometimes blurred (defocus or motion) or JPEG-compressed; seeded. Targets are all zero."""
    photos = [os.path.join(SKIMAGE_DATA, f) for f in FRAME_PHOTOS
              if os.path.exists(os.path.join(SKIMAGE_DATA, f))]
    if not photos or n <= 0:
        return [], []
    rng = np.random.default_rng(seed + 104729)
    xs, ys = [], []
    for j in range(n):
        img = cv2.imread(photos[j % len(photos)], cv2.IMREAD_COLOR)
        img = np.ascontiguousarray(np.rot90(img, int(rng.integers(4))))
        h, w = img.shape[:2]
        aspect = rng.uniform(4 / 3, 16 / 9)
        cw = int(w * rng.uniform(0.5, 1.0))
        ch = min(h, int(cw / aspect))
        cw = min(w, int(ch * aspect))
        y0, x0 = int(rng.integers(0, h - ch + 1)), int(rng.integers(0, w - cw + 1))
        img = img[y0:y0 + ch, x0:x0 + cw]
        if rng.random() < 0.3:
            img = cv2.GaussianBlur(img, (0, 0), float(rng.uniform(0.5, 3)))
        elif rng.random() < 0.2:
            k = int(rng.integers(3, 12))
            kernel = np.zeros((k, k), np.float32)
            kernel[k // 2, :] = 1.0 / k
            if rng.random() < 0.5:
                kernel = kernel.T
            img = cv2.filter2D(img, -1, kernel)
        img = cv2.resize(img, (W, H), interpolation=cv2.INTER_AREA)
        if rng.random() < 0.3:
            _, enc = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, int(rng.integers(30, 90))])
            img = cv2.imdecode(enc, cv2.IMREAD_COLOR)
        xs.append(cv2.cvtColor(img, cv2.COLOR_BGR2RGB))
        ys.append(np.zeros((H, W), np.float32))
    return xs, ys


def make_textures(out_dir, n, seed):
    """n random surface textures (512 x 512 PNG) in out_dir, seeded; returns their paths."""
    from matplotlib import colormaps
    rng = np.random.default_rng(seed)
    maps = [np.load(os.path.join(SAMPLE_DATA, "jacksboro_fault_dem.npz"))["elevation"],
            np.load(os.path.join(SAMPLE_DATA, "topobathy.npz"))["topo"]]
    cmaps = ["viridis", "magma", "terrain", "copper", "pink", "bone", "gist_earth", "RdPu",
             "Oranges", "YlOrBr", "cubehelix", "twilight", "Spectral", "coolwarm", "afmhot"]
    S = 512
    paths = []

    def noise(scale):
        small = rng.random((max(2, S // scale), max(2, S // scale), 3)).astype(np.float32)
        return cv2.resize(small, (S, S), interpolation=cv2.INTER_CUBIC)

    def palette(t):  # t in [0, 1] (H x W) -> colours between random anchors
        k = rng.integers(2, 5)
        anchors = rng.random((k, 3)).astype(np.float32)
        x = np.clip(t, 0, 1) * (k - 1)
        i = np.minimum(x.astype(int), k - 2)
        f = (x - i)[..., None]
        return anchors[i] * (1 - f) + anchors[i + 1] * f

    def pink():  # colour noise with a 1/f spectrum, as natural images have
        fy = np.fft.fftfreq(S)[:, None]
        fx = np.fft.fftfreq(S)[None, :]
        amp = 1.0 / np.maximum(np.hypot(fx, fy), 1.0 / S) ** float(rng.uniform(0.8, 1.3))
        out = np.empty((S, S, 3), np.float32)
        for c in range(3):
            ph = np.exp(2j * np.pi * rng.random((S, S)))
            x = np.real(np.fft.ifft2(amp * ph))
            out[..., c] = (x - x.mean()) / (4 * x.std() + 1e-9) + 0.5
        mix = rng.random((3, 3)).astype(np.float32)  # correlated channels
        mix /= mix.sum(1, keepdims=True)
        return out @ mix.T

    for j in range(n):
        kind = j % 7
        if kind == 5:  # natural-image statistics
            img = pink()
            img = palette(cv2.cvtColor(np.clip(img, 0, 1), cv2.COLOR_RGB2GRAY)) * 0.5 + img * 0.5
        elif kind == 6:  # shaded polygons, dark and bright patches (clothes, hair, glare)
            img = np.ones((S, S, 3), np.float32) * rng.random(3).astype(np.float32)
            for _ in range(int(rng.integers(6, 30))):
                pts = (rng.random((int(rng.integers(3, 7)), 2)) * S).astype(np.int32)
                v = float(rng.choice([0.03, 0.1, 0.5, 0.9, 1.0]))
                c = tuple(float(x) for x in np.clip(v * (0.6 + 0.8 * rng.random(3)), 0, 1))
                cv2.fillPoly(img, [pts], c)
            img = cv2.GaussianBlur(img, (0, 0), float(rng.uniform(1, 8))) * (0.7 + 0.6 * noise(64))
        elif kind == 0:  # colour noise at two or three scales
            img = sum(noise(int(sc)) * w for sc, w in
                      zip(rng.choice([4, 8, 16, 32, 64], 3, replace=False), rng.dirichlet([1, 1, 1])))
            img = palette(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY) * 1.6 - 0.3) * 0.7 + img * 0.3
        elif kind == 1:  # blobs on a background
            img = np.ones((S, S, 3), np.float32) * rng.random(3).astype(np.float32)
            for _ in range(int(rng.integers(20, 120))):
                c = tuple(float(v) for v in rng.random(3))
                cv2.circle(img, (int(rng.integers(0, S)), int(rng.integers(0, S))),
                           int(rng.integers(4, 60)), c, -1)
            img = cv2.GaussianBlur(img, (0, 0), float(rng.uniform(1, 6)))
        elif kind == 2:  # vessel-like curves over tissue-like noise
            img = palette(noise(16)[..., 0]) * 0.6 + 0.4 * noise(4)
            for _ in range(int(rng.integers(5, 25))):
                pts = np.cumsum(rng.normal(0, 25, (12, 2)), 0) + rng.integers(0, S, 2)
                c = tuple(float(v) for v in rng.random(3))
                cv2.polylines(img, [pts.astype(np.int32)], False, c, int(rng.integers(1, 8)),
                              cv2.LINE_AA)
            img = cv2.GaussianBlur(img, (0, 0), 1.0)
        elif kind == 3:  # warped stripes or checks
            yy, xx = np.mgrid[0:S, 0:S].astype(np.float32)
            warp = noise(64)[..., :2] * float(rng.uniform(10, 60))
            f = float(rng.uniform(0.02, 0.15))
            a = np.sin((xx + warp[..., 0]) * f)
            if rng.random() < 0.5:
                a = a * np.sin((yy + warp[..., 1]) * f)
            img = palette(0.5 + 0.5 * a)
        else:  # an elevation map under a colour map
            m = maps[j % len(maps)].astype(np.float32)
            m = (m - m.min()) / max(1e-6, float(m.max() - m.min()))
            m = cv2.resize(m, (S, S), interpolation=cv2.INTER_CUBIC)
            img = colormaps[cmaps[int(rng.integers(len(cmaps)))]](m)[..., :3].astype(np.float32)
            img = img * 0.85 + 0.15 * noise(8)
        if rng.random() < 0.3:  # greyish surfaces too: grey alone must not mean "tool"
            grey = cv2.cvtColor(np.clip(img, 0, 1).astype(np.float32), cv2.COLOR_RGB2GRAY)
            a = float(rng.uniform(0.5, 0.9))
            img = img * (1 - a) + grey[..., None] * a
        img = np.clip(img, 0, 1)
        path = os.path.join(out_dir, "texture_%03d.png" % j)
        cv2.imwrite(path, (img[..., ::-1] * 255).astype(np.uint8))
        paths.append(path)
    return paths


# (scene, level, tools, size, span, textured): each with several seeds.
TRAIN = [
    ("heart", -1, 2, 1.0, 0.9, False), ("heart", -1, 2, 2.0, 0.9, True),
    ("heart", -1, 1, 3.0, 0.8, True), ("organ", -1, 2, 1.5, 0.9, False),
    ("organ", -1, 2, 2.5, 0.9, True), ("mandala", 1, 2, 0.5, 0.9, False),
    ("mandala", 3, 2, 0.8, 0.9, True), ("exploration", -1, 1, 2.0, 0.9, True),
]
# Thin tools on the other scenes too (the held-out mandala's 0.6 stays unseen; --no-thin-tools).
THIN = [("heart", -1, 2, 0.6, 0.9, True), ("organ", -1, 2, 0.6, 0.9, False)]
# Thin textured shafts on the mandala at other levels than the held-out one (--thin-mandala);
# their seeds follow the tool-free sequences', so the other sequences keep theirs.
THIN_MANDALA = [("mandala", 0, 2, 0.6, 0.9, True), ("mandala", 4, 2, 0.5, 0.9, True)]
HELD_OUT = [
    ("heart", -1, 2, 1.8, 0.9, True, None), ("organ", -1, 2, 1.2, 0.9, False, None),
    ("mandala", 2, 2, 0.6, 0.9, True, None), ("heart", -1, 2, 1.5, 0.9, True, PHOTO),
    ("organ", -1, 2, 1.0, 0.9, False, os.path.join(SKIMAGE_DATA, HELD_OUT_PHOTOS[0])),
]


def simulate(sdslam, out, scene, level, tools, size, span, textured, seed, frames, texture=None,
             width=320, height=240):
    cmd = [sdslam, "simulate", "--scene", scene, "--level", str(level), "--tools", str(tools),
           "--tool-size", str(size), "--tool-span", str(span), "--seed", str(seed),
           "--frames", str(frames), "--width", str(width), "--height", str(height), "--tracks", "10",
           "--quiet", "--out", out]
    if textured:
        cmd.append("--tool-textured")
    if texture:
        cmd += ["--texture", texture]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def set_input_size(w, h, multiple=8):
    """The network's input size (multiples of 8: three poolings; of 16 with a stem)."""
    global W, H
    if w % multiple or h % multiple or w < 2 * multiple or h < 2 * multiple:
        sys.exit("train_tool_segmenter: --input-width/--input-height must be multiples of %d, "
                 ">= %d" % (multiple, 2 * multiple))
    W, H = w, h


def load(seq, every, soft=False):
    """Frames and masks at the network's input size; soft: each target pixel is the share of
    tool in it (INTER_AREA), which keeps tools thinner than a pixel of the input."""
    xs, ys = [], []
    names = sorted(os.listdir(os.path.join(seq, "images")))
    for i, n in enumerate(names):
        if i % every:
            continue
        img = cv2.imread(os.path.join(seq, "images", n), cv2.IMREAD_COLOR)
        mask = cv2.imread(os.path.join(seq, "groundtruth", "masks", n), cv2.IMREAD_GRAYSCALE)
        img = cv2.resize(img, (W, H), interpolation=cv2.INTER_AREA)
        mask = cv2.resize(mask, (W, H), interpolation=cv2.INTER_AREA)
        xs.append(cv2.cvtColor(img, cv2.COLOR_BGR2RGB))
        ys.append(mask.astype(np.float32) / 255.0 if soft else (mask > 127).astype(np.float32))
    return xs, ys


class UNet(nn.Module):
    def __init__(self, c=(8, 16, 32)):
        super().__init__()

        def block(i, o):
            return nn.Sequential(nn.Conv2d(i, o, 3, padding=1), nn.BatchNorm2d(o), nn.ReLU(),
                                 nn.Conv2d(o, o, 3, padding=1), nn.BatchNorm2d(o), nn.ReLU())
        self.e1, self.e2, self.e3 = block(3, c[0]), block(c[0], c[1]), block(c[1], c[2])
        self.b = block(c[2], c[2])
        self.d3, self.d2, self.d1 = block(2 * c[2], c[1]), block(2 * c[1], c[0]), block(2 * c[0], c[0])
        self.out = nn.Conv2d(c[0], 1, 1)

    def forward(self, x):
        e1 = self.e1(x)
        e2 = self.e2(F.max_pool2d(e1, 2))
        e3 = self.e3(F.max_pool2d(e2, 2))
        b = self.b(F.max_pool2d(e3, 2))
        d3 = self.d3(torch.cat([F.interpolate(b, scale_factor=2.0, mode="nearest"), e3], 1))
        d2 = self.d2(torch.cat([F.interpolate(d3, scale_factor=2.0, mode="nearest"), e2], 1))
        d1 = self.d1(torch.cat([F.interpolate(d2, scale_factor=2.0, mode="nearest"), e1], 1))
        return self.out(d1)


class StemUNet(nn.Module):
    """The U-Net at half the input's resolution behind a full-resolution stem and head: the
    stem's features (`stem` channels, 3x3) are taken down by a strided 3x3 convolution to the
    U-Net, and its output, upsampled, is joined with them again before the last 3x3 layer, so
    that a tool a few input pixels wide keeps its edges at the input's resolution."""

    def __init__(self, c=(8, 16, 32), stem=4):
        super().__init__()
        self.stem = nn.Sequential(nn.Conv2d(3, stem, 3, padding=1), nn.BatchNorm2d(stem), nn.ReLU())
        self.down = nn.Sequential(nn.Conv2d(stem, c[0], 3, stride=2, padding=1),
                                  nn.BatchNorm2d(c[0]), nn.ReLU())
        self.unet = UNet(c)
        self.unet.e1 = nn.Sequential(nn.Conv2d(c[0], c[0], 3, padding=1), nn.BatchNorm2d(c[0]),
                                     nn.ReLU())
        self.unet.out = nn.Identity()
        self.head = nn.Sequential(nn.Conv2d(c[0] + stem, stem, 3, padding=1), nn.BatchNorm2d(stem),
                                  nn.ReLU(), nn.Conv2d(stem, 1, 1))

    def forward(self, x):
        s = self.stem(x)
        d = self.unet(self.down(s))
        return self.head(torch.cat([F.interpolate(d, scale_factor=2.0, mode="nearest"), s], 1))


def to_tensor(xs):
    return torch.from_numpy(np.stack(xs).astype(np.float32) / 255.0).permute(0, 3, 1, 2)


def augment(x, y, g):
    # Flips, channel order, brightness / contrast / colour jitter: the segmenter must not learn
    # one palette (the tools are grey: a permutation of the channels keeps them what they are).
    if torch.rand(1, generator=g) < 0.5:
        x, y = x.flip(3), y.flip(3)
    if torch.rand(1, generator=g) < 0.5:
        x, y = x.flip(2), y.flip(2)
    if torch.rand(1, generator=g) < 0.5:
        x = x[:, torch.randperm(3, generator=g)]
    n = x.shape[0]
    gain = 0.6 + 0.8 * torch.rand(n, 1, 1, 1, generator=g)
    bias = 0.2 * (torch.rand(n, 1, 1, 1, generator=g) - 0.5)
    colour = 1 + 0.3 * (torch.rand(n, 3, 1, 1, generator=g) - 0.5)
    return (x * gain * colour + bias).clamp(0, 1), y


def iou(logits, y):
    p = logits > 0
    t = y > 0.5
    inter = (p & t).sum().item()
    union = (p | t).sum().item()
    return inter / union if union else 1.0


THRESHOLDS = [round(0.3 + 0.05 * i, 2) for i in range(14)]  # 0.30 .. 0.95


def probability(net, img, refine_radius, refine_eps, refine_guide="grey"):
    """The C++ path at the network's input size (segmenter_path.probability)."""
    return segmenter_path.probability(net, img, W, H, refine_radius, refine_eps, refine_guide)


def calibrate(sdslam, onnx, textures, work, refine_radius, refine_eps, refine_guide):
    """The probability threshold of `--mask cnn`, chosen on validation sequences: every TRAIN
    configuration once more with a new seed (3000 + j), 20 frames at 640 x 480, every second
    one used, the odd ones printed with the next texture of the training pool (never a held-out
    one). They go through the path the C++ takes (`probability`) and the threshold with the best mean
    per-sequence IoU is kept: the loss weighs tool pixels up (pos_weight), so 0.5 marks a rim
    around every tool. Returns (threshold, its mean IoU, the mean IoU at 0.5)."""
    net = cv2.dnn.readNetFromONNX(onnx)
    per = []  # per sequence: (intersection, union) at every threshold
    for j, (scene, level, tools, size, span, tex) in enumerate(TRAIN):
        seq = os.path.join(work, "validation_%d" % j)
        texture = textures[j % len(textures)] if (j % 2 and textures) else None
        simulate(sdslam, seq, scene, level, tools, size, span, tex, 3000 + j, 20, texture,
                 640, 480)
        inter = np.zeros(len(THRESHOLDS))
        union = np.zeros(len(THRESHOLDS))
        names = sorted(os.listdir(os.path.join(seq, "images")))
        for n in names[::2]:
            img = cv2.imread(os.path.join(seq, "images", n), cv2.IMREAD_COLOR)
            gt = cv2.imread(os.path.join(seq, "groundtruth", "masks", n), cv2.IMREAD_GRAYSCALE) > 127
            prob = probability(net, img, refine_radius, refine_eps, refine_guide)
            for k, t in enumerate(THRESHOLDS):
                pred = segmenter_path.tool_mask(prob, t)  # with the edge rule, as the C++
                inter[k] += np.count_nonzero(pred & gt)
                union[k] += np.count_nonzero(pred | gt)
        shutil.rmtree(seq)
        if union.max() > 0:
            per.append(inter / np.maximum(union, 1))
        print("train_tool_segmenter: validation %d/%d (%s, seed %d)" %
              (j + 1, len(TRAIN), scene, 3000 + j), flush=True)
    mean = np.mean(per, axis=0)
    k = int(np.argmax(mean))
    return THRESHOLDS[k], float(mean[k]), float(mean[THRESHOLDS.index(0.5)])


def write_threshold(yaml_path, threshold, iou, iou_half, refine_radius, refine_eps, refine_guide):
    """Adds (or replaces) the calibrated threshold and the refinement it was chosen with in a
    model.yaml, written whole or not at all."""
    keep = [l for l in open(yaml_path)
            if not l.startswith(("threshold:", "threshold_", "refine_"))]
    tmp = yaml_path + ".tmp"
    with open(tmp, "w") as f:
        f.writelines(keep)
        f.write("refine_radius: %d\nrefine_eps: %g\nrefine_guide: %s\n" %
                (refine_radius, refine_eps, refine_guide))
        f.write("threshold: %.2f\n" % threshold)
        f.write("threshold_command: \"%s\"\n" % " ".join(sys.argv))
        f.write("threshold_validation_iou: %.4f\nthreshold_validation_iou_at_0_5: %.4f\n" %
                (iou, iou_half))
    os.replace(tmp, yaml_path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sdslam", default=os.path.join(ROOT, "build", "bin", "sdslam"))
    ap.add_argument("--out", default=os.path.join(ROOT, "assets", "models", "tool_segmenter"))
    ap.add_argument("--frames", type=int, default=30, help="frames per training sequence")
    ap.add_argument("--seeds", type=int, default=6, help="seeds per training configuration")
    ap.add_argument("--epochs", type=int, default=25)
    ap.add_argument("--textures", type=int, default=40, help="random surface textures made")
    ap.add_argument("--photo-textures", type=int, default=24,
                    help="surface textures cut from python3-skimage's photographs")
    ap.add_argument("--threads", type=int, default=0, help="torch threads; 0 = all cores")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cache", default="",
                    help="keep the rendered training frames here (reused when present)")
    ap.add_argument("--input-width", type=int, default=W, help="network input width")
    ap.add_argument("--input-height", type=int, default=H, help="network input height")
    ap.add_argument("--calibrate-only", action="store_true",
                    help="no training: choose the threshold of the model already in --out")
    ap.add_argument("--binary-targets", action="store_true",
                    help="train on a 0/1 mask at the input size instead of each pixel's share "
                         "of tool (the models before the shipped one)")
    ap.add_argument("--no-thin-tools", action="store_true",
                    help="without the thin-tool heart and organ sequences (tool size 0.6)")
    # The shipped model's model.yaml records the command that made it, from before these two
    # became the defaults: accepted so that it runs as recorded.
    ap.add_argument("--soft-targets", action="store_true", help="the default (kept for old commands)")
    ap.add_argument("--thin-tools", action="store_true", help="the default (kept for old commands)")
    ap.add_argument("--thin-mandala", action="store_true",
                    help="also thin textured tools on the mandala at levels 0 and 4 (tool size "
                         "0.5-0.6; the held-out sequence is level 2)")
    ap.add_argument("--photo-frames", type=int, default=80,
                    help="tool-free frames cut straight from photographs (not rendered), "
                         "a real scene with nothing to mask")
    ap.add_argument("--edge-weight", type=float, default=0,
                    help="extra loss weight of the pixels on and next to a tool's edge (0: none)")
    ap.add_argument("--refine-radius", type=int, default=12,
                    help="guided-filter radius (pixels of a 640-wide frame) of the probability before the "
                         "threshold, written to model.yaml; 0: none")
    ap.add_argument("--refine-eps", type=float, default=1e-5, help="the guided filter's regulariser")
    ap.add_argument("--refine-guide", choices=["grey", "colour"], default="colour",
                    help="the guided filter's guide: the frame's grey image or its three colour "
                         "channels (He, Sun and Tang's colour form)")
    ap.add_argument("--channels", default="8,16,32",
                    help="the U-Net's channels at its three levels, comma-separated")
    ap.add_argument("--own-texture-seeds", type=int, default=3,
                    help="seeds of each tool configuration printed with the scene's own texture "
                         "(the others take pool textures)")
    ap.add_argument("--stem", type=int, default=0,
                    help="channels of a full-resolution stem and head around a U-Net at half "
                         "the input's resolution (0: the plain U-Net at the input's)")
    a = ap.parse_args()
    try:
        channels = tuple(int(c) for c in a.channels.split(","))
    except ValueError:
        channels = ()
    if len(channels) != 3 or min(channels) < 1:
        sys.exit("train_tool_segmenter: --channels needs three positive integers, e.g. 8,16,32")
    if a.stem < 0:
        sys.exit("train_tool_segmenter: --stem must be >= 0")
    if not 0 <= a.own_texture_seeds <= a.seeds:
        sys.exit("train_tool_segmenter: --own-texture-seeds must be in [0, --seeds]")
    set_input_size(a.input_width, a.input_height, 16 if a.stem else 8)
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads or max(1, os.cpu_count() or 1))
    g = torch.Generator().manual_seed(a.seed)
    t0 = time.time()
    work = tempfile.mkdtemp(prefix="sdslam-segmenter.")
    if a.calibrate_only:
        try:
            yaml_path = os.path.join(a.out, "model.yaml")
            size = {}
            for line in open(yaml_path):
                key, _, value = line.partition(":")
                if key in ("input_width", "input_height"):
                    size[key] = int(value)
            set_input_size(size["input_width"], size["input_height"])
            made = make_textures(work, a.textures, a.seed)
            photos = make_photo_textures(work, a.photo_textures, a.seed)
            pool = [t for pair in zip(made, photos) for t in pair]
            t, v, half = calibrate(a.sdslam, os.path.join(a.out, "model.onnx"), pool, work,
                                   a.refine_radius, a.refine_eps, a.refine_guide)
            write_threshold(yaml_path, t, v, half, a.refine_radius, a.refine_eps, a.refine_guide)
            print("train_tool_segmenter: threshold %.2f (validation IoU %.3f; %.3f at 0.5); "
                  "wrote %s" % (t, v, half, yaml_path))
        finally:
            shutil.rmtree(work, ignore_errors=True)
        return

    def frames_of(name, make, soft=False):
        # Rendered once; with --cache kept as <name>.npz for the next run.
        name += "_soft" if soft else ""
        path = os.path.join(a.cache, name + ".npz") if a.cache else ""
        if path and os.path.exists(path):
            d = np.load(path)
            return list(d["x"]), list(d["y"])
        seq = os.path.join(work, name)
        make(seq)
        x, y = load(seq, 2, soft)
        shutil.rmtree(seq)
        if path:
            os.makedirs(a.cache, exist_ok=True)
            np.savez_compressed(path, x=np.stack(x), y=np.stack(y))
        return x, y

    try:
        xs, ys, hx, hy = [], [], [], []
        made = make_textures(work, a.textures, a.seed)
        photos = make_photo_textures(work, a.photo_textures, a.seed)
        # The pool alternates made-up textures and photographs while both last; every pooled
        # sequence takes the next texture of the pool.
        textures = [t for pair in zip(made, photos) for t in pair]
        textures += made[len(photos):] + photos[len(made):]
        k = 0
        pooled_count = 0
        # With tools: the scene's own texture for the first seed of each configuration, pool
        # textures for the others; then tool-free sequences over pool textures (a third).
        plan = []
        for (scene, level, tools, size, span, tex) in TRAIN + ([] if a.no_thin_tools else THIN):
            for s in range(a.seeds):
                plan.append((scene, level, tools, size, span, tex, s >= a.own_texture_seeds))
        for scene, level in [("heart", -1), ("organ", -1), ("mandala", 2), ("exploration", -1)]:
            for s in range(a.seeds):
                plan.append((scene, level, 0, 1.0, 0.9, False, True))
        for (scene, level, tools, size, span, tex) in (THIN_MANDALA if a.thin_mandala else []):
            for s in range(a.seeds):
                plan.append((scene, level, tools, size, span, tex, s > 0))
        for (scene, level, tools, size, span, tex, pooled) in plan:
            seed = 1000 + k
            texture = textures[pooled_count % len(textures)] if pooled else None
            pooled_count += 1 if pooled else 0
            # The cache key names the texture by its content: changing the pool re-renders.
            tex_id = (hashlib.sha1(open(texture, "rb").read()).hexdigest()[:10]
                      if pooled else "own")
            name = "train_%s_%d_%d_%d_%s_%dx%d" % (scene, seed, tools, a.frames, tex_id, W, H)
            x, y = frames_of(name, lambda seq: simulate(a.sdslam, seq, scene, level, tools, size,
                                                        span, tex, seed, a.frames, texture),
                             not a.binary_targets)
            xs += x
            ys += y
            k += 1
            print("train_tool_segmenter: %d training frames (%s, seed %d, %d tools, %s)" %
                  (len(xs), scene, seed, tools, "pool texture" if pooled else "own texture"),
                  flush=True)
        px, py = make_photo_frames(a.photo_frames, a.seed)
        xs += px
        ys += py
        if px:
            print("train_tool_segmenter: %d training frames (%d straight from photographs)" %
                  (len(xs), len(px)), flush=True)
        for j, (scene, level, tools, size, span, tex, texture) in enumerate(HELD_OUT):
            held_tex = os.path.splitext(os.path.basename(texture))[0] if texture else "own"
            x, y = frames_of("held_%s_%d_%s_%dx%d" % (scene, 2000 + j, held_tex, W, H),
                             lambda seq: simulate(a.sdslam, seq, scene, level, tools, size, span,
                                                  tex, 2000 + j, 40, texture))
            hx += x
            hy += y
        X, Y = to_tensor(xs), torch.from_numpy(np.stack(ys))[:, None]
        HX, HY = to_tensor(hx), torch.from_numpy(np.stack(hy))[:, None]
        net = StemUNet(channels, a.stem) if a.stem else UNet(channels)
        params = sum(p.numel() for p in net.parameters())
        opt = torch.optim.Adam(net.parameters(), lr=3e-3)
        sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, a.epochs)
        pos = Y.mean().item()
        pos_weight = torch.tensor([(1 - pos) / max(pos, 1e-3)]).clamp(max=10)
        for epoch in range(a.epochs):
            net.train()
            perm = torch.randperm(X.shape[0], generator=g)
            total = 0.0
            for i in range(0, X.shape[0], 16):
                idx = perm[i:i + 16]
                x, y = augment(X[idx], Y[idx], g)
                logits = net(x)
                p = torch.sigmoid(logits)
                dice = 1 - (2 * (p * y).sum() + 1) / (p.sum() + y.sum() + 1)
                # Pixels on and next to a tool's edge (a target strictly between 0 and 1, grown
                # by one pixel) weigh 1 + edge_weight.
                w = None
                if a.edge_weight > 0:
                    edge = ((y > 0) & (y < 1)).float()
                    w = 1 + a.edge_weight * F.max_pool2d(edge, 3, stride=1, padding=1)
                loss = F.binary_cross_entropy_with_logits(logits, y, weight=w,
                                                          pos_weight=pos_weight) + dice
                opt.zero_grad()
                loss.backward()
                opt.step()
                total += loss.item() * len(idx)
            sched.step()
            net.eval()
            with torch.no_grad():
                held = iou(net(HX), HY)
            print("train_tool_segmenter: epoch %d/%d, loss %.4f, held-out IoU %.3f" %
                  (epoch + 1, a.epochs, total / X.shape[0], held), flush=True)
        net.eval()
        with torch.no_grad():
            per = []
            n = 0
            for j in range(len(HELD_OUT)):
                m = len(hx) // len(HELD_OUT)
                per.append(iou(net(HX[n:n + m]), HY[n:n + m]))
                n += m
            held = iou(net(HX), HY)
        os.makedirs(a.out, exist_ok=True)
        tmp = os.path.join(a.out, "model.onnx.tmp")
        torch.onnx.export(net, torch.zeros(1, 3, H, W), tmp, opset_version=11,
                          input_names=["image"], output_names=["logits"])
        os.replace(tmp, os.path.join(a.out, "model.onnx"))
        with open(os.path.join(a.out, "model.yaml.tmp"), "w") as f:
            f.write("# sdslam tool segmenter\n")
            f.write("command: \"%s\"\n" % " ".join(sys.argv))
            f.write("input_width: %d\ninput_height: %d\n" % (W, H))
            f.write("input: \"RGB in [0, 1], 1 x 3 x H x W\"\noutput: \"tool logits, 1 x 1 x H x W\"\n")
            f.write("architecture: \"U-Net, 3 levels, %s channels%s\"\nparameters: %d\n" %
                    ("-".join(str(c) for c in channels),
                     (", at half resolution behind a full-resolution stem and head of %d channels"
                      % a.stem) if a.stem else "", params))
            f.write("training_frames: %d\ntool_free_frames: %d\nrandom_textures: %d\n"
                    "photo_textures: %d\ntextures_used: %d\nepochs: %d\nseed: %d\n" %
                    (len(xs), sum(1 for y in ys if y.max() == 0), len(made), len(photos),
                     min(pooled_count, len(textures)), a.epochs, a.seed))
            f.write("held_out_iou: %.4f\n" % held)
            f.write("held_out_iou_per_sequence:\n")
            for (cfg, v) in zip(HELD_OUT, per):
                f.write("  - {scene: %s, tool_size: %s, textured: %s, texture: %s, iou: %.4f}\n" %
                        (cfg[0], cfg[3], "true" if cfg[5] else "false",
                         os.path.basename(cfg[6]) if cfg[6] else "procedural", v))
            f.write("seconds: %.0f\n" % (time.time() - t0))
        os.replace(os.path.join(a.out, "model.yaml.tmp"), os.path.join(a.out, "model.yaml"))
        t, v, half = calibrate(a.sdslam, os.path.join(a.out, "model.onnx"), textures, work,
                               a.refine_radius, a.refine_eps, a.refine_guide)
        write_threshold(os.path.join(a.out, "model.yaml"), t, v, half, a.refine_radius,
                        a.refine_eps, a.refine_guide)
        print("train_tool_segmenter: threshold %.2f (validation IoU %.3f; %.3f at 0.5)" %
              (t, v, half))
        print("train_tool_segmenter: %d parameters, held-out IoU %.3f (%s), %.0f s; wrote %s" %
              (params, held, ", ".join("%.3f" % v for v in per), time.time() - t0, a.out))
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
