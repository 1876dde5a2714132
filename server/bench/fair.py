#!/usr/bin/python3
# fair.py: what one pond's viewer keeps while others use the server. A calm pond
# (256^2, its viewer at 30 fps, a small click every 0.3 s) is measured:
#   - alone;
#   - beside a pond flooded at 85 impulses/s for 3 s (its viewer asking 60 fps);
#   - beside a heavy live pond (1024^2, 256 pebbles, its viewer asking 30 fps);
#   - during a REST render of 1024^2 with 256 pebbles, and one of 2048^2 with
#     1200 pebbles;
# and a REST render whose work is absurd (2048^2, 16384 pebbles) is timed to its
# refusal. Run from the repository root after a release build:
#   /usr/bin/python3 server/bench/fair.py [--backends auto,cpu]
import argparse, asyncio, json, os, random, sys, threading, time, urllib.error, urllib.request
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "server"))
from pondclient import Server, Viewer


async def count_frames(v, seconds=None, until=None):
    """Frames per second the viewer gets for `seconds`, or while until() is true."""
    n, t0 = 0, time.time()
    while (time.time() - t0 < seconds) if seconds else until():
        try:
            kind, m = await v.recv(timeout=0.5)
        except TimeoutError:
            continue
        n += kind == "frame"
    return n / (time.time() - t0)


async def keep_moving(v, stop, strength=0.2, every=0.3):
    while not stop.is_set():
        await v.send({"type": "impulse", "x": random.random(), "y": random.random(), "strength": strength})
        await asyncio.sleep(every)


async def drain(v, stop):
    while not stop.is_set():
        try:
            await v.recv(timeout=0.5)
        except TimeoutError:
            pass


def pebbles(n, t_max):
    return [{"x": random.random(), "y": random.random(), "t": random.uniform(0, t_max)} for _ in range(n)]


def post_render(s, scene, out):
    t0 = time.time()
    req = urllib.request.Request(s.url + "/api/v1/render", data=json.dumps(scene).encode(),
                                 headers={"Content-Type": "application/json"})
    try:
        r = urllib.request.urlopen(req, timeout=300)
        r.read()
        out.update(status=r.status, work=r.headers.get("X-Pond-Work"))
    except urllib.error.HTTPError as e:
        out.update(status=e.code, body=e.read().decode()[:200])
    out["ms"] = (time.time() - t0) * 1000


async def during_rest(s, calm, scene):
    res = {}
    th = threading.Thread(target=post_render, args=(s, scene, res))
    th.start()
    fps = await count_frames(calm, until=th.is_alive)
    th.join()
    return fps, res


async def main(s):
    random.seed(7)
    calm = await Viewer.join(s, pond="calm", size=256, fps=30)
    await calm.next_frame()
    stop = asyncio.Event()
    mover = asyncio.create_task(keep_moving(calm, stop))
    await asyncio.sleep(1)
    alone = await count_frames(calm, 4)
    print(f"  calm viewer alone: {alone:.1f} fps", flush=True)

    busy = await Viewer.join(s, pond="busy", size=256, fps=60)
    async def flood():
        t0 = time.time()
        while time.time() - t0 < 3:
            await busy.send({"type": "impulse", "x": random.random(), "y": random.random()})
            await asyncio.sleep(1 / 85)
    f, d = asyncio.create_task(flood()), asyncio.create_task(drain(busy, stop))
    await asyncio.sleep(1)
    beside = await count_frames(calm, 3)
    await f
    print(f"  beside a pond flooded at 85 impulses/s (viewer at 60 fps): {beside:.1f} fps "
          f"({100 * beside / alone:.0f}% of alone)", flush=True)

    heavy = await Viewer.join(s, pond="heavy", size=256, fps=30)
    await heavy.send({"type": "scene", "scene": {"grid": 1024, "time": 5, "impulses": pebbles(256, 5)}})
    hd = asyncio.create_task(drain(heavy, stop))
    await asyncio.sleep(3)  # the heavy pond's first frames, and its move to the background lane
    beside_heavy = await count_frames(calm, 4)
    summary = json.loads(urllib.request.urlopen(s.url + "/api/v1/ponds/heavy", timeout=10).read())
    sched = summary.get("schedule", {})
    print(f"  beside a live pond of 1024^2 with 256 pebbles (viewer at 30 fps): {beside_heavy:.1f} fps "
          f"({100 * beside_heavy / alone:.0f}%); the heavy pond: {sched.get('fps', 0):.1f} fps in the "
          f"{sched.get('lane', '?')} lane, {sched.get('cost_ms', 0):.0f} ms a frame", flush=True)
    await heavy.send({"type": "scene", "scene": {"grid": 64, "impulses": []}})
    await asyncio.sleep(1)

    for grid, n in ((1024, 256), (2048, 1200)):
        fps, res = await during_rest(s, calm, {"grid": grid, "time": 5, "impulses": pebbles(n, 5)})
        print(f"  during a REST render {grid}^2 with {n} pebbles ({res['status']}, {res['ms']:.0f} ms, "
              f"{res.get('work') or res.get('body')}): {fps:.1f} fps ({100 * fps / alone:.0f}%)", flush=True)

    res = {}
    post_render(s, {"grid": 2048, "time": 5, "impulses": pebbles(16384, 5)}, res)
    print(f"  an absurd REST render (2048^2, 16384 pebbles): {res['status']} in {res['ms']:.0f} ms: "
          f"{res.get('body')}", flush=True)
    stop.set()
    await asyncio.gather(mover, d, hd)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", default="build/release/server/pond-server")
    ap.add_argument("--backends", default="auto,cpu")
    args = ap.parse_args()
    for backend in args.backends.split(","):
        s = Server(args.server, "--backend", backend)
        print(f"backend {backend}, load {os.getloadavg()[0]:.1f}", flush=True)
        try:
            asyncio.run(main(s))
        finally:
            s.stop()
