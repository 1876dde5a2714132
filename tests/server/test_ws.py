#!/usr/bin/python3
# test_ws.py: the server tested from an independent client (Python
# `websockets`, not Beast) against the real binary on an ephemeral port.
# One CTest per test: test_ws.py --server BIN [--cli POND] TEST
import argparse
import asyncio
import json
import os
import re
import signal
import sys
import tempfile
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pondclient import Server, Viewer, connect, decode_png, http, within  # noqa: E402

import numpy as np  # noqa: E402

ARGS = None


def server(*extra, backend="cpu", env=None, config=None):
    return Server(ARGS.server, "--backend", backend, *extra, env=env, config=config)


async def impulse_frames_change_near_the_impulse(backend="cpu"):
    s = server(backend=backend)
    try:
        v = await Viewer.join(s, pond="t1", size=256)
        assert v.hello["version"] == 1 and v.hello["pond"] == "t1"
        assert v.hello["renderer"]["backend"] in ("cpu", "gl")
        before_meta, before_png = await v.next_frame()
        before = decode_png(before_png).astype(int)
        assert before.shape == (256, 256, 3)
        await v.send({"type": "impulse", "x": 0.25, "y": 0.75, "tag": 42})
        imp = await v.next_text("impulse")
        assert imp["tag"] == 42 and imp["viewer"] == v.hello["viewer"] and abs(imp["x"] - 0.25) < 1e-12
        meta, _ = await v.next_frame(pred=lambda m: imp["id"] in m["impulses"],
                                     what=f"a frame listing impulse {imp['id']}")
        assert meta["frame"] > before_meta["frame"] and meta["plan"]["flat"] is False
        assert meta["width"] == 256 and meta["format"] == "png" and meta["view"] == "caustics"
        assert {p["name"] for p in meta["passes"]} and meta["method"] == "splat"
        # 0.25 s later the ring has radius c * 0.25 = 0.15 m: pixels change near (64, 192), not far away.
        meta, png = await v.next_frame(pred=lambda m: m["time"] - imp["t"] > 0.25,
                                       what="a frame more than 0.25 s after the impulse")
        img = decode_png(png).astype(int)
        diff = np.abs(img - before).sum(axis=2)
        near = diff[192 - 50:192 + 50, 64 - 50:64 + 50].mean()
        far = diff[0:40, 216:256].mean()
        print(f"mean |change| near the impulse {near:.2f}, far {far:.2f}")
        assert near > 1.0 and near > 5 * far
        await v.close()
    finally:
        rc, dt = s.stop()
    assert rc == 0, f"exit code {rc}"


async def auto_backend():
    await impulse_frames_change_near_the_impulse("auto")


async def two_viewers_see_the_same_frames():
    s = server()
    try:
        a = await Viewer.join(s, pond="shared", size=128)
        b = await Viewer.join(s, pond="shared", size=128)
        other = await Viewer.join(s, pond="elsewhere", size=128)
        await a.send({"type": "impulse", "x": 0.5, "y": 0.5})
        imp_a = await a.next_text("impulse")
        imp_b = await b.next_text("impulse")
        assert imp_a == imp_b
        fa, fb = {}, {}
        # Viewer a reads 15 frames; then b reads until it is past a's last one
        # (what b was sent meanwhile waits in its socket). 10 s deadlines.
        for v, d, done in ((a, fa, lambda: len(fa) >= 15), (b, fb, lambda: fb and max(fb) >= max(fa))):
            t0 = time.time()
            while not done() and time.time() - t0 < 10.0:
                kind, m = await v.recv()
                if kind == "frame":
                    d[m[0]["frame"]] = (m[0]["time"], m[0]["impulses"], m[1])
        common = set(fa) & set(fb)
        print(f"viewer a {len(fa)} frames, b {len(fb)}, in common {len(common)}")
        assert len(common) >= 10
        for n in common:
            assert fa[n] == fb[n], f"frame {n} differs between viewers"
        # The other pond never saw that impulse.
        m = await other.next_frame()
        assert imp_a["id"] not in m[0]["impulses"] or m[0]["impulses"] == []
        ponds = json.loads(http(s.url + "/api/v1/ponds")[1])["ponds"]
        by = {p["name"]: p for p in ponds}
        assert by["shared"]["viewers"] == 2 and by["elsewhere"]["viewers"] == 1
        for v in (a, b, other):
            await v.close()
    finally:
        assert s.stop()[0] == 0


