#!/usr/bin/env python3
"""avpuppet live on a GRID clip (issue 17's "done when"): --input bbaf2n.mpg --realtime
--vmc 127.0.0.1:PORT streams every frame it processes as a VMC bundle that oscdump receives,
at the clip's own rate, with the frames it drops said; --csv writes the same frames as a Live
Link Face CSV; Ctrl-C stops it with the CSV complete (every row whole) and nothing partial left;
a receiver that is not listening is one line at the end, not an error; with --record, the
face states are puppet's (--arkit-csv), exactly.

Usage: cli_live_data_test.py AVPUPPET
"""
import atexit
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "live"))
from oscdump import Oscdump, data_dir, fail, free_udp_port, interrupted, vmc_frames  # noqa: E402

FRAMES = 75  # bbaf2n: 3 s at 25 fps


def summary_of(stderr):
    """The numbers of live's summary line: frames, with a face, dropped."""
    line = [l for l in stderr.splitlines() if l.startswith("live ")][-1]
    words = line.split()
    frames = int(words[words.index("frames") - 1])
    dropped = int(words[words.index("dropped") - 1])
    return frames, dropped, line


def csv_rows(path):
    rows = list(csv.reader(open(path)))
    header, rows = rows[0], rows[1:]
    if header[:3] != ["Timecode", "BlendShapeCount", "EyeBlinkLeft"] or len(header) != 63:
        fail("%s: not Live Link Face's header: %s" % (path, header[:4]))
    if any(len(r) != 63 for r in rows):
        fail("%s: a row without 63 cells" % path)
    return rows


