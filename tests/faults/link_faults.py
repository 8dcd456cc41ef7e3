#!/usr/bin/python3
"""Fault injection on the live path: fake device -> relay (the fault) -> PTY -> `emalive serve`
(recording on) -> WebSocket clients. One scenario per run:

    link_faults.py EMALIVE SCENARIO      SCENARIO: replug | stall | corrupt | kill9 | slow | diskfull

Each checks what docs/reliability.md promises and appends rows to faults.tsv (harness.Table).
Exit 0 when everything held, 1 otherwise, 77 when python3-websockets is missing. Timeouts only
guard against hangs; nothing here measures speed.
"""
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
import json
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness as h  # noqa: E402

RATE = 200


def config(rec, **pipeline):
    c = {"source": "serial:" + LINK, "recording": {"dir": rec, "start": True, "sync_interval_ms": 500}}
    if pipeline:
        c["pipeline"] = pipeline
    return c


def setup(cfg_extra=None, rec=None, preexec=None):
    """Starts serve on LINK (the relay's PTY) and the fake device; returns (serve, device, relay)."""
    relay_pty_link = LINK
    rec = rec or os.path.join(WORK, "rec")
    cfg = config(rec)
    for k, v in (cfg_extra or {}).items():
        cfg.setdefault(k, {}).update(v) if isinstance(v, dict) else cfg.__setitem__(k, v)
    # The relay's output PTY must exist before serve opens the port.
    relay = h.Relay(-1, relay_pty_link)
    serve = h.Serve(EMALIVE, WORK, cfg, preexec=preexec)
    dev = h.FakeDevice(EMALIVE)
    relay.fd = dev.fd
    relay.start()
    return serve, dev, relay


def stream_for(relay, frames):
    """Waits until the device has sent `frames` more frames (hang guard 30 s)."""
    start = relay.counts()[0]
    return h.wait_until(lambda: relay.counts()[0] >= start + frames, timeout=30)


def settle(serve, relay, timeout=10):
    """Waits until serve's source has taken every frame the relay delivered intact."""
    want = len(relay.forwarded)
    return h.wait_until(lambda: serve.metrics().get("emalive_source_frames_total", -1) >= want, timeout)


def catch_up(w, last_seq, timeout=10):
    """Waits until the watcher has a frame at or after last_seq: a server that is behind (under
    a sanitizer it may lag the 200 Hz device by a second) still delivers, later."""
    return h.wait_until(lambda: bool(w.seqs) and max(w.seqs) >= last_seq, timeout=timeout)


# Under a sanitizer (scripts/test.sh sets EMALIVE_UNDER_SANITIZER) serve may fall behind the
# device and drop frames by its documented policy, counted (queue and hub drops); elsewhere no
# drop is allowed.
SANITIZER = bool(os.environ.get("EMALIVE_UNDER_SANITIZER"))


def policy_drops(m):
    return (m.get("emalive_queue_drops_total", 0) + m.get("emalive_hub_drops_total", 0)) if SANITIZER else 0


def check_recording(c, rec_dir, relay, expect_missing=None):
    """Each sample of the .amp is, byte for byte, the frame the device sent with the seq the
    recording gives it (rebuilt from first_seq and the sidecar's gaps), in device order; every
    seq of the recorded range is in the file or counted missing in the sidecar's gaps; and every
    frame written intact to serve's PTY is in the file, but for those still in the PTY when it
    was unplugged (the kernel drops them with the port, as a real unplug does; serve then counts
    them missing)."""
    side, samples, size = h.read_recording(rec_dir)
    seqs = [q for q, _ in samples]
    wrong = sum(1 for q, s in samples if relay.sent.get(q) != s)
    c.expect(wrong == 0, "sample with seq q of the recording is frame q the device sent, byte for byte",
             "%d samples, %d differ" % (len(samples), wrong))
    forwarded = set(relay.forwarded)
    out_of_order = sum(1 for a, b in zip(seqs, seqs[1:]) if b <= a)
    not_forwarded = sum(1 for q in seqs if q not in forwarded)
    c.expect(out_of_order == 0 and not_forwarded == 0, "samples in device order, each a frame sent intact",
             "%d out of order, %d never sent intact" % (out_of_order, not_forwarded))
    if samples:
        in_file = set(seqs)
        first, last = min(in_file), max(in_file)
        unseen = sorted(q for q in forwarded if first <= q <= last and q not in in_file)
        in_pty = set(relay.in_pty_at_unplug)
        c.expect(all(q in in_pty for q in unseen),
                 "every frame sent intact is recorded (but those in the PTY when it was unplugged)",
                 "%d sent intact, not recorded: %s (in the PTY at an unplug: %d)" % (len(unseen), unseen[:5], len(in_pty)))
    if samples and side["complete"]:  # after kill -9 the sidecar's gap list lags the file
        missing = sum(g["missing"] or 0 for g in side["gaps"])
        span = last - first + 1
        c.expect(len(in_file) + missing == span,
                 "nothing silently lost: frames in file + counted missing = seq span",
                 "file %d + missing %d, span %d (seq %d..%d)" % (len(in_file), missing, span, first, last))
        if expect_missing is not None:
            lost = sorted(set(expect_missing) & set(range(first, last + 1)))
            c.expect(sorted(set(range(first, last + 1)) - in_file) == lost,
                     "the missing seqs are exactly the frames the fault removed", "%d removed" % len(lost))
    info = subprocess.run([EMALIVE, "info", os.path.join(rec_dir, side["amp_file"])],
                          capture_output=True, text=True)
    c.expect(info.returncode == 0, "`emalive info` reads the recording",
             "exit %d %s" % (info.returncode, info.stderr.strip()[:120]))
    return side, samples, size


