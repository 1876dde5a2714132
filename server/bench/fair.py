#!/usr/bin/python3
# fair.py: a calm pond's viewer (30 fps, a small click every 0.3 s) alone, beside a pond
# flooded at 85 impulses/s for 3 s (its viewer asking 60 fps), and during a heavy REST
# render (1024^2, 256 pebbles). Run from the repository root after a release build:
#   /usr/bin/python3 server/bench/fair.py
import asyncio, json, os, random, sys, threading, time, urllib.request
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "server"))
from pondclient import Server, Viewer

async def fps_of(v, seconds):
    n, t0 = 0, time.time()
    while time.time() - t0 < seconds:
        try:
            kind, m = await v.recv(timeout=1)
        except TimeoutError:
            continue
        n += kind == "frame"
    return n / seconds

async def keep_moving(v, stop):  # a click every 0.3 s keeps the calm pond rendering
    while not stop.is_set():
        await v.send({"type": "impulse", "x": random.random(), "y": random.random(), "strength": 0.2})
        await asyncio.sleep(0.3)

async def main(s):
    calm = await Viewer.join(s, pond="calm", size=256, fps=30)
    await calm.next_frame()
    stop = asyncio.Event()
    mover = asyncio.create_task(keep_moving(calm, stop))
    alone = await fps_of(calm, 4)
    busy = await Viewer.join(s, pond="busy", size=256, fps=60)
    async def flood():
        t0 = time.time()
        while time.time() - t0 < 3:
            await busy.send({"type": "impulse", "x": random.random(), "y": random.random()})
            await asyncio.sleep(1 / 85)
    async def drain():
        while not stop.is_set():
            try: await busy.recv(timeout=0.5)
            except TimeoutError: pass
    f, d = asyncio.create_task(flood()), asyncio.create_task(drain())
    await asyncio.sleep(1)
    beside = await fps_of(calm, 3)
    await f
    # a heavy REST render (1024^2, 256 pebbles, splat) beside the calm viewer
    imps = [{"x": random.random(), "y": random.random(), "t": random.uniform(0, 5)} for _ in range(256)]
    body = json.dumps({"grid": 1024, "time": 5, "impulses": imps}).encode()
    res = {}
    def rest():
        t0 = time.time()
        r = urllib.request.urlopen(urllib.request.Request(s.url + "/api/v1/render", data=body,
                                   headers={"Content-Type": "application/json"}), timeout=120)
        r.read(); res["ms"] = (time.time() - t0) * 1000
    th = threading.Thread(target=rest); th.start()
    t0 = time.time(); n = 0
    while th.is_alive():
        try:
            kind, m = await calm.recv(timeout=0.5)
            n += kind == "frame"
        except TimeoutError:
            pass
    during = n / (time.time() - t0)
    stop.set(); await mover; await d
    print(f"calm pond viewer at 30 fps: alone {alone:.1f} fps; beside a pond flooded at 85 impulses/s (its viewer asking 60 fps) {beside:.1f} fps; "
          f"during a REST render 1024^2 with 256 pebbles ({res.get('ms', 0):.0f} ms) {during:.1f} fps")

for backend in ("auto", "cpu"):
    s = Server("build/release/server/pond-server", "--backend", backend)
    print(f"backend {backend}, load {os.getloadavg()[0]:.1f}")
    try:
        asyncio.run(main(s))
    finally:
        s.stop()
