#!/usr/bin/python3
"""Integration: biofeedback targets over real sockets (docs/biofeedback.md), against `emalive
serve` replaying the built-in session with the recorder on.

  1. Free practice: a sphere target placed over the protocol where T1 is now; T1 passes through
     it again and again. The enter / hit / leave events (every one, with seq and device time)
     are exactly those the same rules give on the coil stream the client receives at full rate,
     and each frame's `targets` message has the distance and score of that frame's T1.
  2. A sequence (two targets, two trials each, one unreachable), started by command: trial_start
     / trial_end in schedule order, times to hit equal to hit time - trial start, the far
     target never hit; `targets-report --csv` on the log gives the figures the streamed
     trial_end events give.
  3. The log beside the recording (NNNN.targets.jsonl) holds the set and, between the first and
     the last event the client saw, exactly the events streamed (the same text).
  4. Errors: a bad target set gets a failed ack naming the field (the set in force stays); with a
     control token, a targets message without it is refused; `serve --targets BAD` exits 1
     naming the field.
  5. The template tongue: part 1's recording played by template_start in a second serve; its
     samples follow the live frames one for one, its coils are those part 1 streamed for the
     same frames, its mesh arrives as binary kind 3; bad files are refused; template_stop ends it.

    serve_targets.py EMALIVE
Exit 77 (skipped) without python3-websockets.
"""
import asyncio, csv, io, json, math, os, re, signal, subprocess, sys, tempfile, time

try:
    import websockets
except ImportError:
    print("python3-websockets missing; skipping")
    sys.exit(77)

EMALIVE = os.path.abspath(sys.argv[1])
# Set by scripts/test.sh in the sanitizer stages: the server may fall behind the 200 Hz replay.
UNDER_SANITIZER = bool(os.environ.get("EMALIVE_UNDER_SANITIZER"))
WORK = tempfile.mkdtemp(prefix="emalive-targets-")
failures = []


def check(ok, what, detail=""):
    print("%s  %s%s" % ("ok  " if ok else "FAIL", what, ("  (%s)" % detail) if detail else ""), flush=True)
    if not ok:
        failures.append(what)


def start_serve(*extra):
    log = os.path.join(WORK, "serve-%d.log" % len(os.listdir(WORK)))
    p = subprocess.Popen([EMALIVE, "serve", "--port", "0", *extra], stdout=open(log, "w"), stderr=subprocess.STDOUT)
    end = time.time() + 60
    while time.time() < end:
        m = re.search(r"listening on http://127\.0\.0\.1:(\d+)/", open(log).read())
        if m:
            return p, int(m.group(1)), log
        if p.poll() is not None:
            break
        time.sleep(0.05)
    raise SystemExit("serve did not start:\n" + open(log).read())


def stop(p):
    p.send_signal(signal.SIGTERM)
    return p.wait(30)


class Client:
    """One WebSocket client: coils (JSON, full rate) and targets; everything it gets, in order."""

    def __init__(self, ws):
        self.ws, self.coils, self.targets, self.events, self.sets, self.acks = ws, {}, {}, [], [], {}
        self.event_texts = []

    async def pump(self, until, seconds):
        end = time.time() + seconds
        while time.time() < end:
            try:
                text = await asyncio.wait_for(self.ws.recv(), timeout=max(0.01, end - time.time()))
            except asyncio.TimeoutError:
                break
            if isinstance(text, bytes):
                continue
            m = json.loads(text)
            t = m.get("type")
            if t == "coils":
                self.coils[m["seq"]] = m
            elif t == "targets":
                self.targets[m["seq"]] = m
            elif t == "target_event":
                self.events.append(m)
                self.event_texts.append(text)
            elif t == "target_set":
                self.sets.append(m)
            elif t == "ack":
                self.acks[m["id"]] = m
            if until and until(self):
                return True
        return False

    async def ack(self, msg, seconds=10):
        await self.ws.send(json.dumps(msg))
        await self.pump(lambda c: msg["id"] in c.acks, seconds)
        return self.acks.get(msg["id"])


def t1(coil_msg):
    return next(s for s in coil_msg["sensors"] if s["name"] == "T1")["pos"]


