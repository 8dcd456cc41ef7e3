#!/usr/bin/python3
"""soak: `emalive serve` on the fake device under a swarm of misbehaving clients, with figures.

    /usr/bin/python3 tests/soak/soak.py EMALIVE --seconds 120 [--swarm 12] [--seed 1]
        [--work DIR] [--tsv build/reliability/soak.tsv]

Set-up: socat makes a pseudo-terminal pair; `emalive serve --source serial:B --record DIR` reads
one end, `emalive fake-device --serial A` (synth: source, 200 Hz) writes the other. One steady
client (its own process) reads binary coils at the full rate for the whole run and logs each
frame's server latency (t_sent - t_received, both server clocks) and end-to-end latency (client
receive time - t_received). A swarm process (tests/soak/soak_client.py) keeps --swarm clients
connecting, subscribing (coils/bvh/mesh, json/binary, random rates), stalling (no reads for up to
8 s: longer than the hub's 5 s slow-consumer limit, so some are closed with 4000) and leaving at
random (clean close or dropped TCP connection).

Phases: warm-up (a quarter of the run, at least 5 s, at most 60 s) with the swarm; swarm stopped,
server quiet (only the steady client connected) -> baseline RSS and open fds; main phase with the
swarm in four rounds, each followed by a quiet sample of RSS and fds (the series is printed);
the last one is the final figure. Then the device stops, then serve.

Checks (exit 1 if any fails):
  recording: frames in the .amp == frames the fake device sent == last_seq - first_seq + 1, no
             gaps, no frames dropped by the recorder, sidecar complete;
  rss:       final VmRSS < 1.05 x baseline (both taken quiet, so open connections do not count);
  fds:       final open fds == baseline, each the fds that stay open over ten looks 0.1 s apart
             (the recorder rewrites its sidecar every second; a moment's fd is no leak, and a
             single look once counted one: 14 14 15 14 15);
  work:      the server's CPU time per frame, measured quiet (only the steady client connected,
             over a 4 s window) after the warm-up and after each round: the last <= max(2 x
             the first, first + 50 us). That is what a soak must catch (a queue that grows,
             work that grows with uptime or with the number of clients seen) measured as work
             rather than as wall-clock time: the sum of the threads' run time (schedstat, ns)
             does not count the time the scheduler gives to other processes, which on a shared
             2-core machine sets a latency p99 (one burst of preemptions doubled a quarter's
             p99, 2.5 -> 6.0 ms; the same code gave 2.2 -> 1.3 ms on the rerun). Run time still
             depends on the caches other processes share: with a compile beside the soak the
             quiet samples went 659 532 406 375 397 us/frame; alone they stay within ~10 %.
  The server latency (t_sent - t_received, both server clocks) and the end-to-end latency
  (includes the Python client): p99 of the first and last quarter of the main phase, each as
  the median of four sub-windows' p99 and raw, are printed as figures, not checked.
"""
import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))


def rss_kb(pid):
    m = re.search(r"VmRSS:\s+(\d+) kB", open("/proc/%d/status" % pid).read())
    return int(m.group(1))


def fd_targets(pid):
    """What the process's open fds point to (sockets, files, pipes), sorted."""
    out = []
    for fd in os.listdir("/proc/%d/fd" % pid):
        try:
            out.append(os.readlink("/proc/%d/fd/%s" % (pid, fd)))
        except FileNotFoundError:
            pass  # closed meanwhile
    return sorted(out)


def persistent_fds(pid, samples=10, interval_s=0.1):
    """The open fds that stay open: the fewest over `samples` looks `interval_s` apart. A leak
    stays; what is open for a moment does not count (the recorder rewrites its sidecar every
    sync interval, an HTTP /metrics request of ours may not be closed yet)."""
    best = None
    for _ in range(samples):
        t = fd_targets(pid)
        if best is None or len(t) < len(best):
            best = t
        time.sleep(interval_s)
    return best


def cpu_ns(pid):
    """The run time of all of the process's threads so far (ns; /proc/PID/task/*/schedstat)."""
    total = 0
    for tid in os.listdir("/proc/%d/task" % pid):
        try:
            total += int(open("/proc/%d/task/%s/schedstat" % (pid, tid)).read().split()[0])
        except (FileNotFoundError, ProcessLookupError):
            pass  # a thread that ended meanwhile
    return total


