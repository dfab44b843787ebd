"""Readers of a sequence folder's files (shared/spec/FORMATS.md) for the analysis scripts."""
import os

import cv2


def read_calib(seq, die):
    """(fx, fy, cx, cy) from SEQ/calib.yaml; `die(message)` when it cannot be read."""
    path = os.path.join(seq, "calib.yaml")
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    if not fs.isOpened():
        die("%s: cannot be read (a sequence folder?)" % path)
    k = [fs.getNode("Camera." + n).real() for n in ("fx", "fy", "cx", "cy")]
    if not k[0] > 0 or not k[1] > 0:
        die("%s: no positive Camera.fx / Camera.fy" % path)
    return k
