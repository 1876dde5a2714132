#!/usr/bin/python3
# test_faults.py: fault injection against the real server binary
# (docs/reliability.md, "Faults"): viewers that vanish mid-frame, half-open
# connections, slowloris clients, a GL backend that fails, SIGTERM while
# streaming, a restart with viewers reconnecting. One CTest per test:
#   test_faults.py --server BIN TEST
import argparse
import asyncio
import base64
import json
import os
import re
import signal
import socket
import struct
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pondclient import Server, TimedOut, Viewer, decode_png, http, run_named_test  # noqa: E402

import websockets  # noqa: E402

ARGS = None

# Log lines a fault may cause and that are not a server problem.
EXPECTED = re.compile(r"listening on|web client|renderer:|REST worker|pond \S+ (created|removed)|viewer \d+ .*"
                      r"(joined|left)|stopping|stopped|changed the scene")


def server(*extra, backend="cpu", env=None, config=None, port=0):
    return Server(ARGS.server, "--backend", backend, *extra, env=env, port=port, config=config)


def unexpected(log):
    return [l for l in log if not EXPECTED.search(l)]


def assert_clean_exit(s, rc):
    """After the test: the server exited 0 and its log holds only expected lines."""
    assert rc == 0, rc
    bad = unexpected(s.log)
    assert not bad, bad


def get_json(url, timeout=5):
    return json.loads(http(url, timeout)[1])


def viewers_of(s, pond):
    for p in get_json(s.url + "/api/v1/ponds")["ponds"]:
        if p["name"] == pond:
            return p["viewers"]
    return 0


