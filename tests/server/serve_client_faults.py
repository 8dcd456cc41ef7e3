#!/usr/bin/python3
"""Faulty clients and a stalling device against a live `emalive serve` (issue 6, "Faults").

    /usr/bin/python3 serve_client_faults.py EMALIVE [--seconds 12]

The device is `emalive fake-device --pty` (the simulated device replaying the built-in session
over the device link) and stalls for 400 ms every 3 s. `serve` reads it from the PTY and records.
While one well-behaved monitor client takes the binary coil stream at the full 200 Hz, the others
misbehave at the same time:
  - a client that subscribes to everything and never reads (a tiny receive buffer);
  - clients that disconnect in the middle of a WebSocket frame they are sending (TCP reset);
  - 100 clients connecting, subscribing and leaving, over and over;
  - garbage: non-JSON text, unknown types, a binary message, an oversized message.
Checked: the monitor gets every sequence number in order with nothing skipped, its rate outside
the stalls is the device rate, the never-reading client is closed as a slow consumer (4000),
the garbage gets protocol errors or the documented close codes, serve stays healthy, exits 0 on
SIGTERM, and the recording holds every frame the device sent (no gaps, sidecar complete).
Exit 0 on success, 1 on a failed check, 77 when python3-websockets is missing.
"""
import argparse
import asyncio
import base64
import glob
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

try:
    import websockets
except ImportError:
    print("python3-websockets is not installed (scripts/setup.sh installs it); skipping")
    sys.exit(77)

RATE_HZ = 200.0
STALL_MS, STALL_EVERY_S = 400, 3
failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


def wait_for(pattern, path, timeout_s=15):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        try:
            m = re.search(pattern, open(path).read())
            if m:
                return m.group(1)
        except FileNotFoundError:
            pass
        time.sleep(0.05)
    raise SystemExit("timed out waiting for %r in %s:\n%s" % (pattern, path, open(path).read()))


# ---- raw WebSocket for the clients the websockets library would not let misbehave -------------

def raw_handshake(port, rcvbuf=None):
    s = socket.socket()
    if rcvbuf:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    s.connect(("127.0.0.1", port))
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall(("GET / HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
               "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\n\r\n" % (port, key)).encode())
    reply = b""
    while b"\r\n\r\n" not in reply:
        chunk = s.recv(1)
        if not chunk:
            raise RuntimeError("handshake: connection closed")
        reply += chunk
    if b" 101 " not in reply.split(b"\r\n")[0]:
        raise RuntimeError("handshake refused: %r" % reply[:80])
    return s


def masked_frame(payload, opcode=0x1):
    mask = os.urandom(4)
    n = len(payload)
    if n < 126:
        head = struct.pack("!BB", 0x80 | opcode, 0x80 | n)
    elif n < 65536:
        head = struct.pack("!BBH", 0x80 | opcode, 0x80 | 126, n)
    else:
        head = struct.pack("!BBQ", 0x80 | opcode, 0x80 | 127, n)
    return head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload))


def never_reader(port):
    """Subscribes to every stream at the full rate, float32 mesh, and never reads again."""
    s = raw_handshake(port, rcvbuf=4096)
    sub = {"type": "subscribe", "streams": ["coils", "bvh", "mesh", "status"], "format": "json"}
    s.sendall(masked_frame(json.dumps(sub).encode()))
    return s


def reset(s):
    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    s.close()