# ---- scenarios --------------------------------------------------------------------------------

def replug(c):
    serve, dev, relay = setup()
    w = h.Watcher(serve.ws_url)
    stream_for(relay, 2 * RATE)
    relay.unplug()
    time.sleep(1.0)  # unplugged for a second: frames sent meanwhile are lost
    relay.plug()
    after = relay.counts()[0]
    stream_for(relay, 3 * RATE)
    states = list(w.states)
    relay.hold()  # stop feeding: the last frames must all be taken
    settle(serve, relay)
    m = serve.metrics()
    closed = w.finish()  # before the shutdown, which closes every client with 1001
    rc = serve.terminate()
    dev.stop()
    lost = relay.lost
    c.expect("disconnected" in states and states[-1] == "streaming",
             "PTY closed and reopened: source disconnected, then streaming again", "states %s" % states)
    c.expect(m.get("emalive_source_reconnects_total") == 1, "one reconnect counted",
             "reconnects %s" % m.get("emalive_source_reconnects_total"))
    c.expect(m.get("emalive_source_missing_frames_total", 0) >= len(lost) and
             m.get("emalive_source_gaps_total", 0) >= 1,
             "the gap is counted by the source", "missing %s >= %d lost while unplugged, gaps %s" % (
                 m.get("emalive_source_missing_frames_total"), len(lost), m.get("emalive_source_gaps_total")))
    c.expect(closed is None and w.seqs and w.seqs[-1] > after,
             "the WebSocket client stays connected and receives frames after the replug",
             "closed=%s, %d frames, last seq %s > %d" % (closed, len(w.seqs), w.seqs[-1] if w.seqs else None, after))
    c.expect(rc == 0, "serve exits 0 on SIGTERM after the replug", "exit %d" % rc)
    side, samples, _ = check_recording(c, os.path.join(WORK, "rec"), relay)
    c.expect(side["gaps"] and side["complete"] is True, "recording continues across the replug with the gap listed",
             "%d samples, gaps %s" % (len(samples), [(g["after_seq"], g["next_seq"]) for g in side["gaps"]][:3]))


def stall(c):
    serve, dev, relay = setup()
    w = h.Watcher(serve.ws_url)
    stream_for(relay, 2 * RATE)
    relay.hold()
    time.sleep(3.0)  # the link is silent for 3 s (stall_ms 200 by default)
    stalled = list(w.states)
    relay.release()
    after = max(relay.forwarded)
    stream_for(relay, 2 * RATE)
    states = list(w.states)
    relay.hold()
    settle(serve, relay)
    closed = w.finish()  # before the shutdown, which closes every client with 1001
    rc = serve.terminate()
    dev.stop()
    c.expect("stalled" in stalled and states[-1] == "streaming",
             "device silent 3 s: status stalled, then streaming", "states %s" % states)
    c.expect(closed is None and w.seqs and w.seqs[-1] > after,
             "the WebSocket client keeps its connection through the stall (ping 5 s, timeout 15 s)",
             "closed=%s, last seq %s > %d" % (closed, w.seqs[-1] if w.seqs else None, after))
    c.expect(rc == 0, "serve exits 0", "exit %d" % rc)
    side, samples, _ = check_recording(c, os.path.join(WORK, "rec"), relay)
    c.expect(len(samples) == len(relay.forwarded),
             "recording complete: every frame the device sent is in the file",
             "%d sent, %d recorded, gaps %d, frames damaged before the relay %d" % (
                 len(relay.forwarded), len(samples), len(side["gaps"]), relay.damaged_upstream))


