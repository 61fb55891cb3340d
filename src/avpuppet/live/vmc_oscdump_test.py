#!/usr/bin/env python3
"""VMC over UDP to a real receiver: liblo-tools' oscdump listens, vmc_send_frames sends known
face states (see KnownState in vmc_send_frames.cpp), and what oscdump printed is checked message
by message: names, argument types, values, and 63 messages per frame ending with /VMC/Ext/T.
Then the same sender to a port nobody listens on: it keeps going, exits 0 and reports once.

Usage: vmc_oscdump_test.py VMC_SEND_FRAMES
"""
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from oscdump import Oscdump, fail, free_udp_port, vmc_frames  # noqa: E402

FRAMES = 5

# ARKit's names in kBlendshapeNames' order (core/face_state.h), capitalised.
ARKIT = """browDownLeft browDownRight browInnerUp browOuterUpLeft browOuterUpRight cheekPuff
cheekSquintLeft cheekSquintRight eyeBlinkLeft eyeBlinkRight eyeLookDownLeft eyeLookDownRight
eyeLookInLeft eyeLookInRight eyeLookOutLeft eyeLookOutRight eyeLookUpLeft eyeLookUpRight
eyeSquintLeft eyeSquintRight eyeWideLeft eyeWideRight jawForward jawLeft jawOpen jawRight
mouthClose mouthDimpleLeft mouthDimpleRight mouthFrownLeft mouthFrownRight mouthFunnel mouthLeft
mouthLowerDownLeft mouthLowerDownRight mouthPressLeft mouthPressRight mouthPucker mouthRight
mouthRollLower mouthRollUpper mouthShrugLower mouthShrugUpper mouthSmileLeft mouthSmileRight
mouthStretchLeft mouthStretchRight mouthUpperUpLeft mouthUpperUpRight noseSneerLeft
noseSneerRight tongueOut""".split()
PERFECT_SYNC = [n[0].upper() + n[1:] for n in ARKIT]


def known_state(k):
    weights = {name: ((i + k) % 10) / 10.0 for i, name in enumerate(ARKIT)}
    head = (0.05 * k, -0.03 * k, 0.02 * k, 1.0 * k, -2.0 * k, 3.0 * k)
    return weights, head


def quaternion_multiply(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def expected_head(head):
    """Position (m) and quaternion in Unity's frame: -t / 1000 and the quaternion of
    Rx(rx) Ry(ry) Rz(rz) with w >= 0 (vmc_messages.h)."""
    rx, ry, rz, tx, ty, tz = head
    q = (math.sin(rx / 2), 0.0, 0.0, math.cos(rx / 2))
    q = quaternion_multiply(q, (0.0, math.sin(ry / 2), 0.0, math.cos(ry / 2)))
    q = quaternion_multiply(q, (0.0, 0.0, math.sin(rz / 2), math.cos(rz / 2)))
    if q[3] < 0:
        q = tuple(-c for c in q)
    return (-tx / 1000, -ty / 1000, -tz / 1000) + q


def expected_presets(w):
    clamp = lambda v: min(1.0, max(0.0, v))
    opening = clamp(w["jawOpen"] - w["mouthClose"])
    rounding = clamp(max(w["mouthPucker"], w["mouthFunnel"]))
    spread = clamp((w["mouthStretchLeft"] + w["mouthStretchRight"] + w["mouthSmileLeft"] +
                    w["mouthSmileRight"]) / 2)
    return {"A": opening * (1 - rounding) * (1 - spread), "I": (1 - opening) * (1 - rounding) * spread,
            "U": (1 - opening) * rounding, "E": opening * (1 - rounding) * spread,
            "O": opening * rounding, "Blink_L": w["eyeBlinkLeft"], "Blink_R": w["eyeBlinkRight"]}


def close(a, b, what):
    if abs(a - b) > 2e-6:
        fail("%s: got %r, expected %r" % (what, a, b))


def check_frame(k, messages):
    if len(messages) != 63:
        fail("frame %d: %d messages, expected 63" % (k, len(messages)))
    weights, head = known_state(k)
    presets = expected_presets(weights)
    names = PERFECT_SYNC + list(presets)
    for i, name in enumerate(names):
        address, types, values = messages[i]
        if (address, types) != ("/VMC/Ext/Blend/Val", "sf") or values[0] != name:
            fail("frame %d message %d: %s %s %r, expected /VMC/Ext/Blend/Val sf %s" %
                 (k, i, address, types, values, name))
        want = weights[ARKIT[i]] if i < len(ARKIT) else presets[name]
        close(values[1], want, "frame %d %s" % (k, name))
    if messages[59][:2] != ("/VMC/Ext/Blend/Apply", ""):
        fail("frame %d: %r where /VMC/Ext/Blend/Apply was expected" % (k, messages[59]))
    address, types, values = messages[60]
    if (address, types, values[0]) != ("/VMC/Ext/Bone/Pos", "sfffffff", "Head"):
        fail("frame %d: %r where /VMC/Ext/Bone/Pos Head was expected" % (k, messages[60]))
    for got, want, what in zip(values[1:], expected_head(head), "px py pz qx qy qz qw".split()):
        close(got, want, "frame %d head %s" % (k, what))
    if messages[61] != ("/VMC/Ext/OK", "i", [1]):
        fail("frame %d: %r where /VMC/Ext/OK i 1 was expected" % (k, messages[61]))
    address, types, values = messages[62]
    if (address, types) != ("/VMC/Ext/T", "f"):
        fail("frame %d: %r where /VMC/Ext/T f was expected" % (k, messages[62]))
    close(values[0], k / 25.0, "frame %d time" % k)


def main():
    if len(sys.argv) != 2:
        fail("usage: vmc_oscdump_test.py VMC_SEND_FRAMES")
    sender = sys.argv[1]
    with Oscdump() as dump:
        sent = subprocess.run([sender, "127.0.0.1:%d" % dump.port, str(FRAMES)],
                              capture_output=True, text=True, timeout=30)
        if sent.returncode != 0:
            fail("vmc_send_frames exited %d: %s" % (sent.returncode, sent.stderr))
    frames = vmc_frames(dump.lines)
    if len(frames) != FRAMES:
        fail("oscdump got %d frames, expected %d (%d lines)" % (len(frames), FRAMES,
                                                                 len(dump.lines)))
    for k, messages in enumerate(frames):
        check_frame(k, messages)
    print("oscdump received %d frames of 63 messages, every name, type and value as sent" % FRAMES)

    # Nobody listening: UDP keeps going, one line at the end, exit 0.
    quiet = subprocess.run([sender, "127.0.0.1:%d" % free_udp_port(), "20"], capture_output=True,
                           text=True, timeout=30)
    report = quiet.stderr.strip().splitlines()
    if quiet.returncode != 0 or len(report) != 1 or "20 bundles" not in report[0]:
        fail("to a port nobody listens on: exit %d, stderr %r" % (quiet.returncode, quiet.stderr))
    print("nobody listening: " + report[0])


if __name__ == "__main__":
    main()
