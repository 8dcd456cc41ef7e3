"""Shared pieces of the fault-injection and security tests (tests/faults, tests/security).

The device side is the real `emalive fake-device --pty` (a simulated AG500 session over the
device link). Between it and `emalive serve` sits a Relay: it reads link frames from the fake
device's PTY, knows every frame the device sent (sequence number and amplitude bytes), and
forwards them to a second PTY that serve opens through a symlink, so a test can pause the link,
corrupt frames, or "unplug" the device (close the PTY) and plug a new one in at the same path.
Needs /usr/bin/python3 with python3-websockets (scripts/setup.sh).
"""
import asyncio
import json
import os
import pty
import select
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import tty
import urllib.request
import zlib

SYNC = b"\xA5\x5A\xC3\x3C"
FRAME = 316          # docs/device-link.md
SAMPLE = 288         # one AG500 .amp sample: 72 float32


def skip(why):
    print("SKIP: " + why)
    sys.exit(77)


def need_websockets():
    try:
        import websockets  # noqa: F401
    except ImportError:
        skip("python3-websockets is not installed (scripts/setup.sh installs it)")


class Table:
    """Rows for build/reliability/{faults,security}.tsv (EMALIVE_RELIABILITY_DIR; unset: none)."""

    def __init__(self, name):
        self.path = None
        d = os.environ.get("EMALIVE_RELIABILITY_DIR")
        if d:
            os.makedirs(d, exist_ok=True)
            self.path = os.path.join(d, name)

    def row(self, check, tried, held, figures=""):
        line = "\t".join(str(x).replace("\t", " ").replace("\n", " ") for x in
                         (check, tried, "yes" if held else "no", figures))
        print("ROW " + line)
        if self.path:
            with open(self.path, "a") as f:
                f.write(line + "\n")


class Checks:
    """Collects named checks; each becomes a table row; fail() at the end if any did not hold."""

    def __init__(self, table, check):
        self.table, self.check, self.failed = table, check, []

    def expect(self, cond, tried, figures=""):
        figures = str(figures)
        self.table.row(self.check, tried, bool(cond), figures)
        if not cond:
            self.failed.append(tried + " (" + figures + ")")
        return bool(cond)

    def finish(self):
        if self.failed:
            print("FAILED:\n  " + "\n  ".join(self.failed))
            sys.exit(1)
        print("ok")


class Pty:
    """A PTY pair in raw mode; the slave path is published through a symlink (the "port")."""

    def __init__(self, link):
        self.master, self.slave = pty.openpty()
        tty.setraw(self.slave)
        os.set_blocking(self.master, False)
        name = os.ttyname(self.slave)
        tmp = link + ".new"
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(name, tmp)
        os.rename(tmp, link)  # atomic replacement, as a USB-serial adapter reappearing

    def close(self):
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass

    def write(self, data):
        """Writes all of data, waiting up to 1 s for room; returns False if it could not."""
        view = memoryview(data)
        deadline = time.monotonic() + 1.0
        while view:
            try:
                n = os.write(self.master, view)
                view = view[n:]
            except BlockingIOError:
                if time.monotonic() > deadline:
                    return False
                select.select([], [self.master], [], 0.05)
            except OSError:
                return False
        return True


