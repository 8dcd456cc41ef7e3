#!/usr/bin/python3
"""Integration: the network devices end to end, over real loopback TCP, with the simulated
devices of `emalive fake-device` replaying the real AG501 sweep ../shared/data/ag501-greek/0021.pos:

  1. rtc3d: fake Wave -> `serve --source rtc3d:127.0.0.1:PORT` (as measured, no rig): the coil
     poses at the WebSocket equal the sweep's, frame by frame, within float rounding; the tool
     labels the device reports are the sensor names; no gaps.
  2. cs5: fake cs5recorder (AG501 16-channel replies) -> serve: the same, from Carstens' poses.
  3. rtc3d with head correction and the AG501 rig: mesh frames arrive and the tongue moves.
  4. record a fake Wave, replay the recording through another fake Wave and record again: the
     two recordings hold the same frames (positions, angles, rms, sequence numbers, device
     counters and timestamps, rotations).

    serve_network_devices.py EMALIVE SWEEP.pos [--part N]
Exit 77 (skipped) without the sweep or python3-websockets.
"""
import argparse, asyncio, json, math, os, re, signal, struct, subprocess, sys, tempfile, time, urllib.request

try:
    import websockets
except ImportError:
    print("python3-websockets missing; skipping")
    sys.exit(77)

SOURCE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(SOURCE))


def read_ag50x_pos(path):
    """(channels, rate, [sample][channel] -> 7 floats) of an AG50x .pos."""
    raw = open(path, "rb").read()
    lines = raw[:4096].split(b"\n")
    size = int(lines[1])
    head = raw[:size].decode("latin-1")
    n = int(re.search(r"NumberOfChannels=(\d+)", head).group(1))
    rate = float(re.search(r"SamplingFrequencyHz=([0-9.]+)", head).group(1))
    rec = 28 * n
    samples = (len(raw) - size) // rec
    out = []
    for s in range(samples):
        vals = struct.unpack_from("<%df" % (7 * n), raw, size + s * rec)
        out.append([vals[7 * c: 7 * c + 7] for c in range(n)])
    return n, rate, out


def read_frame_log(path):
    """[(seq, t_device, timestamp_us, counter, sweep, valid, flags, [quats])] of a NNNN.frames."""
    raw = open(path, "rb").read()
    assert raw[:8] == b"EMAFRLOG", raw[:8]
    n, rb = struct.unpack_from("<II", raw, 12)
    out = []
    for off in range(32, len(raw), rb):
        seq, t_dev, t_rec, ts, cnt, sweep, valid, flags = struct.unpack_from("<QdqQIIIB", raw, off)
        q = struct.unpack_from("<%df" % (4 * n), raw, off + 48)
        out.append((seq, t_dev, ts, cnt, sweep, valid, flags & 1, q))
    return out


class Proc:
    def __init__(self, args, log):
        self.log = log
        self.p = subprocess.Popen(args, stdout=open(log, "w"), stderr=subprocess.STDOUT)

    def wait_for(self, pattern, timeout=20):
        end = time.time() + timeout
        while time.time() < end:
            m = re.search(pattern, open(self.log).read())
            if m:
                return m
            if self.p.poll() is not None:
                break
            time.sleep(0.05)
        raise SystemExit("no %r in %s:\n%s" % (pattern, self.log, open(self.log).read()))

    def stop(self):
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGTERM)
            try:
                self.p.wait(20)
            except subprocess.TimeoutExpired:
                self.p.kill()
                raise SystemExit("%s did not stop on SIGTERM" % self.log)
        return self.p.returncode


def fake(emalive, work, protocol, source, *extra):
    f = Proc([emalive, "fake-device", "--protocol", protocol, "--listen", "127.0.0.1:0", "--source", source] + list(extra),
             os.path.join(work, "fake-%s-%d.log" % (protocol, time.time_ns())))
    port = int(f.wait_for(r"listening on 127\.0\.0\.1:(\d+)").group(1))
    return f, port


def serve(emalive, work, source, coordinates, rig, layout="ag501-greek"):
    cfg = os.path.join(work, "serve-%d.json" % time.time_ns())
    json.dump({"source": source, "layout": layout, "pipeline": {"coordinates": coordinates}, "rig": rig,
               "http": {"port": 0}}, open(cfg, "w"))
    s = Proc([emalive, "serve", "--config", cfg], cfg + ".log")
    port = int(s.wait_for(r"listening on http://127\.0\.0\.1:(\d+)/").group(1))
    return s, port


