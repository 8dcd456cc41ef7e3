#!/usr/bin/python3
"""bench-serve: latency of `emalive serve` from device frame in to WebSocket frame out.

    /usr/bin/python3 bench/bench_serve.py BUILD/server/cli/emalive [--seconds 10] [--clients 1,8,32]

For each client count it starts `emalive serve` (its default source: the built-in session replayed
at 200 Hz; binary coils),
connects N clients (Debian's python3-websockets, one asyncio process), and reports per frame:
  server: t_sent - t_received   (device frame in -> handed to the socket, server clocks only)
  e2e:    client receive time - t_received (includes loopback and this Python client)
as p50/p99 in ms over all clients, frames received vs expected, skipped frames, and the
server's CPU (fraction of one core) and peak RSS (VmHWM). Figures, not pass/fail.

Mesh viewers (60 Hz, int16 by default) run in --client-procs separate processes so that the
Python clients are not the bottleneck; --find-mesh-limit steps the viewer count up (by 25 from
the first --mesh-viewers count) until a viewer is skipped frames, gets < 95 % of its rate or the
server needs more than one core, and prints the largest count that held.
"""
import argparse, asyncio, json, os, re, struct, subprocess, sys, time

import websockets

HEADER = struct.Struct("<BBHIQdddd")


def proc_cpu_s(pid):
    f = open("/proc/%d/stat" % pid).read().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


def proc_hwm_mb(pid):
    m = re.search(r"VmHWM:\s+(\d+) kB", open("/proc/%d/status" % pid).read())
    return int(m.group(1)) / 1024.0


async def client(url, seconds, server_lat, e2e_lat, counts, ready):
    async with websockets.connect(url, max_size=2**24) as ws:
        await ws.recv()  # hello
        await ws.send(json.dumps({"type": "subscribe", "streams": ["coils"], "format": "binary"}))
        ready.append(1)
        n, first, last = 0, None, None
        end = time.time() + seconds + 1.0
        while time.time() < end:
            try:
                msg = await asyncio.wait_for(ws.recv(), 2)
            except asyncio.TimeoutError:
                break
            now = time.time()
            if not isinstance(msg, bytes):
                continue
            kind, _, _, _, seq, t_dev, t_rec, t_proc, t_sent = HEADER.unpack_from(msg)
            if kind != 1:
                continue
            server_lat.append(t_sent - t_rec)
            e2e_lat.append(now - t_rec)
            first = seq if first is None else first
            last = seq
            n += 1
        counts.append((n, (last - first + 1) if first is not None else 0))


async def mesh_viewer(url, seconds, counts, ready, encoding):
    async with websockets.connect(url, max_size=2**24) as ws:
        await ws.recv()
        await ws.send(json.dumps({"type": "subscribe", "streams": ["mesh"], "rate": 60, "mesh_encoding": encoding}))
        ready.append(1)
        n, end = 0, time.time() + seconds + 1.0
        while time.time() < end:
            try:
                msg = await asyncio.wait_for(ws.recv(), 2)
            except asyncio.TimeoutError:
                break
            if isinstance(msg, bytes) and msg[0] == 2:
                n += 1
        counts.append(n)


def mesh_viewer_process(url, n, seconds, encoding, conn):
    """One client process: n mesh viewers on one asyncio loop; sends their frame counts back."""
    async def all_viewers():
        counts, ready = [], []
        tasks = [asyncio.create_task(mesh_viewer(url, seconds, counts, ready, encoding)) for _ in range(n)]
        while len(ready) < n:
            await asyncio.sleep(0.05)
        conn.send("ready")
        await asyncio.gather(*tasks)
        return counts
    conn.send(asyncio.run(all_viewers()))


