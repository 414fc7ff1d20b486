#!/usr/bin/env python3
"""A process agent for the tests (tests/cli/process_agent_test.sh) that misbehaves as its params
say: {"fail": "exit" | "nan" | "garbage" | "slow" | "error" | "none"} after 0.05 s of a trial;
"none" holds the keypoint where it started and says done after 0.2 s. Started with the argument
"no-hello" it never answers the hello; with "old" it speaks protocol 0; with "framing-x" it asks
for a framing that does not exist. With "binary" it speaks the binary framing, where "garbage" is
a frame with an unknown tag, and the further failures "short" (a CMND frame too short for its
numbers) and "badtype" (a command type that is not 0, 1 or 2) exist."""
import json
import struct
import sys
import time

binary = "binary" in sys.argv
inp, out = sys.stdin.buffer, sys.stdout.buffer


def frame(tag, payload):
    out.write(tag + struct.pack("<I", len(payload)) + payload)
    out.flush()


def reply(obj):
    if binary:
        frame(b"JSON", json.dumps(obj).encode())
    else:
        out.write(json.dumps(obj).encode() + b"\n")
        out.flush()


def receive(framed):
    if not framed:
        line = inp.readline()
        return json.loads(line) if line else None
    head = inp.read(8)
    if len(head) < 8:
        return None
    tag, n = head[:4], struct.unpack("<I", head[4:])[0]
    payload = inp.read(n)
    if tag == b"JSON":
        return json.loads(payload)
    d = struct.unpack("<%dd" % (n // 8), payload)
    return {"type": "step", "t": d[0], "X_NK": list(d[3:19])}


fail, X0, framed = "none", None, False
while True:
    m = receive(framed)
    if m is None:
        break
    if m["type"] == "hello":
        if "no-hello" in sys.argv:
            time.sleep(60)
        answer = {"protocol": 0 if "old" in sys.argv else 1}
        if binary:
            answer["framing"] = "binary"
        if "framing-x" in sys.argv:
            answer["framing"] = "x"
        out.write(json.dumps(answer).encode() + b"\n")  # the hello's answer is a line
        out.flush()
        framed = binary
    elif m["type"] == "start":
        fail, X0 = m["params"].get("fail", "none"), None
        reply({"ok": True})
    elif m["type"] == "step":
        X = m["X_NK"] if binary else m["keypoints"][0]["X_NK"]
        if X0 is None:
            X0 = X
        late = m["t"] > 0.05
        if late and fail == "exit":
            sys.exit(3)
        if late and fail == "slow":
            time.sleep(5)
        if late and fail == "garbage":
            if binary:
                frame(b"XYZ\xff", b"")
            else:
                out.write(b"this is not json\n")
                out.flush()
            continue
        if late and fail == "error":
            reply({"error": "asked to fail at a step"})
            continue
        f = [0.0] * 6
        if late and fail == "nan":
            f[5] = float("nan")
        done = m["t"] > 0.2
        if not binary:
            reply({"type": "impedance", "X_NK_ref": X0, "F_K": f, "done": done, "phase": "hold"})
            continue
        kind = 7.0 if late and fail == "badtype" else 2.0
        numbers = [kind, float(done), 0.0] + [0.0] * 6 + f + [-1.0] * 12 + list(X0)
        if late and fail == "short":
            numbers = numbers[:20]
        frame(b"CMND", struct.pack("<%dd" % len(numbers), *numbers) + b"hold")
