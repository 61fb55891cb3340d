"""A real OSC receiver for the tests: liblo-tools' oscdump on a free UDP port, and its output
read back as (address, types, values) messages, split into VMC frames (each ends with
/VMC/Ext/T), and the data folder the live tests read. Imported by vmc_oscdump_test.py,
live_window_data_test.py and cli/cli_live_data_test.py."""
import os
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def data_dir():
    """The data folder with GRID's s1 ($AVP_DATA_DIR, else ../shared/data); without it the test
    skips (exit 77), or fails where AVP_REQUIRE_DATA=1."""
    data = os.environ.get("AVP_DATA_DIR") or os.path.join(os.environ.get("AVP_SOURCE_DIR", "."),
                                                           "..", "shared", "data")
    if not os.path.isdir(os.path.join(data, "grid", "s1")):
        if os.environ.get("AVP_REQUIRE_DATA") == "1":
            fail(data + "/grid/s1 not found, and AVP_REQUIRE_DATA=1 says the data must be there")
        print("skipping: %s/grid/s1 not found (set AVP_DATA_DIR)" % data)
        sys.exit(77)
    return data


def interrupted(command, folder, partial_prefix, after_s, what, env=None):
    """Runs `command`, waits until it has a temporary output (a file in `folder` starting with
    `partial_prefix`: the run is under way, and Ctrl-C is its to handle), then `after_s` more,
    sends SIGINT and returns its stderr, failing the test unless it exits 0."""
    process = subprocess.Popen(command, env=env, stderr=subprocess.PIPE, text=True)
    began = time.monotonic()
    while not [f for f in os.listdir(folder) if f.startswith(partial_prefix)]:
        if time.monotonic() - began > 60 or process.poll() is not None:
            fail(what + " never started writing")
        time.sleep(0.05)
    time.sleep(after_s)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    if process.returncode != 0:
        fail("%s after Ctrl-C exited %d: %s" % (what, process.returncode, stderr))
    return stderr


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Oscdump:
    """with Oscdump() as dump: ... send to dump.port ...; then dump.lines (after the block)."""

    def __enter__(self):
        if not shutil.which("oscdump"):
            fail("oscdump is missing (liblo-tools: run scripts/setup)")
        self.port = free_udp_port()
        self.out = tempfile.TemporaryFile(mode="w+")
        self.process = subprocess.Popen(["oscdump", "-L", str(self.port)], stdout=self.out,
                                        stderr=subprocess.PIPE, text=True)
        time.sleep(0.5)  # oscdump binds its port
        if self.process.poll() is not None:
            fail("oscdump did not start: " + self.process.stderr.read())
        return self

    def __exit__(self, *exc):
        # On a loaded machine oscdump may print well after the datagrams arrived: wait until its
        # output has not grown for half a second (at most 20 s).
        size, still_since, began = -1, time.monotonic(), time.monotonic()
        while time.monotonic() - still_since < 0.5 and time.monotonic() - began < 20:
            time.sleep(0.1)
            now = os.fstat(self.out.fileno()).st_size
            if now != size:
                size, still_since = now, time.monotonic()
        self.process.terminate()
        self.process.wait(timeout=10)
        self.out.seek(0)
        self.lines = [line for line in self.out.read().splitlines() if line.strip()]
        self.out.close()
        return False


def parse(line):
    """oscdump's line: TIMETAG ADDRESS TYPES ARGS..., strings quoted."""
    parts = shlex.split(line)
    address = parts[1]
    types = parts[2] if len(parts) > 2 else ""
    args = parts[3:]
    if len(args) != len(types):
        fail("cannot read oscdump's line: " + line)
    values = [a if t == "s" else int(a) if t == "i" else float(a) for t, a in zip(types, args)]
    return address, types, values


def vmc_frames(lines, last="/VMC/Ext/T"):
    """The messages of each frame: runs of messages up to and with `last` (/avp/time for the
    plain scheme)."""
    frames, current = [], []
    for line in lines:
        current.append(parse(line))
        if current[-1][0] == last:
            frames.append(current)
            current = []
    if current:
        fail("%d messages after the last %s" % (len(current), last))
    return frames
