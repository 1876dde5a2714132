#!/usr/bin/python3
# test_refine.py: refined when still (issue 16, docs/live.md "Refined when
# still"), against the real server binary with real clients. Once a pond is
# still it renders one more frame with its scene's refine method, in the
# background lane; a click stops it. The waves here are damped (beta 8) so
# that a pebble dies in about 1.3 s instead of 5. server/bench/refine.py
# measures the figures. One CTest per test:
#   test_refine.py --server BIN [--backend cpu|gl|auto] TEST
import argparse
import asyncio
import os
import re
import signal
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pondclient import Server, TimedOut, Viewer, http, run_named_test  # noqa: E402

ARGS = None
DAMPED = {"waves": {"beta": 8}}


def server():
    return Server(ARGS.server, "--backend", ARGS.backend)


def metric(s, name):
    text = http(s.url + "/metrics")[1].decode()
    m = re.search(rf"^{name} (\S+)$", text, re.M)
    assert m, f"{name} is not in /metrics"
    return float(m.group(1))


async def set_scene(v, scene):
    await v.send({"type": "scene", "scene": scene})
    await v.next_text("scene")


async def click(v, x=0.5, y=0.5):
    """Sends an impulse; returns (its id, when it was sent)."""
    t = time.monotonic()
    await v.send({"type": "impulse", "x": x, "y": y})
    return (await v.next_text("impulse"))["id"], t


async def frames_until_quiet(v, quiet=2.0, limit=20.0):
    """Every frame until none has come for `quiet` s: [(arrival, meta)]."""
    out, t0 = [], time.monotonic()
    last = t0
    while time.monotonic() - t0 < limit:
        left = last + quiet - time.monotonic()
        if left <= 0:
            return out
        try:
            kind, m = await v.recv(timeout=left)
        except asyncio.TimeoutError:
            return out
        if kind == "frame":  # texts (stats) do not count
            last = time.monotonic()
            out.append((last, m[0]))
    raise AssertionError(f"frames kept coming for {limit} s: the pond never became still")


async def frames_until_refined(v, limit=60.0):
    """Every frame up to and including the first refined one, then every
    frame for 2 s more (there must be none): [(arrival, meta)]. A refinement
    may take seconds (reference, or a sanitized build)."""
    out, t0 = [], time.monotonic()
    while not (out and out[-1][1]["refined"]):
        left = t0 + limit - time.monotonic()
        assert left > 0, f"no refined frame in {limit} s; the last frames: {[m for _, m in out[-2:]]}"
        m = (await v.next_frame(timeout=left))[0]
        out.append((time.monotonic(), m))
    return out + await frames_until_quiet(v)


async def one_refined_frame_when_still():
    s = server()
    try:
        a = await Viewer.join(s, pond="still")
        h = await Viewer.join(s, pond="still", view="height", size=64)
        c = await Viewer.join(s, pond="still", view="scene", size=160)
        await set_scene(a, DAMPED)
        sent0 = metric(s, "pond_refinements_total")
        iid, _ = await click(a)
        got = {}
        for name, v in (("caustics", a), ("height", h), ("scene", c)):
            # From the click's first frame (the scene change's own refinement,
            # stopped by the click or not, came before it).
            first = (await v.next_frame(pred=lambda m: iid in m["impulses"], timeout=30))[0]
            got[name] = [(time.monotonic(), first)] + await frames_until_refined(v)
        fa = got["caustics"]
        live = [m for _, m in fa if not m["refined"]]
        refined = [m for _, m in fa if m["refined"]]
        assert any(iid in m["impulses"] for m in live), "no live frame carried the click"
        assert all(m["method"] == "splat" for m in live), {m["method"] for m in live}
        assert len(refined) == 1, f"{len(refined)} refined frames: {[m['frame'] for m in refined]}"
        r = refined[0]
        assert fa[-1][1] is r, "the refined frame is not the last"
        assert r["method"] == "exact" and r["impulses"] == [] and r["refined_on"] in ("cpu", "gl"), r
        assert r["plan"]["method"] == "exact" and r["plan"]["flat"], r["plan"]
        # It follows the last live frame, which was still water.
        last_live = fa[-2][1]
        assert last_live["plan"]["flat"] and last_live["impulses"] == [], last_live
        wait = fa[-1][0] - fa[-2][0]
        print(f"refined frame {r['frame']} ({r['method']}, {r['render_ms']:.0f} ms on {r['refined_on']}) "
              f"{wait * 1e3:.0f} ms after the last live frame")
        for name in ("height", "scene"):
            metas = [m for _, m in got[name]]
            assert [m["frame"] for m in metas if m["refined"]] == [r["frame"]], (name, metas[-3:])
            assert metas[-1]["refined"] and metas[-1]["view"] == name, (name, metas[-1])
        assert metric(s, "pond_refinements_total") == sent0 + 1
        # A viewer that joins the still pond gets the refined frame.
        late = await Viewer.join(s, pond="still")
        m = (await late.next_frame())[0]
        assert m["refined"] and m["frame"] == r["frame"], m
        # Nothing more is rendered: no second refinement.
        assert await frames_until_quiet(a) == [], "frames after the refined one"
    finally:
        assert s.stop()[0] == 0