def model_events(client, centre, radius, dwell_s, first_seq, last_seq):
    """The enter/hit/leave events docs/biofeedback.md defines, on the coil frames the client got,
    from first_seq (a frame outside the target) to last_seq. Returns (events, ambiguous seqs)."""
    events, ambiguous = [], set()
    inside, since, hit, clock, last_t, last_dt = False, 0.0, False, 0.0, None, 0.0
    for seq in range(first_seq, last_seq + 1):
        m = client.coils[seq]
        p = t1(m)
        d = math.dist(p, centre) if all(math.isfinite(x) for x in p) else float("nan")
        if abs(d - radius) < 1e-3:
            ambiguous.add(seq)  # float rounding of the streamed position could decide either way
        if last_t is not None:
            dt = m["t_device"] - last_t
            if not (0 <= dt <= 1.0):
                dt = last_dt
            clock += dt
            last_dt = dt
        last_t = m["t_device"]
        now_inside = d <= radius
        if now_inside and not inside:
            inside, since, hit = True, clock, False
            events.append(("enter", seq))
        elif not now_inside and inside:
            inside = False
            events.append(("leave", seq))
        if inside and not hit and clock - since >= dwell_s - 1e-9:
            hit = True
            events.append(("hit", seq))
    return events, ambiguous