async def collect(port, frames, streams=("coils",), timeout=20):
    """(hello, [coils frames], mesh messages) from a WebSocket client."""
    async with websockets.connect("ws://127.0.0.1:%d/" % port, max_size=2**24, open_timeout=10) as ws:
        hello = json.loads(await asyncio.wait_for(ws.recv(), 10))
        await ws.send(json.dumps({"type": "subscribe", "streams": list(streams), "format": "json"}))
        coils, meshes = [], []
        end = time.time() + timeout
        while len(coils) < frames and time.time() < end:
            msg = await asyncio.wait_for(ws.recv(), 10)
            if isinstance(msg, bytes):
                if msg[0] == 2:
                    meshes.append(msg)
                continue
            m = json.loads(msg) if msg.startswith("{") else None
            if m and m.get("type") == "coils":
                coils.append(m)
        return hello, coils, meshes


def axis_of(phi, theta):
    ph, th = math.radians(phi), math.radians(theta)
    return (math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph), math.sin(th))


def check_poses_equal_sweep(coils, sweep, what):
    """Every coil pose equals the sweep's sample `seq` (the fake device numbers frames by sample)."""
    checked, last = 0, None
    for fr in coils:
        seq = fr["seq"]
        assert last is None or seq == last + 1, "%s: seq %d after %s (a gap on a clean link)" % (what, seq, last)
        last = seq
        rec = sweep[seq % len(sweep)]
        for c, s in enumerate(fr["sensors"]):
            x, y, z, phi, theta, rms, _ = rec[c]
            if any(math.isnan(v) for v in (x, y, z, phi, theta)):
                assert s["status"] == "missing", "%s: seq %d sensor %d: %s for a NaN sample" % (what, seq, c, s["status"])
                continue
            assert s["status"] == "ok", "%s: seq %d sensor %d: %s" % (what, seq, c, s["status"])
            for g, w in zip(s["pos"], (x, y, z)):
                assert abs(g - w) <= 1e-5 * max(1.0, abs(w)), "%s: seq %d %s pos %r vs %r" % (what, seq, s["name"], s["pos"], (x, y, z))
            wa = axis_of(phi, theta)
            assert max(abs(a - b) for a, b in zip(s["axis"], wa)) < 2e-5, "%s: seq %d %s axis %r vs %r" % (what, seq, s["name"], s["axis"], wa)
            checked += 1
    assert checked > 0
    return checked


def part_rtc3d_poses(emalive, sweep_path, sweep, work):
    # The device's tools are labelled as in ag501-16 (NB, LM, RM, ...); serve's layout names them
    # HL, HR, TB, ...: the labels the device reports (parameters XML) become the sensor names.
    f, fport = fake(emalive, work, "rtc3d", "replay:%s?loop=1" % sweep_path, "--layout", "ag501-16")
    s, port = serve(emalive, work, "rtc3d:127.0.0.1:%d" % fport, "autokal", "")
    try:
        asyncio.run(collect(port, 1))  # the labels arrive with the device's parameters, before frames
        hello, coils, _ = asyncio.run(collect(port, 300))
    finally:
        s.stop(); f.stop()
    assert len(coils) == 300, len(coils)
    names = [x["name"] for x in hello["sensors"]]
    assert names[:4] == ["NB", "LM", "RM", "UI"], names
    assert [x["role"] for x in hello["sensors"]][:3] == ["ref_left", "ref_right", "tongue_back"], hello["sensors"][:3]
    n = check_poses_equal_sweep(coils, sweep, "rtc3d")
    print("1. rtc3d: %d frames, %d sensor poses equal the sweep's; names %s" % (len(coils), n, names[:8]))


def part_cs5_poses(emalive, sweep_path, sweep, work):
    f, fport = fake(emalive, work, "cs5", "replay:%s?loop=1" % sweep_path, "--layout", "ag501-16")
    s, port = serve(emalive, work, "cs5:127.0.0.1:%d" % fport, "autokal", "")
    try:
        hello, coils, _ = asyncio.run(collect(port, 300))
        status = json.loads(urllib.request.urlopen("http://127.0.0.1:%d/api/status" % port, timeout=5).read())
    finally:
        s.stop(); f.stop()
    assert len(coils) == 300, len(coils)
    dev = status["source"]["device"]
    assert dev["model"] == "AG501" and dev["sensors"] == 16 and dev["frames"] == "poses", dev
    assert status["source"]["counters"]["gaps"] == 0, status["source"]["counters"]
    n = check_poses_equal_sweep(coils, sweep, "cs5")
    print("2. cs5: %d frames, %d sensor poses equal the sweep's; device %s, %s, %.1f Hz measured"
          % (len(coils), n, dev["model"], dev["layout"], dev["measured_rate_hz"]))