def main():
    avpuppet = sys.argv[1]
    clip = os.path.join(data_dir(), "grid", "s1", "bbaf2n.mpg")
    tmp = tempfile.mkdtemp()
    atexit.register(shutil.rmtree, tmp, True)
    model = os.path.join(tmp, "s1.json")
    subprocess.run([avpuppet, "params", clip, "-o", os.path.join(tmp, "p.csv"), "--save-model",
                    model, "--landmarks", "none", "-q"], check=True)

    # The done-when command, with a CSV beside it.
    out_csv = os.path.join(tmp, "live.csv")
    with Oscdump() as dump:
        began = time.monotonic()
        run = subprocess.run([avpuppet, "live", "--input", clip, "--realtime", "--model", model,
                              "--vmc", "127.0.0.1:%d" % dump.port, "--csv", out_csv],
                             capture_output=True, text=True, timeout=120)
        took = time.monotonic() - began
    if run.returncode != 0:
        fail("live exited %d: %s" % (run.returncode, run.stderr))
    frames, dropped, line = summary_of(run.stderr)
    received = vmc_frames(dump.lines)
    if len(received) != frames:
        fail("oscdump got %d frames, live says it sent %d" % (len(received), frames))
    if frames + dropped != FRAMES:
        fail("%d frames + %d dropped is not the clip's %d" % (frames, dropped, FRAMES))
    if any(len(m) != 63 for m in received):
        fail("a frame without 63 messages")
    times = [m[-1][2][0] for m in received]
    if times != sorted(times) or times[0] != 0.0 or abs(times[-1] - (FRAMES - 1) / 25) > 0.5:
        fail("the frames' times are not the clip's: %s ... %s" % (times[:3], times[-3:]))
    # Played at the clip's rate: not faster than its 3 s.
    if took < (FRAMES - 1) / 25:
        fail("--realtime took %.2f s for a %.2f s clip" % (took, FRAMES / 25))
    rows = csv_rows(out_csv)
    if len(rows) != frames:
        fail("the CSV has %d rows, live says %d frames" % (len(rows), frames))
    print("live --realtime --vmc: oscdump received %d frames of 63 messages (%d dropped) in "
          "%.2f s; %s" % (frames, dropped, took, line))
    vmc_line = [l for l in run.stderr.splitlines() if l.startswith("VMC: ")]
    if len(vmc_line) != 1 or "not sent" in vmc_line[0]:
        fail("the VMC report: %r" % vmc_line)

    # Ctrl-C a second in: exit 0, the CSV whole, no temporary left.
    stopped_csv = os.path.join(tmp, "stopped.csv")
    stderr = interrupted([avpuppet, "live", "--input", clip, "--realtime", "--model", model,
                          "--csv", stopped_csv], tmp, "stopped.partial-", 0.5, "live --csv")
    rows = csv_rows(stopped_csv)
    frames, _, line = summary_of(stderr)
    if not len(rows) == frames < FRAMES or "stopped" not in line:
        fail("after Ctrl-C: %d rows, %s" % (len(rows), line))
    if [f for f in os.listdir(tmp) if "partial" in f]:
        fail("a temporary file was left: %s" % os.listdir(tmp))
    print("Ctrl-C: %d whole rows; %s" % (len(rows), line))

    # The avatar live draws is posed as puppet poses it: with a recording (the ICT face, its
    # landmark retargeting), live's CSV and puppet's --arkit-csv hold the same states.
    live_states = os.path.join(tmp, "live-states.csv")
    puppet_states = os.path.join(tmp, "puppet-states.csv")
    subprocess.run([avpuppet, "live", "--input", clip, "--model", model, "--record",
                    os.path.join(tmp, "live.mp4"), "--csv", live_states, "-q"], check=True,
                   timeout=120)
    subprocess.run([avpuppet, "puppet", clip, "--model", model, "-o",
                    os.path.join(tmp, "puppet.mp4"), "--arkit-csv", puppet_states, "-q"],
                   check=True, timeout=120)
    a, b = csv_rows(live_states), csv_rows(puppet_states)
    if len(a) != FRAMES or len(b) != FRAMES:
        fail("live wrote %d rows, puppet %d" % (len(a), len(b)))
    worst = max(abs(float(x) - float(y)) for ra, rb in zip(a, b) for x, y in zip(ra[2:], rb[2:]))
    if worst > 1e-3:
        fail("live's states differ from puppet's by up to %g" % worst)
    print("live --record and puppet: the same face states, largest difference %g" % worst)

    # Nobody listening: it keeps going, one line at the end.
    quiet = subprocess.run([avpuppet, "live", "--input", clip, "--model", model, "--vmc",
                            "127.0.0.1:%d" % free_udp_port(), "-q"], capture_output=True, text=True,
                           timeout=120)
    lines = quiet.stderr.strip().splitlines()
    if quiet.returncode != 0 or len(lines) != 1 or not lines[0].startswith("VMC: "):
        fail("to a port nobody listens on: exit %d, stderr %r" % (quiet.returncode, quiet.stderr))
    print("nobody listening: " + lines[0])

    # --osc: the plain scheme, every frame (not --realtime: none dropped), 56 messages each.
    with Oscdump() as dump:
        plain = subprocess.run([avpuppet, "live", "--input", clip, "--model", model, "--osc",
                                "127.0.0.1:%d" % dump.port, "-q"], capture_output=True,
                               text=True, timeout=120)
    if plain.returncode != 0:
        fail("live --osc exited %d: %s" % (plain.returncode, plain.stderr))
    received = vmc_frames(dump.lines, last="/avp/time")
    if len(received) != FRAMES or any(len(m) != 56 for m in received):
        fail("--osc: %d frames, sizes %s" % (len(received), sorted({len(m) for m in received})))
    jaw = [next(v[1] for a, t, v in m if a == "/avp/blend" and v[0] == "jawOpen") for m in received]
    head = received[0][52]
    if head[:2] != ("/avp/head", "ffffff") or max(jaw) <= 0.1:
        fail("--osc: head %r, jawOpen up to %r" % (head, max(jaw)))
    print("live --osc: %d frames of 56 messages, jawOpen up to %.2f" % (len(received), max(jaw)))

    # Bad input: one line, non-zero, no file.
    bad = subprocess.run([avpuppet, "live", "--input", os.path.join(tmp, "nope.mp4"), "--model",
                          model, "--csv", os.path.join(tmp, "bad.csv")], capture_output=True,
                         text=True, timeout=60)
    if bad.returncode == 0 or len(bad.stderr.strip().splitlines()) != 1 or os.path.exists(
            os.path.join(tmp, "bad.csv")):
        fail("a missing input: exit %d, stderr %r" % (bad.returncode, bad.stderr))
    print("a missing input: " + bad.stderr.strip())


if __name__ == "__main__":
    main()
