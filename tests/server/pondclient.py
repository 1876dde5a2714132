# pondclient.py: a small independent client of the Pond server for tests and
# the benchmark: starts the real server binary on an ephemeral port, speaks
# protocol v1 with Python `websockets` (Debian's python3-websockets), parses
# frame messages and decodes their PNG with zlib + numpy.
import asyncio
import collections
import json
import os
import re
import signal
import struct
import subprocess
import tempfile
import threading
import time
import urllib.error
import urllib.request
import zlib

import numpy as np
import websockets


class TimedOut(AssertionError, TimeoutError):
    """A deadline passed; the message says what was awaited and for how long.
    An AssertionError, so a test fails with it; a TimeoutError (asyncio's too),
    so a caller that polls or retries on a timeout still catches it."""


async def within(aw, seconds, what):
    """await aw for at most `seconds`, or TimedOut: "waited S s for WHAT"."""
    try:
        return await asyncio.wait_for(aw, seconds)
    except TimedOut:
        raise  # a deadline inside aw passed first, and says so itself
    except asyncio.TimeoutError:
        raise TimedOut(f"waited {seconds:.1f} s for {what}") from None


async def connect(url, timeout=10, **kw):
    """websockets.connect with a deadline on the opening handshake."""
    return await within(websockets.connect(url, open_timeout=None, **kw), timeout,
                        f"the WebSocket handshake with {url}")


def http(request, timeout=10):
    """urlopen(request).read() with a deadline: (response, body). The timeout
    bounds each blocking step (connect, the answer, each read of the body);
    HTTP errors raise urllib.error.HTTPError as urlopen's do."""
    what = request if isinstance(request, str) else f"{request.get_method()} {request.full_url}"
    try:
        r = urllib.request.urlopen(request, timeout=timeout)
        return r, r.read()
    except urllib.error.HTTPError:
        raise
    except (urllib.error.URLError, TimeoutError) as e:
        if isinstance(e, TimeoutError) or isinstance(e.reason, TimeoutError):
            raise TimedOut(f"waited {timeout:.1f} s for the answer to {what}") from None
        raise


def tail(log, n=15):
    return "".join(log[-n:])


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
        # Its stderr is read on a thread from the start, so that waiting for a
        # line has a deadline even when the server prints nothing at all.
        self.log = []
        self._eof = threading.Event()
        threading.Thread(target=self._drain, daemon=True).start()
        try:
            self.port = self._listening_port(timeout=20)
        finally:
            if cfg_file:
                os.unlink(cfg_file)  # read at start-up, before "listening on"
        self.url = f"http://127.0.0.1:{self.port}"
        self.ws_url = f"ws://127.0.0.1:{self.port}/ws"
        self._ready(timeout=20)

    def _listening_port(self, timeout):
        deadline = time.monotonic() + timeout
        while True:
            eof = self._eof.is_set()  # before the scan: every line is in the log once it is set
            for line in list(self.log):
                m = re.search(r"listening on http://(?:\[[0-9a-fA-F:]+\]|[0-9.]+):(\d+)", line)  # the client uses 127.0.0.1
                if m:
                    return int(m.group(1))
            if eof:
                raise RuntimeError("server did not start: " + "".join(self.log))
            if time.monotonic() > deadline:
                self._kill()
                raise TimedOut(f"waited {timeout:.1f} s for the server's 'listening on' line; its log:\n"
                               + tail(self.log))
            time.sleep(0.02)

    def _ready(self, timeout):
        """Waits until /readyz says ready: a backend is up."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                last = json.loads(http(self.url + "/readyz", timeout=2)[1])
                if last["ready"]:
                    return
            except Exception as e:  # noqa: BLE001  (refused, or not answering yet)
                last = repr(e)
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited ({self.proc.returncode}) before it was ready: " + "".join(self.log))
            if time.monotonic() > deadline:
                self._kill()
                raise TimedOut(f"waited {timeout:.1f} s for {self.url}/readyz to say ready; its last answer: {last}; "
                               f"the server's log:\n{tail(self.log)}")
            time.sleep(0.05)

    def _kill(self):
        """SIGKILL, so that a server that failed its test is not left running."""
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=10)

    def _drain(self):
        for line in self.proc.stderr:
            self.log.append(line)
        self._eof.set()

    def rss_kib(self):
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def wait(self, timeout=10, after="the signal the test sent"):
        """The exit status, for an exit already asked for (a signal the test
        sent itself): a second signal would be a second request, not this one.
        A server still running after `timeout` s is killed, and the test fails."""
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self._kill()
            raise TimedOut(f"waited {timeout:.1f} s for the server (pid {self.proc.pid}) to exit after {after}; "
                           f"killed it. Its last log lines:\n{tail(self.log)}") from None

    def stop(self, sig=signal.SIGTERM, timeout=10):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        t0 = time.time()
        rc = self.wait(timeout, after=signal.Signals(sig).name)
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


class Seen:
    """What came while waiting for something else, for a timeout's message."""

    def __init__(self):
        self.frames, self.last, self.texts = 0, None, collections.Counter()

    def add(self, kind, m):
        if kind == "frame":
            self.frames, self.last = self.frames + 1, m[0]
        else:
            self.texts[m.get("type")] += 1

    def __str__(self):
        parts = []
        if self.frames:
            t = self.last.get("time")
            t = f"{t:.3f} s" if isinstance(t, (int, float)) else t
            parts.append(f"{self.frames} frames (the last: frame {self.last.get('frame')} at t={t}, "
                         f"impulses {self.last.get('impulses')})")
        if self.texts:
            parts.append("texts: " + ", ".join(t if n == 1 else f"{t} x{n}" for t, n in self.texts.items()))
        return " and ".join(parts) or "nothing"