async def a_click_stops_a_refinement():
    s = server()
    try:
        v = await Viewer.join(s, pond="busy")
        await frames_until_quiet(v)
        # A scene change renders a live frame of still water, and the pond asks
        # for its refinement at once: reference takes hundreds of ms at 256^2
        # on a CPU, long enough to land a click in. (A second still moment of
        # the same scene would not do: the frame driver keeps the last flat
        # frame, so refining it again costs nothing.)
        stopped0 = metric(s, "pond_refinements_stopped_total")
        await v.send({"type": "scene", "scene": {**DAMPED, "refine": "reference", "light": {"azimuth": 17}}})
        await v.next_text("scene")
        m = (await v.next_frame())[0]
        assert not m["refined"] and m["plan"]["flat"], m
        await asyncio.sleep(0.1)
        iid, sent = await click(v)
        m = (await v.next_frame(pred=lambda m: iid in m["impulses"] or m["refined"], timeout=10,
                                what="the frame of the click sent during the refinement"))[0]
        latency = time.monotonic() - sent
        assert not m["refined"], f"the refinement's frame came before the click's: {m}"
        assert m["method"] == "splat", m
        print(f"click during a refinement: its frame after {latency * 1e3:.0f} ms")
        deadline = time.monotonic() + 5
        while metric(s, "pond_refinements_stopped_total") < stopped0 + 1:
            assert time.monotonic() < deadline, "the refinement in flight was not stopped: " + "".join(s.log[-6:])
            await asyncio.sleep(0.05)
        # The water calms again: one refined frame, of the reference method.
        rest = await frames_until_refined(v)
        refined = [m for _, m in rest if m["refined"]]
        assert len(refined) == 1 and refined[0]["method"] == "reference", refined
        assert rest[-1][1] is refined[0]
    finally:
        assert s.stop()[0] == 0


async def refine_none_sends_no_refined_frame():
    s = server()
    try:
        v = await Viewer.join(s, pond="plain")
        await set_scene(v, {**DAMPED, "refine": "none"})
        sent0 = metric(s, "pond_refinements_total")
        iid, _ = await click(v)
        metas = [m for _, m in await frames_until_quiet(v)]
        assert any(iid in m["impulses"] for m in metas)
        assert not any(m["refined"] for m in metas), [m["frame"] for m in metas if m["refined"]]
        assert metas[-1]["plan"]["flat"], "the pond did not become still"
        assert metric(s, "pond_refinements_total") == sent0
        # A live method that is the refine method already needs no refinement.
        await set_scene(v, {"method": "exact", "refine": "exact"})
        metas = [m for _, m in await frames_until_quiet(v)]
        assert metas and not any(m["refined"] for m in metas), metas[-1]
    finally:
        assert s.stop()[0] == 0


async def sigterm_stops_a_refinement():
    """SIGTERM while a still pond's refinement renders (reference at 512^2:
    seconds): the server exits 0 within the grace + 1 s, not when the
    refinement would end."""
    grace = 1.0
    s = Server(ARGS.server, "--backend", ARGS.backend, config={"limits": {"shutdown_grace_s": grace}})
    v = await Viewer.join(s, pond="long", size=64)
    await frames_until_quiet(v)
    await v.send({"type": "scene", "scene": {"grid": 512, "refine": "reference", "light": {"azimuth": 11}}})
    await v.next_text("scene")
    await v.next_frame()  # still water: its refinement starts
    await asyncio.sleep(0.3)
    t0 = time.monotonic()
    s.proc.send_signal(signal.SIGTERM)
    rc = s.wait(grace + 10, after="SIGTERM during a refinement")
    dt = time.monotonic() - t0
    print(f"exit {rc} after {dt:.2f} s (grace {grace} s)")
    assert rc == 0 and dt < grace + 1, (rc, dt, "".join(s.log[-5:]))
    assert any("refinement stopped" in line for line in s.log), "".join(s.log[-8:])


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--server", required=True)
    p.add_argument("--backend", default="cpu")
    global ARGS
    ARGS = run_named_test(globals(), p)


if __name__ == "__main__":
    main()
