#!/usr/bin/env python3
"""rest_golden.py: the REST API's answers for a fixed set of requests, byte
for byte, against the ones recorded in rest_golden.json.

A refactor that claims "no behaviour change" must keep these: each case's
status, the headers a client reads (content type, Allow, the X-Pond-* facts
except the timings) and the SHA-256 of the body (error bodies verbatim).

Image bytes depend on the platform: the heightfield's float32 loop is built
for several instruction sets (render/core/heightfield_simd.cpp), a sanitized
build uses the generic one, and llvmpipe's results depend on its LLVM. So
the recording names its platform (the SIMD path and, for GL, the renderer);
GL's image bytes are not compared at all (its float atomics add in an order
that varies from run to run), only their status and headers;
on another platform the image cases are not compared (the error cases still
are), and the test says so. Recorded again on purpose, with the reason in the commit: the GL section on
2026-12-16 for issue 15 (REST renders left the render thread; on a software
GL they run in the background lane with the CPU backend, so X-Pond-Backend
is cpu there; the CPU section, unchanged, still holds issue 14's "no
behaviour change"); both on 2026-12-17 for issue 18 (every 8-bit png is
palette[index] of a 256-colour ramp and deflated with the measured
settings of docs/frames.md, so its bytes changed and png16/npy did not;
the png-index cases and X-Pond-Ramp are new; "bad format" names
png-index). Re-record on purpose only:
    python3 tests/server/rest_golden.py --server build/release/server/pond-server --record
"""
import argparse
import hashlib
import json
import os
import sys
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pondclient import Server, http  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
GOLDEN = os.path.join(HERE, "rest_golden.json")
HEADERS = ["Content-Type", "Allow", "Cache-Control", "WWW-Authenticate", "Retry-After", "X-Pond-Method",
           "X-Pond-Backend", "X-Pond-Grid", "X-Pond-Format", "X-Pond-View", "X-Pond-Ramp", "X-Content-Type-Options"]

RIPPLES = {"grid": 64, "time": 1.1, "impulses": [{"x": 0.3, "y": 0.4, "t": 0.2}, {"x": 0.7, "y": 0.6, "t": 0.5}],
           "light": {"elevation": 65, "azimuth": 30}}
HEIGHTS = [[0.002 * ((i * 7 + j * 3) % 11 - 5) / 5 for j in range(24)] for i in range(24)]

# (name, method, path, JSON body or None, renders an image)
CASES = [
    ("get default png", "GET", "/api/v1/render?grid=64", None, True),
    ("get png16", "GET", "/api/v1/render?grid=64&format=png16&elevation=55", None, True),
    ("get npy", "GET", "/api/v1/render?grid=48&format=npy&time=0.7", None, True),
    ("get png-index", "GET", "/api/v1/render?grid=64&format=png-index", None, True),
    ("post ripples png", "POST", "/api/v1/render", RIPPLES, True),
    ("post ripples exact", "POST", "/api/v1/render", {**RIPPLES, "method": "exact"}, True),
    ("post ripples paper", "POST", "/api/v1/render", {**RIPPLES, "method": "paper", "format": "png16"}, True),
    ("post ripples paper8", "POST", "/api/v1/render", {**RIPPLES, "method": "paper8"}, True),
    ("post ripples reference", "POST", "/api/v1/render", {**RIPPLES, "grid": 32, "method": "reference"}, True),
    ("post height png", "POST", "/api/v1/render", {**RIPPLES, "view": "height"}, True),
    ("post height png16", "POST", "/api/v1/render", {**RIPPLES, "view": "height", "format": "png16"}, True),
    ("post height npy", "POST", "/api/v1/render", {**RIPPLES, "view": "height", "format": "npy"}, True),
    ("post height png-index", "POST", "/api/v1/render", {**RIPPLES, "view": "height", "format": "png-index"}, True),
    ("post scene view", "POST", "/api/v1/render", {**RIPPLES, "view": "scene", "size": "160x120"}, True),
    ("post heightfield", "POST", "/api/v1/render", {"heightfield": HEIGHTS, "format": "npy"}, True),
    ("post flat", "POST", "/api/v1/render", {"grid": 32}, True),
    ("bad format", "GET", "/api/v1/render?grid=64&format=jpeg", None, False),
    ("bad view", "GET", "/api/v1/render?view=side", None, False),
    ("scene as png16", "POST", "/api/v1/render", {"view": "scene", "format": "png16"}, False),
    ("scene as png-index", "POST", "/api/v1/render", {"view": "scene", "format": "png-index"}, False),
    ("bad size", "POST", "/api/v1/render", {"view": "scene", "size": "10x10"}, False),
    ("grid too large", "GET", "/api/v1/render?grid=4096", None, False),
    ("unknown field", "POST", "/api/v1/render", {"grid": 64, "colour": "red"}, False),
    ("nan", "GET", "/api/v1/render?elevation=nan", None, False),
    ("bad query", "GET", "/api/v1/render?grid=%zz", None, False),
    ("method not allowed", "PUT", "/api/v1/render", None, False),
    ("no endpoint", "GET", "/api/v1/nothing", None, False),
    ("livez", "GET", "/livez", None, False),
    ("ponds", "GET", "/api/v1/ponds", None, False),
    ("no pond", "GET", "/api/v1/ponds/nowhere", None, False),
    ("bad pond name", "GET", "/api/v1/ponds/a%20b", None, False),
    ("impulse to no pond", "POST", "/api/v1/ponds/nowhere/impulses", {"x": 0.5, "y": 0.5}, False),
    ("impulse bad json", "POST", "/api/v1/ponds/nowhere/impulses", "{", False),
    ("ws without upgrade", "GET", "/ws", None, False),
]