class Viewer:
    def __init__(self, ws):
        self.ws = ws
        self.hello = None

    @classmethod
    async def join(cls, server, pond="default", **hello):
        ws = await connect(f"{server.ws_url}?pond={pond}", max_size=64 << 20)
        v = cls(ws)
        await v.send({"type": "hello", "version": 1, **hello})
        v.hello = await v.next_text("hello")
        return v

    async def send(self, obj, timeout=10):
        # Blocks only while the server reads nothing (the socket's buffers full).
        await within(self.ws.send(json.dumps(obj) if not isinstance(obj, (str, bytes)) else obj), timeout,
                     "the server to take a message (the send was blocked)")

    async def recv(self, timeout=10):
        m = await within(self.ws.recv(), timeout, "a message from the server")
        if isinstance(m, bytes):
            return "frame", parse_frame(m)
        return "text", json.loads(m)

    async def next_message(self, what, accept, timeout=10):
        """The first message for which accept(kind, m) is true, skipping the
        others; TimedOut after `timeout` s names what and what came instead.
        The deadline holds even while other messages keep coming."""
        deadline = time.monotonic() + timeout
        seen = Seen()
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                break
            try:
                kind, m = await self.recv(left)
            except asyncio.TimeoutError:
                break
            if accept(kind, m):
                return m
            seen.add(kind, m)
        raise TimedOut(f"waited {timeout:.1f} s for {what}; got {seen}")

    async def next_text(self, type_, timeout=10):
        def accept(kind, m):
            if kind == "text" and m.get("type") == "error" and type_ != "error":
                raise AssertionError(f"expected {type_}, got error {m}")
            return kind == "text" and m.get("type") == type_

        return await self.next_message(f"a text message of type {type_!r}", accept, timeout)

    async def next_frame(self, timeout=10, pred=None, what=None):
        """The next frame, or the next whose metadata passes pred (described by what)."""
        what = what or ("a frame" if pred is None else "a frame that passes the test's predicate")
        return await self.next_message(what, lambda kind, m: kind == "frame" and (pred is None or pred(m[0])),
                                       timeout)

    async def closed(self, timeout=10, what="the server to close the connection"):
        """Reads (and drops) messages until the server closes: its ConnectionClosed."""
        try:
            await self.next_message(what, lambda kind, m: False, timeout)
        except websockets.ConnectionClosed as c:
            return c

    async def close(self):
        await self.ws.close()


def run_named_test(tests, parser):
    """main() of a script with one CTest per test function: parses `parser`
    (plus a positional TEST), runs tests[TEST] (awaiting it if it is a
    coroutine) and prints PASS. Returns the parsed arguments' namespace,
    which the script's tests read as ARGS (set before the test runs)."""
    parser.add_argument("test")
    args = parser.parse_args()
    tests["ARGS"] = args
    r = tests[args.test]()
    if asyncio.iscoroutine(r):
        asyncio.run(r)
    print("PASS", args.test)
    return args
