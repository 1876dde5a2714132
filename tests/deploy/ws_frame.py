#!/usr/bin/python3
"""ws_frame.py: open Pond WebSocket viewers, read frame messages, check each one.

Each viewer first sends the protocol's hello ({"type": "hello", "version": 1},
with --fps/--size when given; proto/ws/README.md). A frame message is binary: a 4-byte little-endian uint32 JSON length, the JSON
metadata, then PNG bytes. Every message read is checked (length in range, JSON
parses, PNG signature). Prints one JSON line per viewer:
  {"url": ..., "frames": N, "fps": F, "png_bytes": B, "upstream": H, "meta": {...}}
where "upstream" is the X-Pond-Upstream response header a test proxy adds (or
null), and "meta" the first frame's metadata. Exits 1 naming the failure.

  ws_frame.py URL [URL ...] [--frames N] [--seconds S] [--hold S] [--timeout S]

--frames N   read N frames per viewer, then close (default 1)
--seconds S  read for S seconds instead, counting frames (fps measurements)
--hold S     keep every viewer open S seconds after reading, before closing
             (so a test can ask the servers who is connected)
--fps F, --size S   the view asked for in the hello (server defaults otherwise)
--scene JSON send {"type": "scene", "scene": JSON} after the hello (e.g. '{"grid": 128}')
--impulse-every S   send an impulse at a random point every S seconds, so a
             pond keeps moving (a still pond sends one frame and waits)
All viewers connect at once; the same URL may be given several times.
Uses Debian's python3-websockets (10.x, asyncio API): run with /usr/bin/python3.
"""
import argparse
import asyncio
import json
import random
import struct
import sys
import time

import websockets

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class FrameError(Exception):
    pass


def parse_frame(message):
    if not isinstance(message, (bytes, bytearray)):
        raise FrameError(f"expected a binary frame message, got text: {message[:120]!r}")
    if len(message) < 4:
        raise FrameError(f"message of {len(message)} bytes is shorter than its length prefix")
    (json_len,) = struct.unpack_from("<I", message, 0)
    if 4 + json_len > len(message):
        raise FrameError(f"JSON length {json_len} runs past the {len(message)}-byte message")
    try:
        meta = json.loads(message[4:4 + json_len])
    except ValueError as e:
        raise FrameError(f"metadata is not JSON: {e}") from None
    png = message[4 + json_len:]
    if not png.startswith(PNG_SIGNATURE):
        raise FrameError(f"payload after the metadata is not a PNG (starts {bytes(png[:8])!r})")
    return meta, len(png)


async def poke(ws, every):
    """Keeps a pond moving: one impulse every `every` seconds until cancelled."""
    while True:
        await ws.send(json.dumps({"type": "impulse", "x": random.random(), "y": random.random()}))
        await asyncio.sleep(every)


async def opened(url, args):
    """The connection, its handshake done within --timeout seconds."""
    try:
        return await websockets.connect(url, max_size=64 << 20, open_timeout=args.timeout, close_timeout=2)
    except asyncio.TimeoutError:
        raise FrameError(f"waited {args.timeout} s for the WebSocket handshake") from None


async def viewer(url, args):
    ws = await opened(url, args)
    try:
        upstream = ws.response_headers.get("X-Pond-Upstream")
        hello = {"type": "hello", "version": 1}
        if args.fps:
            hello["fps"] = args.fps
        if args.size:
            hello["size"] = args.size
        await ws.send(json.dumps(hello))
        if getattr(args, "scene", None):
            await ws.send(json.dumps({"type": "scene", "scene": json.loads(args.scene)}))
        poker = None
        if getattr(args, "impulse_every", 0):
            poker = asyncio.ensure_future(poke(ws, args.impulse_every))
        frames, texts, png_bytes, first_meta = 0, 0, 0, None
        start = time.monotonic()
        deadline = start + args.seconds if args.seconds else None
        # Without --seconds each frame has --timeout s to come, from the one
        # before: the text messages between (stats, every second) do not
        # restart that wait, or a still pond would keep it waiting for ever.
        frame_by = start + args.timeout
        while True:
            if deadline is None and frames >= args.frames:
                break
            wait = (frame_by if deadline is None else deadline) - time.monotonic()
            try:
                if wait <= 0:
                    raise asyncio.TimeoutError
                message = await asyncio.wait_for(ws.recv(), timeout=wait)
            except asyncio.TimeoutError:
                if deadline is not None:
                    break
                raise FrameError(f"waited {args.timeout} s for a frame (got {frames} of {args.frames}, "
                                 f"and {texts} text messages)") from None
            if isinstance(message, str):
                texts += 1
                continue  # text messages carry status, not frames
            meta, n = parse_frame(message)
            frames += 1
            frame_by = time.monotonic() + args.timeout
            png_bytes += n
            if first_meta is None:
                first_meta = meta
        elapsed = time.monotonic() - start
        if poker:
            poker.cancel()
        if frames == 0:
            raise FrameError(f"no frame message received in {args.seconds} s")
        if args.hold:
            await asyncio.sleep(args.hold)
        return {"url": url, "frames": frames, "fps": round(frames / elapsed, 2) if args.seconds else None,
                "png_bytes": png_bytes // frames, "upstream": upstream, "meta": first_meta}
    finally:
        await ws.close()  # close_timeout bounds it


async def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("urls", nargs="+")
    p.add_argument("--frames", type=int, default=1)
    p.add_argument("--seconds", type=float, default=0.0)
    p.add_argument("--hold", type=float, default=0.0)
    p.add_argument("--timeout", type=float, default=15.0)
    p.add_argument("--fps", type=int, default=0)
    p.add_argument("--size", type=int, default=0)
    p.add_argument("--impulse-every", type=float, default=0.0)
    p.add_argument("--scene", default="")
    args = p.parse_args()
    results = await asyncio.gather(*(viewer(u, args) for u in args.urls), return_exceptions=True)
    failed = 0
    for url, r in zip(args.urls, results):
        if isinstance(r, BaseException):
            failed += 1
            print(f"ws_frame: {url}: {type(r).__name__}: {r}", file=sys.stderr)
        else:
            print(json.dumps(r, sort_keys=True))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(asyncio.run(main()))