async def part_free_and_sequence(port, rec_dir):
    async with websockets.connect("ws://127.0.0.1:%d/" % port, max_size=None) as ws:
        c = Client(ws)
        hello = json.loads(await ws.recv())
        check("targets" in hello.get("streams", []), "hello offers the targets stream", hello.get("streams"))
        await ws.send(json.dumps({"type": "subscribe", "streams": ["coils", "targets"], "format": "json"}))
        await c.pump(None, 1.0)
        last = max(c.coils)
        centre = [round(x, 3) for x in t1(c.coils[last])]
        radius, outer, dwell = 2.0, 6.0, 0.05
        target = {"name": "here", "sensor": "T1", "shape": "sphere", "center_mm": centre, "radius_mm": radius,
                  "outer_mm": outer, "dwell_ms": dwell * 1000}
        a = await c.ack({"type": "targets", "id": "set1", "set": {"targets": [target]}})
        check(a and a["ok"] and a["result"]["targets"] == 1, "a target set over the protocol is acked", a)
        await c.pump(None, 6.0)
        check(c.sets and c.sets[-1]["set"]["targets"][0]["name"] == "here", "subscribers get the target_set message")

        # 1. every event, exactly where the rules put it on the streamed coil frames. Checked over
        # each run of consecutive frames the client got, from a frame outside the target on (the
        # state after it depends on nothing earlier); without a sanitizer the whole window is one
        # run. Under one the server may fall behind and skip frames for this client by policy.
        scored = sorted(s for s in c.targets if s in c.coils)
        runs, run = [], []
        for s_ in scored:
            if run and s_ != run[-1] + 1:
                runs.append(run)
                run = []
            run.append(s_)
        if run:
            runs.append(run)
        missing = (scored[-1] - scored[0] + 1 - len(scored)) if scored else -1
        check(scored and (missing == 0 or UNDER_SANITIZER), "the client got every coil frame of the scored window",
              "%d..%d, %d missing%s" % (scored[0], scored[-1], missing, " (sanitizer: checked per run)" if missing else ""))
        got, want, checked = [], [], 0
        for run in runs:
            first = next((s_ for s_ in run if not c.targets[s_]["targets"][0]["inside"]), None)
            if first is None or first == run[-1]:
                continue
            w, ambiguous = model_events(c, centre, radius, dwell, first, run[-1])
            want += w
            # After frame `first` the target is left (outside); a leave at `first` itself ends an
            # entry that began before.
            got += [(e["event"], e["seq"]) for e in c.events
                    if first < e["seq"] <= run[-1] and e["event"] in ("enter", "leave", "hit")]
            checked += run[-1] - first
        same = got == want
        if not same:
            print("got  %s\nwant %s" % (got[:8], want[:8]))
        check(same and len(want) >= 6 and checked >= 400, "enter/hit/leave events equal the rules applied to the coil stream",
              "%d frames in %d runs, %d events (%d enter, %d hit), first diff at %s" % (
                  checked, len(runs), len(got), sum(1 for e in got if e[0] == "enter"), sum(1 for e in got if e[0] == "hit"),
                  next((i for i, (x, y) in enumerate(zip(got, want)) if x != y), None)))
        check(any(e[0] == "enter" for e in want) and sum(1 for e in want if e[0] == "hit") < sum(1 for e in want if e[0] == "enter"),
              "the window has entries shorter than the dwell (no hit) and longer (hit)")
        worst = 0.0
        for s in scored:
            if s in c.coils:
                d = math.dist(t1(c.coils[s]), centre)
                r = c.targets[s]["targets"][0]
                worst = max(worst, abs(r["distance_mm"] - d))
                want_score = 1.0 if d <= radius else max(0.0, (outer - d) / (outer - radius))
                worst = max(worst, abs(r["score"] - want_score) * 10)  # score rounded to 1e-4
        check(worst < 1e-3, "each frame's distance and score are those of its T1 position", "worst %.2g" % worst)
        ev_t = {(e["event"], e["seq"]): e["t_device"] for e in c.events}
        check(all(abs(ev_t[k] - c.coils[k[1]]["t_device"]) < 1e-9 for k in got), "events carry their frame's device time")

        # 2. a sequence: here (reachable) and far (40 mm above), two trials each.
        far = dict(target, name="far", center_mm=[centre[0], centre[1], centre[2] + 40.0])
        here = dict(target, radius_mm=3.0)
        seq = {"order": ["here", "far"], "trials": 2, "trial_s": 1.5, "rest_s": 0.2}
        a = await c.ack({"type": "targets", "id": "set2", "set": {"targets": [here, far], "sequence": seq}})
        check(a and a["ok"], "a target set with a sequence is acked", a)
        a = await c.ack({"type": "command", "id": "go", "name": "targets_start"})
        check(a and a["ok"] and a["result"]["trials"] == 4, "targets_start is acked with the trial count", a)
        n0 = len(c.events)
        await c.pump(lambda c: any(e["event"] == "sequence_end" for e in c.events[n0:]), 15)
        seq_events = c.events[n0:]
        starts = [e for e in seq_events if e["event"] == "trial_start"]
        ends = [e for e in seq_events if e["event"] == "trial_end"]
        check([e["target"] for e in starts] == ["here", "far", "here", "far"] and [e["trial"] for e in ends] == [1, 2, 3, 4],
              "trials run in schedule order", [(e["target"], e.get("trial")) for e in starts])
        check(all(not e["hit"] and e["peak_score"] == 0 for e in ends if e["target"] == "far"),
              "the unreachable target is never hit")
        ok_tth = True
        for e in ends:
            if e["hit"]:
                start = next(s for s in starts if s["trial"] == e["trial"])
                hit = next(h for h in seq_events if h["event"] == "hit" and h.get("trial") == e["trial"])
                ok_tth &= abs(e["time_to_hit_s"] - (hit["t_device"] - start["t_device"])) < 1e-6
            else:
                ok_tth &= e["time_to_hit_s"] is None
        check(ok_tth, "time to hit = the hit's device time - the trial start's", [(e["target"], e["hit"], e["time_to_hit_s"]) for e in ends])
        a = await c.ack({"type": "command", "id": "again", "name": "targets_pause"})
        check(a and not a["ok"] and a["code"] == "unavailable" and "done" in a["error"],
              "a command that does not apply is refused with the sequence state", a)

        # 4. a bad set is refused naming the field; the set in force stays.
        bad = dict(target, radius_mm=-2)
        a = await c.ack({"type": "targets", "id": "bad", "set": {"targets": [bad]}})
        check(a and not a["ok"] and a["code"] == "bad_message" and "targets[0].radius_mm" in a["error"],
              "a bad radius gets a failed ack naming the field", a)
        a = await c.ack({"type": "targets", "id": "bad2", "set": {"targets": [dict(target, sensor="T9")]}})
        check(a and not a["ok"] and "targets[0].sensor" in a["error"], "an unknown sensor is named", a)
        await c.pump(None, 0.3)
        check(max(c.targets.items())[1]["targets"][0]["name"] == "here" and len(max(c.targets.items())[1]["targets"]) == 2,
              "the set in force stays after a refused one")
        return c, ends