class Relay(threading.Thread):
    """Fake device PTY -> (fault) -> serve's PTY. Modes: forward, hold (buffer, the link stalls),
    unplugged (the PTY is gone; frames the device sends meanwhile are lost)."""

    def __init__(self, device_fd, link):
        super().__init__(daemon=True)
        self.fd, self.link = device_fd, link
        self.out = Pty(link)
        self.lock = threading.Lock()
        self.buf = b""
        self.mode = "forward"
        self.held = []
        self.sent = {}            # seq -> amplitude bytes, every frame the device sent
        self.order = []           # seqs in the order the device sent them
        self.forwarded = []       # seqs written intact to serve's PTY
        self.corrupted = []       # seqs written corrupted
        self.lost = []            # seqs the device sent while unplugged / not writable
        self.in_pty_at_unplug = []  # forwarded seqs that may still have been in the PTY at an unplug
        self.garbage_runs = 0
        self.damaged_upstream = 0  # frames that arrived broken from the fake device
        self.transform = None     # f(seq, frame_bytes) -> (bytes, corrupted: bool)
        self.stopped = False

    # -- control (main thread) --
    def hold(self):
        with self.lock:
            self.mode = "hold"

    def release(self):
        with self.lock:
            held, self.held = self.held, []
            self.mode = "forward"
            for seq, data in held:
                self._write(seq, data)

    def unplug(self):
        with self.lock:
            self.mode = "unplugged"
            # The port vanishes (as /dev/ttyUSB0 does): the link goes first, so serve cannot
            # reopen the closed PTY's number, which another PTY on the machine may reuse.
            os.unlink(self.link)
            # What serve had not read yet goes with the port. A PTY holds a few KB: at most the
            # last 16 frames (300 bytes each); which of them is not observable from here.
            self.in_pty_at_unplug += self.forwarded[-16:]
            self.out.close()

    def plug(self):
        with self.lock:
            self.out = Pty(self.link)
            self.mode = "forward"

    def stop(self):
        self.stopped = True

    def counts(self):
        with self.lock:
            return len(self.order), len(self.forwarded), len(self.corrupted), len(self.lost)

    # -- thread --
    def _write(self, seq, data):
        corrupted = False
        if self.transform:
            data, corrupted = self.transform(seq, data)
        if self.out.write(data):
            (self.corrupted if corrupted else self.forwarded).append(seq)
        else:
            self.lost.append(seq)

    def run(self):
        while not self.stopped:
            r, _, _ = select.select([self.fd], [], [], 0.05)
            if not r:
                continue
            try:
                chunk = os.read(self.fd, 65536)
            except OSError:
                break
            if not chunk:
                break
            self.buf += chunk
            while True:
                at = self.buf.find(SYNC)
                if at < 0:
                    self.buf = self.buf[-3:]
                    break
                if len(self.buf) - at < FRAME:
                    self.buf = self.buf[at:]
                    break
                frame = self.buf[at:at + FRAME]
                if zlib.crc32(frame[4:312]) != struct.unpack_from("<I", frame, 312)[0]:
                    # Damaged before the relay (the fake device lost bytes on a full PTY when
                    # the machine is loaded): not a frame the device sent. Resync past this sync.
                    self.damaged_upstream += 1
                    self.buf = self.buf[at + 1:]
                    continue
                self.buf = self.buf[at + FRAME:]
                seq = struct.unpack_from("<I", frame, 8)[0]
                with self.lock:
                    self.sent[seq] = frame[24:312]
                    self.order.append(seq)
                    if self.mode == "forward":
                        self._write(seq, frame)
                    elif self.mode == "hold":
                        self.held.append((seq, frame))
                    else:
                        self.lost.append(seq)


