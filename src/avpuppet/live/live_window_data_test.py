#!/usr/bin/env python3
"""avpuppet live with its window, on a GRID clip, in a virtual X server (Xvfb) the test starts
(issue 17): --window shows the moving ICT head while VMC goes to oscdump, with no --model (the
speaker's model is learnt as frames arrive and --save-model writes it); screenshots taken from
the X server's framebuffer while it plays are tracked by our own tracker, which must find a face
in each, with the mouth opening differently between them; --record keeps every frame of the
input, with its sound; Ctrl-C completes the recording; no display is one line while the other
outputs go on; a face that leaves the picture is held, eased to the neutral face, and followed
again when it comes back.

Usage: live_window_data_test.py AVPUPPET
"""
import atexit
import csv
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from oscdump import Oscdump, data_dir, fail, interrupted, vmc_frames  # noqa: E402

FRAMES = 75  # bbaf2n: 3 s at 25 fps


class Xvfb:
    """A virtual X server whose screen is a file (-fbdir): screenshots without any X client."""

    def __init__(self, folder):
        if not shutil.which("Xvfb"):
            fail("Xvfb is missing (xvfb: run scripts/setup)")
        self.folder = folder
        read, write = os.pipe()
        self.process = subprocess.Popen(
            ["Xvfb", "-displayfd", str(write), "-screen", "0", "1280x720x24", "-fbdir", folder,
             "-nolisten", "tcp"], pass_fds=(write,), stderr=subprocess.DEVNULL)
        os.close(write)
        number = b""
        while not number.endswith(b"\n"):
            chunk = os.read(read, 16)
            if not chunk:
                fail("Xvfb did not start")
            number += chunk
        os.close(read)
        self.display = ":" + number.decode().strip()
        atexit.register(self.stop)

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            self.process.wait(timeout=10)

    def screenshot(self):
        """The screen as (width, height, RGB bytes), from the XWD file Xvfb keeps."""
        data = open(os.path.join(self.folder, "Xvfb_screen0"), "rb").read()
        header = struct.unpack(">25I", data[:100])
        size, width, height, line, colours = header[0], header[4], header[5], header[12], header[19]
        if header[11] != 32:
            fail("Xvfb's screen is not 32 bits per pixel")
        offset = size + colours * 12
        rgb = bytearray(width * height * 3)
        for y in range(height):
            row = data[offset + y * line: offset + y * line + width * 4]
            out = y * width * 3
            rgb[out + 0: out + width * 3: 3] = row[2::4]
            rgb[out + 1: out + width * 3: 3] = row[1::4]
            rgb[out + 2: out + width * 3: 3] = row[0::4]
        return width, height, bytes(rgb)


def lit_box(shot):
    """The bounding box of the pixels that are not black (the window on the black root)."""
    width, height, rgb = shot
    xs, ys = [], []
    for y in range(0, height, 4):
        for x in range(0, width, 4):
            i = (y * width + x) * 3
            if rgb[i] or rgb[i + 1] or rgb[i + 2]:
                xs.append(x)
                ys.append(y)
    return (min(xs), min(ys), max(xs), max(ys)) if xs else None


def save_png(shot, path):
    width, height, rgb = shot
    ppm = path + ".ppm"
    with open(ppm, "wb") as f:
        f.write(b"P6 %d %d 255\n" % (width, height) + rgb)
    subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-i", ppm, path], check=True)
    os.remove(ppm)


def probe(path, what):
    run = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-show_entries",
                          "stream=codec_type,nb_read_frames", "-of", "json", path],
                         capture_output=True, text=True)
    if run.returncode != 0:
        fail("%s: ffprobe cannot read it: %s" % (what, run.stderr.strip()))
    streams = json.loads(run.stdout)["streams"]
    video = [s for s in streams if s["codec_type"] == "video"]
    return int(video[0]["nb_read_frames"]), any(s["codec_type"] == "audio" for s in streams)


def llf_rows(path):
    rows = list(csv.reader(open(path)))
    return rows[0], rows[1:]