def disconnect_mid_frame(port):
    """Sends the header and half the payload of a subscribe message, then resets the connection."""
    s = raw_handshake(port)
    frame = masked_frame(json.dumps({"type": "subscribe", "streams": ["coils", "mesh"]}).encode())
    s.sendall(frame[: len(frame) // 2])
    time.sleep(0.02)
    reset(s)


def reset_while_streaming(port):
    """Subscribes to the binary coils at the full rate (a write every 5 ms, light enough not to
    load a sanitizer build), takes about 20 frames, then resets the connection while the server
    keeps writing to it (what made WebSocket++ log a '[fatal] handle_write_frame error' line per
    reset)."""
    s = raw_handshake(port)
    s.sendall(masked_frame(json.dumps({"type": "subscribe", "streams": ["coils"], "format": "binary"}).encode()))
    s.settimeout(2)
    got = 0
    try:
        while got < 9000:
            b = s.recv(4096)
            if not b:
                break
            got += len(b)
    except socket.timeout:
        pass
    reset(s)


def closed_by_server(s, timeout_s):
    """Drains s; True when the server closed the connection within timeout_s."""
    s.settimeout(timeout_s)
    deadline = time.time() + timeout_s
    try:
        while time.time() < deadline:
            if not s.recv(1 << 16):
                return True
    except ConnectionResetError:
        return True
    except socket.timeout:
        pass
    return False


# ---- websockets-library actors ------------------------------------------------------------------

# The binary frame header (docs/protocol.md): kind, version, flags, count, seq, t_device, ...
HEADER = struct.Struct("<BBHIQdddd")


async def monitor(url, seconds, result):
    """The well-behaved client: binary coils at the full rate; records seq and arrival times.

    Binary (436 bytes a frame) so that the backlog a stalled device delivers at once (80 frames
    after a 400 ms stall) fits the server's per-client buffer (64 KiB) even when this Python
    client is scheduled late on a busy machine."""
    async with websockets.connect(url, max_size=2 ** 24) as ws:
        hello = json.loads(await ws.recv())
        result["hello"] = hello
        await ws.send(json.dumps({"type": "subscribe", "streams": ["coils", "status", "palate"], "format": "binary"}))
        seqs, arrivals, skipped, palates = [], [], [], []
        end = time.time() + seconds
        while time.time() < end:
            raw = await asyncio.wait_for(ws.recv(), 5)
            if isinstance(raw, bytes):
                kind, _, _, _, seq, t_dev = HEADER.unpack_from(raw)[:6]
                if kind != 1:
                    continue
                if not seqs:
                    result["t_first"] = t_dev
                result["t_last"] = t_dev
                seqs.append(seq)
                arrivals.append(time.monotonic())
                continue
            msg = json.loads(raw)
            if msg["type"] == "status" and "client" in msg:
                skipped.append(msg["client"].get("skipped", 0))
            elif msg["type"] == "palate":
                palates.append(msg)
        result.update(seqs=seqs, arrivals=arrivals, skipped=skipped, palates=palates)


async def churn(url, rounds, clients, result):
    ok = 0
    for _ in range(rounds):
        async def one():
            # max_queue=None: the library keeps reading after the first frame, so that its
            # close handshake is not stuck behind a full message queue (it would wait out
            # close_timeout, 10 s, for each of the 100 clients).
            async with websockets.connect(url, open_timeout=10, max_queue=None) as ws:
                hello = json.loads(await ws.recv())
                await ws.send(json.dumps({"type": "subscribe", "streams": ["coils", "mesh"], "format": "binary"}))
                await asyncio.wait_for(ws.recv(), 5)
                return hello["type"] == "hello"
        done = await asyncio.gather(*[one() for _ in range(clients)], return_exceptions=True)
        ok += sum(1 for d in done if d is True)
        result.setdefault("errors", []).extend(repr(d) for d in done if d is not True)
    result["ok"] = ok


async def garbage(url, result):
    """Each bad message on its own connection; collects what the server answered."""
    answers = {}
    cases = {
        "not_json": "this is not json {",
        "unknown_type": json.dumps({"type": "launch_rockets"}),
        "no_type": json.dumps({"streams": ["coils"]}),
        "bad_stream": json.dumps({"type": "subscribe", "streams": ["everything"]}),
        "binary": b"\x00\x01\x02\x03",
        "oversized": json.dumps({"type": "ping", "pad": "x" * 100000}),
    }
    for name, payload in cases.items():
        try:
            async with websockets.connect(url, max_size=2 ** 24) as ws:
                await ws.recv()  # hello
                await ws.send(payload)
                try:
                    while True:
                        reply = json.loads(await asyncio.wait_for(ws.recv(), 3))
                        if reply["type"] == "error":
                            answers[name] = "error:" + reply.get("code", "?")
                            break
                except websockets.ConnectionClosed as e:
                    answers[name] = "close:%d" % e.code
        except websockets.ConnectionClosed as e:
            answers[name] = "close:%d" % e.code
    result["answers"] = answers


async def run_clients(port, seconds):
    url = "ws://127.0.0.1:%d/" % port
    mon, ch, gb = {}, {}, {}
    loop = asyncio.get_running_loop()
    slow = await loop.run_in_executor(None, never_reader, port)
    tasks = [asyncio.create_task(monitor(url, seconds, mon))]
    await asyncio.sleep(1.0)
    tasks.append(asyncio.create_task(churn(url, 4, 100, ch)))
    tasks.append(asyncio.create_task(garbage(url, gb)))
    for _ in range(20):
        await loop.run_in_executor(None, disconnect_mid_frame, port)
        await loop.run_in_executor(None, reset_while_streaming, port)
        await asyncio.sleep(0.1)
    await asyncio.gather(*tasks)
    slow_closed = await loop.run_in_executor(None, closed_by_server, slow, 5.0)
    return mon, ch, gb, slow_closed


def http_status(port, path):
    """The HTTP status code of GET path (the standard library only: no curl on a fresh machine)."""
    import urllib.error
    import urllib.request
    try:
        return urllib.request.urlopen("http://127.0.0.1:%d%s" % (port, path), timeout=5).status
    except urllib.error.HTTPError as e:
        return e.code


def metric(port, name):
    import urllib.request
    text = urllib.request.urlopen("http://127.0.0.1:%d/metrics" % port, timeout=5).read().decode()
    total = 0.0
    for line in text.splitlines():
        if line.startswith(name) and not line.startswith("#"):
            total += float(line.split()[-1])
    return total


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("emalive")
    ap.add_argument("--seconds", type=float, default=12.0)
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="emalive-faults-")
    config = os.path.join(work, "serve.json")
    # A slow consumer is closed after 2 s above the limit (default 5 s) to keep the test short.
    json.dump({"limits": {"slow_client_close_s": 2.0}}, open(config, "w"))
    dev = subprocess.Popen([a.emalive, "fake-device", "--pty", "--source", "replay:builtin?loop=1",
                            "--stall-ms", str(STALL_MS), "--stall-every", str(STALL_EVERY_S)],
                           stdout=open(os.path.join(work, "dev.out"), "w"),
                           stderr=open(os.path.join(work, "dev.err"), "w"))
    srv = None
    try:
        pty = wait_for(r"(/dev/pts/\d+)", os.path.join(work, "dev.out"))
        log = os.path.join(work, "serve.log")
        srv = subprocess.Popen([a.emalive, "serve", "--config", config, "--source", "serial:" + pty, "--port", "0",
                                "--record", os.path.join(work, "rec")],
                               stdout=open(log, "w"), stderr=subprocess.STDOUT)
        port = int(wait_for(r"listening on http://127\.0\.0\.1:(\d+)/", log))
        mon, ch, gb, slow_closed = asyncio.run(run_clients(port, a.seconds))

        seqs = mon.get("seqs", [])
        missing = [(s, b) for s, b in zip(seqs, seqs[1:]) if b != s + 1]
        drops = metric(port, "emalive_queue_drops_total")
        span_s = (mon["t_last"] - mon["t_first"]) if len(seqs) > 1 else 0
        # Under a sanitizer (EMALIVE_UNDER_SANITIZER, set by scripts/test.sh) the server runs 3-10x
        # slower and may fall behind a 200 Hz device on 2 shared cores: the processing queue then
        # (or the hub) drops frames by policy, counted. There the monitor must still get every frame
        # in order except counted drops, at the device's rate of sequence numbers; the recording (checked
        # below) must still hold every frame.
        sanitizer = bool(os.environ.get("EMALIVE_UNDER_SANITIZER"))
        if sanitizer:
            # Both places that drop by policy: the processing queue, and the hub's latest-frame
            # hand-over when its I/O thread falls behind.
            hub_drops = metric(port, "emalive_hub_drops_total")
            lost = sum(b - s - 1 for s, b in missing)
            # A monitor that falls behind a sanitized server also has frames skipped in its own
            # latest-frame slot, counted and reported to it in status (client.skipped).
            own_skipped = max(mon.get("skipped", [0]) or [0])
            check(len(seqs) > 0 and all(b > s for s, b in zip(seqs, seqs[1:])) and lost <= drops + hub_drops + own_skipped,
                  "monitor got %d frames in order; the %d it missed are counted drops (queue %d, hub %d, its own slot %d; under a sanitizer)"
                  % (len(seqs), lost, drops, hub_drops, own_skipped))
            rate = (seqs[-1] - seqs[0]) / span_s if span_s > 0 else 0
        else:
            check(len(seqs) > 0 and not missing,
                  "monitor got %d frames, every sequence number in order (%s..%s; breaks %s; queue drops %d)"
                  % (len(seqs), seqs[:1], seqs[-1:], missing[:5], drops))
            # Its rate: frames received per second of device time (200 Hz when nothing is lost; the
            # device's stalls delay frames, they do not remove them).
            rate = (len(seqs) - 1) / span_s if span_s > 0 else 0
        if not sanitizer:
            check(max(mon.get("skipped", [0]) or [0]) == 0, "monitor: server reports 0 frames skipped for it")
        check(abs(rate - RATE_HZ) < 0.01 * RATE_HZ,
              "monitor rate %.2f %s per device second (device %g Hz)"
              % (rate, "sequence numbers" if sanitizer else "frames", RATE_HZ))
        arr = mon.get("arrivals", [])
        stalls = sum(1 for s, b in zip(arr, arr[1:]) if b - s >= 0.3)
        # A server behind the device (sanitizer) shows the stalls as no gap in arrival times: the
        # device's own stall count is checked instead (after it exits, below).
        if not sanitizer:
            check(stalls >= int(a.seconds / STALL_EVERY_S) - 2,
                  "the device stalled and came back (%d stalls seen by the monitor)" % stalls)
        palates = mon.get("palates", [])
        check("palate" in mon["hello"]["streams"] and len(palates) >= 2 and len(palates[-1]["points_mm"]) >= 10
              and palates[-1]["samples"] > palates[0]["samples"],
              "live palate estimate streamed: %d messages, last with %s points from %s samples"
              % (len(palates), len(palates[-1]["points_mm"]) if palates else 0, palates[-1]["samples"] if palates else 0))
        check(ch.get("ok") == 400, "400 churn connections got hello and a frame (%s; errors %s)"
              % (ch.get("ok"), ch.get("errors", [])[:3]))
        answers = gb.get("answers", {})
        expected = {"not_json": "error:", "unknown_type": "error:", "no_type": "error:", "bad_stream": "error:",
                    "binary": "close:1003", "oversized": "close:1009"}
        for name, want in expected.items():
            check(answers.get(name, "").startswith(want), "garbage %-12s -> %s (want %s)" % (name, answers.get(name), want))
        closes = metric(port, "emalive_slow_client_closes_total")
        check(slow_closed and closes == 1,
              "the never-reading client was closed as a slow consumer (closed %s, slow closes %d)" % (slow_closed, closes))
        health = http_status(port, "/healthz")
        check(health == 200, "serve healthy after the faults (/healthz %s)" % health)
        # The device stops first and lingers until its reader closes, so serve has read everything it sent.
        dev.send_signal(signal.SIGTERM)
        time.sleep(0.7)
        srv.send_signal(signal.SIGTERM)
        rc = srv.wait(20)
        srv = None
        check(rc == 0, "serve exit code %d after SIGTERM" % rc)
        # Client resets are debug-level events (issue 14): at the default level none reaches the log.
        log_lines = open(log).read().splitlines()
        ws_lines = [l for l in log_lines if "websocket:" in l or "handle_write_frame" in l or "[fatal]" in l]
        check(not ws_lines and len(log_lines) < 40,
              "40 client resets and 20 half frames leave no line in serve's log at the default level "
              "(%d lines in all, %d from WebSocket++: %s)" % (len(log_lines), len(ws_lines), ws_lines[:2]))
        dev.wait(10)
        dev_err = open(os.path.join(work, "dev.err")).read()
        sent = int(re.search(r"sent (\d+) frames", dev_err).group(1))
        dev_stalls = int(re.search(r"stalls (\d+)", dev_err).group(1))
        check(dev_stalls >= int(a.seconds / STALL_EVERY_S) - 1,
              "the device stalled %d times (every %g s)" % (dev_stalls, STALL_EVERY_S))
        side_path = sorted(glob.glob(os.path.join(work, "rec", "*.json")))[0]
        side = json.load(open(side_path))
        frames = os.path.getsize(side_path[:-5] + ".amp") // (12 * 6 * 4)
        check(side.get("complete") is True and side["gaps"] == [] and side["frames"] == frames,
              "recording complete: %d frames in the .amp, sidecar frames %s, complete %s, gaps %s"
              % (frames, side.get("frames"), side.get("complete"), side.get("gaps", [])[:5]))
        check(sent == frames, "recording holds every frame the device sent (sent %d, recorded %d; device: %s)"
              % (sent, frames, open(os.path.join(work, "dev.err")).read().strip()[-300:]))
    finally:
        if srv:
            srv.kill()
            print(open(os.path.join(work, "serve.log")).read())
        if dev.poll() is None:
            dev.kill()
    if failures:
        print("%d check(s) failed" % len(failures))
        print(open(os.path.join(work, "serve.log")).read()[-3000:])
        sys.exit(1)
    subprocess.run(["rm", "-rf", work])
    print("ok")


if __name__ == "__main__":
    main()