def quiet_cpu_per_frame_us(pid, port, seconds=4.0):
    """CPU time per processed frame over `seconds` (microseconds)."""
    f0, c0 = metrics(port)["emalive_frames_processed_total"], cpu_ns(pid)
    time.sleep(seconds)
    f1, c1 = metrics(port)["emalive_frames_processed_total"], cpu_ns(pid)
    return (c1 - c0) / 1e3 / max(1.0, f1 - f0)


def metrics(port):
    text = urllib.request.urlopen("http://127.0.0.1:%d/metrics" % port, timeout=5).read().decode()
    out = {}
    for line in text.splitlines():
        if line.startswith("#") or " " not in line:
            continue
        k, v = line.rsplit(" ", 1)
        try:
            out[k] = float(v)
        except ValueError:
            pass
    return out


def wait_quiet(port, clients, timeout_s=20.0):
    """Waits until the hub reports `clients` open connections, then a settle second."""
    end = time.time() + timeout_s
    while time.time() < end:
        if metrics(port).get("emalive_clients") == clients:
            time.sleep(1.0)
            return True
        time.sleep(0.2)
    return False


def percentile(values, q):
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))]


def windowed_p99(values, windows=4):
    """Median of the p99s of `windows` consecutive equal parts of values (0 when empty)."""
    if not values:
        return 0.0
    n = len(values)
    parts = [values[k * n // windows:(k + 1) * n // windows] for k in range(windows)]
    p99s = sorted(percentile(p, 0.99) for p in parts if p)
    mid = len(p99s) // 2
    return p99s[mid] if len(p99s) % 2 else 0.5 * (p99s[mid - 1] + p99s[mid])


def wait_for(pattern, path, timeout_s, what):
    end = time.time() + timeout_s
    while time.time() < end:
        if os.path.exists(path):
            m = re.search(pattern, open(path, errors="replace").read())
            if m:
                return m
        time.sleep(0.1)
    raise SystemExit("soak: %s did not appear in %s:\n%s" % (what, path, open(path, errors="replace").read() if os.path.exists(path) else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("emalive")
    ap.add_argument("--seconds", type=float, default=120)
    ap.add_argument("--swarm", type=int, default=12)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--work", default=None)
    ap.add_argument("--tsv", default=None, help="append the reliability rows here")
    args = ap.parse_args()

    import tempfile
    work = args.work or tempfile.mkdtemp(prefix="emalive-soak-")
    os.makedirs(work, exist_ok=True)
    warm_s = max(5.0, min(60.0, args.seconds / 4))
    main_s = max(5.0, args.seconds - warm_s)
    procs = []

    def spawn(cmd, name, merge=False):
        out = open(os.path.join(work, name + ".out"), "w")
        p = subprocess.Popen(cmd, stdout=out, stderr=out if merge else open(os.path.join(work, name + ".err"), "w"))
        procs.append(p)
        return p

    try:
        dev_end, srv_end = os.path.join(work, "dev"), os.path.join(work, "srv")
        spawn(["socat", "pty,raw,echo=0,link=" + dev_end, "pty,raw,echo=0,link=" + srv_end], "socat")
        end = time.time() + 10
        while not (os.path.exists(dev_end) and os.path.exists(srv_end)) and time.time() < end:
            time.sleep(0.05)
        rec = os.path.join(work, "rec")
        srv = spawn([args.emalive, "serve", "--source", "serial:" + srv_end, "--port", "0",
                     "--record", rec], "serve", merge=True)
        port = int(wait_for(r"listening on http://127\.0\.0\.1:(\d+)/", os.path.join(work, "serve.out"), 15,
                            "the serve port").group(1))
        dev = spawn([args.emalive, "fake-device", "--serial", dev_end, "--source", "synth:seed=%d&noise=0.0004" % args.seed],
                    "device")
        url = "ws://127.0.0.1:%d/" % port
        lat_log = os.path.join(work, "steady.tsv")
        steady = spawn(["/usr/bin/python3", os.path.join(HERE, "soak_client.py"), "steady", url, "--log", lat_log], "steady")
        if not wait_quiet(port, 1):
            raise SystemExit("soak: the steady client did not connect")

        def swarm(seconds, seed):
            p = subprocess.run(["/usr/bin/python3", os.path.join(HERE, "soak_client.py"), "swarm", url,
                                "--seconds", str(seconds), "--clients", str(args.swarm), "--seed", str(seed)],
                               capture_output=True, text=True, timeout=seconds + 60)
            if p.returncode != 0:
                raise SystemExit("soak: swarm failed:\n" + p.stdout + p.stderr)
            return json.loads(p.stdout)

        print("soak: serve pid %d on port %d, warm-up %.0f s, main %.0f s, %d swarm clients"
              % (srv.pid, port, warm_s, main_s, args.swarm), flush=True)
        s1 = swarm(warm_s, args.seed)
        if not wait_quiet(port, 1):
            raise SystemExit("soak: clients still open after the warm-up swarm left")
        cpu_series = [quiet_cpu_per_frame_us(srv.pid, port)]
        fds0 = persistent_fds(srv.pid)
        rss0, fd0, t_main0 = rss_kb(srv.pid), len(fds0), time.time()
        # The main phase in four rounds, sampled quiet after each: the series shows whether
        # memory levels off (allocator caches) or keeps growing (a leak).
        s2, rss_series, fd_series, quiet = {}, [rss0], [fd0], True
        for r in range(4):
            for k, v in swarm(main_s / 4, args.seed + 1 + r).items():
                s2[k] = s2.get(k, 0) + v if k != "error_kinds" else s2.get(k, []) + v
            quiet = wait_quiet(port, 1) and quiet
            cpu_series.append(quiet_cpu_per_frame_us(srv.pid, port))
            rss_series.append(rss_kb(srv.pid))
            fds1 = persistent_fds(srv.pid)
            fd_series.append(len(fds1))
        t_main1 = time.time()
        rss1, fd1 = rss_series[-1], fd_series[-1]
        m = metrics(port)

        steady.send_signal(signal.SIGTERM)
        steady.wait(10)
        dev.send_signal(signal.SIGTERM)
        dev.wait(10)
        time.sleep(1.0)  # the last bytes through socat and the link decoder
        srv.send_signal(signal.SIGTERM)
        srv_rc = srv.wait(30)
        dev_err = open(os.path.join(work, "device.err")).read()
        sent = int(re.search(r"sent (\d+) frames", dev_err).group(1))
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.kill()
                p.wait()

    side_path = sorted(f for f in os.listdir(rec) if f.endswith(".json"))[0]
    side = json.load(open(os.path.join(rec, side_path)))
    amp_frames = os.path.getsize(os.path.join(rec, side["amp_file"])) // (12 * 6 * 4)

    # Steady client: "t_recv<TAB>seq<TAB>server_latency_s<TAB>e2e_latency_s" per frame.
    rows = [tuple(float(x) for x in l.split("\t")) for l in open(lat_log) if l.strip()]
    main_rows = [r for r in rows if t_main0 <= r[0] <= t_main1]
    q = (t_main1 - t_main0) / 4
    first = [r for r in main_rows if r[0] < t_main0 + q]
    last = [r for r in main_rows if r[0] >= t_main1 - q]
    p99_srv_first, p99_srv_last = percentile([r[2] for r in first], 0.99) * 1e3, percentile([r[2] for r in last], 0.99) * 1e3
    med_first, med_last = windowed_p99([r[2] for r in first]) * 1e3, windowed_p99([r[2] for r in last]) * 1e3
    p99_e2e_first, p99_e2e_last = percentile([r[3] for r in first], 0.99) * 1e3, percentile([r[3] for r in last], 0.99) * 1e3
    seqs = [int(r[1]) for r in rows]
    steady_skipped = sum(b - a - 1 for a, b in zip(seqs, seqs[1:]) if b > a + 1)

    rec_ok = (srv_rc == 0 and side.get("complete") is True and side["gaps"] == [] and
              side["recorder"]["dropped_frames"] == 0 and amp_frames == side["frames"] == sent and
              side.get("last_seq", -1) - side.get("first_seq", 0) + 1 == sent)
    rss_growth = (rss1 - rss0) / rss0
    rss_ok = rss_growth < 0.05
    fd_ok = quiet and fd1 == fd0
    cpu_limit = max(2.0 * cpu_series[0], cpu_series[0] + 50.0)
    cpu_ok = quiet and len(first) > 100 and len(last) > 100 and cpu_series[-1] <= cpu_limit
    swarm_tot = {k: s1.get(k, 0) + s2.get(k, 0) for k in s2 if k != "error_kinds"}
    swarm_tot["error_kinds"] = s1.get("error_kinds", []) + s2.get("error_kinds", [])

    fig_rec = ("device sent %d, recorded %d (sidecar %d, seq %s..%s), gaps %d, recorder drops %d, serve exit %d"
               % (sent, amp_frames, side["frames"], side.get("first_seq"), side.get("last_seq"), len(side["gaps"]),
                  side["recorder"]["dropped_frames"], srv_rc))
    fig_rss = "VmRSS %.1f MB after warm-up, %.1f MB at end (%+.2f %%); quiet samples %s MB" % (
        rss0 / 1024, rss1 / 1024, 100 * rss_growth, " ".join("%.1f" % (x / 1024) for x in rss_series))
    fd_new = sorted(set(fds1) - set(fds0))
    fig_fd = "open fds %d after warm-up, %d at end%s; quiet samples %s%s" % (
        fd0, fd1, "" if quiet else " (server not quiet)", " ".join(str(x) for x in fd_series),
        "; new at end: " + " ".join(fd_new) if fd_new else "")
    fig_cpu = ("server CPU %.0f us/frame after warm-up, %.0f us/frame at end (limit %.0f); quiet samples %s us/frame"
               % (cpu_series[0], cpu_series[-1], cpu_limit, " ".join("%.0f" % x for x in cpu_series)))
    fig_lat = ("server p99 (median of 4 sub-windows) %.2f ms first quarter, %.2f ms last quarter; "
               "raw quarter p99 %.2f / %.2f ms; e2e p99 %.2f / %.2f ms; %d frames, %d skipped"
               % (med_first, med_last, p99_srv_first, p99_srv_last, p99_e2e_first, p99_e2e_last, len(rows),
                  steady_skipped))
    fig_swarm = ("%d connections, %d subscribes, %d stalls, %d closed by server (4000: %d), %d clean leaves, %d aborts, %d errors; "
                 "hub: %d slow closes, %d skipped frames, %d hub drops, %d queue drops"
                 % (swarm_tot["connects"], swarm_tot["subscribes"], swarm_tot["stalls"], swarm_tot["server_closes"],
                    swarm_tot["closes_4000"], swarm_tot["leaves"], swarm_tot["aborts"], swarm_tot["errors"],
                    m.get("emalive_slow_client_closes_total", -1), m.get("emalive_client_frames_skipped_total", -1),
                    m.get("emalive_hub_drops_total", -1), m.get("emalive_queue_drops_total", -1)))
    checks = [("soak: recording complete", rec_ok, fig_rec),
              ("soak: RSS growth < 5 % after warm-up", rss_ok, fig_rss),
              ("soak: no fd leak", fd_ok, fig_fd),
              ("soak: CPU per frame unchanged", cpu_ok, fig_cpu)]
    what = "serve on fake-device over socat PTY, recorder on, %.0f s (%.0f s warm-up), swarm of %d" % (
        args.seconds, warm_s, args.swarm)
    print("soak: swarm: " + fig_swarm)
    if swarm_tot["errors"]:
        print("soak: swarm errors: %s" % swarm_tot["error_kinds"][:5])
    for name, ok, fig in checks:
        print("%-42s %s  %s" % (name, "held" if ok else "FAILED", fig))
    print("%-42s %s  %s" % ("soak: latency (figure)", "     ", fig_lat))
    if args.tsv:
        os.makedirs(os.path.dirname(os.path.abspath(args.tsv)), exist_ok=True)
        with open(args.tsv, "w") as f:
            for name, ok, fig in checks:
                f.write("%s\t%s\t%s\t%s\n" % (name, what, "yes" if ok else "no", fig))
            f.write("soak: client swarm\t%s\t%s\t%s\n" % (what, "yes" if swarm_tot["errors"] == 0 else "no", fig_swarm))
            f.write("soak: latency (figure, not checked)\t%s\t-\t%s\n" % (what, fig_lat))
    if not all(ok for _, ok, _ in checks) or swarm_tot["errors"]:
        print("soak: FAILED (work folder %s)" % work)
        return 1
    if not args.work:
        import shutil
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
