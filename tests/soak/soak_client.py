#!/usr/bin/python3
"""The clients of the soak (tests/soak/soak.py), Debian's python3-websockets.

    soak_client.py steady URL --log FILE
        One well-behaved client: binary coils at the full rate until SIGTERM; appends
        "t_recv<TAB>seq<TAB>server_latency_s<TAB>e2e_latency_s" per frame to FILE.
    soak_client.py swarm URL --seconds S --clients N [--seed K]
        Keeps N misbehaving clients alive for S seconds (each one, when it ends, is replaced):
        connect, maybe subscribe (random streams, format, rate), read, stall (stop reading for
        0.5-8 s), leave (close, or drop the TCP connection without a close frame). Then closes
        every client and prints the counts as one JSON object on stdout.
"""
import argparse
import asyncio
import json
import random
import signal
import struct
import sys
import time

import websockets

HEADER = struct.Struct("<BBHIQdddd")  # kind, version, flags, payload bytes, seq, t_dev, t_rec, t_proc, t_sent


async def steady(args):
    stop = asyncio.Event()
    asyncio.get_running_loop().add_signal_handler(signal.SIGTERM, stop.set)
    log = open(args.log, "w", buffering=1)
    async with websockets.connect(args.url, max_size=2**24, open_timeout=10) as ws:
        await ws.recv()  # hello
        await ws.send(json.dumps({"type": "subscribe", "streams": ["coils"], "format": "binary"}))
        while not stop.is_set():
            try:
                msg = await asyncio.wait_for(ws.recv(), 1.0)
            except asyncio.TimeoutError:
                continue
            now = time.time()
            if not isinstance(msg, bytes):
                continue
            kind, _, _, _, seq, _t_dev, t_rec, _t_proc, t_sent = HEADER.unpack_from(msg)
            if kind == 1:
                log.write("%.6f\t%d\t%.6f\t%.6f\n" % (now, seq, t_sent - t_rec, now - t_rec))
    return 0


def random_subscription(rng):
    streams = rng.sample(["coils", "bvh", "mesh", "status"], rng.randint(1, 3))
    sub = {"type": "subscribe", "streams": streams, "format": rng.choice(["json", "binary"])}
    if rng.random() < 0.5:
        sub["rate"] = rng.choice([10, 30, 60, 100, 200])
    return sub


async def one_client(url, rng, counts, deadline):
    try:
        ws = await websockets.connect(url, max_size=2**24, open_timeout=10, max_queue=4, close_timeout=2)
    except Exception as e:  # the server refusing is a finding: it has capacity for N clients
        counts["errors"] += 1
        counts["error_kinds"].append("connect: %r" % e)
        return
    counts["connects"] += 1
    try:
        await asyncio.wait_for(ws.recv(), 10)  # hello
        fed = False  # subscribed to a stream that sends every (decimated) frame
        if rng.random() < 0.85:
            sub = random_subscription(rng)
            await ws.send(json.dumps(sub))
            counts["subscribes"] += 1
            fed = "coils" in sub["streams"] or "bvh" in sub["streams"]
        # A few rounds of reading then stalling.
        for _ in range(rng.randint(0, 3)):
            end = time.time() + rng.uniform(0.2, 3.0)
            while time.time() < end and time.time() < deadline:
                try:
                    await asyncio.wait_for(ws.recv(), 5)
                except asyncio.TimeoutError:
                    if fed:
                        raise
                    break
            if time.time() >= deadline:
                break
            counts["stalls"] += 1
            await asyncio.sleep(min(rng.uniform(0.5, 8.0), max(0.0, deadline - time.time())))
        if rng.random() < 0.3:
            ws.transport.abort()  # gone without a close frame
            counts["aborts"] += 1
        else:
            await ws.close()
            counts["leaves"] += 1
    except websockets.ConnectionClosed as e:
        counts["server_closes"] += 1
        code = e.rcvd.code if getattr(e, "rcvd", None) else getattr(e, "code", None)
        if code == 4000:
            counts["closes_4000"] += 1
        ws.transport.abort()
    except asyncio.TimeoutError:
        counts["errors"] += 1
        counts["error_kinds"].append("no frame for 5 s while reading")
        ws.transport.abort()


async def swarm(args):
    rng = random.Random(args.seed)
    counts = {k: 0 for k in ("connects", "subscribes", "stalls", "server_closes", "closes_4000", "leaves", "aborts", "errors")}
    counts["error_kinds"] = []
    deadline = time.time() + args.seconds

    async def slot(i):
        r = random.Random(rng.random())
        while time.time() < deadline:
            await one_client(args.url, r, counts, deadline)
            await asyncio.sleep(r.uniform(0.0, 0.5))

    await asyncio.gather(*(slot(i) for i in range(args.clients)))
    counts["error_kinds"] = counts["error_kinds"][:5]
    print(json.dumps(counts))
    return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("role", choices=["steady", "swarm"])
    ap.add_argument("url")
    ap.add_argument("--log")
    ap.add_argument("--seconds", type=float, default=10)
    ap.add_argument("--clients", type=int, default=12)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    return asyncio.run(steady(args) if args.role == "steady" else swarm(args))


if __name__ == "__main__":
    sys.exit(main())