def simd_path():
    """What heightfield_simd.cpp picks on this CPU, for an unsanitized build."""
    flags = set()
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("flags"):
                flags = set(line.split(":", 1)[1].split())
                break
    if {"avx512f", "avx512bw", "avx512vl", "avx512dq"} <= flags:
        return "avx512"
    if {"avx2", "fma", "bmi2"} <= flags:
        return "avx2"
    return "sse2"


def ask(server, method, path, body):
    data = None
    headers = {}
    if body is not None:
        data = body.encode() if isinstance(body, str) else json.dumps(body).encode()
        headers["Content-Type"] = "application/json"
    req = urllib.request.Request(server.url + path, data=data, method=method, headers=headers)
    try:
        r, payload = http(req, timeout=60)
        status, hdrs = r.status, r.headers
    except urllib.error.HTTPError as e:
        status, hdrs, payload = e.code, e.headers, e.read()
    out = {"status": status}
    for h in HEADERS:
        if hdrs.get(h) is not None:
            out[h] = hdrs.get(h)
    if hdrs.get("Content-Type", "").startswith("application/json"):
        out["body"] = payload.decode()
    else:
        out["sha256"] = hashlib.sha256(payload).hexdigest()
        out["bytes"] = len(payload)
    return out


def run_backend(binary, backend):
    s = Server(binary, "--backend", backend)
    try:
        readyz = json.loads(http(s.url + "/readyz")[1])
        got = {name: ask(s, m, p, b) for name, m, p, b, _ in CASES}
    finally:
        rc, _ = s.stop()
        assert rc == 0, f"the server exited with {rc}"
    return readyz, got


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", required=True)
    ap.add_argument("--sanitized", action="store_true", help="a sanitized build: the generic SIMD path")
    ap.add_argument("--backends", default="cpu,gl")
    ap.add_argument("--record", action="store_true")
    args = ap.parse_args()
    simd = "generic" if args.sanitized else simd_path()
    golden = json.load(open(GOLDEN)) if os.path.exists(GOLDEN) else {"backends": {}}
    failures, skipped = [], []
    for backend in args.backends.split(","):
        try:
            readyz, got = run_backend(args.server, backend)
        except RuntimeError as e:
            if backend != "gl":
                raise
            skipped.append(f"gl: the server could not start it ({str(e)[:200]})")
            continue
        platform = {"simd": simd, "renderer": readyz.get("renderer", "")} if backend == "gl" else {"simd": simd}
        if args.record:
            golden["backends"][backend] = {"platform": platform, "cases": got}
            print(f"{backend}: recorded {len(got)} cases on {platform}")
            continue
        want = golden["backends"].get(backend)
        if want is None:
            skipped.append(f"{backend}: nothing recorded")
            continue
        same_platform = want["platform"] == platform
        if not same_platform:
            skipped.append(f"{backend}: images recorded on {want['platform']}, this is {platform}; "
                           "only the error cases compared")
        for name, _, _, _, image in CASES:
            if image and not same_platform:
                continue
            w, g = want["cases"].get(name), got[name]
            if image and backend == "gl" and w is not None:
                # GL's splat and exact passes add with float atomics, whose
                # order varies from run to run (the last bit of a sum, so the
                # bytes): GL's images are compared by status and headers only.
                w = {k: v for k, v in w.items() if k not in ("sha256", "bytes")}
                g = {k: v for k, v in g.items() if k not in ("sha256", "bytes")}
            if w != g:
                failures.append(f"{backend} / {name}:\n  recorded {json.dumps(w)}\n  now      {json.dumps(g)}")
        what = "error" if not same_platform else "all (images by headers)" if backend == "gl" else "all"
        print(f"{backend}: {len(CASES)} cases, {what} cases compared")
    if args.record:
        with open(GOLDEN, "w") as f:
            json.dump(golden, f, indent=1, sort_keys=True)
            f.write("\n")
        return 0
    for s in skipped:
        print("note:", s)
    if failures:
        print(f"{len(failures)} REST answers differ from the recording:")
        print("\n".join(failures))
        return 1
    print("REST answers identical to the recording")
    return 0


if __name__ == "__main__":
    sys.exit(main())
