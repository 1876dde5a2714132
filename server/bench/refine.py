#!/usr/bin/python3
# refine.py: refined when still (issue 16, docs/live.md "Refined when still"),
# measured against the real server binary:
#   - how long after a pond becomes still its refined frame arrives (from the
#     arrival of the last live frame, still water, to the refined frame's), at
#     each grid; each trial's scene has a new light azimuth, so that every
#     refinement is rendered (the frame driver keeps the last flat frame: a
#     still moment of a scene seen before costs nothing);
#   - click-to-frame latency with refinement on (exact) and off (none), in one
#     run, trials alternating: a click on a still pond, and a click 20 ms after
#     the pond's still frame arrived (while its refinement renders, when on).
# Damped waves (beta 8: a pebble lives about 1.3 s) keep a trial short.
#
#   /usr/bin/python3 server/bench/refine.py --server build/release/server/pond-server
#       [--backends auto,cpu] [--grids 256,512] [--trials 8]
import argparse
import asyncio
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "server"))
from pondclient import Server, Viewer  # noqa: E402


async def until_still(v, refine_on, quiet=1.0, limit=30):
    """Reads frames until the pond is still: returns (arrival of the last
    live frame, arrival of the refined frame or None, its meta)."""
    last_live, refined, meta = None, None, None
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        try:
            kind, m = await v.recv(timeout=quiet)
        except asyncio.TimeoutError:
            if last_live is not None and (refined or not refine_on):
                return last_live, refined, meta
            continue
        if kind != "frame":
            continue
        if m[0]["refined"]:
            refined, meta = time.monotonic(), m[0]
        else:
            last_live, refined, meta = time.monotonic(), None, None
    raise TimeoutError("the pond did not become still")


async def click_latency(v):
    t = time.monotonic()
    await v.send({"type": "impulse", "x": 0.4, "y": 0.6})
    iid = (await v.next_text("impulse"))["id"]
    await v.next_frame(pred=lambda m: iid in m["impulses"], timeout=10)
    return time.monotonic() - t


async def one_backend(binary, backend, grids, trials):
    s = Server(binary, "--backend", backend)
    rows = []
    try:
        for grid in grids:
            v = await Viewer.join(s, pond=f"refine{grid}", fps=30)
            after_still, refine_ms, lat = [], [], {(on, kind): [] for on in (True, False) for kind in ("still", "refining")}
            for k in range(trials):
                for on in (True, False):
                    scene = {"grid": grid, "waves": {"beta": 8}, "refine": "exact" if on else "none",
                             "light": {"azimuth": (k * 2 + on) * 3.7 % 360}}
                    await v.send({"type": "scene", "scene": scene})
                    await v.next_text("scene")
                    await v.send({"type": "impulse", "x": 0.5, "y": 0.5})  # stops the scene change's refinement
                    last_live, refined, meta = await until_still(v, on)
                    if on:
                        after_still.append(refined - last_live)
                        refine_ms.append(meta["render_ms"])
                    lat[(on, "still")].append(await click_latency(v))
                    # The next still moment: click 5 ms after its still frame arrives.
                    while True:
                        m = (await v.next_frame(timeout=15))[0]
                        if m["plan"]["flat"] and not m["impulses"] and not m["refined"]:
                            break
                    await asyncio.sleep(0.005)
                    lat[(on, "refining")].append(await click_latency(v))
                    await until_still(v, on)
            await v.close()
            rows.append((backend, grid, after_still, refine_ms, lat))
    finally:
        s.stop()
    return rows


def ms(xs, p=50):
    xs = sorted(xs)
    return 1e3 * xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--server", required=True)
    p.add_argument("--backends", default="auto,cpu")
    p.add_argument("--grids", default="256,512")
    p.add_argument("--trials", type=int, default=8)
    a = p.parse_args()
    grids = [int(g) for g in a.grids.split(",")]
    print("| backend | grid | refined after still, p50 / max ms | refine render p50 ms "
          "| click on a still pond p50 ms, on / off | click during the refinement p50 ms, on / off |")
    print("|---|---:|---:|---:|---:|---:|")
    for b in a.backends.split(","):
        for backend, grid, after, rms, lat in asyncio.run(one_backend(a.server, b, grids, a.trials)):
            print(f"| {backend} | {grid} | {ms(after):.0f} / {1e3 * max(after):.0f} | {statistics.median(rms):.0f} "
                  f"| {ms(lat[(True, 'still')]):.1f} / {ms(lat[(False, 'still')]):.1f} "
                  f"| {ms(lat[(True, 'refining')]):.1f} / {ms(lat[(False, 'refining')]):.1f} |", flush=True)
    print(f"\n{a.trials} trials per cell; waves.beta 8; latency: from sending the impulse to the first frame "
          "that holds its id.")


if __name__ == "__main__":
    main()
