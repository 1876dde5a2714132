// harness.mjs: the real pond server on a free port, and Debian's chromium
// driven by playwright-core (no browser is ever downloaded).
import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, mkdirSync, existsSync } from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
export const POND_BIN = process.env.POND_BIN || path.resolve(here, '../../build/web/cli/pond');
export const POND_WEB = process.env.POND_WEB || path.resolve(here, '../../web');
export const CHROMIUM = process.env.POND_CHROMIUM || '/usr/bin/chromium';
export const ARTIFACTS = process.env.POND_ARTIFACTS || path.join(os.tmpdir(), 'pond-browser');
mkdirSync(ARTIFACTS, { recursive: true });

// `pond serve ARGS`, or, where this `pond` was built without its server (the
// top-level CMakeLists adds cli/ before server/, so `if(TARGET pond_server)`
// in cli/ is false), the same entry point as `pond-server ARGS`.
export function serverCommand() {
  const probe = spawnSync(POND_BIN, ['serve', '--help'], { encoding: 'utf8', timeout: 10000 });
  if (probe.error?.code === 'ETIMEDOUT') throw new WaitTimeout(`waited 10.0 s for \`${POND_BIN} serve --help\` to answer`);
  if (probe.error) throw new Error(`cannot run ${POND_BIN}: ${probe.error.message}`);
  if (!/has no server/.test(`${probe.stderr}${probe.stdout}`)) return { bin: POND_BIN, pre: ['serve'], via: 'pond serve' };
  const alt = process.env.POND_SERVER_BIN || path.resolve(path.dirname(POND_BIN), '../server/pond-server');
  if (existsSync(alt)) return { bin: alt, pre: [], via: `pond-server (${POND_BIN} has no server)` };
  return null;
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Every wait in these tests has a deadline, and a missed one says what it
// waited for and for how long (playwright's own says "Timeout 15000ms
// exceeded" and the call). A test that fails this way fails in seconds, not at
// CTest's timeout.
export class WaitTimeout extends Error {}

const secs = (ms) => (ms / 1000).toFixed(1);

// wait(timeout): a promise; a playwright call or fetch given that timeout,
// or any promise at all (it is raced against the same deadline).
export async function within(what, timeout, wait) {
  let timer;
  const expired = new Promise((_, reject) => {
    timer = setTimeout(() => reject(Object.assign(new Error('deadline'), { name: 'TimeoutError' })), timeout);
  });
  try {
    return await Promise.race([wait(timeout), expired]);
  } catch (e) {
    if (e?.name !== 'TimeoutError') throw e;
    const detail = e.message === 'deadline' ? '' : ` (${e.message.split('\n')[0]})`;
    throw new WaitTimeout(`waited ${secs(timeout)} s for ${what}${detail}`);
  } finally {
    clearTimeout(timer);
  }
}

// fetch with a deadline on the answer and its body: { res, body } (body a Buffer).
export function fetchWithin(url, init = {}, timeout = 30000) {
  return within(`${init.method || 'GET'} ${url}`, timeout, async (ms) => {
    const res = await fetch(url, { ...init, signal: AbortSignal.timeout(ms) });
    return { res, body: Buffer.from(await res.arrayBuffer()) };
  });
}

// Each test's own deadline, far above what a test takes: page.evaluate, the
// mouse and the keyboard have none of their own, and a page that hangs in one
// fails its test here ("test timed out after 120000ms"), not at CTest's timeout.
export const TEST_TIMEOUT = 120000;

// page.goto with a deadline that names the page.
export const goto = (page, url, timeout = 30000) =>
  within(`${url} to load`, timeout, (ms) => page.goto(url, { timeout: ms }));

export function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

export class PondServer {
  // extra: more arguments for pond serve (e.g. ['--token', 'T']).
  constructor(port, cmd = serverCommand(), extra = []) {
    if (!cmd) throw new Error(`${POND_BIN} was built without its server and no pond-server was found`);
    this.cmd = cmd;
    this.port = port;
    this.extra = extra;
    this.proc = null;
    this.log = [];
  }

  get origin() {
    return `http://127.0.0.1:${this.port}`;
  }

  async start(timeoutMs = 20000) {
    const args = [...this.cmd.pre, '--listen', `127.0.0.1:${this.port}`, '--web', POND_WEB, '--backend', 'cpu', ...this.extra];
    const proc = spawn(this.cmd.bin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    this.proc = proc;
    const keep = (d) => {
      this.log.push(...d.toString().split('\n').filter(Boolean));
      if (this.log.length > 400) this.log.splice(0, this.log.length - 400);
    };
    proc.stdout.on('data', keep);
    proc.stderr.on('data', keep);
    const exited = new Promise((r) => proc.once('exit', (code, sig) => r({ code, sig })));
    proc.exitedPromise = exited;
    const t0 = Date.now();
    while (Date.now() - t0 < timeoutMs) {
      const early = await Promise.race([exited, sleep(100).then(() => null)]);
      if (early) throw new Error(`pond serve exited (${JSON.stringify(early)}):\n${this.log.slice(-20).join('\n')}`);
      try {
        // 2 s an answer: a server that accepts and never answers is retried, not waited for.
        const r = await fetch(`${this.origin}/readyz`, { signal: AbortSignal.timeout(2000) });
        if (r.ok) return;
      } catch {}
    }
    throw new WaitTimeout(`waited ${secs(timeoutMs)} s for pond serve to be ready on ${this.origin}:\n${this.log.slice(-20).join('\n')}`);
  }

  // Throws with the server's last log lines when it is no longer running.
  assertAlive(what = '') {
    const p = this.proc;
    if (!p || p.exitCode !== null || p.signalCode !== null)
      throw new Error(`pond server is not running${what ? ` (${what})` : ''} (exit ${p?.exitCode}, signal ${p?.signalCode}):\n${this.log.slice(-15).join('\n')}`);
  }

  // SIGKILL: the page sees the connection drop the hard way.
  async kill(signal = 'SIGKILL') {
    const p = this.proc;
    if (!p || p.exitCode !== null || p.signalCode !== null) return;
    p.kill(signal);
    const done = await Promise.race([p.exitedPromise, sleep(8000).then(() => null)]);
    if (!done) {
      p.kill('SIGKILL');
      await within(`pond server (pid ${p.pid}) to exit after SIGKILL`, 10000, () => p.exitedPromise);
    }
    this.proc = null;
  }
}

export async function launchBrowser() {
  const userDataDir = mkdtempSync(path.join(os.tmpdir(), 'pond-chromium-'));
  const launch = (timeout) => chromium.launchPersistentContext(userDataDir, {
    timeout,
    executablePath: CHROMIUM,
    headless: true,
    args: [
      '--headless',
      '--no-sandbox',
      '--disable-gpu',
      '--disable-quic',
      '--no-first-run',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
    ],
    viewport: { width: 1280, height: 860 },
  });
  const context = await within(`${CHROMIUM} to start`, 30000, launch);
  // Playwright's own default, said here: every action (click, textContent, ...)
  // waits at most 30 s for its element, and its error names the action and the locator.
  context.setDefaultTimeout(30000);
  return {
    context,
    async close() {
      try {
        await within('chromium to close', 10000, () => context.close()).catch((e) => {
          if (e instanceof WaitTimeout) throw e; // any other error: it is gone already
        });
      } finally {
        rmSync(userDataDir, { recursive: true, force: true });
      }
    },
  };
}

// Waits for a predicate evaluated in the page; returns its value.
export async function waitFor(page, fn, arg, { timeout = 15000, what = 'condition' } = {}) {
  const h = await within(what, timeout, (ms) => page.waitForFunction(fn, arg, { timeout: ms, polling: 50 }));
  return h.jsonValue();
}

// The canvas as luminance, downsampled to `n` x `n` (box filter).
export async function canvasLuma(page, n = 64) {
  return page.evaluate((n) => {
    const c = document.getElementById('view');
    const tmp = document.createElement('canvas');
    tmp.width = n;
    tmp.height = n;
    const g = tmp.getContext('2d');
    g.imageSmoothingQuality = 'high';
    g.drawImage(c, 0, 0, n, n);
    const d = g.getImageData(0, 0, n, n).data;
    const out = new Array(n * n);
    for (let i = 0; i < n * n; i++) out[i] = 0.2126 * d[4 * i] + 0.7152 * d[4 * i + 1] + 0.0722 * d[4 * i + 2];
    return { n, v: out, frame: Number(c.dataset.frame || 0) };
  }, n);
}

// Centroid (in [0,1]^2) and total of |a - b|.
export function diffCentroid(a, b) {
  const n = a.n;
  let sx = 0;
  let sy = 0;
  let s = 0;
  for (let y = 0; y < n; y++)
    for (let x = 0; x < n; x++) {
      const d = Math.abs(a.v[y * n + x] - b.v[y * n + x]);
      sx += d * (x + 0.5);
      sy += d * (y + 0.5);
      s += d;
    }
  return { x: sx / s / n, y: sy / s / n, total: s, mean: s / (n * n) };
}

// Share of |a - b| within radius r of (cx, cy).
export function diffShareNear(a, b, cx, cy, r) {
  const n = a.n;
  let near = 0;
  let all = 0;
  for (let y = 0; y < n; y++)
    for (let x = 0; x < n; x++) {
      const d = Math.abs(a.v[y * n + x] - b.v[y * n + x]);
      all += d;
      if (Math.hypot((x + 0.5) / n - cx, (y + 0.5) / n - cy) <= r) near += d;
    }
  return all > 0 ? near / all : 0;
}