BAD = [
    ("not json", "bad_json", ""),
    ('[1,2]', "bad_request", ""),
    ('{"x":1}', "bad_request", "type"),
    ('{"type":"fly"}', "bad_request", "type"),
    ('{"type":"impulse","x":3,"y":0.5}', "bad_request", "x"),
    ('{"type":"impulse","x":0.5}', "bad_request", "y"),
    ('{"type":"impulse","x":0.5,"y":"a"}', "bad_request", "y"),
    ('{"type":"impulse","x":0.5,"y":0.5,"strength":11}', "bad_request", "strength"),
    ('{"type":"impulse","x":0.5,"y":0.5,"tag":1.5}', "bad_request", "tag"),
    ('{"type":"impulse","x":0.5,"y":0.5,"colour":1}', "bad_request", "colour"),
    ('{"type":"view","size":2000}', "bad_request", "size"),
    ('{"type":"view","fps":0}', "bad_request", "fps"),
    ('{"type":"view","view":"xray"}', "bad_request", "view"),
    ('{"type":"scene","scene":{"water":{"scattering":-1}}}', "bad_request", "scene.water.scattering"),
    ('{"type":"scene","scene":{"grid":4000}}', "bad_request", "scene.grid"),
    ('{"type":"scene","scene":{"light":{"pattern":"/etc/passwd.npy"}}}', "bad_request", "scene.light.pattern"),
    ('{"type":"scene","scene":5}', "bad_request", "scene"),
    ('{"type":"ack","frame":-1}', "bad_request", "frame"),
    ('{"type":"ack","frame":99999999}', "bad_request", "frame"),
    ('{"type":"hello","version":1}', "bad_request", "type"),
    ("x" * 5000, "message_too_large", ""),
]


async def bad_inputs_get_errors_and_the_server_keeps_serving():
    # 20 impulses a second (the default is 100): the burst below outruns it
    # however slow the build (an ASan server takes ~2 ms an impulse).
    s = server(config={"limits": {"impulse_rate": 20}})
    try:
        v = await Viewer.join(s, pond="bad", size=64)
        # Before hello, anything else is refused.
        raw = await connect(s.ws_url)
        await raw.send('{"type":"impulse","x":0.5,"y":0.5}')
        e = json.loads(await within(raw.recv(), 10, "the error answering an impulse sent before hello"))
        assert e["type"] == "error" and e["code"] == "hello_required", e
        await raw.send('{"type":"hello","version":2}')
        e = json.loads(await within(raw.recv(), 10, "the error answering a hello of version 2"))
        assert e["code"] == "unsupported_version" and e["field"] == "version", e
        await raw.close()
        for i, (text, code, field) in enumerate(BAD):
            if i and i % 10 == 0:  # stay below the abuse limit (20 errors in 10 s) per connection
                await v.close()
                v = await Viewer.join(s, pond="bad", size=64)
            await v.send(text)
            e = await v.next_text("error")
            assert e["code"] == code and e["field"] == field, (text[:60], e)
            assert e["message"].startswith(field + ":") if field else e["message"], e
            print(f"{text[:50]!r:55} -> {e['message']}")
        # A binary message is refused too.
        await v.ws.send(b"\x00\x01")
        e = await v.next_text("error")
        assert e["code"] == "bad_request"
        # The same connection still works: an impulse is answered.
        await v.send({"type": "impulse", "x": 0.5, "y": 0.5})
        assert (await v.next_text("impulse"))["type"] == "impulse"
        # Abuse: a burst of invalid messages closes the connection with a reason.
        for _ in range(40):
            try:
                await v.send("{")
            except Exception:
                break
        closed = await v.closed(what="the server to close a connection that sent 40 invalid messages")
        assert closed is not None and closed.code == 1008 and "invalid" in closed.reason, closed
        # Rate limit: more than this server's 20 impulses in a second.
        w = await Viewer.join(s, pond="rate", size=64)
        for i in range(150):
            await w.send({"type": "impulse", "x": 0.5, "y": 0.5})
        limited = 0
        t0 = time.time()
        while time.time() - t0 < 3:
            kind, m = await w.recv()
            if kind == "text" and m["type"] == "error":
                assert m["code"] in ("rate_limited", "pond_full"), m
                limited += 1
            if limited >= 20:
                break
        assert limited >= 20, limited
        # The server still serves others.
        x = await Viewer.join(s, pond="after", size=64)
        await x.next_frame()
        assert json.loads(http(s.url + "/livez")[1])["status"] == "ok"
    finally:
        assert s.stop()[0] == 0