def run_mesh(emalive, n_viewers, seconds, encoding, client_procs):
    """Returns (held, summary line)."""
    import multiprocessing, urllib.request
    proc = subprocess.Popen([emalive, "serve", "--port", "0"], stdout=subprocess.PIPE, text=True)
    port = None
    for line in proc.stdout:
        m = re.search(r"listening on http://127.0.0.1:(\d+)/", line)
        if m:
            port = int(m.group(1))
            break
    url = "ws://127.0.0.1:%d/" % port
    procs, pipes = [], []
    per = [n_viewers // client_procs + (1 if i < n_viewers % client_procs else 0) for i in range(client_procs)]
    for k in [k for k in per if k]:
        a, b = multiprocessing.Pipe()
        pr = multiprocessing.Process(target=mesh_viewer_process, args=(url, k, seconds, encoding, b))
        pr.start()
        procs.append(pr)
        pipes.append(a)
    for a in pipes:
        a.recv()  # "ready"
    skipped0 = int(re.search(r"^emalive_client_frames_skipped_total (\d+)",
                             urllib.request.urlopen("http://127.0.0.1:%d/metrics" % port, timeout=5).read().decode(), re.M).group(1))
    cpu0, t0 = proc_cpu_s(proc.pid), time.time()
    time.sleep(seconds)
    cpu1, t1 = proc_cpu_s(proc.pid), time.time()
    text = urllib.request.urlopen("http://127.0.0.1:%d/metrics" % port, timeout=5).read().decode()
    skipped = int(re.search(r"^emalive_client_frames_skipped_total (\d+)", text, re.M).group(1)) - skipped0
    counts = [c for a in pipes for c in a.recv()]
    for pr in procs:
        pr.join()
    hwm = proc_hwm_mb(proc.pid)
    proc.terminate()
    proc.wait(timeout=10)
    per_viewer_hz = sum(counts) / max(1, n_viewers) / (seconds + 1.0)
    cpu = (cpu1 - cpu0) / (t1 - t0)
    want_hz = 200.0 / round(200.0 / 60)
    held = skipped == 0 and min(counts or [0]) / (seconds + 1.0) >= 0.95 * want_hz and cpu <= 1.0
    line = ("mesh viewers %3d (%s, 60 Hz, %d client processes): %.1f Hz per viewer (slowest %.1f) | skipped %d | "
            "server cpu %.1f %% of a core | peak RSS %.1f MB | %s"
            % (n_viewers, encoding, len(procs), per_viewer_hz, min(counts or [0]) / (seconds + 1.0), skipped,
               100 * cpu, hwm, "held" if held else "NOT held"))
    print(line, flush=True)
    return held


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))] * 1e3 if v else float("nan")


async def run_case(emalive, n_clients, seconds):
    proc = subprocess.Popen([emalive, "serve", "--port", "0"], stdout=subprocess.PIPE, text=True)
    port = None
    for line in proc.stdout:
        m = re.search(r"listening on http://127.0.0.1:(\d+)/", line)
        if m:
            port = int(m.group(1))
            break
    url = "ws://127.0.0.1:%d/" % port
    server_lat, e2e_lat, counts, ready = [], [], [], []
    tasks = [asyncio.create_task(client(url, seconds, server_lat, e2e_lat, counts, ready)) for _ in range(n_clients)]
    while len(ready) < n_clients:
        await asyncio.sleep(0.05)
    cpu0, t0 = proc_cpu_s(proc.pid), time.time()
    await asyncio.sleep(seconds)
    cpu1, t1 = proc_cpu_s(proc.pid), time.time()
    await asyncio.gather(*tasks)
    hwm = proc_hwm_mb(proc.pid)
    skipped = None
    try:
        import urllib.request
        text = urllib.request.urlopen("http://127.0.0.1:%d/metrics" % port, timeout=5).read().decode()
        skipped = int(re.search(r"^emalive_client_frames_skipped_total (\d+)", text, re.M).group(1))
    except Exception:
        pass
    proc.terminate()
    proc.wait(timeout=10)
    got = sum(c[0] for c in counts)
    span = sum(c[1] for c in counts)
    print("clients %3d: server p50 %.3f ms p99 %.3f ms | e2e p50 %.3f ms p99 %.3f ms | frames %d of %d | skipped %s | cpu %.1f %% of a core | peak RSS %.1f MB"
          % (n_clients, pct(server_lat, .5), pct(server_lat, .99), pct(e2e_lat, .5), pct(e2e_lat, .99),
             got, span, skipped, 100 * (cpu1 - cpu0) / (t1 - t0), hwm), flush=True)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("emalive")
    p.add_argument("--seconds", type=float, default=10)
    p.add_argument("--clients", default="1,8,32")
    p.add_argument("--mesh-viewers", default="50", help="counts of 60 Hz mesh viewers to try ('' = none)")
    p.add_argument("--mesh-encoding", default="int16")
    p.add_argument("--client-procs", type=int, default=4, help="processes the mesh viewers are spread over")
    p.add_argument("--find-mesh-limit", action="store_true", help="step the mesh viewer count up until it fails")
    a = p.parse_args()
    for n in [int(x) for x in a.clients.split(",") if x]:
        asyncio.run(run_case(a.emalive, n, a.seconds))
    counts = [int(x) for x in a.mesh_viewers.split(",") if x]
    if a.find_mesh_limit and counts:
        n, best = counts[0], 0
        while run_mesh(a.emalive, n, a.seconds, a.mesh_encoding, a.client_procs):
            best, n = n, n + 25
        print("mesh viewers sustained without drops: %d (the next step, %d, did not hold)" % (best, n), flush=True)
    else:
        for n in counts:
            run_mesh(a.emalive, n, a.seconds, a.mesh_encoding, a.client_procs)


if __name__ == "__main__":
    main()
