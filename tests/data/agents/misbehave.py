#!/usr/bin/env python3
"""A process agent for the tests (tests/cli/process_agent_test.sh) that misbehaves as its params
say: {"fail": "exit" | "nan" | "garbage" | "slow" | "error" | "none"} after 0.05 s of a trial;
"none" holds the keypoint where it started and says done after 0.2 s. Started with the argument
"no-hello" it never answers the hello; with "old" it speaks protocol 0."""
import json
import sys
import time


def reply(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


fail, X0 = "none", None
for line in sys.stdin:
    m = json.loads(line)
    if m["type"] == "hello":
        if "no-hello" in sys.argv:
            time.sleep(60)
        reply({"protocol": 0 if "old" in sys.argv else 1})
    elif m["type"] == "start":
        fail, X0 = m["params"].get("fail", "none"), None
        reply({"ok": True})
    elif m["type"] == "step":
        if X0 is None:
            X0 = m["keypoints"][0]["X_NK"]
        late = m["t"] > 0.05
        if late and fail == "exit":
            sys.exit(3)
        if late and fail == "slow":
            time.sleep(5)
        if late and fail == "garbage":
            sys.stdout.write("this is not json\n")
            sys.stdout.flush()
            continue
        if late and fail == "error":
            reply({"error": "asked to fail at a step"})
            continue
        f = [0.0] * 6
        if late and fail == "nan":
            f[5] = float("nan")
        reply({"type": "impedance", "X_NK_ref": X0, "F_K": f, "done": m["t"] > 0.2, "phase": "hold"})