def wait_for(pred, timeout, step=0.1):
    """Seconds until pred() held, or None after `timeout` s (callers say what they waited for)."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        if pred():
            return time.time() - t0
        time.sleep(step)
    return None


def recv_within(sk, n, seconds, what):
    """sk.recv(n), or TimedOut after `seconds` without a byte."""
    sk.settimeout(seconds)
    try:
        return sk.recv(n)
    except TimeoutError:
        raise TimedOut(f"waited {seconds:.1f} s for {what}") from None


def raw_ws(port, pond, size=256):
    """A WebSocket by hand on a plain socket: upgrade, then a masked hello."""
    sk = socket.create_connection(("127.0.0.1", port), timeout=10)
    key = base64.b64encode(os.urandom(16)).decode()
    sk.sendall((f"GET /ws?pond={pond} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
    head = b""
    while b"\r\n\r\n" not in head:
        b = recv_within(sk, 1, 10, f"the answer to the WebSocket upgrade (got {head!r})")
        assert b, f"closed before the end of the upgrade answer: {head!r}"
        head += b
    assert head.startswith(b"HTTP/1.1 101"), head
    payload = json.dumps({"type": "hello", "version": 1, "size": size, "fps": 60}).encode()
    mask = os.urandom(4)
    sk.sendall(bytes([0x81, 0x80 | len(payload)]) + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))
    return sk


async def viewer_reset_mid_frame():
    """Viewers that reset the connection (RST) in the middle of a frame: the
    server drops them, keeps its viewer count right and keeps serving."""
    s = server()
    try:
        keeper = await Viewer.join(s, pond="reset", size=64)
        for i in range(20):
            # A moving pond, so 1024-px frames (hundreds of KB) keep coming.
            await keeper.send({"type": "impulse", "x": 0.2 + 0.03 * i, "y": 0.5})
            sk = raw_ws(s.port, "reset", size=1024)
            got = 0
            while got < 16384:  # the hello and the start of a frame: cut mid-frame
                chunk = recv_within(sk, 4096, 10, f"the hello and a 1024-px frame (got {got} of 16384 bytes)")
                assert chunk, "closed early"
                got += len(chunk)
            sk.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
            sk.close()  # RST, with the server's frame half sent
        left = wait_for(lambda: viewers_of(s, "reset") == 1, 10)
        assert left is not None, f"waited 10 s for the pond's viewer count to fall to 1; still {viewers_of(s, 'reset')}"
        await keeper.send({"type": "impulse", "x": 0.5, "y": 0.5})
        imp = await keeper.next_text("impulse")
        await keeper.next_frame(pred=lambda m: imp["id"] in m["impulses"], what=f"a frame listing impulse {imp['id']}")
        # The sessions themselves are gone too (the gauge drops when a session is destroyed,
        # after its last handler; the pond forgets the viewer when its read fails).
        metric = lambda: "\npond_viewers 1\n" in http(s.url + "/metrics")[1].decode()
        freed = wait_for(metric, 10)
        assert freed is not None, "waited 10 s for pond_viewers 1 in /metrics: sessions of reset viewers are still alive"
        print(f"20 resets mid-frame; pond viewer count back to 1 after {left:.2f} s, sessions freed after "
              f"{freed:.2f} s more; the keeper still gets frames")
    finally:
        rc, _ = s.stop()
    assert_clean_exit(s, rc)


def half_open_connections():
    """A viewer that stops answering (no reads, no pongs) is closed after
    limits.ws_idle_timeout_s; an HTTP connection that sends nothing after
    limits.http_timeout_s."""
    s = server(config={"limits": {"ws_idle_timeout_s": 2, "http_timeout_s": 2}})
    try:
        sk = raw_ws(s.port, "half")
        assert wait_for(lambda: viewers_of(s, "half") == 1, 5) is not None, "waited 5 s for the raw viewer to join"
        t0 = time.time()
        gone = wait_for(lambda: viewers_of(s, "half") == 0, 10)
        assert gone is not None, "waited 10 s for the silent viewer to be dropped: it is still counted"
        print(f"silent viewer dropped after {time.time() - t0:.1f} s (idle timeout 2 s)")
        h = socket.create_connection(("127.0.0.1", s.port), timeout=10)
        t0 = time.time()
        data = recv_within(h, 100, 10, "the server to close a silent HTTP connection (http_timeout_s 2)")
        dt = time.time() - t0
        print(f"silent HTTP connection closed after {dt:.1f} s (timeout 2 s), got {data!r}")
        assert data == b"" and 1.5 < dt < 5, (data, dt)
        assert get_json(s.url + "/livez")["status"] == "ok"
        sk.close()
        h.close()
    finally:
        rc, _ = s.stop()
    assert_clean_exit(s, rc)


def slowloris():
    """Clients that drip their request headers a byte at a time: each is cut
    after limits.http_timeout_s for the whole request; meanwhile others are
    answered at once."""
    s = server(config={"limits": {"http_timeout_s": 2}})
    socks, stop = [], threading.Event()
    closed_after = []

    def drip(sk):
        t0 = time.time()
        req = b"GET /api/v1/ponds HTTP/1.1\r\nHost: 127.0.0.1\r\n" + b"X-Slow: " + b"a" * 10000
        for b in req:
            if stop.is_set():
                return
            try:
                sk.sendall(bytes([b]))
                sk.settimeout(0.25)
                if sk.recv(1) == b"":
                    break
            except socket.timeout:
                continue
            except OSError:
                break
        closed_after.append(time.time() - t0)

    try:
        threads = []
        for _ in range(30):
            sk = socket.create_connection(("127.0.0.1", s.port), timeout=10)
            socks.append(sk)
            t = threading.Thread(target=drip, args=(sk,), daemon=True)
            t.start()
            threads.append(t)
        lat = []
        for _ in range(10):
            t0 = time.time()
            assert get_json(s.url + "/livez")["status"] == "ok"
            lat.append(time.time() - t0)
            time.sleep(0.1)
        deadline = time.monotonic() + 10  # for all of them: each is cut after 2 s
        for t in threads:
            t.join(max(0, deadline - time.monotonic()))
        print(f"30 slowloris clients cut after {min(closed_after, default=0):.1f}..{max(closed_after, default=0):.1f} s; "
              f"/livez meanwhile in at most {max(lat) * 1000:.0f} ms")
        assert len(closed_after) == 30, \
            f"waited 10 s more for the slowloris clients to be cut: {len(closed_after)} of 30 were"
        assert max(closed_after) < 6, closed_after
        assert max(lat) < 1.0, lat
    finally:
        stop.set()
        for sk in socks:
            sk.close()
        rc, dt = s.stop()
    assert rc == 0, rc


async def gl_failure_falls_back_to_cpu():
    """POND_GL_FAIL=1 (the GL context fault switch, render/gl/context.cpp):
    --backend auto falls back to the CPU backend and says so in /readyz and
    the log; --backend gl refuses to start (exit 1) with the reason."""
    s = server(backend="auto", env={"POND_GL_FAIL": "1"})
    try:
        r = get_json(s.url + "/readyz")
        print("readyz:", r)
        assert r["ready"] is True and r["backend"] == "cpu", r
        assert "using the CPU backend" in r["note"] or "no GL backend" in r["note"], r
        line = [l for l in s.log if "renderer: backend" in l]
        print("log:", line[0].strip() if line else None)
        assert line and "cpu" in line[0] and ("POND_GL_FAIL" in line[0] or "no GL backend" in line[0]), s.log
        v = await Viewer.join(s, pond="fallback", size=64)
        assert v.hello["renderer"]["backend"] == "cpu"
        meta, png = await v.next_frame()
        assert meta["backend"] == "cpu" and decode_png(png).shape == (64, 64, 3)
        await v.close()
    finally:
        rc, _ = s.stop()
    assert rc == 0, rc
    import subprocess
    p = subprocess.run([ARGS.server, "--listen", "127.0.0.1:0", "--backend", "gl"], env={**os.environ,
                       "POND_GL_FAIL": "1"}, capture_output=True, text=True, timeout=20)
    print(f"--backend gl with POND_GL_FAIL=1: exit {p.returncode}; " +
          [l for l in p.stderr.splitlines() if "renderer" in l][0])
    assert p.returncode == 1 and "no renderer" in p.stderr, p.stderr


async def gl_lost_while_running_falls_back_to_cpu():
    """POND_GL_FAIL_AFTER=N (render/gl/gl_backend.cpp): the GL backend works for
    N frames, then every render fails as on a lost context. The render thread
    swaps in the CPU backend after three failures in a row: the viewer's
    stream goes on (its frames now say cpu), /readyz and the log say why."""
    # The pond stays in the live lane (a slow, sanitized build's frames would
    # move it to the background lane, which renders with the CPU backend on llvmpipe).
    s = server(backend="gl", env={"POND_GL_FAIL_AFTER": "4"}, config={"limits": {"live_slice_ms": 1e6}})
    try:
        r = get_json(s.url + "/readyz")
        assert r["backend"] == "gl", r
        v = await Viewer.join(s, pond="lost", size=64, fps=30)
        await v.send({"type": "impulse", "x": 0.5, "y": 0.5})
        backends = []
        t0 = time.time()
        while time.time() - t0 < 30 and backends.count("cpu") < 3:
            meta, png = await v.next_frame(timeout=10)
            backends.append(meta["backend"])
            assert decode_png(png).shape == (64, 64, 3)
        print("frame backends:", backends)
        assert backends[0] == "gl" and backends.count("cpu") >= 3, backends
        assert backends.index("cpu") > backends.index("gl"), backends
        r = get_json(s.url + "/readyz")
        print("readyz:", r)
        assert r["ready"] is True and r["backend"] == "cpu" and "GL failed" in r["note"], r
        lost = [l for l in s.log if "using the CPU backend" in l]
        assert lost, s.log
        await v.close()
    finally:
        rc, _ = s.stop()
    assert rc == 0, rc
    lines = unexpected(s.log)
    # The three failed renders are logged as errors, and nothing else.
    assert all("render failed" in l and "POND_GL_FAIL_AFTER" in l for l in lines), lines


async def sigterm_while_streaming():
    """SIGTERM with 8 viewers streaming and a REST render in flight: the render
    is answered in full, every viewer gets 1001 going_away, exit 0 within 5 s.
    The grace period is long (15 s) so that a loaded machine cannot cut the
    render short; the signal goes a third of the way into it."""
    s = server(config={"limits": {"shutdown_grace_s": 15}})
    result = {}
    render_url = s.url + "/api/v1/render?grid=320&method=exact"
    t0 = time.time()
    http(render_url, timeout=30)
    render_s = time.time() - t0

    def rest():
        t0 = time.time()
        try:
            r, body = http(render_url, timeout=30)
            result["status"], result["body"] = r.status, body
        except Exception as e:  # noqa: BLE001
            result["error"] = repr(e)
        result["s"] = time.time() - t0
        result["end"] = time.time()

    try:
        vs = [await Viewer.join(s, pond=f"p{i % 2}", size=128, fps=30) for i in range(8)]
        for v in vs[:2]:
            await v.send({"type": "impulse", "x": 0.5, "y": 0.5})
        for v in vs:
            await v.next_frame()
        t = threading.Thread(target=rest)
        t.start()
        await asyncio.sleep(min(0.3, render_s / 3))  # the render is queued or running
        t_term = time.time()
        s.proc.send_signal(signal.SIGTERM)
        codes = []
        for i, v in enumerate(vs):
            codes.append((await v.closed(what=f"the server to close viewer {i} of 8 at SIGTERM")).code)
        t.join(20)
        rc = s.wait(after="SIGTERM")
        dt = time.time() - t_term
        print(f"close codes {codes}; REST {result.get('status')} {len(result.get('body', b''))} bytes "
              f"after {result.get('s', 0):.2f} s; exit {rc} after {dt:.2f} s")
        assert codes == [1001] * 8, codes
        assert not t.is_alive(), "waited 20 s for the answer to the REST render in flight at SIGTERM"
        assert result.get("end", 0) > t_term, "the REST render was not in flight at SIGTERM (too fast a render)"
        assert result.get("status") == 200 and result["body"][:8] == b"\x89PNG\r\n\x1a\n", (result, s.log)
        assert rc == 0 and dt < 5, (rc, dt)
    finally:
        if s.proc.poll() is None:
            s.stop(signal.SIGKILL)
    bad = unexpected(s.log)
    assert not bad, bad


async def restart_viewers_reconnect():
    """The server restarts on the same port; viewers that reconnect with a
    short back-off are streaming again from the new process."""
    s = server()
    port = s.port
    cur = {"srv": s, "restarted": False}
    stats = {"reconnects": 0, "frames_before": 0, "frames_after": [0] * 4}

    async def viewer(i):
        while True:
            restarted = cur["restarted"]
            try:
                v = await Viewer.join(cur["srv"], pond="again", size=64)
            except (OSError, websockets.InvalidHandshake, websockets.ConnectionClosed, asyncio.TimeoutError):
                await asyncio.sleep(0.2)  # refused while the server is down: back off, retry
                continue
            if restarted:
                stats["reconnects"] += 1
            try:
                while True:
                    await v.send({"type": "impulse", "x": 0.2 + 0.2 * i, "y": 0.5})
                    kind, m = await v.recv(timeout=10)
                    if kind == "frame":
                        if restarted:
                            stats["frames_after"][i] += 1
                            if stats["frames_after"][i] >= 5:
                                v.ws.transport.close()  # leave (its close handshake would wait behind frames)
                                return
                        else:
                            stats["frames_before"] += 1
                    await asyncio.sleep(0.05)
            except (websockets.ConnectionClosed, asyncio.TimeoutError):
                await asyncio.sleep(0.2)

    tasks = [asyncio.create_task(viewer(i)) for i in range(4)]
    await asyncio.sleep(3)
    rc, dt = await asyncio.get_running_loop().run_in_executor(None, s.stop)
    assert rc == 0
    # The old process is gone: any join from now on reaches the new one, which
    # may answer before this test has read its "listening" line.
    cur["restarted"] = True
    await asyncio.sleep(0.5)  # viewers retry against a closed port meanwhile
    t0 = time.time()
    s2 = await asyncio.get_running_loop().run_in_executor(None, lambda: server(port=port))
    cur["srv"] = s2
    try:
        done, pending = await asyncio.wait(tasks, timeout=30)
        for t in pending:
            t.cancel()
        print(f"restart on port {port}: {stats['frames_before']} frames before; {stats['reconnects']} reconnects, "
              f"frames from the new process per viewer {stats['frames_after']} within {time.time() - t0:.1f} s")
        assert stats["frames_before"] >= 4, stats
        assert stats["reconnects"] >= 4 and min(stats["frames_after"]) >= 5, \
            f"waited 30 s for 4 viewers to stream 5 frames each from the new process: {stats}"
    finally:
        rc2, _ = s2.stop()
    assert rc2 == 0


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--server", required=True)
    run_named_test(globals(), p)


if __name__ == "__main__":
    main()
