#!/usr/bin/python3
"""scaleout_check.py: checks pond sharding through the nginx of deploy/nginx/.

Run by tests/deploy/scaleout.sh with the proxy's URL and each replica's
address and pid. Three checks, each printed as `ok NAME: ...` or `FAIL ...`:
  meet      several viewers of one pond, connected at once through the proxy,
            all land on one replica (the X-Pond-Upstream header the test proxy
            adds; and, where the server has GET /api/v1/ponds, only that
            replica lists the pond)
  spread    ponds with different names spread over more than one replica
  failover  after one replica gets SIGTERM, the ponds of the others stay where
            they were and the dead one's ponds move to a live replica

  scaleout_check.py --proxy http://127.0.0.1:P --backend 127.0.0.1:B1=PID1 ...
"""
import argparse
import asyncio
import json
import os
import signal
import sys
import time
import types
import urllib.error
import urllib.request
from collections import Counter

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ws_frame  # noqa: E402  (beside this file)


async def open_viewers(urls, hold=0.0):
    """One frame from each URL, all connected at once; held open `hold` s."""
    args = types.SimpleNamespace(frames=1, seconds=0.0, hold=hold, timeout=20.0, fps=0, size=0)
    return await asyncio.gather(*(ws_frame.viewer(u, args) for u in urls))


def ponds_listing(backend):
    """The JSON of GET /api/v1/ponds on a replica, or None where there is none."""
    try:
        with urllib.request.urlopen(f"http://{backend}/api/v1/ponds", timeout=5) as r:
            return json.load(r)
    except (urllib.error.URLError, ValueError, OSError):
        return None


def mentions(doc, name):
    """Whether a JSON document holds the string `name` anywhere."""
    if isinstance(doc, str):
        return doc == name
    if isinstance(doc, dict):
        return any(mentions(k, name) or mentions(v, name) for k, v in doc.items())
    if isinstance(doc, list):
        return any(mentions(v, name) for v in doc)
    return False


def ws_url(proxy, pond):
    return proxy.replace("http://", "ws://", 1) + f"/ws?pond={pond}"


async def check_meet(proxy, backends, pond="meet-here", viewers=4):
    # Hold the viewers open while the replicas are asked who holds the pond.
    task = asyncio.ensure_future(open_viewers([ws_url(proxy, pond)] * viewers, hold=3.0))
    await asyncio.sleep(1.5)
    listings = {b: await asyncio.to_thread(ponds_listing, b) for b in backends}
    results = await task
    upstreams = Counter(answered(r["upstream"]) for r in results)
    if None in upstreams:
        return False, "the proxy sent no X-Pond-Upstream header"
    if len(upstreams) != 1:
        return False, f"viewers of {pond} landed on {dict(upstreams)}"
    home = next(iter(upstreams))
    note = f"{viewers} viewers of {pond} all on {home}"
    if all(v is None for v in listings.values()):
        return True, note + " (no GET /api/v1/ponds on the replicas to cross-check)"
    holders = sorted(b for b, doc in listings.items() if doc is not None and mentions(doc, pond))
    if holders != [home]:
        return False, f"{note}, but GET /api/v1/ponds lists {pond} on {holders}"
    return True, note + f"; GET /api/v1/ponds lists it on {home} only: {json.dumps(listings[home])[:200]}"


def answered(upstream):
    """The replica that answered: nginx lists every one it tried, "A, B"."""
    return upstream.split(",")[-1].strip() if upstream else None


async def place(proxy, names):
    results = await open_viewers([ws_url(proxy, n) for n in names])
    return {n: answered(r["upstream"]) for n, r in zip(names, results)}


async def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--proxy", required=True)
    p.add_argument("--backend", action="append", required=True, help="HOST:PORT=PID")
    p.add_argument("--ponds", type=int, default=12)
    args = p.parse_args()
    pids = dict(b.split("=", 1) for b in args.backend)
    backends = list(pids)
    passed = failed = 0

    def report(name, ok, text):
        nonlocal passed, failed
        print(f"{'ok' if ok else 'FAIL'} {name}: {text}", flush=True)
        passed, failed = passed + ok, failed + (not ok)

    report("meet", *(await check_meet(args.proxy, backends)))

    names = [f"pond-{i:02d}" for i in range(args.ponds)]
    before = await place(args.proxy, names)
    load = Counter(before.values())
    report("spread", len(load) > 1,
           f"{len(names)} ponds over {len(load)} of {len(backends)} replicas: "
           + ", ".join(f"{b}={load.get(b, 0)}" for b in backends))

    # Take down the replica holding the most ponds, as a crashed pod would be.
    victim = load.most_common(1)[0][0]
    os.kill(int(pids[victim]), signal.SIGTERM)
    time.sleep(1.0)
    after = await place(args.proxy, names)
    kept = [n for n in names if before[n] != victim]
    moved = [n for n in names if before[n] == victim]
    stayed = all(after[n] == before[n] for n in kept)
    rehomed = all(after[n] not in (victim, None) for n in moved)
    report("failover", stayed and rehomed,
           f"stopped {victim}: {len(kept)} ponds elsewhere "
           f"{'kept their replica' if stayed else 'MOVED: ' + str({n: (before[n], after[n]) for n in kept if after[n] != before[n]})}; "
           f"its {len(moved)} moved to {dict(Counter(after[n] for n in moved))}")

    print(f"scaleout: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(asyncio.run(main()))