def main():
    avpuppet = sys.argv[1]
    data = data_dir()
    clip = os.path.join(data, "grid", "s1", "bbaf2n.mpg")
    tmp = tempfile.mkdtemp()
    atexit.register(shutil.rmtree, tmp, True)
    xvfb = Xvfb(tmp)
    env = dict(os.environ, DISPLAY=xvfb.display, AVP_DATA_DIR=data)

    # The done-when run: a window, VMC to oscdump, a recording, the model learnt on the way.
    record = os.path.join(tmp, "live.mp4")
    model = os.path.join(tmp, "learnt.json")
    shots = os.path.join(tmp, "shots")
    os.mkdir(shots)
    with Oscdump() as dump:
        live = subprocess.Popen([avpuppet, "live", "--input", clip, "--realtime", "--window",
                                 "--vmc", "127.0.0.1:%d" % dump.port, "--record", record,
                                 "--save-model", model], env=env, stderr=subprocess.PIPE,
                                text=True)
        began, box = time.monotonic(), None
        while box is None:  # the window's first picture
            if time.monotonic() - began > 60 or live.poll() is not None:
                fail("no window appeared: %s" % (live.stderr.read() if live.poll() else ""))
            time.sleep(0.05)
            box = lit_box(xvfb.screenshot())
        taken = []
        for k in range(4):
            time.sleep(0.45)
            taken.append(xvfb.screenshot())
        _, stderr = live.communicate(timeout=120)
    if live.returncode != 0:
        fail("live exited %d: %s" % (live.returncode, stderr))
    print("window at %s; %s" % (box, " | ".join(stderr.strip().splitlines())))
    x0, y0, x1, y1 = box
    if not (600 <= x1 - x0 + 4 <= 680 and 440 <= y1 - y0 + 4 <= 520):
        fail("the window is %dx%d, not the 640x480 asked for" % (x1 - x0 + 4, y1 - y0 + 4))
    for k, shot in enumerate(taken):
        save_png(shot, os.path.join(shots, "shot%d.png" % k))
    keep = os.environ.get("AVP_KEEP_SCREENSHOTS")
    if keep:
        shutil.copytree(shots, keep, dirs_exist_ok=True)

    # Our tracker on the screenshots: a face in each, the mouth not still.
    tracked = os.path.join(tmp, "shots.csv")
    subprocess.run([avpuppet, "track", shots, "-o", tracked, "-q"], check=True, env=env)
    rows = list(csv.DictReader(open(tracked)))
    if len(rows) != len(taken) or not all(r["success"] == "1" for r in rows):
        fail("the tracker did not find the avatar's face in every screenshot: %s" %
             [r["success"] for r in rows])
    openings = [float(r["y_66"]) - float(r["y_62"]) for r in rows]
    if max(openings) - min(openings) < 2.0:
        fail("the avatar's mouth did not move between screenshots: %s" % openings)
    print("tracked in the screenshots: inner-lip opening %s px" %
          ", ".join("%.1f" % o for o in openings))

    frames = [l for l in stderr.splitlines() if l.startswith("live ")][-1]
    sent = int(frames.split()[2])
    received = vmc_frames(dump.lines)
    if len(received) != sent or any(len(m) != 63 for m in received):
        fail("oscdump got %d frames for %d sent" % (len(received), sent))
    count, audio = probe(record, "--record")
    if count != FRAMES or not audio:
        fail("--record: %d frames (the clip has %d), audio %s" % (count, FRAMES, audio))
    fitted = subprocess.run([avpuppet, "params", clip, "--model", model, "-o",
                             os.path.join(tmp, "p.csv"), "-q"], capture_output=True, text=True)
    if fitted.returncode != 0:
        fail("the model --save-model wrote does not fit the clip: %s" % fitted.stderr)
    print("oscdump: %d frames; --record: %d frames with sound; --save-model: a model params uses"
          % (len(received), count))

    # Ctrl-C mid-way: the recording is complete up to it, nothing partial is left.
    stopped = os.path.join(tmp, "stopped.mp4")
    interrupted([avpuppet, "live", "--input", clip, "--realtime", "--record", stopped,
                 "--side-by-side"], tmp, "stopped.partial-", 1.5, "live --record", env)
    count, _ = probe(stopped, "the recording stopped by Ctrl-C")
    if not 5 <= count < FRAMES:
        fail("the recording stopped by Ctrl-C has %d frames" % count)
    if [f for f in os.listdir(tmp) if "partial" in f]:
        fail("a temporary file was left: %s" % os.listdir(tmp))
    print("Ctrl-C: a whole recording of %d frames" % count)

    # No display: one line, and the CSV is still written.
    headless = dict(env)
    headless.pop("DISPLAY")
    headless.pop("WAYLAND_DISPLAY", None)
    out_csv = os.path.join(tmp, "headless.csv")
    run = subprocess.run([avpuppet, "live", "--input", clip, "--window", "--csv", out_csv],
                         env=headless, capture_output=True, text=True, timeout=120)
    said = [l for l in run.stderr.splitlines() if "window" in l]
    if run.returncode != 0 or len(said) != 1 or "the other outputs go on" not in said[0]:
        fail("no display: exit %d, %r" % (run.returncode, run.stderr))
    _, rows = llf_rows(out_csv)
    if len(rows) != FRAMES:
        fail("no display: the CSV has %d rows" % len(rows))
    print("no display: " + said[0])
    alone = subprocess.run([avpuppet, "live", "--input", clip, "--window"], env=headless,
                           capture_output=True, text=True, timeout=120)
    lines = alone.stderr.strip().splitlines()
    if alone.returncode == 0 or len(lines) != 1 or "no other output" not in lines[0]:
        fail("no display and only --window: exit %d, %r" % (alone.returncode, alone.stderr))
    print("no display, only --window: " + lines[0])

    # The face leaves the picture for 1.6 s (frames 25-64 black): held 0.5 s, then eased to the
    # neutral face, which it reaches; then followed again.
    away = os.path.join(tmp, "away.mp4")
    subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-i", clip, "-vf",
                    "drawbox=enable='between(n,25,64)':x=0:y=0:w=iw:h=ih:color=black:t=fill",
                    "-an", "-c:v", "libx264", "-crf", "18", away], check=True)
    away_csv = os.path.join(tmp, "away.csv")
    run = subprocess.run([avpuppet, "live", "--input", away, "--csv", away_csv, "-q"],
                         env=env, capture_output=True, text=True, timeout=120)
    if run.returncode != 0:
        fail("live on the clip the face leaves: %s" % run.stderr)
    header, rows = llf_rows(away_csv)
    values = [[float(v) for v in r[2:]] for r in rows]
    jaw = header.index("JawOpen") - 2
    if values[24] == [0.0] * len(values[24]):
        fail("the face was neutral before it left")
    for f in range(25, 38):  # held: 0.5 s
        if values[f] != values[24]:
            fail("frame %d, 0.5 s after the face left, is not the last face held" % f)
    for f in range(38, 63):
        if abs(values[f][jaw]) > abs(values[f - 1][jaw]) + 1e-9:
            fail("frame %d: the jaw does not ease towards neutral" % f)
    if any(abs(v) > 1e-9 for v in values[64]):
        fail("1.6 s after the face left the avatar is not neutral: %s" % values[64][:8])
    back = [any(abs(v) > 1e-6 for v in values[f]) for f in range(65, FRAMES)]
    if not any(back[:10]):
        fail("the face came back at frame 65 but the avatar stayed neutral")
    print("face away for frames 25-64: held to frame 37, neutral by 64, followed again from %d"
          % (65 + back.index(True)))
    # bench live, briefly: a row per avatar, every frame accounted for.
    run = subprocess.run([avpuppet, "bench", "live", clip, "--seconds", "5"], env=env,
                         capture_output=True, text=True, timeout=300)
    if run.returncode != 0:
        fail("bench live exited %d: %s" % (run.returncode, run.stderr))
    rows = [l.split() for l in run.stdout.splitlines()
            if l.startswith("built-in head") or l.startswith("ict-face")]
    if len(rows) != 2:
        fail("bench live: not a row per avatar: %s" % run.stdout)
    for r in rows:
        frames, dropped, sent = int(r[-9]), int(r[-8]), int(r[-6])
        if frames != 125 or sent + dropped != frames:
            fail("bench live: %d frames, %d sent, %d dropped" % (frames, sent, dropped))
    print(run.stdout.strip())
    print("OK")


if __name__ == "__main__":
    main()
