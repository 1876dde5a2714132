#!/usr/bin/python3
# bench.py: the server's measured figures (docs/server.md): click-to-first-frame
# latency, one viewer at 60 fps, a 4 s pointer drag, many viewers for a minute with memory, and
# REST render latency with concurrent clients. Starts the real server binary.
#
#   /usr/bin/python3 server/bench/bench.py --server build/release/server/pond-server [--backend cpu]
#       [--only latency,fps60,drag,viewers,rest] [--viewers 32] [--seconds 60]
import argparse
import asyncio
import http.client
import json
import math
import os
import random
import statistics
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "server"))
from pondclient import Server, Viewer  # noqa: E402


def pct(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


GAP = 0.0  # seconds between clicks; 0: 0.15 to 0.35 s at random
BETA = 1.0  # waves.beta of the live ponds: 1 is the model's default (impulses live 10.6 s)


async def setup(v, grid):
    await v.send({"type": "scene", "scene": {"grid": grid, "waves": {"beta": BETA}}})
    await v.next_text("scene")


async def latency(s, n, grid):
    """Click-to-first-frame: send impulse, wait for the first frame whose impulses hold its id."""
    v = await Viewer.join(s, pond="lat", size=grid, fps=30)
    await v.send({"type": "scene", "scene": {"grid": grid, "waves": {"beta": BETA}}})
    await v.next_text("scene")
    await v.next_frame()
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        await v.send({"type": "impulse", "x": random.random(), "y": random.random()})
        imp = await v.next_text("impulse")
        await v.next_frame(pred=lambda m: imp["id"] in m["impulses"])
        out.append((time.perf_counter() - t0) * 1000)
        await asyncio.sleep(GAP if GAP else random.uniform(0.15, 0.35))  # a person clicking a few times a second
    await v.close()
    return out


async def fps60(s, seconds, size):
    v = await Viewer.join(s, pond="fps60", size=size, fps=60)
    await setup(v, size)
    await v.next_frame()
    n, t0, last, render = 0, time.time(), 0, []
    while time.time() - t0 < seconds:
        if time.time() - last > 0.5:
            await v.send({"type": "impulse", "x": random.random(), "y": random.random()})
            last = time.time()
        kind, m = await v.recv()
        if kind == "frame":
            n += 1
            render.append(m[0]["render_ms"])
    await v.close()
    return n / (time.time() - t0), statistics.median(render)


async def drag(s, grid, rate=20.0, drag_s=4.0, watch_s=3.0):
    """A pointer drag as a person makes it: `rate` impulses a second round a
    circle for `drag_s` seconds, then `watch_s` seconds of watching; one viewer
    at 30 fps. Returns the frames per second it received in each phase and the
    median render time (issue 13: after the drag the viewer keeps >= 27 fps)."""
    v = await Viewer.join(s, pond="drag", size=grid, fps=30)
    await v.send({"type": "scene", "scene": {"grid": grid}})  # the model's waves: what a person gets
    await v.next_text("scene")
    await v.next_frame()
    frames = {"drag": 0, "after": 0}
    render = {"drag": [], "after": []}
    t0 = time.time()
    sent = 0
    while True:
        now = time.time() - t0
        if now >= drag_s + watch_s:
            break
        phase = "drag" if now < drag_s else "after"
        if phase == "drag" and sent < now * rate:
            a = 2 * 3.141592653589793 * now / drag_s
            await v.send({"type": "impulse", "x": 0.5 + 0.3 * math.cos(a), "y": 0.5 + 0.3 * math.sin(a)})
            sent += 1
        try:
            kind, m = await v.recv(timeout=max(0.001, min(1.0 / rate, drag_s + watch_s - now)))
        except TimeoutError:
            continue
        if kind == "frame":
            frames[phase] += 1
            render[phase].append(m[0]["render_ms"])
    await v.close()
    return {k: (frames[k] / (drag_s if k == "drag" else watch_s), statistics.median(render[k]) if render[k] else 0)
            for k in frames}, sent


async def many(s, count, seconds, size):
    viewers = [await Viewer.join(s, pond="many", size=size, fps=30) for _ in range(count)]
    await setup(viewers[0], size)
    counts = [0] * count
    stop = time.time() + seconds

    async def reader(i, v):
        while time.time() < stop:
            try:
                kind, _ = await v.recv(timeout=2)
            except asyncio.TimeoutError:
                continue
            counts[i] += kind == "frame"

    async def clicker():
        while time.time() < stop:
            await viewers[0].send({"type": "impulse", "x": random.random(), "y": random.random()})
            await asyncio.sleep(0.5)

    rss = []

    async def sampler():
        while time.time() < stop:
            rss.append((time.time(), s.rss_kib()))
            await asyncio.sleep(1)

    t0 = time.time()
    await asyncio.gather(clicker(), sampler(), *[reader(i, v) for i, v in enumerate(viewers)])
    dt = time.time() - t0
    for v in viewers:
        await v.close()
    fps = [c / dt for c in counts]
    return min(fps), statistics.median(fps), rss


def rest(s, clients, per_client, grid):
    times = []
    lock = threading.Lock()
    body = json.dumps({"grid": grid})

    def run():
        c = http.client.HTTPConnection("127.0.0.1", s.port)
        for _ in range(per_client):
            t0 = time.perf_counter()
            c.request("POST", "/api/v1/render", body, {"Content-Type": "application/json"})
            r = c.getresponse()
            r.read()
            assert r.status == 200, r.status
            with lock:
                times.append((time.perf_counter() - t0) * 1000)

    ts = [threading.Thread(target=run) for _ in range(clients)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    return times


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--server", required=True)
    p.add_argument("--backend", default="cpu")
    p.add_argument("--only", default="latency,fps60,drag,viewers,rest")
    p.add_argument("--viewers", type=int, default=32)
    p.add_argument("--seconds", type=int, default=60)
    p.add_argument("--clicks", type=int, default=200)
    p.add_argument("--gap", type=float, default=0.0, help="seconds between clicks (default 0.15-0.35 at random)")
    p.add_argument("--beta", type=float, default=1.0, help="waves.beta of the live ponds (model default 1)")
    a = p.parse_args()
    global BETA, GAP
    BETA, GAP = a.beta, a.gap
    only = a.only.split(",")
    s = Server(a.server, "--backend", a.backend)
    print(f"server {a.server} backend {a.backend}, waves.beta {BETA}; machine load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    try:
        if "latency" in only:
            lat = asyncio.run(latency(s, a.clicks, 256))
            print(f"click-to-first-frame 256^2: n={len(lat)} p50={pct(lat, 50):.1f} ms p99={pct(lat, 99):.1f} ms "
                  f"max={max(lat):.1f} ms")
        if "fps60" in only:
            fps, rms = asyncio.run(fps60(s, 10, 256))
            print(f"one viewer asking 60 fps at 256^2: {fps:.1f} fps (median render {rms:.1f} ms)")
        if "viewers" in only:
            lo, med, rss = asyncio.run(many(s, a.viewers, a.seconds, 256))
            first = [r for t, r in rss[: max(1, len(rss) // 6)]]
            last = [r for t, r in rss[-max(1, len(rss) // 6):]]
            print(f"{a.viewers} viewers x 30 fps for {a.seconds} s at 256^2: per-viewer fps min {lo:.1f} median {med:.1f}; "
                  f"server RSS first {statistics.mean(first) / 1024:.1f} MiB, last {statistics.mean(last) / 1024:.1f} MiB, "
                  f"max {max(r for t, r in rss) / 1024:.1f} MiB")
        if "drag" in only:
            for grid in (256,):
                phases, sent = asyncio.run(drag(s, grid))
                print(f"a 4 s drag at 20 impulses/s ({sent} sent), one viewer at 30 fps, {grid}^2: "
                      f"{phases['drag'][0]:.1f} fps while dragging (median render {phases['drag'][1]:.1f} ms), "
                      f"{phases['after'][0]:.1f} fps in the 3 s after (median render {phases['after'][1]:.1f} ms)")
        if "rest" in only:
            rest(s, 1, 5, 256)  # warm up
            t = rest(s, 2, 50, 256)
            print(f"REST POST 256^2 PNG, 2 concurrent clients: n={len(t)} p50={pct(t, 50):.1f} ms p99={pct(t, 99):.1f} ms")
    finally:
        rc, dt = s.stop()
        print(f"SIGTERM: exit {rc} in {dt:.2f} s")


if __name__ == "__main__":
    main()
