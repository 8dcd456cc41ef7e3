#!/usr/bin/python3
"""bench-devices: the live pipeline fed by the simulated network devices, at the rates of the
real ones, with the rig and its collision pass on.

    /usr/bin/python3 bench/bench_devices.py BUILD/server/cli/emalive [--seconds 10] [--clients 1,8]
        [--sweep ../shared/data/ag501-greek/0021.pos]

Cases (each: `emalive fake-device` -> `emalive serve` over loopback TCP -> N WebSocket clients):
  200 Hz  AG500 over cs5 (amplitudes, solved by emalive), the built-in session, default rig
  250 Hz  AG501 over cs5 (Carstens' poses, 16-channel replies), the AG501 sweep, the AG501 rig
  400 Hz  NDI Wave over RTC3D, the AG501 sweep re-timed to 400 Hz, the AG501 rig
(the AG501 rig is config/rigs/ag501-greek.json with the default rig's collision pass added.)
For each case and client count it prints, as figures (no pass/fail):
  - per-stage latency p50/p99 (the server's own: solve/poses, head, rig, palate, all processing);
  - device-in -> WebSocket-out p50/p99 over every frame every client got (t_sent - t_received of
    the binary coils header: the server's clocks only), and the same at the client (e2e, incl.
    loopback and the client);
  - frames received vs sent by the device, gaps the source counted;
  - the server's CPU (share of one core) and each core's busy share over the run.
The clients are bench/ws_load_client (C++, epoll; built with the benchmarks): 8 Python clients
would take more of the 2 cores than the server itself. The AG501 cases need the sweep (skipped
without it). --realtime N runs serve with pipeline.realtime_priority N (needs CAP_SYS_NICE).
"""
import argparse, json, os, re, subprocess, sys, tempfile, time, urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_serve import proc_cpu_s  # noqa: E402  (the server's CPU time, shared with bench_serve)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def core_times():
    out = {}
    for line in open("/proc/stat"):
        if re.match(r"cpu\d", line):
            f = line.split()
            v = list(map(int, f[1:]))
            out[f[0]] = (sum(v) - v[3] - v[4], sum(v))  # busy, total (idle and iowait are not busy)
    return out


def start(args, pattern, log):
    p = subprocess.Popen(args, stdout=open(log, "w"), stderr=subprocess.STDOUT)
    end = time.time() + 30
    while time.time() < end:
        m = re.search(pattern, open(log).read())
        if m:
            return p, m
        time.sleep(0.05)
    p.kill()
    raise SystemExit("no %r in %s" % (pattern, open(log).read()))


def busy_between(cores0, cores1):
    return ["%s %.0f %%" % (c, 100.0 * (cores1[c][0] - cores0[c][0]) / max(1, cores1[c][1] - cores0[c][1]))
            for c in sorted(cores1)]


def measure(port, n_clients, seconds, server_pid, mesh, load_client):
    """One client (0) also takes the int16 mesh stream (a viewer) when mesh; the others coils only."""
    args = [load_client, str(port), str(n_clients), str(seconds)] + (["--mesh"] if mesh else [])
    p = subprocess.Popen(args, stdout=subprocess.PIPE, text=True)
    time.sleep(1.0)  # the client's own settling second
    cpu0, t0, cores0 = proc_cpu_s(server_pid), time.time(), core_times()
    time.sleep(seconds)
    cpu1, t1, cores1 = proc_cpu_s(server_pid), time.time(), core_times()
    out = json.loads(p.communicate(timeout=30)[0])
    return out, (cpu1 - cpu0) / (t1 - t0), busy_between(cores0, cores1)


