#!/usr/bin/env python3
"""A reference device under test in detections mode: a YOLO ONNX export run with OpenCV's DNN
(cv2.dnn, Debian's python3-opencv), answering each frame with its boxes; the bench's own
ByteTrack and PTA run on them. It does what SILBench's built-in `kind: onnx` detector does
(Ultralytics' letterbox, the v8 output layout [1, 4 + C, N], per-class NMS), so with the same
model the two give the same trigger results (docs/dut_protocol.md says within what).

    /usr/bin/python3 tools/dut/onnx_detections.py --model assets/models/tube_yolo.onnx
"""
import argparse
import sys

import cv2
import numpy as np

import silbench_dut as dut


def letterbox_transform(width, height, size):
    """Ultralytics' LetterBox (auto=False, scaleup, centred) and scale_boxes, as the bench's
    InputTransformFor: (gain, resized w, h, pad left, top, pad x, y for boxes)."""
    gain = min(size / height, size / width)
    rw, rh = round(width * gain), round(height * gain)
    dw, dh = 0.5 * (size - rw), 0.5 * (size - rh)
    left, top = round(dw - 0.1), round(dh - 0.1)
    pad_x = round(0.5 * (size - width * gain) - 0.1)
    pad_y = round(0.5 * (size - height * gain) - 0.1)
    return gain, rw, rh, left, top, pad_x, pad_y


class YoloDetector:
    def __init__(self, model, size, conf, nms, max_det, threads):
        cv2.setNumThreads(threads)
        self.net = cv2.dnn.readNetFromONNX(model)
        self.net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
        self.net.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
        self.size, self.conf, self.nms, self.max_det = size, conf, nms, max_det
        self.canvas = None

    def detect(self, rgb):
        h, w = rgb.shape[:2]
        s = self.size
        gain, rw, rh, left, top, pad_x, pad_y = letterbox_transform(w, h, s)
        if self.canvas is None:
            self.canvas = np.full((s, s, 3), 114, np.uint8)
        self.canvas[top:top + rh, left:left + rw] = (
            rgb if (rw, rh) == (w, h) else cv2.resize(rgb, (rw, rh), interpolation=cv2.INTER_LINEAR))
        blob = cv2.dnn.blobFromImage(self.canvas, 1.0 / 255.0, swapRB=False, crop=False)
        self.net.setInput(blob)
        out = self.net.forward()[0]            # [4 + C, N]
        scores = out[4:]
        cls = scores.argmax(axis=0)
        score = scores[cls, np.arange(out.shape[1])].astype(np.float64)
        keep = score > self.conf
        cx, cy, bw, bh = (out[i][keep].astype(np.float64) for i in range(4))
        score, cls = score[keep], cls[keep]
        x0 = np.clip((cx - 0.5 * bw - pad_x) / gain, 0, w)
        x1 = np.clip((cx + 0.5 * bw - pad_x) / gain, 0, w)
        y0 = np.clip((cy - 0.5 * bh - pad_y) / gain, 0, h)
        y1 = np.clip((cy + 0.5 * bh - pad_y) / gain, 0, h)
        area = (x1 - x0) * (y1 - y0)
        cand = [(x0[i], y0[i], x1[i], y1[i], min(1.0, score[i]), int(cls[i]))
                for i in range(len(score)) if area[i] > 0]
        return nms_per_class(cand, self.nms, self.max_det)


def iou(a, b):
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def nms_per_class(cand, thresh, max_keep):
    """Greedy NMS by descending score (stable), per class, as the bench's NmsPerClass."""
    order = sorted(range(len(cand)), key=lambda i: -cand[i][4])
    kept = []
    for i in order:
        if len(kept) >= max_keep:
            break
        d = cand[i]
        if not any(k[5] == d[5] and iou(k, d) > thresh for k in kept):
            kept.append(d)
    return kept


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--model", default="assets/models/tube_yolo.onnx",
                   help="ONNX file (relative to the working folder; default: %(default)s)")
    p.add_argument("--input-size", type=int, default=320, help="the model's imgsz (default 320)")
    p.add_argument("--conf", type=float, default=0.1, help="score threshold (default 0.1)")
    p.add_argument("--nms", type=float, default=0.7, help="NMS IoU (default 0.7)")
    p.add_argument("--max-det", type=int, default=300, help="boxes kept per frame (default 300)")
    p.add_argument("--threads", type=int, default=1, help="OpenCV threads (default 1)")
    a = p.parse_args()
    detector = YoloDetector(a.model, a.input_size, a.conf, a.nms, a.max_det, a.threads)
    session = dut.Session(name="onnx_detections.py", mode="detections")
    for frame in session.frames():
        session.reply_detections(frame, detector.detect(frame.rgb))


if __name__ == "__main__":
    sys.exit(main())
