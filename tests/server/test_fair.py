#!/usr/bin/python3
# test_fair.py: no pond and no request takes the render lanes from the others
# (issue 15, docs/server.md "Fair shares and bounded work"), against the real
# server binary with real clients. Pass marks compare a viewer's frame rate
# with its own rate alone in the same test (conditions, not the clock), with
# a margin for a shared CI machine; server/bench/fair.py measures the
# figures. One CTest per test:
#   test_fair.py --server BIN [--backend cpu|gl|auto] TEST
import argparse
import asyncio
import json
import os
import random
import signal
import sys
import threading
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pondclient import Server, TimedOut, Viewer, http, run_named_test  # noqa: E402

ARGS = None


def server(config=None):
    return Server(ARGS.server, "--backend", ARGS.backend, config=config)


def pebbles(n, t_max=5, seed=1):
    rnd = random.Random(seed)
    return [{"x": round(rnd.random(), 3), "y": round(rnd.random(), 3), "t": round(rnd.uniform(0, t_max), 2)}
            for _ in range(n)]


def post_render(s, scene, out=None, timeout=120):
    """POST /api/v1/render; `out` gets status, body (errors), seconds."""
    out = {} if out is None else out
    req = urllib.request.Request(s.url + "/api/v1/render", data=json.dumps(scene).encode(),
                                 headers={"Content-Type": "application/json"})
    t0 = time.time()  # from the request's first byte: the client's JSON encoding is not the server's time
    try:
        r, body = http(req, timeout=timeout)
        out.update(status=r.status, work=r.headers.get("X-Pond-Work"), bytes=len(body))
    except urllib.error.HTTPError as e:
        out.update(status=e.code, body=json.loads(e.read()))
    except (ConnectionError, urllib.error.URLError) as e:
        out.update(status=None, body=repr(e))
    out["s"] = time.time() - t0
    return out


async def count_frames(v, seconds=None, until=None):
    n, t0 = 0, time.time()
    while (time.time() - t0 < seconds) if seconds else until():
        try:
            kind, _ = await v.recv(timeout=0.5)
        except (TimeoutError, asyncio.TimeoutError):
            continue
        n += kind == "frame"
    return n / (time.time() - t0)


async def keep_moving(v, stop):
    """A small click every 0.3 s: the calm pond keeps rendering at its viewer's fps."""
    rnd = random.Random(2)
    while not stop.is_set():
        await v.send({"type": "impulse", "x": rnd.random(), "y": rnd.random(), "strength": 0.2})
        await asyncio.sleep(0.3)


async def drain(v, stop):
    while not stop.is_set():
        try:
            await v.recv(timeout=0.5)
        except (TimeoutError, asyncio.TimeoutError):
            pass


def absurd_work_is_refused_at_once():
    """2048^2 with 16384 pebbles, exact at 2048^2, and a live scene beyond the
    live limits: 413 too_much_work naming the field and the limit, at once."""
    s = server()
    try:
        for scene, field in (({"grid": 2048, "time": 5, "impulses": pebbles(16384)}), "impulses"), \
                             (({"grid": 2048, "method": "exact"}), "method"):
            out = post_render(s, scene)
            print(f"{field}: {out['status']} in {out['s'] * 1000:.0f} ms: {out['body']['error']['message']}")
            err = out["body"]["error"]
            assert out["status"] == 413 and err["code"] == "too_much_work" and err["field"] == field, out
            assert "allow at most" in err["message"], err
            assert out["s"] < 2, f"the refusal took {out['s']:.2f} s: it must come before any render"
        assert post_render(s, {"grid": 64})["status"] == 200

        async def live():
            v = await Viewer.join(s, pond="big", size=64)
            await v.send({"type": "scene", "scene": {"grid": 1024, "method": "exact"}})
            e = await v.next_text("error")
            print("live:", e["message"])
            assert e["code"] == "too_much_work" and e["field"] == "scene.method", e
            await v.close()
        asyncio.run(live())
    finally:
        assert s.stop()[0] == 0


def rest_deadline_abandons_a_long_render():
    """limits.rest_deadline_s: a render still running then is abandoned (503
    deadline), its work freed; the next render is answered as usual."""
    s = server(config={"limits": {"rest_deadline_s": 1}})
    try:
        out = post_render(s, {"grid": 2048, "time": 5, "impulses": pebbles(1200)})
        print(f"long render: {out['status']} after {out['s']:.2f} s: {out.get('body')}")
        assert out["status"] == 503 and out["body"]["error"]["code"] == "deadline", out
        assert "limits.rest_deadline_s" in out["body"]["error"]["message"], out
        assert out["s"] < 5, f"abandoned only after {out['s']:.2f} s (deadline 1 s)"
        after = post_render(s, {"grid": 64})
        assert after["status"] == 200, after
        rss = s.rss_kib()
        print(f"next render: 200 in {after['s'] * 1000:.0f} ms; RSS {rss / 1024:.0f} MiB")
        assert rss < 1024 * 1024, f"RSS {rss} KiB after the abandoned render: its fields were not freed"
    finally:
        assert s.stop()[0] == 0