async def slow_viewer_does_not_slow_others():
    s = server()
    try:
        fast = await Viewer.join(s, pond="slow", size=64, fps=30)
        # A light pond (64^2, impulses fade in about 2.5 s) so the CPU backend keeps 30 fps
        # on a shared machine: this test is about the server, not the renderer.
        await fast.send({"type": "scene", "scene": {"grid": 64, "waves": {"beta": 4}}})
        await fast.next_text("scene")

        async def measure(seconds):
            n, rss, t0, last = 0, [], time.time(), 0
            while time.time() - t0 < seconds:
                if time.time() - last > 0.5:  # keep the pond moving
                    await fast.send({"type": "impulse", "x": 0.3 + 0.4 * np.random.rand(), "y": 0.5})
                    last = time.time()
                kind, m = await fast.recv()
                n += kind == "frame"
                rss.append(s.rss_kib())
            return n / (time.time() - t0), rss

        alone, _ = await measure(4)
        # The slow viewer asks for the biggest frames at 60 fps and never reads: its socket fills.
        slow = await connect(f"{s.ws_url}?pond=slow", max_size=64 << 20, max_queue=1, read_limit=1024)
        await slow.send(json.dumps({"type": "hello", "version": 1, "size": 1024, "fps": 60}))
        slow.transport.pause_reading()
        await measure(2)  # its socket buffers fill
        beside, rss = await measure(8)
        print(f"normal viewer alone {alone:.1f} fps, beside a viewer that never reads {beside:.1f} fps; "
              f"server RSS {rss[0] / 1024:.1f} -> {rss[-1] / 1024:.1f} MiB")
        assert beside >= 0.9 * min(30.0, alone), (alone, beside)
        assert rss[-1] - rss[0] < 32 * 1024, "memory grows"
        metrics = http(s.url + "/metrics")[1].decode()
        dropped = [l for l in metrics.splitlines() if l.startswith("pond_frames_dropped_total")]
        print(dropped[0])
        assert int(float(dropped[0].split()[1])) > 0, "the slow viewer's frames were not dropped"
        slow.transport.close()
    finally:
        rc, dt = s.stop()
        assert rc == 0 and dt < 5, (rc, dt)


async def sigterm_closes_viewers_going_away():
    s = server()
    v = await Viewer.join(s, pond="stop", size=64)
    await v.next_frame()
    t_term = time.time()
    s.proc.send_signal(signal.SIGTERM)
    code = (await v.closed(what="the server to close the viewer at SIGTERM")).code
    rc = s.wait(after="SIGTERM")
    dt = time.time() - t_term
    print(f"close code {code}, exit {rc} after {dt:.2f} s")
    assert code == 1001 and rc == 0 and dt < 5