class Process:
    """A child with stdout+stderr captured through a pipe (so RLIMIT_FSIZE never hits the log)."""

    def __init__(self, args, preexec=None):
        self.args = args
        self.p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  preexec_fn=preexec)
        self.lines = []
        self.t = threading.Thread(target=self._read, daemon=True)
        self.t.start()

    def _read(self):
        for line in self.p.stdout:
            self.lines.append(line.decode("utf-8", "replace").rstrip("\n"))

    def log(self):
        return "\n".join(self.lines)

    def wait_line(self, pred, timeout=15):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for line in list(self.lines):
                v = pred(line)
                if v:
                    return v
            if self.p.poll() is not None and not self.t.is_alive():
                break
            time.sleep(0.05)
        return None

    def terminate(self, sig=signal.SIGTERM, timeout=15):
        if self.p.poll() is None:
            self.p.send_signal(sig)
        try:
            rc = self.p.wait(timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            rc = self.p.wait()
        self.t.join(5)  # the whole log
        return rc


class Serve(Process):
    """`emalive serve --config FILE` on a free port; .port once listening."""

    def __init__(self, emalive, work, config, extra=(), preexec=None):
        self.config_path = os.path.join(work, "serve-%d.json" % int(time.monotonic() * 1e6))
        config.setdefault("http", {}).setdefault("port", 0)
        with open(self.config_path, "w") as f:
            json.dump(config, f)
        super().__init__([emalive, "serve", "--config", self.config_path] + list(extra), preexec)
        import re
        port = self.wait_line(lambda l: (re.search(r"listening on http://[^ ]*:(\d+)/", l) or [None, None])[1])
        if not port:
            self.terminate()
            raise SystemExit("serve did not start:\n" + self.log())
        self.port = int(port)
        self.base = "http://127.0.0.1:%d" % self.port
        self.ws_url = "ws://127.0.0.1:%d/" % self.port

    def metrics(self, token=None):
        url = self.base + "/metrics" + ("?token=" + token if token else "")
        text = urllib.request.urlopen(url, timeout=5).read().decode()
        out = {}
        for line in text.splitlines():
            if line and not line.startswith("#"):
                name, _, value = line.rpartition(" ")
                try:
                    out[name] = float(value)
                except ValueError:
                    pass
        return out


class FakeDevice:
    """`emalive fake-device --pty`; the test reads its PTY (raw) through .fd."""

    def __init__(self, emalive, source="synth:seed=5&noise=0.0004"):
        self.proc = Process([emalive, "fake-device", "--pty", "--source", source, "--linger-ms", "0"])
        path = self.proc.wait_line(lambda l: l if l.startswith("/dev/pts/") else None)
        if not path:
            raise SystemExit("fake-device gave no PTY:\n" + self.proc.log())
        self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
        tty.setraw(self.fd)

    def stop(self):
        self.proc.terminate()
        try:
            os.close(self.fd)
        except OSError:
            pass


class Watcher:
    """A WebSocket client subscribed to json coils + status, run in its own thread: records
    every coil seq, every status, and whether/how the connection closed."""

    def __init__(self, url, streams=("coils", "status")):
        self.url, self.streams = url, list(streams)
        self.seqs, self.statuses, self.states = [], [], []
        self.closed = None
        self.connected = threading.Event()
        self.stop_flag = False
        self.t = threading.Thread(target=lambda: asyncio.run(self._run()), daemon=True)
        self.t.start()
        if not self.connected.wait(10):
            raise SystemExit("watcher could not connect to " + url)

    async def _run(self):
        import websockets
        try:
            async with websockets.connect(self.url, max_size=2**24, open_timeout=10) as ws:
                await ws.recv()  # hello
                await ws.send(json.dumps({"type": "subscribe", "streams": self.streams, "format": "json"}))
                self.connected.set()
                while not self.stop_flag:
                    try:
                        msg = await asyncio.wait_for(ws.recv(), 0.2)
                    except asyncio.TimeoutError:
                        continue
                    if isinstance(msg, bytes) or not msg.startswith("{"):
                        continue
                    m = json.loads(msg)
                    if m["type"] == "coils":
                        self.seqs.append(m["seq"])
                    elif m["type"] == "status":
                        self.statuses.append(m)
                        st = m["source"]["state"]
                        if not self.states or self.states[-1] != st:
                            self.states.append(st)
        except Exception as e:  # noqa: BLE001 - recorded, the test asserts on it
            self.closed = repr(e)
        self.connected.set()

    def finish(self):
        self.stop_flag = True
        self.t.join(5)
        return self.closed


def wait_until(pred, timeout=15, step=0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(step)
    return pred()


def read_recording(rec_dir):
    """(sidecar dict, list of (seq, sample bytes)) of the first sweep in rec_dir; the seq of each
    sample rebuilt from first_seq and the sidecar's gaps."""
    sides = sorted(f for f in os.listdir(rec_dir) if f.endswith(".json"))
    if not sides:
        raise SystemExit("no recording in " + rec_dir)
    side = json.load(open(os.path.join(rec_dir, sides[0])))
    data = open(os.path.join(rec_dir, side["amp_file"]), "rb").read()
    samples = [data[i:i + SAMPLE] for i in range(0, len(data) - len(data) % SAMPLE, SAMPLE)]
    gaps = {g["sample"]: g["next_seq"] for g in side.get("gaps", [])}
    out, seq = [], side.get("first_seq", 0)
    for i, s in enumerate(samples):
        if i in gaps:
            seq = gaps[i]
        out.append((seq, s))
        seq += 1
    return side, out, len(data)


def tmpdir():
    return tempfile.mkdtemp(prefix="emalive-faults-")
