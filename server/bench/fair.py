#!/usr/bin/python3
# fair.py: what one pond's viewer keeps while others use the server, and how
# fast absurd work is refused and a heavy render stopped, per backend and
# over several runs. It runs the scenarios of tests/server/test_fair.py (the
# same clients, the same scenes) and prints their figures:
#   - a calm pond (256^2, its viewer at 30 fps, a small click every 0.3 s)
#     alone, beside a pond flooded at 85 impulses/s (its viewer asking 60 fps),
#     beside a 1024^2 pond with 200 pebbles, and during a REST render of
#     2048^2 with 800 pebbles;
#   - a REST render of 2048^2 with 16384 pebbles and exact at 2048^2: the
#     time to their 413;
#   - SIGTERM with a heavy REST render in flight and with a heavy live pond
#     (grace 1 s): the time to exit.
# Run from the repository root after a release build, on a quiet machine:
#   /usr/bin/python3 server/bench/fair.py [--backends auto,cpu] [--runs 3]
import argparse, asyncio, os, sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "server"))
import test_fair  # noqa: E402

SCENARIOS = ["a_calm_pond_keeps_its_frames", "absurd_work_is_refused_at_once",
             "sigterm_stops_a_heavy_rest_render", "sigterm_stops_a_heavy_live_pond"]

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", default="build/release/server/pond-server")
    ap.add_argument("--backends", default="auto,cpu")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    for backend in args.backends.split(","):
        test_fair.ARGS = argparse.Namespace(server=args.server, backend=backend)
        for run in range(args.runs):
            print(f"== backend {backend}, run {run + 1}, load {os.getloadavg()[0]:.1f}", flush=True)
            for name in SCENARIOS:
                r = getattr(test_fair, name)()
                if asyncio.iscoroutine(r):
                    asyncio.run(r)