async def sigterm_does_not_wait_for_a_viewer_that_stopped_reading():
    """A viewer that no longer reads never answers the close: the server waits
    1 s for it (not Beast's suggested 30 s, not the 4.5 s grace) and exits 0."""
    s = server()
    ws = await connect(f"{s.ws_url}?pond=deaf", max_queue=1)
    try:
        await ws.send(json.dumps({"type": "hello", "version": 1, "size": 64}))
        await within(ws.recv(), 10, "the server's hello")  # the viewer has joined
        ws.transport.pause_reading()
        await asyncio.sleep(0.3)
        t_term = time.time()
        s.proc.send_signal(signal.SIGTERM)
        rc = await asyncio.get_running_loop().run_in_executor(None, lambda: s.wait(after="SIGTERM"))
        dt = time.time() - t_term
        print(f"exit {rc} after {dt:.2f} s with a viewer that stopped reading")
        assert rc == 0 and 0.9 < dt < 3.5, (rc, dt)
    finally:
        ws.transport.abort()
        if s.proc.poll() is None:
            s.stop(signal.SIGKILL)


def rest_render_matches_pond_render():
    if not ARGS.cli or not os.path.exists(ARGS.cli):
        print("SKIP: no pond CLI binary")
        return
    import subprocess
    s = server()
    try:
        scene = {"grid": 128, "time": 0.9, "impulses": [{"x": 0.3, "y": 0.4, "t": 0.2}],
                 "light": {"elevation": 70}}
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "scene.json")
            with open(path, "w") as f:
                json.dump(scene, f)
            for fmt in ("png", "png16", "npy"):
                out = os.path.join(d, "out." + fmt)
                subprocess.run([ARGS.cli, "render", "--backend", "cpu", "--scene", path, "--out", out,
                                "--format", fmt], check=True, capture_output=True, timeout=60)
                req = urllib.request.Request(s.url + "/api/v1/render", data=json.dumps({**scene, "format": fmt}).encode(),
                                             headers={"Content-Type": "application/json"})
                r, body = http(req, timeout=30)
                assert r.headers["X-Pond-Backend"] == "cpu" and r.headers["X-Pond-Method"] == "splat"
                assert body == open(out, "rb").read(), f"{fmt}: REST differs from pond render"
                print(f"{fmt}: {len(body)} bytes, identical")
    finally:
        assert s.stop()[0] == 0


async def ack_flow_control_holds_frames():
    s = server()
    try:
        v = await Viewer.join(s, pond="ack", size=64, fps=60)
        await v.send({"type": "scene", "scene": {"grid": 64}})
        meta, _ = await v.next_frame()
        await v.send({"type": "ack", "frame": meta["frame"]})  # ack mode from now on
        await v.send({"type": "impulse", "x": 0.5, "y": 0.5})
        got = []
        t0 = time.time()
        while time.time() - t0 < 1.5:
            try:
                kind, m = await v.recv(timeout=0.2)
            except asyncio.TimeoutError:
                continue
            if kind == "frame":
                got.append(m[0]["frame"])
        print(f"frames without an ack: {got}")
        assert 1 <= len(got) <= 2, got
        await v.send({"type": "ack", "frame": got[-1]})
        more = await v.next_frame(timeout=5)
        assert more[0]["frame"] > got[-1]
    finally:
        assert s.stop()[0] == 0


PROTO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "proto")


