"""The SILBench device-under-test protocol, client side (docs/dut_protocol.md, version 1).

Copy this file beside your own stack. A client reads the bench's handshake line from stdin,
answers with its own, then loops: read a frame (a 64-byte little-endian header, RGB8 bytes,
uint16 depth bytes), answer with one line of JSON on stdout. Log to stderr only: stdout carries
replies and nothing else. Needs Debian's python3-numpy (run with /usr/bin/python3).

    import silbench_dut as dut
    session = dut.Session(name="my_stack", mode="detections")
    for frame in session.frames():
        boxes = my_detector(frame.rgb)                 # HxWx3 uint8, RGB
        session.reply_detections(frame, [(x0, y0, x1, y1, score, cls), ...])
"""
import json
import struct
import sys

import numpy as np

PROTOCOL = "silbench-dut"
VERSION = 1
# magic, header bytes, frame index, capture time (ns), width, height, RGB bytes, depth bytes,
# exposure (s), analog gain, belt encoder speed (m/s)
HEADER = struct.Struct("<4sIqqIIIIddd")
assert HEADER.size == 64


class Frame:
    """One frame: index, t_capture_ns, rgb (HxWx3 uint8), depth_mm (HxW uint16, 0 = invalid),
    exposure_s, gain, encoder_mps."""

    __slots__ = ("index", "t_capture_ns", "rgb", "depth_mm", "exposure_s", "gain", "encoder_mps")


def _read_exactly(stream, n):
    buf = bytearray(n)
    view = memoryview(buf)
    got = 0
    while got < n:
        k = stream.readinto(view[got:])
        if not k:
            return None if got == 0 else _truncated(got, n)
        got += k
    return buf


def _truncated(got, n):
    raise EOFError(f"the bench's stream ended inside a frame ({got} of {n} bytes)")


class Session:
    """The handshake and the frame loop. `hello` is the bench's handshake (a dict): width,
    height, fps, camera {fx, fy, cx, cy, distortion}, trigger_line [ax, ay, bx, by], pass."""

    def __init__(self, name, mode, stdin=None, stdout=None):
        self._in = stdin or sys.stdin.buffer
        self._out = stdout or sys.stdout
        line = self._in.readline()
        if not line:
            raise EOFError("the bench closed stdin before its handshake")
        self.hello = json.loads(line)
        if self.hello.get("protocol") != PROTOCOL or self.hello.get("version") != VERSION:
            raise ValueError(f"not a {PROTOCOL} v{VERSION} handshake: {line[:200]!r}")
        if self.hello.get("mode") != mode:
            print(f"{name}: the bench asks for mode {self.hello.get('mode')}, this client "
                  f"answers in {mode}", file=sys.stderr)
        self._send({"protocol": PROTOCOL, "version": VERSION, "mode": mode, "name": name})

    def _send(self, obj):
        self._out.write(json.dumps(obj, separators=(",", ":")) + "\n")
        self._out.flush()

    def frames(self):
        """Yields Frames until the bench closes stdin (the end of the pass)."""
        while True:
            head = _read_exactly(self._in, HEADER.size)
            if head is None:
                return
            (magic, size, index, t_ns, w, h, rgb_bytes, depth_bytes, exposure, gain,
             enc) = HEADER.unpack(head)
            if magic != b"SBF1" or size != HEADER.size:
                raise ValueError(f"bad frame header (magic {magic!r}, size {size})")
            f = Frame()
            f.index, f.t_capture_ns = index, t_ns
            f.exposure_s, f.gain, f.encoder_mps = exposure, gain, enc
            rgb = _read_exactly(self._in, rgb_bytes)
            f.rgb = np.frombuffer(rgb, np.uint8).reshape(h, w, 3)
            if depth_bytes:
                depth = _read_exactly(self._in, depth_bytes)
                f.depth_mm = np.frombuffer(depth, "<u2").reshape(h, w)
            else:
                f.depth_mm = None
            yield f

    def reply_detections(self, frame, detections):
        """detections: iterable of (x0, y0, x1, y1, score, class) in image pixels."""
        self._send({"frame": frame.index, "detections": [
            {"box": [float(x0), float(y0), float(x1), float(y1)], "score": float(s),
             "class": int(c)} for x0, y0, x1, y1, s, c in detections]})

    def reply_events(self, frame, signal, triggers=()):
        """signal: the digital output after this frame; triggers: (track id, x, y) fired now."""
        self._send({"frame": frame.index, "signal": bool(signal), "triggers": [
            {"id": int(i), "x": float(x), "y": float(y)} for i, x, y in triggers]})
