#!/usr/bin/python3
# soak.py: soak and load test of the real server (docs/reliability.md, "Soak
# and load"). 64 viewers over 8 ponds, a quarter of them slow readers, one
# viewer per pond clicking at the impulse rate limit, REST renders in
# parallel. Prints per-viewer frames delivered and dropped, click-to-frame
# p50/p99, REST p50/p99 and the server's RSS every 10 s. Passes when every
# fast viewer keeps >= 90 % of its frame rate (the rate it had in a baseline
# phase without slow readers and REST load, at most the fps it asked for),
# RSS grows < 10 % from the sample at --warmup (60 s) into the load phase to
# the last, every
# REST render answers 200, and the server logs nothing unexpected.
#
#   soak.py --server BIN [--seconds 60] [--grid 64] [--fps 10] ...
# CTest runs it bounded (--seconds 100 --warmup 50, about 140 s in all); pass --seconds 600
# or more for a long soak.
import argparse
import asyncio
import json
import os
import re
import statistics
import sys
import threading
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pondclient import Server, TimedOut, connect, parse_frame, within  # noqa: E402

import websockets  # noqa: E402

EXPECTED = re.compile(r"listening on|web client|renderer:|REST worker|pond \S+ (created|removed)|viewer \d+ .*"
                      r"(joined|left)|stopping|stopped|changed the scene")


def pct(xs, p):
    if not xs:
        return float("nan")
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


class V:
    """One viewer: fast (reads everything), slow (one message every --slow-gap s) or a clicker
    (fast, and sends impulses at the rate limit)."""

    def __init__(self, pond, kind):
        self.pond, self.kind = pond, kind
        self.id = None
        self.frames = []  # arrival times
        self.sent = {}    # tag -> send time
        self.lat = []     # click-to-frame, s
        self.pending = {}  # impulse id -> send time
        self.limited = 0
        self.errors = []
        self.closed = None


async def run_viewer(a, url, v, stop):
    kw = dict(max_size=64 << 20)
    if v.kind == "slow":
        # No client keep-alive pings: a reader this slow would time its own pings out (1011).
        kw.update(max_queue=1, read_limit=4096, ping_interval=None, close_timeout=2)
    ws = await connect(f"{url}?pond={v.pond}", **kw)
    size = a.slow_size if v.kind == "slow" else a.size  # bigger frames fill a slow reader's socket sooner
    await ws.send(json.dumps({"type": "hello", "version": 1, "size": size, "fps": a.fps}))

    async def hello():
        while True:
            m = json.loads(await ws.recv())
            if m["type"] == "hello":
                return m

    v.id = (await within(hello(), 30, f"the hello of a {v.kind} viewer of {v.pond}"))["viewer"]
    if v.kind == "clicker":
        await ws.send(json.dumps({"type": "scene", "scene": {"grid": a.grid, "waves": {"beta": a.beta}}}))

    async def click():
        k = 0
        period = 1.0 / a.impulse_rate
        nxt = time.time()
        while not stop.is_set():
            k += 1
            v.sent[k] = time.time()
            await ws.send(json.dumps({"type": "impulse", "x": 0.1 + 0.8 * ((k * 0.618) % 1),
                                      "y": 0.1 + 0.8 * ((k * 0.382) % 1), "tag": k}))
            nxt += period
            await asyncio.sleep(max(0, nxt - time.time()))

    clicker = asyncio.create_task(click()) if v.kind == "clicker" else None
    try:
        while not stop.is_set():
            try:
                msg = await asyncio.wait_for(ws.recv(), 1.0)
            except asyncio.TimeoutError:
                continue
            now = time.time()
            if isinstance(msg, bytes):
                meta, _ = parse_frame(msg)
                v.frames.append(now)
                for i in meta["impulses"]:
                    t = v.pending.pop(i, None)
                    if t is not None:
                        v.lat.append(now - t)
            else:
                m = json.loads(msg)
                if m["type"] == "impulse" and m.get("viewer") == v.id and "tag" in m:
                    t = v.sent.pop(m["tag"], None)
                    if t is not None:
                        v.pending[m["id"]] = t
                elif m["type"] == "error":
                    if m["code"] == "rate_limited":
                        v.limited += 1
                    else:
                        v.errors.append(m)
            if v.kind == "slow":
                await asyncio.sleep(a.slow_gap)
    except websockets.ConnectionClosed as c:
        v.closed = c
    finally:
        if clicker:
            clicker.cancel()
        await ws.close()


def rest_client(a, url, stop, out):
    while not stop.is_set():
        t0 = time.time()
        try:
            r = urllib.request.urlopen(f"{url}/api/v1/render?grid={a.rest_grid}&time={t0 % 10:.3f}", timeout=30)
            r.read()
            out.append((r.status, time.time() - t0))
        except urllib.error.HTTPError as e:
            out.append((e.code, time.time() - t0))
        except Exception:  # noqa: BLE001
            out.append((0, time.time() - t0))


