"""The network input: the Ultralytics predict letterbox, its inverse, tensor and blob forms.

Training, the PyTorch evaluation, the cv2.dnn check and eval_onnx.py all go through
letterbox(); dnn_input() is exactly what a C++ consumer runs before cv::dnn's forward.
"""
import cv2
import numpy as np
import torch

PAD_GREY = 114


def letterbox(img, size, value=PAD_GREY):
    """Ultralytics predict letterbox: keep the aspect, resize (INTER_LINEAR), centre on a grey
    size x size canvas with the padding split round(d/2 -+ 0.1).

    Returns (img, gain, (left, top))."""
    h, w = img.shape[:2]
    r = min(size / h, size / w)
    nw, nh = int(round(w * r)), int(round(h * r))
    dw, dh = (size - nw) / 2, (size - nh) / 2
    if (nw, nh) != (w, h):
        img = cv2.resize(img, (nw, nh), interpolation=cv2.INTER_LINEAR)
    top, bottom = int(round(dh - 0.1)), int(round(dh + 0.1))
    left, right = int(round(dw - 0.1)), int(round(dw + 0.1))
    img = cv2.copyMakeBorder(img, top, bottom, left, right, cv2.BORDER_CONSTANT,
                             value=(value, value, value))
    return img, r, (left, top)


def unletterbox(dets, gain, pad, w, h):
    """Maps [K, >=4] x1 y1 x2 y2 ... rows from letterboxed back to w x h frame pixels."""
    d = dets.copy()
    d[:, [0, 2]] = ((d[:, [0, 2]] - pad[0]) / gain).clip(0, w)
    d[:, [1, 3]] = ((d[:, [1, 3]] - pad[1]) / gain).clip(0, h)
    return d


def to_tensor(bgr):
    """BGR uint8 HWC -> RGB float32 CHW / 255."""
    chw = np.ascontiguousarray(bgr[:, :, ::-1].transpose(2, 0, 1))
    return torch.from_numpy(chw).float() / 255.0


def dnn_input(img, size):
    """Letterbox + cv2.dnn.blobFromImage(1/255, swapRB): the ONNX input of a BGR frame.

    Returns (blob [1, 3, size, size], letterboxed image, gain, (left, top))."""
    lb, gain, pad = letterbox(img, size)
    blob = cv2.dnn.blobFromImage(lb, 1 / 255.0, (size, size), swapRB=True, crop=False)
    return blob, lb, gain, pad