def run_case(emalive, name, protocol, source, layout, rig, fake_layout, n_clients, seconds, work, mesh, load_client):
    fake, m = start([emalive, "fake-device", "--protocol", protocol, "--listen", "127.0.0.1:0", "--source", source,
                     "--layout", fake_layout], r"listening on 127\.0\.0\.1:(\d+)", os.path.join(work, "fake.log"))
    cfg = os.path.join(work, "serve.json")
    json.dump({"source": "%s:127.0.0.1:%s" % (protocol, m.group(1)), "layout": layout, "rig": rig,
               "http": {"port": 0}, "pipeline": {"realtime_priority": REALTIME[0]}}, open(cfg, "w"))
    log = os.path.join(work, "serve.log")
    serve, m = start([emalive, "serve", "--config", cfg], r"listening on http://127\.0\.0\.1:(\d+)/", log)
    port = int(m.group(1))
    try:
        # measure with the collision pass on (its fields are built in the background at start)
        end = time.time() + 60
        while "collision with palate and teeth on" not in open(log).read() and time.time() < end:
            time.sleep(0.1)
        collision = "collision with palate and teeth on" in open(log).read()
        r, cpu, busy = measure(port, n_clients, seconds, serve.pid, mesh, load_client)
        status = json.loads(urllib.request.urlopen("http://127.0.0.1:%d/api/status" % port, timeout=5).read())
    finally:
        serve.terminate(); serve.wait(10)
        fake.terminate(); fake.wait(10)
    lat = status["latency_ms"]
    stages = ", ".join("%s %.3f/%.3f" % (s["stage"], s["p50"], s["p99"]) for s in lat["stages"])
    src = status["source"]
    print("%s, %d client%s%s%s: measured %.1f Hz | stages p50/p99 ms: %s; processing %.3f/%.3f | device-in -> WS-out "
          "p50 %.3f ms p99 %.3f ms (client e2e p50 %.3f p99 %.3f) | frames %d of %d, source gaps %d | server cpu %.1f %% "
          "of a core | cores: %s"
          % (name, n_clients, "" if n_clients == 1 else "s", " (one also takes the mesh)" if mesh else "",
             "" if collision else " (collision NOT on)",
             src["device"]["measured_rate_hz"], stages, lat["processing_p50"], lat["processing_p99"],
             r["server_p50_ms"], r["server_p99_ms"], r["e2e_p50_ms"], r["e2e_p99_ms"], r["frames"], r["span"],
             src["counters"]["gaps"], 100 * cpu, ", ".join(busy)), flush=True)


REALTIME = [0]  # pipeline.realtime_priority of the serve runs (--realtime)


def collision_rig(work):
    """config/rigs/ag501-greek.json with the collision pass of config/rigs/mngu0.json (both on the demo
    meshes): the AG501 cases then run the rig as a lab would, with collision on."""
    rigs = os.path.join(ROOT, "config", "rigs")
    rig = json.load(open(os.path.join(rigs, "ag501-greek.json")))
    rig["collision"] = json.load(open(os.path.join(rigs, "mngu0.json")))["collision"]
    for k, v in rig["meshes"].items():
        rig["meshes"][k] = os.path.normpath(os.path.join(rigs, v))
    for k in ("maxilla", "mandible"):
        rig["meshes"].setdefault(k, os.path.normpath(os.path.join(rigs, "..", "assets", k + ".ply")))
    path = os.path.join(work, "ag501-greek-collision.json")
    json.dump(rig, open(path, "w"))
    return path


def main():
    p = argparse.ArgumentParser()
    p.add_argument("emalive")
    p.add_argument("--seconds", type=float, default=10)
    p.add_argument("--clients", default="1,8")
    p.add_argument("--sweep", default=os.path.join(ROOT, "..", "shared", "data", "ag501-greek", "0021.pos"))
    p.add_argument("--cases", default="200,250,400")
    p.add_argument("--no-mesh", action="store_true", help="coils only (else client 0 also takes the int16 mesh)")
    p.add_argument("--realtime", type=int, default=0, help="pipeline.realtime_priority for serve (0: normal scheduling)")
    a = p.parse_args()
    REALTIME[0] = a.realtime
    load_client = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(a.emalive)), "..", "..", "bench",
                                                "ws_load_client"))
    if not os.path.exists(load_client):
        raise SystemExit("%s is not built (it is built with the benchmarks, EMALIVE_BENCH=ON)" % load_client)
    ag501_rig = collision_rig(tempfile.mkdtemp(prefix="bench-devices-"))
    cases = {
        "200": ("200 Hz AG500 (cs5, amplitudes)", "cs5", "replay:builtin?loop=1", "mngu0", "demo", "mngu0"),
        "250": ("250 Hz AG501 (cs5, poses)", "cs5", "replay:%s?loop=1" % a.sweep, "ag501-greek", ag501_rig, "ag501-16"),
        "400": ("400 Hz NDI Wave (RTC3D)", "rtc3d", "replay:%s?loop=1&rate=400" % a.sweep, "ag501-greek", ag501_rig, "ag501-16"),
    }
    with tempfile.TemporaryDirectory() as work:
        for key in a.cases.split(","):
            name, protocol, source, layout, rig, fake_layout = cases[key]
            if key != "200" and not os.path.exists(a.sweep):
                print("%s: skipped (no %s)" % (name, a.sweep))
                continue
            for n in [int(x) for x in a.clients.split(",") if x]:
                run_case(a.emalive, name, protocol, source, layout, rig, fake_layout, n, a.seconds, work, not a.no_mesh,
                         load_client)


if __name__ == "__main__":
    main()