def corrupt(c):
    k, g = 10, 25
    state = {"n": 0}

    def transform(seq, frame):
        state["n"] += 1
        n = state["n"]
        if n % k == 0:  # flip one bit inside the amplitudes: the CRC must catch it
            b = bytearray(frame)
            b[24 + (n * 7) % 288] ^= 1 << (n % 8)
            return bytes(b), True
        if n % g == 0:  # garbage before the frame (never the first sync byte 0xA5)
            relay.garbage_runs += 1
            return bytes([(0x11 * n + i) % 0xA0 for i in range(7)]) + frame, False
        return frame, False

    serve, dev, relay = setup()
    relay.transform = transform
    w = h.Watcher(serve.ws_url)
    stream_for(relay, 5 * RATE)
    relay.hold()
    settle(serve, relay)
    catch_up(w, max(relay.forwarded))
    m = serve.metrics()
    w.finish()
    rc = serve.terminate()
    dev.stop()
    nc = len(relay.corrupted)
    c.expect(m.get("emalive_source_crc_errors_total") == nc, "every corrupted frame counted as a CRC error",
             "%d corrupted (1 in %d), crc_errors %s" % (nc, k, m.get("emalive_source_crc_errors_total")))
    c.expect(m.get("emalive_source_resyncs_total", 0) >= relay.garbage_runs,
             "garbage bytes between frames resynchronised",
             "%d garbage runs, resyncs %s" % (relay.garbage_runs, m.get("emalive_source_resyncs_total")))
    bad = set(relay.corrupted)
    got = set(w.seqs)
    lo, hi = (min(w.seqs), max(w.seqs)) if w.seqs else (0, -1)
    delivered_bad = got & bad
    want = {s for s in relay.forwarded if lo <= s <= hi}
    # A client too slow for 200 Hz skips frames, counted by the server (client.skipped).
    skipped = w.statuses[-1]["client"]["skipped"] if w.statuses else 0
    drops = policy_drops(m)
    c.expect(not delivered_bad and got <= want and len(want - got) <= skipped + drops,
             "no corrupted frame delivered to clients, all intact ones delivered",
             "client got %d of %d intact, %d skipped as slow, %d dropped by policy (sanitizer), corrupted delivered %d" % (
                 len(got), len(want), skipped, drops, len(delivered_bad)))
    c.expect(rc == 0, "serve exits 0", "exit %d" % rc)
    check_recording(c, os.path.join(WORK, "rec"), relay, expect_missing=relay.corrupted)


def kill9(c):
    serve, dev, relay = setup()
    stream_for(relay, 3 * RATE)
    relay.hold()  # from here on nothing reaches serve: the count below is what it had been sent
    time.sleep(0.05)
    sent = len(relay.forwarded)
    serve.p.send_signal(signal.SIGKILL)
    serve.p.wait(10)
    dev.stop()
    rec = os.path.join(WORK, "rec")
    side, samples, size = check_recording(c, rec, relay)
    sync_frames = 500 * RATE // 1000
    loss = sent - len(samples)
    c.expect(size % h.SAMPLE == 0, "kill -9 leaves only whole samples in the .amp", "%d bytes" % size)
    c.expect(side["complete"] is False and side["frames"] <= len(samples),
             "the sidecar is valid JSON, marked incomplete, not ahead of the .amp",
             "sidecar frames %d, file %d" % (side["frames"], len(samples)))
    # Bound: the writer's unwritten buffer (at most one sync interval) + the PTY and queue slack.
    c.expect(0 <= loss <= sync_frames + 16, "loss after kill -9 within the sync interval",
             "sent %d, in file %d, lost %d (sync interval 500 ms = %d frames)" % (sent, len(samples), loss, sync_frames))


