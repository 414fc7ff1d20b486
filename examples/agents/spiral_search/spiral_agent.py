#!/usr/bin/env python3
"""A spiral-search peg insertion, written from scratch as a kpam2 process agent (the
protocol of examples/agents/README.md, binary frames for the steps unless started with --json;
the standard library and numpy only).

  "agent": {"command": ["python3", "spiral_agent.py"], "params": {...}}

Phases, all as impedance commands on the held keypoint in the nominal frame N (the perceived
hole_top: z out of the hole):
  descend  the reference goes down at descend_mps until the keypoint lags it by contact_lag_m
           (the tip rests on the fixture);
  spiral   pressing press_m below the contact height, the reference runs an Archimedean spiral
           (pitch_m per turn, at spiral_mps) around the contact point until the keypoint drops
           drop_m below the contact height (the tip found the opening);
  insert   the reference goes down at insert_mps to depth_m; done there.
Every number can be set in "params".
"""
import json
import math
import struct
import sys

import numpy as np

DEFAULTS = {
    "descend_mps": 0.01,
    "contact_lag_m": 0.0015,
    "press_m": 0.004,
    "pitch_m": 0.0004,
    "spiral_mps": 0.015,
    "max_radius_m": 0.004,
    "drop_m": 0.0003,
    "insert_mps": 0.01,
    "depth_m": 0.018,
    "stiffness_N_per_m": 1000.0,
    "damping_Ns_per_m": 60.0,
    "rotational_stiffness_Nm_per_rad": 3.0,  # soft: the contact aligns the peg with the hole
    "rotational_damping_Nms_per_rad": 0.3,
}


class Spiral:
    def __init__(self, params):
        self.p = dict(DEFAULTS)
        self.p.update(params or {})
        self.phase = "descend"
        self.start = None     # the first keypoint pose in N (4x4)
        self.z_ref = None
        self.contact = None   # (x, y, z) where the tip came to rest
        self.theta = 0.0

    def command(self, xyz, done=False):
        """The impedance command: (reference pose X_NK_ref, stiffness, damping, done, phase)."""
        X = self.start.copy()
        X[:3, 3] = xyz
        k, d = self.p["stiffness_N_per_m"], self.p["damping_Ns_per_m"]
        kr, dr = self.p["rotational_stiffness_Nm_per_rad"], self.p["rotational_damping_Nms_per_rad"]
        return X, [kr, kr, kr, k, k, k], [dr, dr, dr, d, d, d], done, self.phase

    def step(self, dt, X):
        """One control step: the period and the held keypoint's perceived pose in N (4x4)."""
        p = X[:3, 3]
        if self.start is None:
            self.start = X
            self.z_ref = p[2]
        if self.phase == "descend":
            self.z_ref -= self.p["descend_mps"] * dt
            if p[2] - self.z_ref > self.p["contact_lag_m"]:
                self.phase = "spiral"
                self.contact = p.copy()
            return self.command([self.start[0, 3], self.start[1, 3], self.z_ref])
        if self.phase == "spiral":
            if p[2] < self.contact[2] - self.p["drop_m"]:
                self.phase = "insert"
                self.z_ref = p[2]
                self.hole_xy = p[:2].copy()
            else:
                b = self.p["pitch_m"] / (2 * math.pi)
                r = b * self.theta
                if r > self.p["max_radius_m"]:
                    self.theta, r = 0.0, 0.0  # start the spiral again
                self.theta += self.p["spiral_mps"] * dt / max(r, 2 * b)
                x = self.contact[0] + r * math.cos(self.theta)
                y = self.contact[1] + r * math.sin(self.theta)
                return self.command([x, y, self.contact[2] - self.p["press_m"]])
        # insert
        self.z_ref = max(self.z_ref - self.p["insert_mps"] * dt, -self.p["depth_m"])
        done = bool(p[2] < -self.p["depth_m"] + 0.002)
        return self.command([self.hole_xy[0], self.hole_xy[1], self.z_ref - 0.002], done)


class JsonFraming:
    """One JSON line per message (the protocol's default framing)."""

    def __init__(self):
        self.inp, self.out = sys.stdin.buffer, sys.stdout.buffer

    def receive(self):
        line = self.inp.readline()
        return json.loads(line) if line else None

    def reply(self, obj):
        self.out.write(json.dumps(obj).encode() + b"\n")
        self.out.flush()

    def command(self, c):
        X, stiffness, damping, done, phase = c
        self.reply({"type": "impedance", "X_NK_ref": X.flatten(order="F").tolist(),
                    "stiffness": stiffness, "damping": damping, "done": done, "phase": phase})


class BinaryFraming(JsonFraming):
    """Frames: a 4-byte tag, a little-endian uint32 byte count, the payload. A STEP frame's doubles
    are t, dt, the keypoint count, each X_NK (16, column-major), F_K_K, F_S_S, the joint count, q, v;
    the answer, a CMND frame: type (2: impedance), done, give_up, V_NK, F_K, stiffness, damping,
    X_NK_ref, then the phase's bytes. Other messages are JSON frames."""

    def receive(self):
        head = self.inp.read(8)
        if len(head) < 8:
            return None
        tag, n = head[:4], struct.unpack("<I", head[4:])[0]
        payload = self.inp.read(n)
        if tag == b"JSON":
            return json.loads(payload)
        d = np.frombuffer(payload, dtype="<f8")
        return {"type": "step", "dt": d[1], "X": d[3:19].reshape((4, 4), order="F")}

    def frame(self, tag, payload):
        self.out.write(tag + struct.pack("<I", len(payload)) + payload)
        self.out.flush()

    def reply(self, obj):
        self.frame(b"JSON", json.dumps(obj).encode())

    def command(self, c):
        X, stiffness, damping, done, phase = c
        head = [2.0, float(done), 0.0] + [0.0] * 12 + stiffness + damping
        self.frame(b"CMND", np.concatenate([head, X.flatten(order="F")]).astype("<f8").tobytes() + phase.encode())


def main():
    """Started with "--json" the agent asks for the JSON framing of the steps, else the binary one."""
    io = JsonFraming()
    agent = None
    while True:
        m = io.receive()
        if m is None:
            return 0
        kind = m.get("type")
        if kind == "hello":
            binary = "--json" not in sys.argv and "binary" in m.get("framings", [])
            io.reply({"protocol": 1, "framing": "binary" if binary else "json"})
            if binary:
                io = BinaryFraming()
        elif kind == "start":
            agent = Spiral(m.get("params"))
            io.reply({"ok": True})
        elif kind == "step":
            if "X" not in m:
                m["X"] = np.array(m["keypoints"][0]["X_NK"], dtype=float).reshape((4, 4), order="F")
            io.command(agent.step(m["dt"], m["X"]))
        elif kind == "end":
            agent = None


if __name__ == "__main__":
    sys.exit(main())