def sigterm_stops_a_heavy_rest_render():
    """SIGTERM while a REST render that would take seconds more runs: at the
    end of the grace it stops (503 stopping) and the server exits 0 within
    the grace + 1 s."""
    grace = 1.0
    s = server(config={"limits": {"shutdown_grace_s": grace}})
    out = {}
    th = threading.Thread(target=post_render, args=(s, {"grid": 2048, "time": 5, "impulses": pebbles(1200)}, out))
    th.start()
    time.sleep(0.5)
    t0 = time.time()
    s.proc.send_signal(signal.SIGTERM)
    rc = s.wait(grace + 10, after="SIGTERM with a REST render in flight")
    dt = time.time() - t0
    th.join(20)
    print(f"exit {rc} after {dt:.2f} s (grace {grace} s); the render: {out}")
    assert rc == 0 and dt < grace + 1, (rc, dt)
    assert out.get("status") == 503 and out["body"]["error"]["code"] == "stopping", out


async def sigterm_stops_a_heavy_live_pond():
    """SIGTERM while a 1024^2 pond with 256 pebbles renders: the server exits
    0 within the grace + 1 s."""
    grace = 1.0
    s = server(config={"limits": {"shutdown_grace_s": grace}})
    v = await Viewer.join(s, pond="heavy", size=64, fps=30)
    await v.send({"type": "scene", "scene": {"grid": 1024, "time": 5}})
    for k, p in enumerate(pebbles(256)):  # impulse messages, under the rate limit
        await v.send({"type": "impulse", "x": p["x"], "y": p["y"]})
        if k % 50 == 49:
            await asyncio.sleep(0.6)
    await v.next_frame(timeout=30)
    summary = json.loads(http(s.url + "/api/v1/ponds/heavy")[1])
    print("the heavy pond:", summary["schedule"])
    t0 = time.time()
    s.proc.send_signal(signal.SIGTERM)
    rc = s.wait(grace + 10, after="SIGTERM with a heavy pond rendering")
    dt = time.time() - t0
    print(f"exit {rc} after {dt:.2f} s (grace {grace} s)")
    assert rc == 0 and dt < grace + 1, (rc, dt)


class frame_clock:
    """Reads a viewer all the time (so that nothing piles up unread) and
    keeps when each frame arrived; rate(t0, t1) is frames per second then."""
    def __init__(self, v, stop):
        self.times = []
        self.task = asyncio.create_task(self._read(v, stop))

    async def _read(self, v, stop):
        while not stop.is_set():
            try:
                kind, _ = await v.recv(timeout=0.5)
            except (TimeoutError, asyncio.TimeoutError):
                continue
            if kind == "frame":
                self.times.append(time.time())

    def rate(self, t0, t1):
        return sum(t0 <= t < t1 for t in self.times) / (t1 - t0)


async def window(seconds):
    t0 = time.time()
    await asyncio.sleep(seconds)
    return t0, time.time()


async def a_calm_pond_keeps_its_frames():
    """A calm pond's viewer (256^2, 30 fps, small clicks) keeps its own fps
    alone beside a pond flooded at 85 impulses/s (its viewer asking 60 fps),
    beside a 1024^2 pond with 200 pebbles, and during a heavy REST render."""
    s = server()
    stop = asyncio.Event()
    try:
        calm = await Viewer.join(s, pond="calm", size=256, fps=30)
        await calm.next_frame()
        clock = frame_clock(calm, stop)
        tasks = [clock.task, asyncio.create_task(keep_moving(calm, stop))]
        await asyncio.sleep(1)
        alone = clock.rate(*await window(3))
        got = {}

        busy = await Viewer.join(s, pond="busy", size=256, fps=60)
        tasks.append(asyncio.create_task(drain(busy, stop)))
        async def flood():
            rnd = random.Random(3)
            t0 = time.time()
            while time.time() - t0 < 3:  # 255 impulses: within max_pond_impulses
                await busy.send({"type": "impulse", "x": rnd.random(), "y": rnd.random()})
                await asyncio.sleep(1 / 85)
        f = asyncio.create_task(flood())
        await asyncio.sleep(0.8)
        got["flood"] = clock.rate(*await window(2))
        await f

        heavy = await Viewer.join(s, pond="heavy", size=128, fps=30)
        tasks.append(asyncio.create_task(drain(heavy, stop)))
        await heavy.send({"type": "scene", "scene": {"grid": 1024, "time": 5}})
        for k, p in enumerate(pebbles(200)):
            await heavy.send({"type": "impulse", "x": p["x"], "y": p["y"]})
            if k % 50 == 49:
                await asyncio.sleep(0.6)
        await asyncio.sleep(1.5)
        sched = json.loads(http(s.url + "/api/v1/ponds/heavy")[1])["schedule"]
        print("the heavy pond:", sched)
        assert sched["lane"] == "background" and "background lane" in sched["why_lower"], sched
        got["heavy pond"] = clock.rate(*await window(2))
        await heavy.send({"type": "scene", "scene": {"grid": 64, "impulses": []}})

        out = {}
        th = threading.Thread(target=post_render, args=(s, {"grid": 2048, "time": 5, "impulses": pebbles(800)}, out))
        t0 = time.time()
        th.start()
        while th.is_alive():
            await asyncio.sleep(0.05)
        got["REST render"] = clock.rate(t0, time.time())
        assert out["status"] == 200, out
        print(f"calm viewer alone {alone:.1f} fps; " +
              "; ".join(f"beside the {k} {v:.1f} fps ({100 * v / alone:.0f}%)" for k, v in got.items()) +
              f"; the REST render took {out['s']:.1f} s")
        for k, v in got.items():
            assert v >= 0.75 * alone, f"beside the {k} the calm viewer got {v:.1f} fps, alone {alone:.1f}"
    finally:
        stop.set()
        rc, _ = s.stop()
    assert rc == 0, rc


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--server", required=True)
    p.add_argument("--backend", default="cpu")
    run_named_test(globals(), p)


if __name__ == "__main__":
    main()