def slow(c):
    delay_us = 10000  # 100 frames/s at best: half the device rate
    serve, dev, relay = setup({"pipeline": {"debug_processing_delay_us": delay_us, "queue_frames": 64}})
    w = h.Watcher(serve.ws_url)
    stream_for(relay, 4 * RATE)
    relay.hold()
    settle(serve, relay)
    m = serve.metrics()
    status = w.statuses[-1] if w.statuses else {}
    w.finish()
    rc = serve.terminate()
    dev.stop()
    frames = m.get("emalive_source_frames_total", 0)
    drops = m.get("emalive_queue_drops_total", 0)
    processed = m.get("emalive_frames_processed_total", 0)
    c.expect(frames == len(relay.forwarded), "acquisition unaffected: the source took every frame the device sent",
             "device %d, source %d" % (len(relay.forwarded), frames))
    c.expect(drops > 0 and processed + drops <= frames <= processed + drops + 64 + 1,
             "processing behind: frames queue (64) then drop-oldest, every drop counted",
             "source %d = processed %d + dropped %d + queued" % (frames, processed, drops))
    c.expect(status.get("pipeline", {}).get("queue_drops", 0) > 0, "drops reported in status too",
             "status queue_drops %s" % status.get("pipeline", {}).get("queue_drops"))
    inc = all(a < b for a, b in zip(w.seqs, w.seqs[1:]))
    c.expect(inc and len(w.seqs) < frames, "clients get fewer frames, still in order",
             "%d of %d frames, increasing %s" % (len(w.seqs), frames, inc))
    c.expect(rc == 0, "serve exits 0", "exit %d" % rc)
    side, samples, _ = check_recording(c, os.path.join(WORK, "rec"), relay)
    c.expect(len(samples) == len(relay.forwarded),
             "recording complete despite slow processing (recording happens before processing)",
             "%d sent, %d recorded, frames damaged before the relay %d" % (
                 len(relay.forwarded), len(samples), relay.damaged_upstream))


