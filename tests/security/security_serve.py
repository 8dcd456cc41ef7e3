#!/usr/bin/python3
"""Security rules of every network input of `emalive serve` (docs/security.md), each tried with
real sockets against a live server. One group per run:

    security_serve.py EMALIVE GROUP      GROUP: http | ws | tokens

http:   static files (path traversal in every spelling, symlinks out of the root, NUL, hidden
        files, no listing), HTTP methods (405 + Allow), oversized request line and headers,
        slow headers (handshake timeout), many idle connections, the Host (DNS rebinding) guard.
ws:     Origin allowed/refused, message size limit, binary messages, malformed JSON, per-client
        message rate limit, control token for commands, the client limit.
tokens: non-loopback bind needs a viewer token; viewer token on WebSocket and /api, /metrics.
Rows go to security.tsv (harness.Table). Exit 0 when every rule held, 1 otherwise, 77 when
python3-websockets is missing.
"""
import asyncio
import json
import os
import shutil
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "faults"))
import harness as h  # noqa: E402

SECRET = "top-secret-outside-the-root"
VIEWER = "viewer-token-0123456789abcdef"
CONTROL = "control-token-0123456789abcdef"


def raw(port, data, timeout=5.0, read_all=True):
    """Sends bytes on a fresh connection, returns (status code or None, headers dict, body)."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    try:
        s.sendall(data)
        out = b""
        while True:
            try:
                b = s.recv(65536)
            except socket.timeout:
                break
            if not b:
                break
            out += b
            if not read_all and b"\r\n\r\n" in out:
                break
    finally:
        s.close()
    head, _, body = out.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    try:
        code = int(lines[0].split()[1])
    except (IndexError, ValueError):
        code = None
    headers = {}
    for l in lines[1:]:
        k, _, v = l.partition(":")
        headers[k.strip().lower()] = v.strip()
    return code, headers, body


def get(port, target, method="GET", host=None, extra=""):
    host = host or "127.0.0.1:%d" % port
    return raw(port, ("%s %s HTTP/1.1\r\nHost: %s\r\n%sConnection: close\r\n\r\n" %
                      (method, target, host, extra)).encode("latin-1"))


def upgrade(port, host=None, origin=None, target="/"):
    host = host or "127.0.0.1:%d" % port
    req = ("GET %s HTTP/1.1\r\nHost: %s\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
           "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n" % (target, host))
    if origin:
        req += "Origin: %s\r\n" % origin
    return raw(port, (req + "\r\n").encode(), timeout=2.0, read_all=False)[0]


# ---- http -------------------------------------------------------------------------------------

def group_http(c, work):
    www = os.path.join(work, "www")
    os.makedirs(os.path.join(www, "sub"))
    open(os.path.join(work, "secret.txt"), "w").write(SECRET)
    open(os.path.join(www, "index.html"), "w").write("<p>viewer index</p>")
    open(os.path.join(www, "sub", "file.txt"), "w").write("inside file")
    open(os.path.join(www, ".hidden"), "w").write(SECRET)
    os.symlink(os.path.join(work, "secret.txt"), os.path.join(www, "link.txt"))
    os.symlink(work, os.path.join(www, "out"))
    serve = h.Serve(EMALIVE, work, {"source": "synth:seed=1", "http": {"web_root": www}})
    p = serve.port
    try:
        ok = [("/", b"viewer index"), ("/index.html", b"viewer index"), ("/sub/file.txt", b"inside file")]
        good = all(get(p, t)[0] == 200 and want in get(p, t)[2] for t, want in ok)
        c.expect(good, "static files inside the root are served", ", ".join(t for t, _ in ok))
        attacks = ["/../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt", "/sub/..%2f..%2fsecret.txt",
                   "/sub/%2e%2e/%2e%2e/secret.txt", "/..%5csecret.txt", "/..\\secret.txt", "//secret.txt",
                   "/" + work.lstrip("/") + "/secret.txt", work + "/secret.txt", "/%2f" + work.lstrip("/") + "/secret.txt",
                   "/link.txt", "/out/secret.txt", "/index.html%00.txt", "/%00", "/.hidden", "/sub/.%2e/.%2e/secret.txt",
                   "http://127.0.0.1/../secret.txt", "/%252e%252e/secret.txt", "/%", "/%zz"]
        leaks = []
        for t in attacks:
            code, _, body = get(p, t)
            if code == 200 and (SECRET.encode() in body) or code is None or code >= 500:
                leaks.append("%s -> %s" % (t, code))
            elif SECRET.encode() in body:
                leaks.append("%s leaked" % t)
        c.expect(not leaks, "no path traversal: ../, %2e%2e, encoded slashes and backslashes, absolute paths, "
                 "symlinks out of the root, NUL, hidden files", "%d attacks refused (404); failures %s" % (len(attacks), leaks))
        code, _, body = get(p, "/sub/")
        c.expect(code == 404 and b"file.txt" not in body, "no directory listing", "/sub/ -> %s" % code)
        bad = []
        for m in ["POST", "PUT", "DELETE", "PATCH", "OPTIONS", "TRACE", "PROPFIND", "FOO"]:
            code, hd, _ = get(p, "/index.html", method=m)
            if code != 405 or hd.get("allow") != "GET, HEAD":
                bad.append("%s -> %s allow=%r" % (m, code, hd.get("allow")))
        c.expect(not bad, "HTTP methods other than GET/HEAD refused with 405 and Allow: GET, HEAD", "8 methods; %s" % bad)
        code, hd, body = get(p, "/index.html", method="HEAD")
        c.expect(code == 200 and body == b"" and hd.get("content-length") == str(len("<p>viewer index</p>")),
                 "HEAD gives the headers without a body", "HEAD -> %s, length %s" % (code, hd.get("content-length")))
        code1 = raw(p, b"GET /" + b"a" * 20000 + b" HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")[0]
        code2 = raw(p, b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + b"b" * 20000 + b"\r\n\r\n")[0]
        code3 = raw(p, b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n" + b"X-A: 1\r\n" * 3000 + b"\r\n")[0]
        alive = get(p, "/healthz")[0] == 200
        c.expect(code1 == 431 and code2 == 431 and code3 == 431 and alive,
                 "oversized request line / header / header count refused (16000-byte header limit)",
                 "20 kB line %s, 20 kB header %s, 3000 headers %s, still serving %s" % (code1, code2, code3, alive))
        code = raw(p, b"GET /\x00 HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")[0]
        c.expect(code in (400, 404), "a raw NUL in the request line is refused", "-> %s" % code)
        # Slowloris: one header byte every 0.5 s. The open-handshake timeout (5 s) must end it
        # while other clients are served.
        s = socket.create_connection(("127.0.0.1", p), timeout=1)
        s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n")
        t0 = time.monotonic()
        closed_after, served_meanwhile = None, True
        while time.monotonic() - t0 < 12:
            try:
                s.sendall(b"X")
                s.settimeout(0.5)
                if s.recv(1) == b"":
                    closed_after = time.monotonic() - t0
                    break
            except socket.timeout:
                pass
            except OSError:
                closed_after = time.monotonic() - t0
                break
            served_meanwhile = served_meanwhile and get(p, "/healthz")[0] == 200
        s.close()
        c.expect(closed_after is not None and served_meanwhile,
                 "slow headers (slowloris) cut off by the handshake timeout, others served meanwhile",
                 "closed after %s s (timeout 5 s)" % (None if closed_after is None else round(closed_after, 1)))
        # Many idle connections from one peer: each costs a socket until the handshake timeout.
        idle = []
        for _ in range(200):
            idle.append(socket.create_connection(("127.0.0.1", p), timeout=2))
        served = get(p, "/healthz")[0] == 200
        time.sleep(6.5)
        gone = 0
        for s in idle:
            s.settimeout(0.2)
            try:
                gone += s.recv(1) == b""
            except socket.timeout:
                pass
            except OSError:
                gone += 1
            s.close()
        c.expect(served and gone == len(idle), "200 idle connections from one peer: others still served, "
                 "all closed by the server after the handshake timeout", "%d of %d closed after 6.5 s" % (gone, len(idle)))
        # DNS rebinding: a name the attacker controls resolving to 127.0.0.1.
        evil = "evil.example.com:%d" % p
        r_http = get(p, "/api/session", host=evil)[0]
        r_static = get(p, "/", host=evil)[0]
        r_ws = upgrade(p, host=evil)
        fine = [get(p, "/api/session", host=hst)[0] for hst in ("127.0.0.1:%d" % p, "localhost:%d" % p, "[::1]:%d" % p)]
        c.expect(r_http == 403 and r_static == 403 and r_ws == 403 and fine == [200, 200, 200],
                 "Host guard (DNS rebinding): a foreign host name is refused, IP literals and localhost pass",
                 "evil: api %s, static %s, ws %s; 127.0.0.1/localhost/[::1]: %s" % (r_http, r_static, r_ws, fine))
        # Odd spellings the probe found accepted (issue 14): refused before the guard looks at the name.
        odd = ["[evil.example]:%d" % p, "999.999.999.999:%d" % p, "127.0.0.1:%d@evil.example" % p]
        odd_codes = [get(p, "/api/session", host=o)[0] for o in odd]
        two = raw(p, ("GET /api/session HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nHost: evil.example\r\n"
                      "Connection: close\r\n\r\n" % p).encode())[0]
        two_ws = upgrade(p, host="127.0.0.1:%d\r\nHost: evil.example" % p)
        c.expect(odd_codes == [400, 400, 400] and two == 400 and two_ws == 400,
                 "Host parsed strictly: [name], 999.999.999.999, host:port@name and two Host headers refused (400)",
                 "%s; two headers: http %s, ws %s" % (dict(zip(odd, odd_codes)), two, two_ws))
        hd = get(p, "/index.html")[1]
        c.expect(hd.get("x-content-type-options") == "nosniff" and hd.get("referrer-policy") == "no-referrer",
                 "responses carry nosniff and no-referrer (tokens in URLs must not leak)",
                 "%s / %s" % (hd.get("x-content-type-options"), hd.get("referrer-policy")))
        cors = [k for t in ("/api/session", "/metrics", "/") for k in
                get(p, t, extra="Origin: http://evil.example.com\r\n")[1] if k.startswith("access-control-")]
        c.expect(not cors, "no CORS headers: a cross-origin page cannot read the API", "%s" % cors)
    finally:
        serve.terminate()


# ---- ws ---------------------------------------------------------------------------------------

async def ws_checks(c, serve):
    import websockets
    from websockets.exceptions import ConnectionClosed, InvalidStatusCode
    url, p = serve.ws_url, serve.port

    async def connect(**kw):
        ws = await websockets.connect(url, max_size=2**24, open_timeout=5, **kw)
        await ws.recv()  # hello
        return ws

    async def refused(**kw):
        try:
            ws = await websockets.connect(url, open_timeout=5, **kw)
            await ws.close()
            return 101
        except InvalidStatusCode as e:
            return e.status_code

    async def close_code(ws, timeout=5):
        try:
            while True:
                await asyncio.wait_for(ws.recv(), timeout)
        except ConnectionClosed as e:
            return e.rcvd.code if e.rcvd else None
        except asyncio.TimeoutError:
            return "open"

    async def reply(ws, types=("error", "ack", "pong")):
        while True:
            m = json.loads(await asyncio.wait_for(ws.recv(), 5))
            if m["type"] in types:
                return m

    own = ["http://127.0.0.1:%d" % p, "http://localhost:%d" % p]
    codes_ok = [await refused(origin=o) for o in own] + [await refused()]
    codes_bad = [await refused(origin=o) for o in ("http://evil.example.com", "null", "http://127.0.0.1:1", "https://127.0.0.1:%d" % p)]
    c.expect(codes_ok == [101, 101, 101] and codes_bad == [403] * 4,
             "Origin: the server's own origins (and none, for scripts) accepted, others refused with 403",
             "own/none %s, foreign/null/other port/https %s" % (codes_ok, codes_bad))

    ws = await connect()
    await ws.send("{" + " " * (64 * 1024) + "}")
    code = await close_code(ws)
    ws = await connect()
    await ws.send(json.dumps({"type": "ping", "t_client": 1, "pad": "x" * (60 * 1024)}))
    under = (await reply(ws))["type"]
    await ws.close()
    c.expect(code == 1009 and under == "pong", "client messages above 64 KiB closed with 1009, below accepted",
             "64 KiB + 2 -> close %s, 60 KiB -> %s" % (code, under))

    ws = await connect()
    await ws.send(b"\x00\x01")
    c.expect(await close_code(ws) == 1003, "binary client messages closed with 1003", "")

    ws = await connect()
    await ws.send("{not json")
    e1 = await reply(ws)
    await ws.send(json.dumps({"type": "launch_missiles"}))
    e2 = await reply(ws)
    await ws.send(json.dumps({"type": "ping", "t_client": 2}))
    e3 = await reply(ws)
    await ws.close()
    c.expect(e1.get("code") == "bad_json" and e2.get("code") == "unknown_type" and e3["type"] == "pong",
             "malformed and unknown messages answered with an error, connection kept", "%s, %s" % (e1.get("code"), e2.get("code")))

    ws = await connect()
    limited, sent = 0, 0
    for i in range(400):
        try:
            await ws.send(json.dumps({"type": "ping", "t_client": i}))
            sent += 1
        except ConnectionClosed:
            break
    code = None
    try:
        while True:
            m = json.loads(await asyncio.wait_for(ws.recv(), 5))
            limited += m.get("code") == "rate_limited"
    except ConnectionClosed as e:
        code = e.rcvd.code if e.rcvd else None
    except asyncio.TimeoutError:
        code = "open"
    c.expect(limited > 0 and code == 4001, "per-client message rate limit (50/s, burst 100): rate_limited errors, "
             "then close 4001", "%d sent at once, %d rate_limited, close %s" % (sent, limited, code))
    other = await connect()
    await other.send(json.dumps({"type": "ping", "t_client": 3}))
    c.expect((await reply(other))["type"] == "pong", "another client is not affected by one client's rate limit", "")
    await other.close()

    ws = await connect()
    cmd = {"type": "command", "name": "record_stop", "args": {}}

    async def ask(msg):
        await ws.send(json.dumps(msg))
        return await reply(ws, ("ack",))
    a1 = await ask(dict(cmd, id="a"))
    a2 = await ask(dict(cmd, id="b", token="wrong-token-0123456789"))
    a3 = await ask(dict(cmd, id="c", token=CONTROL))
    c.expect(a1["code"] == "unauthorized" and a2["code"] == "unauthorized" and a3.get("code") != "unauthorized",
             "commands need the control token: ack unauthorized without or with a wrong one",
             "none %s, wrong %s, right ok=%s %s" % (a1["code"], a2["code"], a3["ok"], a3.get("code", "")))
    for i in range(4):
        await ws.send(json.dumps(dict(cmd, id="x%d" % i)))
    c.expect(await close_code(ws) == 1008, "5 unauthorised commands close the connection with 1008", "")


async def many_clients(c, serve, limit):
    import websockets
    from websockets.exceptions import InvalidStatusCode
    conns = [await websockets.connect(serve.ws_url, open_timeout=5) for _ in range(limit)]
    try:
        await websockets.connect(serve.ws_url, open_timeout=5)
        extra = 101
    except InvalidStatusCode as e:
        extra = e.status_code
    await conns[0].close()
    await asyncio.sleep(0.3)
    again = await websockets.connect(serve.ws_url, open_timeout=5)
    await again.close()
    for w in conns[1:]:
        await w.close()
    rejected = serve.metrics().get("emalive_connections_rejected_total")
    c.expect(extra == 503 and rejected and rejected >= 1, "client limit (limits.max_clients): one more is refused with 503, "
             "room frees when one leaves", "limit %d, extra -> %s, rejected_total %s" % (limit, extra, rejected))


def group_ws(c, work):
    serve = h.Serve(EMALIVE, work, {"source": "synth:seed=1", "security": {"control_token": CONTROL}})
    try:
        asyncio.run(ws_checks(c, serve))
    finally:
        serve.terminate()
    serve = h.Serve(EMALIVE, work, {"source": "synth:seed=1", "limits": {"max_clients": 4}})
    try:
        asyncio.run(many_clients(c, serve, 4))
    finally:
        serve.terminate()


# ---- tokens -----------------------------------------------------------------------------------

async def viewer_checks(c, serve):
    import websockets
    from websockets.exceptions import InvalidStatusCode

    async def status(url, **kw):
        try:
            ws = await websockets.connect(url, open_timeout=5, **kw)
            hello = json.loads(await ws.recv())
            await ws.close()
            return hello["type"]
        except InvalidStatusCode as e:
            return e.status_code
    u = serve.ws_url
    r = [await status(u), await status(u + "?token=wrong-but-long-enough-x"), await status(u + "?token=" + VIEWER[:-1]),
         await status(u + "?token=" + VIEWER),
         await status(u, extra_headers={"Authorization": "Bearer " + VIEWER})]
    c.expect(r == [401, 401, 401, "hello", "hello"], "viewer token required on the WebSocket (query or Bearer)",
             "none/wrong/prefix/right/bearer: %s" % r)


def group_tokens(c, work):
    out = subprocess.run([EMALIVE, "serve", "--bind", "0.0.0.0", "--port", "0"], capture_output=True, text=True, timeout=20)
    c.expect(out.returncode != 0 and "token" in (out.stdout + out.stderr),
             "a non-loopback bind without a viewer token is refused at start", "exit %d: %s" % (
                 out.returncode, (out.stdout + out.stderr).strip().splitlines()[-1][:100]))
    cfg = os.path.join(work, "short.json")
    json.dump({"http": {"bind": "0.0.0.0", "port": 0}, "security": {"viewer_token": "short"}}, open(cfg, "w"))
    out = subprocess.run([EMALIVE, "serve", "--config", cfg], capture_output=True, text=True, timeout=20)
    c.expect(out.returncode != 0 and "16 characters" in out.stderr + out.stdout, "tokens shorter than 16 characters refused",
             "exit %d" % out.returncode)
    serve = h.Serve(EMALIVE, work, {"source": "synth:seed=1", "http": {"bind": "0.0.0.0"},
                                     "security": {"viewer_token": VIEWER, "control_token": CONTROL}})
    try:
        asyncio.run(viewer_checks(c, serve))
        p = serve.port
        api = [get(p, t)[0] for t in ("/api/session", "/metrics", "/api/session?token=" + VIEWER, "/metrics?token=" + VIEWER)]
        bearer = get(p, "/api/session", extra="Authorization: Bearer %s\r\n" % VIEWER)[0]
        public = [get(p, t)[0] for t in ("/healthz", "/")]
        c.expect(api == [401, 401, 200, 200] and bearer == 200 and public == [200, 200],
                 "viewer token required for /api/* and /metrics (query or Bearer); /healthz and the page are public",
                 "api/metrics without %s, with %s, bearer %s, healthz/page %s" % (api[:2], api[2:], bearer, public))
        lan = get(p, "/api/session?token=" + VIEWER, host="ema-pc.lan:%d" % p)[0]
        c.expect(lan == 200, "with a viewer token the Host guard is off (LAN names work; the token protects)", "-> %s" % lan)
        # Guessing by reconnecting (issue 14): each request is a new connection from 127.0.0.1.
        first = [get(p, "/api/session?token=guess-%016d" % i)[0] for i in range(5)]
        right_blocked = get(p, "/api/session?token=" + VIEWER)[0]  # within the 1 s wait
        t0 = time.monotonic()
        checked = refused = 0
        wait = 0
        while time.monotonic() - t0 < 3.0:
            code, hdr, _ = get(p, "/api/session?token=guess-x%015d" % (checked + refused))
            if code == 401:
                checked += 1
            elif code == 429:
                refused += 1
                wait = int(hdr.get("retry-after", "0"))
        time.sleep(max(wait, 4) + 0.2)  # the longest wait so far is 4 s (after the 7th failure)
        right_later = get(p, "/api/session?token=" + VIEWER)[0]
        m = serve.metrics(token=VIEWER)
        c.expect(first == [401] * 5 and right_blocked == 429 and checked <= 3 and refused > 0 and right_later == 200
                 and m.get("emalive_auth_failures_total", 0) >= 5 + checked
                 and m.get("emalive_auth_backoff_refusals_total", 0) >= refused + 1,
                 "token guessing backs off per address: 5 free failures, then 1 s doubling to 60 s; counted on /metrics",
                 "5 wrong %s, then the right one %d; next 3 s of guesses: %d checked, %d refused with 429; right token "
                 "after the wait %d; failures_total %s, refusals_total %s" % (
                     first, right_blocked, checked, refused, right_later,
                     m.get("emalive_auth_failures_total"), m.get("emalive_auth_backoff_refusals_total")))
    finally:
        serve.terminate()
    # A viewer token without a control token: viewers watch, nobody commands (issue 14).
    serve = h.Serve(EMALIVE, work, {"source": "replay:builtin?loop=1", "security": {"viewer_token": VIEWER}})
    try:
        hello, acks = asyncio.run(commands_without_control_token(serve))
        said = [l for l in serve.lines if "commands" in l and "disabled" in l]
        c.expect(hello.get("control", {}).get("enabled") is False and
                 all(a.get("ok") is False and a.get("code") == "unauthorized" and "disabled" in a.get("error", "")
                     for a in acks) and len(acks) == 3 and said,
                 "a viewer token without a control token: every command refused, hello says so, serve says so at start",
                 "hello control %s; acks %s; log %r" % (hello.get("control"), [(a.get("ok"), a.get("code")) for a in acks],
                                                        said[:1]))
        code, _, body = get(serve.port, "/api/status?token=" + VIEWER)
        replay = json.loads(body).get("replay", {}) if code == 200 else {}
        c.expect(replay.get("paused") is False, "the refused pause did not pause the replay", "status %s, replay %s" % (code, replay))
    finally:
        serve.terminate()


async def commands_without_control_token(serve):
    import websockets
    async with websockets.connect(serve.ws_url + "?token=" + VIEWER, open_timeout=5, max_queue=None) as ws:
        hello = json.loads(await ws.recv())
        acks = []
        for i, cmd in enumerate([{"name": "pause"}, {"name": "record_start"}, {"name": "seek", "args": {"position_s": 1.0}}]):
            await ws.send(json.dumps(dict(cmd, type="command", id="c%d" % i)))
            while True:
                m = json.loads(await asyncio.wait_for(ws.recv(), 5))
                if m.get("type") == "ack":
                    acks.append(m)
                    break
    return hello, acks


if __name__ == "__main__":
    EMALIVE, group = sys.argv[1], sys.argv[2]
    h.need_websockets()
    work = h.tmpdir()
    checks = h.Checks(h.Table("security.tsv"), {"http": "HTTP input", "ws": "WebSocket input", "tokens": "tokens"}[group])
    try:
        {"http": group_http, "ws": group_ws, "tokens": group_tokens}[group](checks, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    checks.finish()
