#!/usr/bin/python3
"""The tool segmenter's path from a frame to its tool probability, as the C++ runs it
(slam/masking/masks.cc, ToolProbability): the network through OpenCV's dnn module, the
sigmoid, the upsampling and the guided-filter refinement, and the mask from it (the threshold,
then only the components that reach the frame's edge: KeepEdgeComponents). Used by the training script's
calibration (scripts/train_tool_segmenter.py), which must score thresholds on exactly what
`sdslam run --mask cnn` computes; tests/scripts/segmenter_path_test.py checks the two agree.
Needs only python3-opencv and numpy (not torch).
"""
import math

import cv2
import numpy as np


def guided_coefficients(guide, p, r, eps):
    """He, Sun and Tang's guided filter's coefficients a and b, each averaged over the windows
    covering a pixel (the output is a guide + b), as the C++ (GuidedFilterCoefficients)."""
    k = (2 * r + 1, 2 * r + 1)
    box = lambda x: cv2.boxFilter(x, cv2.CV_32F, k)
    mi, mp = box(guide), box(p)
    a = (box(guide * p) - mi * mp) / (box(guide * guide) - mi * mi + np.float32(eps))
    b = mp - a * mi
    return box(a), box(b)


def guided_coefficients_colour(guide, p, r, eps):
    """The colour guided filter's coefficients (He, Sun and Tang, eq. 14): in each window p is
    fitted as a linear function of the three channels, a = (cov(I) + eps U)^-1 cov(I, p),
    b = mean(p) - a . mean(I); a (H x W x 3) and b averaged over the windows covering a pixel,
    as the C++ (GuidedFilterCoefficientsColour)."""
    k = (2 * r + 1, 2 * r + 1)
    box = lambda x: cv2.boxFilter(x, cv2.CV_32F, k)
    ch = [guide[:, :, c] for c in range(3)]
    mi = [box(c) for c in ch]
    mp = box(p)
    cov_ip = np.stack([box(c * p) - m * mp for c, m in zip(ch, mi)], axis=-1)
    s = np.empty(p.shape + (3, 3), np.float32)
    for i in range(3):
        for j in range(i, 3):
            v = box(ch[i] * ch[j]) - mi[i] * mi[j]
            s[..., i, j] = v
            s[..., j, i] = v
    s += np.float32(eps) * np.eye(3, dtype=np.float32)
    a = np.linalg.solve(s.astype(np.float64), cov_ip[..., None].astype(np.float64))[..., 0]
    a = a.astype(np.float32)
    b = mp - (a[..., 0] * mi[0] + a[..., 1] * mi[1] + a[..., 2] * mi[2])
    return np.stack([box(np.ascontiguousarray(a[..., c])) for c in range(3)], axis=-1), box(b)


def probability(net, img, W, H, refine_radius, refine_eps, refine_guide="grey"):
    """The C++ path (ToolProbability): RGB in [0, 1] at the network's size W x H, a sigmoid,
    then a bilinear upsampling to the frame, or (radius > 0) the fast guided filter with the
    frame's colour or grey image as the guide: coefficients at about 320 pixels wide (the radius
    given for a 640-wide frame, scaled), upsampled, a I + b at the frame's."""
    net.setInput(cv2.dnn.blobFromImage(img, 1.0 / 255, (W, H), swapRB=True, crop=False))
    logits = net.forward()[0, 0]
    prob = (1.0 / (1.0 + np.exp(-logits))).astype(np.float32)
    full = (img.shape[1], img.shape[0])
    if refine_radius <= 0:
        return cv2.resize(prob, full, interpolation=cv2.INTER_LINEAR)
    sub = max(1, img.shape[1] // 320)  # RefineSubsampling
    small = ((img.shape[1] + sub - 1) // sub, (img.shape[0] + sub - 1) // sub)
    r = max(1, int(math.floor(refine_radius * img.shape[1] / 640.0 / sub + 0.5)))
    if refine_guide == "colour":
        guide = img.astype(np.float32) / np.float32(255)  # B, G, R as OpenCV reads them
        coefficients = guided_coefficients_colour
    else:
        guide = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY).astype(np.float32) / np.float32(255)
        coefficients = guided_coefficients
    a, b = coefficients(cv2.resize(guide, small, interpolation=cv2.INTER_AREA),
                        cv2.resize(prob, small, interpolation=cv2.INTER_LINEAR), r, refine_eps)
    a = cv2.resize(a, full, interpolation=cv2.INTER_LINEAR)
    b = cv2.resize(b, full, interpolation=cv2.INTER_LINEAR)
    q = (a * guide).sum(axis=2) if guide.ndim == 3 else a * guide
    return np.clip(q + b, 0, 1)


def keep_edge_components(mask, margin=2):
    """The components of a boolean mask (8-connected) with a pixel within `margin` pixels of
    the image's edge, the others cleared (slam/masking/masks.cc, KeepEdgeComponents; tools
    enter the view from its edge); margin < 0: the mask as it is."""
    if margin < 0 or not mask.any():
        return mask
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8,
                                                           ltype=cv2.CV_32S)
    h, w = mask.shape
    x, y = stats[:, cv2.CC_STAT_LEFT], stats[:, cv2.CC_STAT_TOP]
    x1 = x + stats[:, cv2.CC_STAT_WIDTH] - 1
    y1 = y + stats[:, cv2.CC_STAT_HEIGHT] - 1
    keep = (x <= margin) | (y <= margin) | (x1 >= w - 1 - margin) | (y1 >= h - 1 - margin)
    keep[0] = False
    return keep[labels] & mask


def tool_mask(prob, threshold, edge_margin=2):
    """`--mask cnn`'s mask from the tool probability (CnnMask::Compute)."""
    return keep_edge_components(prob > threshold, edge_margin)