def fps_between(v, t0, t1):
    n = sum(1 for t in v.frames if t0 <= t < t1)
    return n / (t1 - t0)


async def soak(a):
    s = Server(a.server, "--backend", a.backend,
               config={"limits": {"impulse_rate": a.impulse_rate, "max_viewers": 256}})
    print(f"server pid {s.proc.pid} port {s.port}; {a.viewers} viewers over {a.ponds} ponds, grid {a.grid}, "
          f"{a.fps} fps, frames {a.size} px (slow readers {a.slow_size} px, one message per {a.slow_gap} s), impulses {a.impulse_rate}/s per pond (the rate limit), "
          f"beta {a.beta}, {a.rest_clients} REST clients at grid {a.rest_grid}, backend {a.backend}")
    ok = True
    try:
        stop = asyncio.Event()
        per_pond = a.viewers // a.ponds
        slow_per_pond = per_pond // 4
        viewers = []
        for p in range(a.ponds):
            for k in range(per_pond):
                kind = "clicker" if k == 0 else ("slow" if k > per_pond - 1 - slow_per_pond else "fast")
                viewers.append(V(f"soak{p}", kind))
        fast = [v for v in viewers if v.kind != "slow"]
        slow = [v for v in viewers if v.kind == "slow"]
        tasks = []
        # Baseline: the fast viewers and clickers alone.
        for v in fast:
            tasks.append(asyncio.create_task(run_viewer(a, s.ws_url, v, stop)))
            await asyncio.sleep(0.01)
        await asyncio.sleep(3)  # scenes applied, ponds moving
        b0 = time.time()
        await asyncio.sleep(a.baseline)
        b1 = time.time()
        base = {id(v): fps_between(v, b0, b1) for v in fast}
        base_med = statistics.median(base.values())
        print(f"baseline {a.baseline:.0f} s: fast viewers median {base_med:.2f} fps "
              f"(min {min(base.values()):.2f}), asked {a.fps}")
        # Load: the slow readers and the REST clients join.
        for v in slow:
            tasks.append(asyncio.create_task(run_viewer(a, s.ws_url, v, stop)))
            await asyncio.sleep(0.01)
        rest_out, rest_stop, rest_threads = [], threading.Event(), []
        for _ in range(a.rest_clients):
            t = threading.Thread(target=rest_client, args=(a, s.url, rest_stop, rest_out), daemon=True)
            t.start()
            rest_threads.append(t)
        await asyncio.sleep(2)  # the slow readers' sockets fill
        l0 = time.time()
        rss = []
        while time.time() - l0 < a.seconds:
            await asyncio.sleep(min(10, a.seconds - (time.time() - l0)))
            el = time.time() - l0
            r = s.rss_kib()
            rss.append(r)
            lat = [x for v in fast for x in v.lat]
            done = sum(1 for st, _ in rest_out if st == 200)
            print(f"t={el:5.0f} s  RSS {r / 1024:6.1f} MiB  frames to fast viewers {sum(len(v.frames) for v in fast)}"
                  f"  to slow {sum(len(v.frames) for v in slow)}  clicks {len(lat)}  REST {done}", flush=True)
        l1 = time.time()
        rest_stop.set()
        stop.set()
        # Each viewer stops within a second of `stop` and closes within its close_timeout (10 s at most).
        results = await within(asyncio.gather(*tasks, return_exceptions=True), 30,
                               f"the {len(tasks)} viewers to stop and close")
        for v, r in zip(fast + slow, results):
            if isinstance(r, BaseException):
                print(f"viewer {v.id} ({v.kind}, {v.pond}) failed: {type(r).__name__}: {r}")
        # A REST client finishes the render it has in flight (30 s at most: its urlopen timeout).
        deadline = time.monotonic() + 35
        for t in rest_threads:
            t.join(max(0, deadline - time.monotonic()))
        if any(t.is_alive() for t in rest_threads):
            raise TimedOut("waited 35 s for the REST clients to finish their last render")
        await asyncio.sleep(0.5)  # the server logs each viewer's leave line
    finally:
        rc, dt = s.stop()

    # Frames sent and dropped per viewer, from the server's "left pond" lines.
    left = {}
    for line in s.log:
        m = re.search(r"viewer (\d+) left pond \S+ \(.*; (\d+) frames sent, (\d+) dropped[,)]", line)
        if m:
            left[int(m.group(1))] = (int(m.group(2)), int(m.group(3)))
    print(f"\n{'viewer':>6} {'pond':>6} {'kind':>7} {'frames':>7} {'fps':>6} {'base':>6} {'sent':>6} {'dropped':>7}")
    for v in viewers:
        sent, dropped = left.get(v.id, (-1, -1))
        b = base.get(id(v))
        print(f"{v.id:>6} {v.pond:>6} {v.kind:>7} {len(v.frames):>7} {fps_between(v, l0, l1):6.2f} "
              f"{(f'{b:6.2f}' if b is not None else '     -')} {sent:>6} {dropped:>7}")
    lat = [x for v in fast for x in v.lat]
    rest_ok = [d for st, d in rest_out if st == 200]
    rest_bad = [st for st, _ in rest_out if st != 200]
    fast_fps = {id(v): fps_between(v, l0, l1) for v in fast}
    worst = min(fast, key=lambda v: fast_fps[id(v)] / max(1e-9, min(a.fps, base[id(v)])))
    worst_ratio = fast_fps[id(worst)] / max(1e-9, min(a.fps, base[id(worst)]))
    # RSS rises while the allocator and buffers reach their working size (about a minute
    # here), then stays flat: growth is measured from the first sample after --warmup.
    k = min(len(rss) - 1, max(0, int(a.warmup // 10) - 1))
    ref = rss[k] if rss else 0
    growth = (rss[-1] - ref) / ref if len(rss) >= 2 and ref else 0.0
    dropped_fast = sum(left.get(v.id, (0, 0))[1] for v in fast)
    dropped_slow = sum(left.get(v.id, (0, 0))[1] for v in slow)
    print(f"\nload phase {l1 - l0:.0f} s:")
    print(f"  fast viewers ({len(fast)}): median {statistics.median(fast_fps.values()):.2f} fps, "
          f"min {min(fast_fps.values()):.2f}; worst against its baseline {worst_ratio * 100:.1f} %")
    print(f"  slow viewers ({len(slow)}): median {statistics.median([fps_between(v, l0, l1) for v in slow]):.2f} fps")
    print(f"  frames dropped (server): fast viewers {dropped_fast}, slow viewers {dropped_slow}")
    print(f"  click to frame: {len(lat)} clicks, p50 {pct(lat, 50) * 1000:.0f} ms, p99 {pct(lat, 99) * 1000:.0f} ms; "
          f"rate_limited {sum(v.limited for v in viewers)}")
    print(f"  REST {a.rest_grid}^2: {len(rest_ok)} renders, p50 {pct(rest_ok, 50) * 1000:.0f} ms, "
          f"p99 {pct(rest_ok, 99) * 1000:.0f} ms, not 200: {len(rest_bad)} {sorted(set(rest_bad))}")
    print(f"  RSS every 10 s (MiB): {' '.join(f'{r / 1024:.1f}' for r in rss)}; growth {growth * 100:+.1f} % "
          f"from t={(k + 1) * 10} s to the end, {(rss[-1] - rss[0]) / rss[0] * 100:+.1f} % from t=10 s")
    print(f"  server exit {rc} after {dt:.2f} s")
    bad_log = [l.strip() for l in s.log if not EXPECTED.search(l)]
    errors = [e for v in viewers for e in v.errors]
    closed = [v.closed for v in viewers if v.closed is not None]
    checks = [
        (worst_ratio >= 0.9, f"every fast viewer keeps >= 90 % of its frame rate (worst {worst_ratio * 100:.1f} %)"),
        (growth < 0.10, f"RSS grows < 10 % after the warm-up ({growth * 100:+.1f} %)"),
        (not rest_bad and rest_ok, "every REST render answered 200"),
        (not bad_log, f"nothing unexpected logged {bad_log[:5]}"),
        (not errors, f"no error messages but rate_limited {errors[:3]}"),
        (not closed, f"no viewer closed by the server {closed[:3]}"),
        (len(left) == len(viewers), f"every viewer's leave logged ({len(left)} of {len(viewers)})"),
        (rc == 0, "clean exit"),
    ]
    for good, what in checks:
        print(("PASS " if good else "FAIL ") + what)
        ok = ok and bool(good)
    return ok


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--server", required=True)
    p.add_argument("--backend", default="cpu")
    p.add_argument("--seconds", type=float, default=60, help="load phase")
    p.add_argument("--baseline", type=float, default=10)
    p.add_argument("--warmup", type=float, default=60, help="load-phase seconds before the RSS reference sample")
    p.add_argument("--viewers", type=int, default=64)
    p.add_argument("--ponds", type=int, default=8)
    p.add_argument("--grid", type=int, default=64)
    p.add_argument("--size", type=int, default=64, help="frame size asked by viewers")
    p.add_argument("--fps", type=int, default=10)
    p.add_argument("--beta", type=float, default=4, help="wave damping of the soak ponds (1/s)")
    p.add_argument("--impulse-rate", type=float, default=5, help="the server's limit, and the clickers' rate")
    p.add_argument("--slow-size", type=int, default=128, help="frame size asked by slow readers")
    p.add_argument("--slow-gap", type=float, default=0.5, help="slow readers read one message per this")
    p.add_argument("--rest-clients", type=int, default=2)
    p.add_argument("--rest-grid", type=int, default=64)
    a = p.parse_args()
    ok = asyncio.run(soak(a))
    print("PASS soak" if ok else "FAIL soak")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