def part_rtc3d_rig(emalive, sweep_path, work):
    f, fport = fake(emalive, work, "rtc3d", "replay:%s?loop=1" % sweep_path, "--layout", "ag501-greek")
    s, port = serve(emalive, work, "rtc3d:127.0.0.1:%d" % fport, "head", os.path.join(ROOT, "config/rigs/ag501-greek.json"))
    try:
        hello, coils, meshes = asyncio.run(collect(port, 250, ("coils", "mesh")))
    finally:
        s.stop(); f.stop()
    assert hello["rig"] is not None, hello["rig"]
    assert len(meshes) > 100, len(meshes)
    v = hello["rig"]["tongue_vertices"]
    def verts(m):
        return struct.unpack_from("<%df" % (3 * v), m, 48 + 80)
    a, b = verts(meshes[0]), verts(meshes[-1])
    moved = max(abs(x - y) for x, y in zip(a, b))
    assert moved > 0.5, "the tongue did not move: %.3f mm" % moved
    ok = sum(1 for fr in coils for x in fr["sensors"] if x["status"] == "ok")
    assert ok > 0
    print("3. rtc3d + head + rig: %d mesh frames, tongue vertices moved up to %.1f mm" % (len(meshes), moved))


def record(emalive, source, out, frames):
    r = subprocess.run([emalive, "record", "--source", source, "--out", out, "--frames", str(frames)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return r.stderr


def part_record_replay(emalive, sweep_path, work):
    a, b = os.path.join(work, "rec-a"), os.path.join(work, "rec-b")
    f, fport = fake(emalive, work, "rtc3d", "replay:%s?loop=1" % sweep_path, "--layout", "ag501-greek",
                    "--missing-tool", "0.02", "--counter-jump-every", "0.5")
    try:
        record(emalive, "rtc3d:127.0.0.1:%d" % fport, a, 400)
    finally:
        f.stop()
    f, fport = fake(emalive, work, "rtc3d", "replay:%s" % os.path.join(a, "0001.pos"))
    try:
        record(emalive, "rtc3d:127.0.0.1:%d" % fport, b, 400)
    finally:
        f.stop()
    na, ra, sa = read_ag50x_pos(os.path.join(a, "0001.pos"))
    nb, rb, sb = read_ag50x_pos(os.path.join(b, "0001.pos"))
    assert (na, ra) == (nb, rb) == (16, 250.0), (na, ra, nb, rb)
    assert len(sa) == len(sb) == 400, (len(sa), len(sb))
    la, lb = read_frame_log(os.path.join(a, "0001.frames")), read_frame_log(os.path.join(b, "0001.frames"))
    def same(x, y):
        return (math.isnan(x) and math.isnan(y)) or struct.pack("<f", x) == struct.pack("<f", y)
    missing = 0
    for i in range(400):
        for c in range(16):
            for k in range(7):
                assert same(sa[i][c][k], sb[i][c][k]), "sample %d sensor %d value %d: %r vs %r" % (i, c, k, sa[i][c][k], sb[i][c][k])
            missing += math.isnan(sa[i][c][0])
        ea, eb = la[i], lb[i]
        assert ea[0] == eb[0] and ea[1] == eb[1] and ea[2] == eb[2] and ea[3] == eb[3] and ea[5] == eb[5], (i, ea[:6], eb[:6])
        assert all(same(x, y) for x, y in zip(ea[7], eb[7])), "sample %d: rotations differ" % i
    gaps = sum(1 for i in range(1, 400) if la[i][0] != la[i - 1][0] + 1)
    assert gaps > 0 and missing > 0, (gaps, missing)
    print("4. record a fake Wave, replay it, record again: 400 frames identical (incl. %d gaps, %d missing tools, rotations)"
          % (gaps, missing))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("emalive")
    p.add_argument("sweep")
    p.add_argument("--part", type=int, default=0)
    a = p.parse_args()
    if not os.path.exists(a.sweep):
        print("reference data %s not found; skipping" % a.sweep)
        sys.exit(77)
    n, rate, sweep = read_ag50x_pos(a.sweep)
    with tempfile.TemporaryDirectory() as work:
        parts = [lambda: part_rtc3d_poses(a.emalive, a.sweep, sweep, work),
                 lambda: part_cs5_poses(a.emalive, a.sweep, sweep, work),
                 lambda: part_rtc3d_rig(a.emalive, a.sweep, work),
                 lambda: part_record_replay(a.emalive, a.sweep, work)]
        for i, run in enumerate(parts, 1):
            if a.part in (0, i):
                run()
    print("ok")


if __name__ == "__main__":
    main()
