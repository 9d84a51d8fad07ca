#!/usr/bin/env python3
"""A device-under-test client for the tests (standard library only): answers like a good client
and misbehaves on request.

    fault_client.py [--mode detections|events] [--fault F] [--at N]

Good replies: detections mode, one box [index, a, index + 10, a + b + 1] (a = sum(rgb) % 1000,
b = sum(depth) % 1000) with score 0.5 (the test checks the bytes arrived); events mode, the signal high on odd frames
and a trigger (id = index) on frames divisible by 3. Faults, from frame N on (default 0): crash
(exit 3), segv (SIGSEGV), hang, malformed (not JSON), wrong_frame, garbage (a log line on stdout
instead of a reply), early (a line on stdout before reading frame N), bad_box; at the
handshake: version (answers version 2), mode (answers the other mode), silent (never answers).
The client writes 'fault_client pid=<pid>' to stderr first.
"""
import argparse
import json
import os
import signal
import struct
import sys
import time

HEADER = struct.Struct("<4sIqqIIIIddd")


def read_exactly(stream, n):
    data = b""
    while len(data) < n:
        chunk = stream.read(n - len(data))
        if not chunk:
            return None
        data += chunk
    return data


def send(obj):
    sys.stdout.write((obj if isinstance(obj, str) else json.dumps(obj)) + "\n")
    sys.stdout.flush()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--mode", default="detections")
    p.add_argument("--fault", default="none")
    p.add_argument("--at", type=int, default=0)
    a = p.parse_args()
    print(f"fault_client pid={os.getpid()}", file=sys.stderr, flush=True)
    stdin = sys.stdin.buffer
    hello = json.loads(stdin.readline())
    if a.fault == "silent":
        time.sleep(60)
    version = 2 if a.fault == "version" else hello["version"]
    mode = a.mode
    if a.fault == "mode":
        mode = "events" if a.mode == "detections" else "detections"
    send({"protocol": "silbench-dut", "version": version, "mode": mode, "name": "fault_client"})
    answered = 0
    while True:
        if a.fault == "early" and answered >= a.at:
            send("early bird")
        head = read_exactly(stdin, HEADER.size)
        if head is None:
            print("fault_client: stdin closed, bye", file=sys.stderr)
            return 0
        _, _, index, t_ns, w, h, nrgb, ndepth, _, _, _ = HEADER.unpack(head)
        rgb = read_exactly(stdin, nrgb)
        depth = read_exactly(stdin, ndepth) if ndepth else b""
        due = index >= a.at
        if due and a.fault == "crash":
            print(f"fault_client: crashing on frame {index}", file=sys.stderr, flush=True)
            sys.exit(3)
        if due and a.fault == "segv":
            os.kill(os.getpid(), signal.SIGSEGV)
        if due and a.fault == "hang":
            print(f"fault_client: hanging on frame {index}", file=sys.stderr, flush=True)
            time.sleep(60)
        if due and a.fault == "malformed":
            send('{"frame": %d, "detections": [' % index)
            continue
        if due and a.fault == "garbage":
            send("loading weights... done")
            continue
        answered += 1
        frame = index + 1 if due and a.fault == "wrong_frame" else index
        if a.mode == "events":
            send({"frame": frame, "signal": index % 2 == 1,
                  "triggers": [{"id": index, "x": 1.5, "y": 2.5}] if index % 3 == 0 else []})
            continue
        depth_sum = sum(struct.unpack(f"<{ndepth // 2}H", depth)) if ndepth else 0
        box = [index, sum(rgb) % 1000, index + 10, sum(rgb) % 1000 + depth_sum % 1000 + 1]
        if due and a.fault == "bad_box":
            box = [10, 10, 5, 20]
        send({"frame": frame, "detections": [{"box": box, "score": 0.5, "class": 1}],
              "future_key": "ignored"})


if __name__ == "__main__":
    sys.exit(main())