def report_rows(log):
    p = subprocess.run([EMALIVE, "targets-report", "--csv", log], capture_output=True, text=True)
    check(p.returncode == 0, "targets-report reads the log", p.stderr.strip()[:200])
    return {r["target"]: r for r in csv.DictReader(io.StringIO(p.stdout))}, p


def template_part(rec, first_client):
    side = json.load(open(os.path.join(rec, "0001.json")))
    cfg = os.path.join(WORK, "template.json")
    json.dump({"recording": {"dir": rec}, "http": {"port": 0}}, open(cfg, "w"))
    serve, port, _ = start_serve("--config", cfg)

    async def run():
        async with websockets.connect("ws://127.0.0.1:%d/" % port, max_size=None) as ws:
            hello = json.loads(await ws.recv())
            check("template" in hello["streams"], "hello offers the template stream", hello["streams"])
            c = Client(ws)
            for bad, why in (("../0001.amp", "without '..'"), ("nosuch.amp", "no recording 'nosuch.amp'")):
                a = await c.ack({"type": "command", "id": "bad-" + bad, "name": "template_start", "args": {"file": bad}})
                check(a and not a["ok"] and a["code"] == "bad_message" and why in a["error"], "template_start refuses %s" % bad, a)
            templates, meshes = [], []
            await ws.send(json.dumps({"type": "subscribe", "streams": ["template"], "format": "json"}))
            a = await c.ack({"type": "command", "id": "tpl", "name": "template_start", "args": {"file": "0001.amp"}})
            check(a and a["ok"] and abs(a["result"]["duration_s"] - side["frames"] / 200.0) < 1e-6,
                  "template_start plays a recording of the recording folder", a)
            end = time.time() + 3
            while time.time() < end:
                m = await ws.recv()
                if isinstance(m, bytes):
                    if m[0] == 3:
                        meshes.append(m)
                    continue
                j = json.loads(m)
                if j["type"] == "template":
                    templates.append(j)
            bad_steps = [(a["seq"], a["sample"], b["seq"], b["sample"]) for a, b in zip(templates, templates[1:])
                         if b["sample"] != a["sample"] + (b["seq"] - a["seq"])]
            ok_step = not bad_steps
            if bad_steps:
                print("steps (seq, sample) -> (seq, sample) off: %s" % bad_steps[:5])
            check(len(templates) > 100 and ok_step, "template samples follow the live frames one for one",
                  "%d messages, samples %s..%s" % (len(templates), templates[0]["sample"] if templates else None,
                                                  templates[-1]["sample"] if templates else None))
            first_seq = side.get("first_seq", 0)
            worst, compared = 0.0, 0
            for t in templates:
                live = first_client.coils.get(first_seq + t["sample"])
                if not live:
                    continue
                for a_, b_ in zip(t["sensors"], live["sensors"]):
                    if a_["pos"][0] is not None and b_["pos"][0] is not None:
                        worst = max(worst, math.dist(a_["pos"], b_["pos"]))
                compared += 1
            # The template's solver runs sample by sample like the live one: the same input from
            # the same state, the same poses. Only if the template had to skip samples (a server
            # behind the live rate under a sanitizer) do its trackers start elsewhere, and then
            # converge to the same minimum within the solver's tolerance, not bit for bit.
            skipped = any(b["sample"] - a["sample"] > 1 for a, b in zip(templates, templates[1:]))
            bound = 0.05 if skipped else 1e-3
            check(compared > 100 and worst < bound, "the template's coils are those streamed live for the same frames",
                  "%d frames compared, worst %.2g mm (bound %g%s)" % (compared, worst, bound,
                                                                     ", samples skipped" if skipped else ""))
            V = hello["rig"]["tongue_vertices"]
            check(meshes and all(len(m) == 48 + 80 + 12 * V for m in meshes), "the template mesh arrives as binary kind 3",
                  "%d messages, %s bytes" % (len(meshes), len(meshes[0]) if meshes else None))
            a = await c.ack({"type": "command", "id": "stop", "name": "template_stop"})
            check(a and a["ok"], "template_stop is acked", a)
            n = 0
            end = time.time() + 0.5
            while time.time() < end:
                try:
                    m = await asyncio.wait_for(ws.recv(), 0.5)
                except asyncio.TimeoutError:
                    break
                if not isinstance(m, bytes) and json.loads(m)["type"] == "template":
                    n += 1
            check(n <= 2, "no template after template_stop", "%d after the stop" % n)

    try:
        asyncio.run(run())
    finally:
        stop(serve)


