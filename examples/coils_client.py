#!/usr/bin/python3
"""Subscribe to the JSON coil stream of `emalive serve` and print or save it.

    /usr/bin/python3 examples/coils_client.py [--url ws://127.0.0.1:8080/] [--rate 50]
        [--frames N] [--csv out.csv] [--token VIEWER_TOKEN] [--check-order]

Uses Debian's python3-websockets (apt install python3-websockets). Call /usr/bin/python3
explicitly: a `python3` earlier on PATH (pyenv, conda) may lack the module.
Each frame is one JSON text message (docs/protocol.md, "coils"); positions are mm in the head
frame. --check-order exits 1 unless the sequence numbers arrive strictly increasing, with no gap
larger than the decimation step (used by the test suite).
"""
import argparse
import asyncio
import csv
import json
import sys

import websockets


async def run(args):
    url = args.url
    if args.token:
        url += ("&" if "?" in url else "?") + "token=" + args.token
    async with websockets.connect(url, max_size=2**24, open_timeout=10) as ws:
        hello = json.loads(await asyncio.wait_for(ws.recv(), 10))
        if hello.get("type") != "hello":
            raise SystemExit("expected hello, got %r" % hello.get("type"))
        names = [s["name"] for s in hello["sensors"]]
        rate = hello["rate"]
        print("connected: %s, protocol %s, source %s at %g Hz, %d sensors"
              % (hello["server"], hello["protocol"], hello["source"]["uri"], rate, len(names)),
              file=sys.stderr)
        sub = {"type": "subscribe", "streams": ["coils"], "format": "json"}
        if args.rate:
            sub["rate"] = args.rate
        await ws.send(json.dumps(sub))
        step = max(1, round(rate / args.rate)) if args.rate else 1

        writer = None
        if args.csv:
            out = open(args.csv, "w", newline="")
            writer = csv.writer(out)
            header = ["seq", "t_device"]
            for n in names:
                header += [n + "_x", n + "_y", n + "_z", n + "_ux", n + "_uy", n + "_uz", n + "_rms", n + "_status"]
            writer.writerow(header)

        received, last_seq, bad = 0, None, 0
        while args.frames <= 0 or received < args.frames:
            msg = await asyncio.wait_for(ws.recv(), args.timeout)
            if isinstance(msg, bytes) or not msg.startswith("{"):
                continue
            frame = json.loads(msg)
            if frame["type"] != "coils":
                continue  # status, ack, ...
            seq = frame["seq"]
            if last_seq is not None and not (last_seq < seq <= last_seq + step):
                bad += 1
                print("order: seq %d after %d" % (seq, last_seq), file=sys.stderr)
            last_seq = seq
            received += 1
            if writer:
                row = [seq, frame["t_device"]]
                for s in frame["sensors"]:
                    pos = s["pos"] or [None] * 3
                    axis = s["axis"] or [None] * 3
                    row += pos + axis + [s["rms"], s["status"]]
                writer.writerow(row)
            elif not args.quiet:
                t1 = frame["sensors"][0]
                print(seq, "%.3f" % frame["t_device"], t1["name"], t1["pos"], t1["status"])
        print("received %d frames, last seq %s, %d out of order" % (received, last_seq, bad), file=sys.stderr)
        return 1 if (args.check_order and bad) else 0


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--url", default="ws://127.0.0.1:8080/")
    p.add_argument("--rate", type=float, default=0, help="frames per second wanted (default: all)")
    p.add_argument("--frames", type=int, default=0, help="stop after N frames (default: run until ^C)")
    p.add_argument("--csv", help="save to this CSV file instead of printing")
    p.add_argument("--token", help="viewer token, when the server needs one")
    p.add_argument("--timeout", type=float, default=10.0, help="seconds to wait for a frame")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--check-order", action="store_true")
    args = p.parse_args()
    try:
        sys.exit(asyncio.run(run(args)))
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
