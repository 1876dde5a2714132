#!/usr/bin/python3
"""capacity.py: what one `pond serve` replica holds: ponds x viewers at an fps.

For each PONDSxVIEWERS case, opens that many WebSocket viewers at once (each
pond its own name), reads frames for --seconds, and prints one row: the fps
each viewer got (min / median; one viewer per pond drops an impulse every
--impulse-every s so the ponds keep moving), the server's CPU use over the window (from
/proc/PID/stat, in cores) and its resident memory. A case holds when every
viewer got at least --fps-ok frames per second. Ends with the largest case
that held, ponds x viewers.

  capacity.py --url ws://127.0.0.1:8080 --pid PID [--seconds 10] [--fps 30] \\
              [--scene '{"grid": 128}'] 1x1 1x8 2x4 4x4 ...
"""
import argparse
import asyncio
import os
import statistics
import sys
import time
import types

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ws_frame  # noqa: E402  (beside this file)

TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK  # utime + stime


def rss_mib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return 0.0


async def run_case(args, ponds, viewers, tag):
    # The first viewer of each pond keeps it moving with an impulse a second.
    base = dict(frames=1, seconds=args.seconds, hold=0.0, timeout=20.0, fps=args.fps, size=args.size)
    poking = types.SimpleNamespace(**base, impulse_every=args.impulse_every, scene=args.scene)
    watching = types.SimpleNamespace(**base, impulse_every=0.0, scene="")
    jobs = [ws_frame.viewer(f"{args.url}/ws?pond=cap-{tag}-{p}", poking if v == 0 else watching)
            for p in range(ponds) for v in range(viewers)]
    c0, t0 = cpu_seconds(args.pid), time.monotonic()
    results = await asyncio.gather(*jobs, return_exceptions=True)
    cores = (cpu_seconds(args.pid) - c0) / (time.monotonic() - t0)
    errors = [r for r in results if isinstance(r, BaseException)]
    fps = sorted(r["fps"] for r in results if not isinstance(r, BaseException))
    png = statistics.median(r["png_bytes"] for r in results if not isinstance(r, BaseException)) if fps else 0
    return fps, errors, cores, png


async def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--url", required=True, help="ws://HOST:PORT of one replica")
    p.add_argument("--pid", type=int, required=True, help="the replica's pid, for its CPU and memory")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--fps", type=int, default=30, help="asked for in each hello")
    p.add_argument("--fps-ok", type=float, default=27.0, help="a case holds when every viewer gets this")
    p.add_argument("--size", type=int, default=0, help="view size asked for (server default otherwise)")
    p.add_argument("--impulse-every", type=float, default=0.5,
                   help="seconds between impulses into each pond (0: leave ponds still)")
    p.add_argument("--scene", default="", help='scene patch the first viewer of each pond sends, e.g. \'{"grid": 128}\'')
    p.add_argument("cases", nargs="+", help="PONDSxVIEWERS, e.g. 4x8")
    args = p.parse_args()
    print(f"{'ponds x viewers':>16} {'fps min':>8} {'fps med':>8} {'cpu cores':>9} {'rss MiB':>8} "
          f"{'png KiB':>8}  holds")
    best = None
    for i, case in enumerate(args.cases):
        ponds, viewers = (int(x) for x in case.lower().split("x"))
        fps, errors, cores, png = await run_case(args, ponds, viewers, i)
        holds = not errors and fps and fps[0] >= args.fps_ok
        print(f"{ponds:>7} x {viewers:<6} {fps[0] if fps else 0:>8.1f} "
              f"{statistics.median(fps) if fps else 0:>8.1f} {cores:>9.2f} {rss_mib(args.pid):>8.0f} "
              f"{png / 1024:>8.1f}  {'yes' if holds else 'no'}"
              + (f"  ({len(errors)} failed: {errors[0]})" if errors else ""), flush=True)
        if holds and (best is None or ponds * viewers > best[0] * best[1]):
            best = (ponds, viewers)
        await asyncio.sleep(1.0)  # let the server drop the finished ponds' viewers
    print("capacity: largest case that held at "
          f"{args.fps_ok:g}+ fps per viewer: " + (f"{best[0]} ponds x {best[1]} viewers" if best else "none"))
    return 0


if __name__ == "__main__":
    sys.exit(asyncio.run(main()))