def main():
    rec = os.path.join(WORK, "rec")
    serve, port, log = start_serve("--record", rec)
    try:
        client, ends = asyncio.run(part_free_and_sequence(port, rec))
    finally:
        rc = stop(serve)
    check(rc == 0, "serve exits 0", "exit %d" % rc)

    # 3. the log beside the recording.
    logs = [f for f in os.listdir(rec) if f.endswith(".targets.jsonl")]
    check(logs == ["0001.targets.jsonl"], "the log is NNNN.targets.jsonl beside the recording", logs)
    lines = open(os.path.join(rec, logs[0])).read().splitlines() if logs else []
    sets = [l for l in lines if json.loads(l)["type"] == "target_set"]
    check(len(sets) >= 2, "the log holds each target set", "%d sets" % len(sets))
    events = [l for l in lines if json.loads(l)["type"] == "target_event"]
    if client.event_texts and client.event_texts[0] in events:
        i = events.index(client.event_texts[0])
        window = events[i:i + len(client.event_texts)]
        check(window == client.event_texts, "the log's events equal the streamed ones, text for text",
              "%d streamed, %d in the log window" % (len(client.event_texts), len(window)))
    else:
        check(False, "the client's first event is in the log")

    rows, p = report_rows(os.path.join(rec, logs[0])) if logs else ({}, None)
    print(p.stdout if p else "")
    for name in ("here", "far"):
        mine = [e for e in ends if e["target"] == name]
        hits = [e for e in mine if e["hit"]]
        r = rows.get(name, {})
        ok = (r and int(r["trials"]) == len(mine) and int(r["hits"]) == len(hits) and
              abs(float(r["mean_score"]) - sum(e["score"] for e in mine) / len(mine)) < 1e-5 and
              (not hits and r["mean_time_to_hit_s"] == "" or
               hits and abs(float(r["mean_time_to_hit_s"]) - sum(e["time_to_hit_s"] for e in hits) / len(hits)) < 1e-5))
        check(bool(ok), "targets-report figures for '%s' match the trial_end events" % name, r)

    # 4. control token and a bad --targets file.
    token = "0123456789abcdef-control"
    cfg = os.path.join(WORK, "token.json")
    json.dump({"security": {"control_token": token}, "http": {"port": 0}}, open(cfg, "w"))
    serve, port, _ = start_serve("--config", cfg)

    async def token_part():
        async with websockets.connect("ws://127.0.0.1:%d/" % port) as ws:
            c = Client(ws)
            s = {"targets": [{"name": "a", "sensor": "T1", "center_mm": [0, 0, 0]}]}
            a = await c.ack({"type": "targets", "id": "no", "set": s})
            check(a and not a["ok"] and a["code"] == "unauthorized", "with a control token, a set without it is refused", a)
            a = await c.ack({"type": "targets", "id": "yes", "token": token, "set": s})
            check(a and a["ok"], "with the token it is taken", a)

    try:
        asyncio.run(token_part())
    finally:
        stop(serve)
    bad = os.path.join(WORK, "bad.json")
    json.dump({"targets": [{"name": "a", "sensor": "T1", "center_mm": [0, 0]}]}, open(bad, "w"))
    p = subprocess.run([EMALIVE, "serve", "--port", "0", "--targets", bad], capture_output=True, text=True, timeout=60)
    check(p.returncode == 1 and "targets[0].center_mm" in p.stderr, "serve --targets with a bad file exits 1 naming the field",
          "exit %d: %s" % (p.returncode, p.stderr.strip()[:160]))

    template_part(rec, client)

    if failures:
        print("FAILED: %d check(s); work folder %s" % (len(failures), WORK))
        return 1
    print("all target checks held")
    return 0


if __name__ == "__main__":
    sys.exit(main())