def head_answers_headers_only():
    """HEAD wherever GET works: the GET's status and headers, no body, and the
    connection stays in step (a body after a HEAD answer would be read as the
    next answer). HEAD /api/v1/render is answered from the request's checks
    and cost estimate, nothing rendered."""
    import socket
    with tempfile.TemporaryDirectory() as web:
        with open(os.path.join(web, "index.html"), "w") as f:
            f.write("<!doctype html><title>pond</title>" + "x" * 5000)
        s = server("--web", web)
        try:
            def exchange(sock, method, path):
                sock.sendall(f"{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
                head = b""
                while b"\r\n\r\n" not in head:
                    chunk = sock.recv(1)
                    assert chunk, f"{method} {path}: the connection closed in the headers"
                    head += chunk
                lines = head.decode().split("\r\n")
                status = int(lines[0].split()[1])
                hdrs = {k.lower(): v.strip() for k, v in (l.split(":", 1) for l in lines[1:] if ":" in l)}
                body = b""
                if method == "GET":
                    n = int(hdrs["content-length"])
                    while len(body) < n:
                        body += sock.recv(n - len(body))
                return status, hdrs, body

            for path in ("/", "/livez", "/readyz", "/metrics", "/api/v1/ponds", "/api/v1/render?grid=32"):
                sock = socket.create_connection(("127.0.0.1", s.port), timeout=10)
                st_h, h, _ = exchange(sock, "HEAD", path)
                # The same connection answers a GET next: nothing was left of the HEAD's answer.
                st_g, g, body = exchange(sock, "GET", path)
                sock.close()
                print(f"HEAD {path}: {st_h}, content-type {h.get('content-type')}, "
                      f"content-length {h.get('content-length')}; then GET {st_g}, {len(body)} bytes")
                assert st_h == st_g == 200, (path, st_h, st_g)
                assert h["content-type"] == g["content-type"], (path, h, g)
                if path.startswith("/api/v1/render"):
                    assert "content-length" not in h and h["x-pond-grid"] == g["x-pond-grid"] == "32", h
                    assert h["x-pond-work"] == g["x-pond-work"] and "x-pond-render-ms" not in h, h
                elif path in ("/", "/livez"):  # a fixed body: the same length
                    assert h["content-length"] == g["content-length"], (path, h, g)
            sock = socket.create_connection(("127.0.0.1", s.port), timeout=10)
            st, h, _ = exchange(sock, "HEAD", "/api/v1/render?grid=99999")
            assert st == 400, st
            sock.close()
        finally:
            assert s.stop()[0] == 0


def check_against_schema(kind, msg):
    """Required keys present, no key the schema does not list, const type/version."""
    with open(os.path.join(PROTO, "ws", f"{kind}.schema.json")) as f:
        sch = json.load(f)
    for k in sch["required"]:
        assert k in msg, f"{kind}: missing {k} in {msg}"
    for k in msg:
        assert k in sch["properties"], f"{kind}: {k} is not in the schema"
    for k, p in sch["properties"].items():
        if "const" in p and k in msg:
            assert msg[k] == p["const"], (kind, k, msg[k])
        if "enum" in p and k in msg:
            assert msg[k] in p["enum"], (kind, k, msg[k])


async def examples_and_schemas_match_the_server():
    ex = os.path.join(PROTO, "examples", "ws")
    s = server()
    try:
        v = await Viewer.join(s, pond="proto", size=64)
        check_against_schema("server.hello", v.hello)
        seen = set()
        # Every valid client example is accepted: no error comes back.
        for name in ("impulse", "view", "ack", "pause", "resume", "scene"):
            with open(os.path.join(ex, "client", name + ".json")) as f:
                msg = json.load(f)
            check_against_schema("client." + name, msg)
            await v.send(msg)
        t0 = time.time()
        while time.time() - t0 < 15 and not {"impulse", "scene", "frame", "stats"} <= seen:
            try:
                kind, m = await v.recv(timeout=0.5)
            except asyncio.TimeoutError:
                continue
            if kind == "frame":
                check_against_schema("server.frame", m[0])
                seen.add("frame")
            else:
                assert m["type"] != "error", m
                check_against_schema("server." + m["type"], m)
                seen.add(m["type"])
        assert {"impulse", "scene", "frame", "stats"} <= seen, seen
        for name in ("impulse", "error", "stats", "scene", "frame", "frame_refined"):
            with open(os.path.join(ex, "server", name + ".json")) as f:
                check_against_schema("server." + name.split("_")[0], json.load(f))
        # Every invalid example gets the error it documents.
        for name in sorted(os.listdir(os.path.join(ex, "invalid"))):
            with open(os.path.join(ex, "invalid", name)) as f:
                case = json.load(f)
            await v.send(case["message"])
            e = await v.next_text("error")
            check_against_schema("server.error", e)
            assert (e["code"], e["field"]) == (case["expect"]["code"], case["expect"]["field"]), (name, e)
            print(f"{name:28} -> {e['message']}")
    finally:
        assert s.stop()[0] == 0


def a_network_bind_needs_a_token_by_default():
    """Issue 19: a bind beyond loopback without a token makes a random one and
    logs the URL that carries it; /api/*, /metrics and /ws need it, /livez,
    /readyz and the page do not. --no-auth opens it, with a warning; with a
    token as well it is refused at start. Loopback stays open (every other
    test)."""
    import subprocess
    import urllib.error

    def status(url, headers=None):
        try:
            return http(urllib.request.Request(url, headers=headers or {}))[0].status
        except urllib.error.HTTPError as e:
            return e.code

    s = server("--listen", "0.0.0.0:0")
    try:
        line = next(l for l in s.log if "token:" in l)
        m = re.search(r"open http://[^/\s]+:(\d+)/\?token=([0-9a-f]{32}) ", line)
        assert m and int(m.group(1)) == s.port, line
        token = m.group(2)
        assert any("token on (generated)" in l for l in s.log), s.log
        print("logged:", line.strip().split("pond serve: ")[-1][:90] + "...")
        for path in ("/api/v1/render?grid=8", "/api/v1/ponds", "/metrics"):
            st = status(s.url + path)
            assert st == 401, (path, st)
            assert status(s.url + path + ("&" if "?" in path else "?") + "token=" + token) == 200, path
            assert status(s.url + path, {"Authorization": "Bearer " + token}) == 200, path
            assert status(s.url + path, {"Authorization": "Bearer " + "0" * 32}) == 401, path
        for path in ("/livez", "/readyz"):
            assert status(s.url + path) == 200, path

        async def ws():
            ws = await connect(s.ws_url + "?pond=p")
            await ws.send(json.dumps({"type": "hello", "version": 1}))
            e = json.loads(await within(ws.recv(), 10, "the answer to a hello without the token"))
            assert e["type"] == "error" and e["code"] == "unauthorized", e
            await ws.close()
            v = await Viewer.join(s, pond="p", token=token)
            await v.next_frame()
            await v.close()
        asyncio.run(ws())
        print("401 without it on /api/v1/render, /api/v1/ponds, /metrics and /ws; 200 with it; probes open")
    finally:
        assert s.stop()[0] == 0

    s = server("--listen", "0.0.0.0:0", "--no-auth")
    try:
        assert any("warning: --no-auth" in l for l in s.log), s.log
        assert any("token off (--no-auth)" in l for l in s.log), s.log
        assert status(s.url + "/api/v1/render?grid=8") == 200
        print("--no-auth: open, with a warning in the log")
    finally:
        assert s.stop()[0] == 0

    for extra, env, word in ((["--no-auth", "--token", "t"], {}, "--no-auth"),
                             (["--listen", "0.0.0.0:0"], {"POND_NO_AUTH": "yes"}, "POND_NO_AUTH")):
        r = subprocess.run([ARGS.server, *extra], capture_output=True, text=True, timeout=20,
                           env={**os.environ, **env})
        assert r.returncode != 0 and word in r.stderr, (extra, r.returncode, r.stderr)
        print(f"{' '.join(extra)} {env or ''}: exit {r.returncode}: {r.stderr.strip().splitlines()[-1]}")


def main():
    global ARGS
    p = argparse.ArgumentParser()
    p.add_argument("--server", required=True)
    p.add_argument("--cli")
    p.add_argument("test")
    ARGS = p.parse_args()
    fn = globals()[ARGS.test]
    r = fn()
    if asyncio.iscoroutine(r):
        asyncio.run(r)
    print("PASS", ARGS.test)


if __name__ == "__main__":
    main()
