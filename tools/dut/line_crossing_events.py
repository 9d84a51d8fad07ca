#!/usr/bin/env python3
"""A reference device under test in events mode: a whole trigger stack outside SILBench. It runs
the YOLO ONNX detector of onnx_detections.py, its own tiny tracker (greedy IoU matching) and a
line-crossing trigger on the handshake's trigger line, and answers each frame with its digital
output (high while a tracked box touches the line, as the bench's PTA signal mode) and the
trigger events fired (a track's centre crossing the line, once per track). The bench scores that
signal against the laser as the oscilloscope does.

    /usr/bin/python3 tools/dut/line_crossing_events.py --model assets/models/tube_yolo.onnx
"""
import argparse
import sys

import silbench_dut as dut
from onnx_detections import YoloDetector, iou


def side(a, b, p):
    return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])


def crosses(p0, p1, a, b):
    """Segment p0p1 properly crosses segment ab (endpoints of ab included)."""
    d0, d1 = side(a, b, p0), side(a, b, p1)
    if (d0 >= 0) == (d1 >= 0):
        return False
    e0, e1 = side(p0, p1, a), side(p0, p1, b)
    return (e0 >= 0) != (e1 >= 0) or e0 == 0 or e1 == 0


def touches(box, a, b):
    """Segment ab meets the box (closed): an endpoint inside, or ab crosses an edge."""
    x0, y0, x1, y1 = box[:4]
    inside = lambda p: x0 <= p[0] <= x1 and y0 <= p[1] <= y1
    if inside(a) or inside(b):
        return True
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    signs = {side(a, b, c) >= 0 for c in corners}
    if len(signs) == 1:
        return False
    return (max(a[0], b[0]) >= x0 and min(a[0], b[0]) <= x1 and
            max(a[1], b[1]) >= y0 and min(a[1], b[1]) <= y1)


class Track:
    def __init__(self, tid, box):
        self.id, self.box, self.missed, self.hits = tid, box, 0, 1
        self.centre = ((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)
        self.fired = False


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--model", default="assets/models/tube_yolo.onnx")
    p.add_argument("--input-size", type=int, default=320)
    p.add_argument("--conf", type=float, default=0.5, help="detections tracked (default 0.5)")
    p.add_argument("--match-iou", type=float, default=0.3, help="greedy IoU gate (default 0.3)")
    p.add_argument("--max-age", type=int, default=10, help="frames a lost track is kept")
    p.add_argument("--threads", type=int, default=1)
    a = p.parse_args()
    detector = YoloDetector(a.model, a.input_size, a.conf, 0.7, 300, a.threads)
    session = dut.Session(name="line_crossing_events.py", mode="events")
    la, lb = session.hello["trigger_line"][:2], session.hello["trigger_line"][2:]
    tracks, next_id = [], 1
    for frame in session.frames():
        dets = sorted(detector.detect(frame.rgb), key=lambda d: -d[4])
        pairs = sorted(((iou(t.box, d), ti, di) for ti, t in enumerate(tracks)
                        for di, d in enumerate(dets)), reverse=True)
        used_t, used_d, triggers, matched = set(), set(), [], []
        for o, ti, di in pairs:
            if o < a.match_iou or ti in used_t or di in used_d:
                continue
            used_t.add(ti), used_d.add(di)
            t, d = tracks[ti], dets[di]
            c = ((d[0] + d[2]) / 2, (d[1] + d[3]) / 2)
            if not t.fired and crosses(t.centre, c, la, lb):
                t.fired = True
                triggers.append((t.id, (t.centre[0] + c[0]) / 2, (t.centre[1] + c[1]) / 2))
            t.box, t.centre, t.missed = d, c, 0
            t.hits += 1
            matched.append(t)
        for ti, t in enumerate(tracks):
            if ti not in used_t:
                t.missed += 1
        tracks = [t for t in tracks if t.missed <= a.max_age]
        for di, d in enumerate(dets):
            if di not in used_d:
                tracks.append(Track(next_id, d))
                next_id += 1
        signal = any(touches(t.box, la, lb) for t in matched)
        session.reply_events(frame, signal, triggers)


if __name__ == "__main__":
    sys.exit(main())
