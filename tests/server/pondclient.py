# pondclient.py: a small independent client of the Pond server for tests and
# the benchmark: starts the real server binary on an ephemeral port, speaks
# protocol v1 with Python `websockets` (Debian's python3-websockets), parses
# frame messages and decodes their PNG with zlib + numpy.
import asyncio
import json
import os
import re
import signal
import struct
import subprocess
import tempfile
import time
import urllib.request
import zlib

import numpy as np
import websockets


class Server:
    """The real server on 127.0.0.1:0; the port comes from its 'listening on' line."""

    def __init__(self, binary, *args, env=None, port=0, config=None):
        """config: a dict passed as a --config file (removed once the server is up)."""
        self.binary = binary
        cmd = [binary] if os.path.basename(binary) == "pond-server" else [binary, "serve"]
        cfg_file = None
        if config is not None:
            with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
                json.dump(config, f)
            cfg_file = f.name
            args = (*args, "--config", cfg_file)
        e = dict(os.environ)
        e.update(env or {})
        self.proc = subprocess.Popen(cmd + ["--listen", f"127.0.0.1:{port}", *args], stderr=subprocess.PIPE,
                                     stdout=subprocess.DEVNULL, env=e, text=True)
        self.log = []
        deadline = time.time() + 20
        self.port = None
        while time.time() < deadline:
            line = self.proc.stderr.readline()
            if not line:
                break
            self.log.append(line)
            m = re.search(r"listening on http://127\.0\.0\.1:(\d+)", line)
            if m:
                self.port = int(m.group(1))
                break
        if cfg_file:
            os.unlink(cfg_file)  # read at start-up, before "listening on"
        if self.port is None:
            raise RuntimeError("server did not start: " + "".join(self.log))
        import threading
        threading.Thread(target=self._drain, daemon=True).start()
        self.url = f"http://127.0.0.1:{self.port}"
        self.ws_url = f"ws://127.0.0.1:{self.port}/ws"
        for _ in range(200):  # ready once a backend is up
            try:
                if json.loads(urllib.request.urlopen(self.url + "/readyz", timeout=2).read())["ready"]:
                    break
            except Exception:
                pass
            time.sleep(0.05)

    def _drain(self):
        for line in self.proc.stderr:
            self.log.append(line)

    def rss_kib(self):
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def wait(self, timeout=10):
        """The exit status, for an exit already asked for (a signal the test
        sent itself): a second signal would be a second request, not this one."""
        return self.proc.wait(timeout=timeout)

    def stop(self, sig=signal.SIGTERM, timeout=10):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        t0 = time.time()
        rc = self.proc.wait(timeout=timeout)
        return rc, time.time() - t0


def parse_frame(msg):
    """One binary message: uint32 LE length L, L bytes of JSON, the PNG."""
    (n,) = struct.unpack_from("<I", msg, 0)
    meta = json.loads(msg[4:4 + n].decode("utf-8"))
    return meta, bytes(msg[4 + n:])


def decode_png(data):
    """8-bit RGB/grey non-interlaced PNG -> numpy array (H, W, C)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and interlace == 0
            ch = {0: 1, 2: 3, 6: 4}[ctype]
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = w * ch
    out = np.zeros((h, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=y * (stride + 1) + 1).astype(np.int32)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 255
        else:
            cur = np.zeros(stride, dtype=np.int32)
            for x in range(stride):
                a = cur[x - ch] if x >= ch else 0
                b = prev[x]
                c = prev[x - ch] if x >= ch else 0
                if f == 1:
                    p = a
                elif f == 3:
                    p = (a + b) // 2
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + p) & 255
        out[y] = cur
        prev = cur
    return out.reshape(h, w, ch)


class Viewer:
    def __init__(self, ws):
        self.ws = ws
        self.hello = None

    @classmethod
    async def join(cls, server, pond="default", **hello):
        ws = await websockets.connect(f"{server.ws_url}?pond={pond}", max_size=64 << 20)
        v = cls(ws)
        await v.send({"type": "hello", "version": 1, **hello})
        v.hello = await v.next_text("hello")
        return v

    async def send(self, obj):
        await self.ws.send(json.dumps(obj) if not isinstance(obj, (str, bytes)) else obj)

    async def recv(self, timeout=10):
        m = await asyncio.wait_for(self.ws.recv(), timeout)
        if isinstance(m, bytes):
            return "frame", parse_frame(m)
        return "text", json.loads(m)

    async def next_text(self, type_, timeout=10):
        deadline = time.time() + timeout
        while True:
            kind, m = await self.recv(max(0.01, deadline - time.time()))
            if kind == "text" and m.get("type") in (type_, "error" if type_ != "error" else None):
                if m["type"] == "error" and type_ != "error":
                    raise AssertionError(f"expected {type_}, got error {m}")
                return m

    async def next_frame(self, timeout=10, pred=None):
        deadline = time.time() + timeout
        while True:
            kind, m = await self.recv(max(0.01, deadline - time.time()))
            if kind == "frame" and (pred is None or pred(m[0])):
                return m

    async def close(self):
        await self.ws.close()