def diskfull(c):
    rec = os.path.join(WORK, "small")
    os.makedirs(rec)
    how = None
    preexec = None
    if os.geteuid() == 0 and not os.environ.get("EMALIVE_FAULTS_NO_TMPFS") and subprocess.run(["mount", "-t", "tmpfs", "-o", "size=160k", "tmpfs", rec],
                                            capture_output=True).returncode == 0:
        how = "tmpfs of 160 KiB"
    else:
        limit = 160 * 1024

        def preexec():
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        how = "RLIMIT_FSIZE 160 KiB"
    try:
        serve, dev, relay = setup(rec=rec, preexec=preexec)
        w = h.Watcher(serve.ws_url)
        # 160 KiB hold ~560 samples: 5 s of device time fills it half-way through.
        stream_for(relay, 5 * RATE)
        relay.hold()
        settle(serve, relay)
        catch_up(w, max(relay.forwarded) - RATE // 10)
        time.sleep(1.2)  # the next status message (once a second) carries the recording state
        status = w.statuses[-1] if w.statuses else {}
        health_code, health_body = http_get(serve, "/healthz")
        w.finish()
        rc = serve.terminate()
        dev.stop()
        log = serve.log()
        amp = [f for f in os.listdir(rec) if f.endswith(".amp")]
        amp_path = os.path.join(rec, amp[0]) if amp else "?"
        err = status.get("recording", {}).get("error", "")
        c.expect(amp and amp_path in err or (amp and amp[0] in str(err)),
                 "disk full (%s): status names the recording's error and file" % how, "status error %r" % err)
        c.expect(amp and amp_path in log and ("No space" in log or "too large" in log),
                 "disk full: the log names the file and the cause",
                 [l for l in log.splitlines() if ".amp" in l][:1])
        c.expect(health_code == 503 and "recording failed" in health_body,
                 "disk full: /healthz 503 says the recording failed", "%d %r" % (health_code, health_body.strip()[:120]))
        c.expect(rc == 0, "serve exits 0", "exit %d" % rc)
        side, samples, size = check_recording(c, rec, relay)
        last_recorded = samples[-1][0] if samples else -1
        after = [s for s in w.seqs if s > last_recorded]
        c.expect(len(after) >= RATE and max(w.seqs) >= max(relay.forwarded) - RATE // 10,
                 "serve keeps streaming to clients after the disk is full",
                 "client got %d frames after the last recorded seq %d, up to seq %d of %d" % (
                     len(after), last_recorded, max(w.seqs), max(relay.forwarded)))
        c.expect(size % h.SAMPLE == 0 and 0 < len(samples) < len(relay.forwarded),
                 "what was written before the disk filled stays readable (whole samples)",
                 "%d bytes = %d samples of %d sent" % (size, len(samples), len(relay.forwarded)))
    finally:
        if how.startswith("tmpfs"):
            subprocess.run(["umount", rec])


def http_get(serve, path):
    """(status, body) of GET path on serve."""
    try:
        with urllib.request.urlopen(serve.base + path, timeout=5) as r:
            return r.status, r.read().decode()
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode()


def health_until(serve, want_code, timeout=10):
    """Polls /healthz until it answers want_code; (code, body, seconds waited)."""
    t0 = time.monotonic()
    code, body = http_get(serve, "/healthz")
    while code != want_code and time.monotonic() - t0 < timeout:
        time.sleep(0.05)
        code, body = http_get(serve, "/healthz")
    return code, body, time.monotonic() - t0


def health(c):
    """/healthz follows what the device delivers: every frame corrupted (the probe's 5 % of bytes
    leaves none intact) or a silent link gives 503 within health.max_frame_age_s, with the
    reason; intact frames again give 200."""
    max_age = 1.0
    serve, dev, relay = setup({"health": {"max_frame_age_s": max_age}})
    stream_for(relay, RATE)
    code0, body0, _ = health_until(serve, 200)

    def flip_every_frame(seq, frame):
        b = bytearray(frame)
        b[24 + seq % 288] ^= 0x10
        return bytes(b), True

    relay.transform = flip_every_frame
    t_bad = time.monotonic()
    code1, body1, waited1 = health_until(serve, 503)
    detail_code, detail = http_get(serve, "/api/health")
    detail = json.loads(detail) if detail_code in (200, 503) else {}
    verbose_code, _ = http_get(serve, "/healthz?verbose")
    relay.transform = None
    code2, body2, waited2 = health_until(serve, 200)
    relay.hold()  # a silent link
    code3, body3, waited3 = health_until(serve, 503)
    relay.release()
    code4, body4, waited4 = health_until(serve, 200)
    rc = serve.terminate()
    dev.stop()
    c.expect(code0 == 200 and body0.strip() == "ok", "/healthz 200 ok while intact frames arrive", "%d %r" % (code0, body0.strip()))
    c.expect(code1 == 503 and "no valid frame" in body1 and "CRC errors" in body1 and waited1 <= max_age + 2,
             "every frame corrupted: /healthz 503 naming the cause within max_frame_age_s (%g s)" % max_age,
             "%d after %.1f s: %r" % (code1, time.monotonic() - t_bad if code1 != 503 else waited1, body1.strip()[:160]))
    src = detail.get("parts", {}).get("source", {})
    c.expect(detail_code == 503 and detail.get("status") == "unhealthy" and src.get("state") == "unhealthy"
             and src.get("crc_errors", 0) > 0 and verbose_code == 503,
             "/api/health (and /healthz?verbose) give the per-part state with the reason",
             "%d status %s, source %s, crc_errors %s, parts %s" % (detail_code, detail.get("status"), src.get("state"),
                                                             src.get("crc_errors"), sorted(detail.get("parts", {}))))
    c.expect(code2 == 200, "intact frames again: /healthz 200", "%d after %.1f s" % (code2, waited2))
    c.expect(code3 == 503 and "no valid frame" in body3 and waited3 <= max_age + 2,
             "a silent link: /healthz 503 within max_frame_age_s", "%d after %.1f s: %r" % (code3, waited3, body3.strip()[:120]))
    c.expect(code4 == 200, "the link back: /healthz 200", "%d after %.1f s" % (code4, waited4))
    c.expect(rc == 0, "serve exits 0", "exit %d" % rc)


if __name__ == "__main__":
    EMALIVE, scenario = sys.argv[1], sys.argv[2]
    h.need_websockets()
    WORK = h.tmpdir()
    LINK = os.path.join(WORK, "ttyEMA")
    names = {"replug": "device unplug/replug (PTY)", "stall": "stalled link", "corrupt": "corrupting link",
             "kill9": "kill -9 during recording", "slow": "slow processing thread",
             "diskfull": "disk full during recording", "health": "health of a corrupted or silent link"}
    checks = h.Checks(h.Table("faults.tsv"), names[scenario])
    try:
        {"replug": replug, "stall": stall, "corrupt": corrupt, "kill9": kill9, "slow": slow,
         "diskfull": diskfull, "health": health}[scenario](checks)
    finally:
        shutil.rmtree(WORK, ignore_errors=True)
    checks.finish()
