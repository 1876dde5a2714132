// frames.test.mjs: the ramp8 encoding (issue 18, docs/frames.md) in a real
// browser against the real `pond serve --backend cpu`. The page asks for
// ramp8 frames and colours them with the hello's ramps on its canvas; what it
// shows must be, pixel for pixel, the REST RGB render of the same frame
// (caustics and height). A client that asks for rgb still gets RGB frames,
// and they are the ramp8 frames through the ramps, at the grid's size and
// resized; the scene view stays RGB.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { PondServer, freePort, launchBrowser, waitFor, goto, sleep, TEST_TIMEOUT } from './harness.mjs';
import { rampLut } from '../../web/js/protocol.js';

let server;
let browser;
const uniq = `${process.pid}-${Date.now() % 100000}`;
const figures = {};

before(async () => {
  server = new PondServer(await freePort());
  await server.start();
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.kill('SIGTERM');
  console.log(`# frames figures: ${JSON.stringify(figures)}`);
});

async function openPage(query) {
  const page = await browser.context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warning') problems.push(`console: ${m.text()}`);
  });
  page.problems = problems;
  await goto(page, `${server.origin}/?${query}`);
  await waitFor(page, () => window.pond?.state.connection === 'live' && window.pond.frames.drawn > 0, null, {
    what: 'the page to go live and draw a frame',
  });
  return page;
}

// Two pebbles that stay in the scene (not clicks): the REST render of the
// pond's scene at a frame's time is then that frame.
const RIPPLES = {
  impulses: [
    { x: 0.3, y: 0.4, t: 0.05, strength: 1 },
    { x: 0.65, y: 0.62, t: 0.2, strength: -1.5 },
  ],
  time: 0.3,
};

test('rampLut packs 256 RGB triplets as RGBA for a Uint32Array over ImageData, and refuses another length', () => {
  const bytes = Buffer.alloc(768);
  for (let i = 0; i < 768; i++) bytes[i] = (i * 7) % 256;
  const lut = rampLut(bytes.toString('base64'));
  assert.equal(lut.length, 256);
  const rgba = new Uint8Array(lut.buffer); // little-endian, as ImageData's bytes
  for (const i of [0, 1, 128, 255]) assert.deepEqual([...rgba.slice(4 * i, 4 * i + 4)], [...bytes.slice(3 * i, 3 * i + 3), 255]);
  assert.throws(() => rampLut(Buffer.alloc(765).toString('base64')), /ramp: 765 bytes, expected 768/);
});

for (const view of ['caustics', 'height']) {
  test(`ramp8 ${view} frames on the canvas are the REST RGB render of the same frame, pixel for pixel`, { timeout: TEST_TIMEOUT }, async () => {
    const page = await openPage(`pond=ramp-${view}-${uniq}&view=${view}`);
    await page.evaluate((scene) => window.pond.send({ type: 'scene', scene }), RIPPLES);
    await waitFor(page, () => {
      const m = window.pond.frames.lastMeta;
      return m && m.impulses.length === 2 && m.time > 0.4 && !m.plan?.flat;
    }, null, { what: 'a drawn frame with both pebbles' });
    // Stop the stream: the canvas then holds the last frame drawn, and lastMeta says which.
    await page.evaluate(() => window.pond.send({ type: 'pause' }));
    await sleep(600);
    const r = await page.evaluate(async () => {
      const meta = window.pond.frames.lastMeta;
      const c = document.getElementById('view');
      const shown = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      const body = { ...window.pond.state.scene, time: meta.time, view: meta.view, format: 'png' };
      const res = await fetch('/api/v1/render', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
      if (!res.ok) return { error: `REST ${res.status}: ${await res.text()}` };
      const blob = await res.blob();
      const bmp = await createImageBitmap(blob, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
      const g = new OffscreenCanvas(bmp.width, bmp.height).getContext('2d');
      g.drawImage(bmp, 0, 0);
      const want = g.getImageData(0, 0, bmp.width, bmp.height).data;
      let wrong = 0;
      let first = null;
      const colours = new Set();
      for (let k = 0; k < want.length; k += 4) {
        colours.add((want[k] << 16) | (want[k + 1] << 8) | want[k + 2]);
        if (shown[k] !== want[k] || shown[k + 1] !== want[k + 1] || shown[k + 2] !== want[k + 2]) {
          wrong++;
          first ??= { pixel: k / 4, shown: [...shown.slice(k, k + 3)], want: [...want.slice(k, k + 3)] };
        }
      }
      return {
        encoding: meta.encoding, view: meta.view, frame: meta.frame, time: meta.time,
        canvas: [c.width, c.height], rest: [bmp.width, bmp.height], restBytes: blob.size,
        wrong, first, colours: colours.size, drawn: window.pond.frames.drawn, failed: window.pond.frames.failed,
      };
    });
    assert.ok(!r.error, r.error);
    assert.equal(r.encoding, 'ramp8', 'the page asks for ramp8 frames');
    assert.equal(r.view, view);
    assert.deepEqual(r.canvas, r.rest);
    assert.ok(r.colours > 40, `the frame shows ${r.colours} colours: something to compare`);
    assert.equal(r.wrong, 0, `${r.wrong} pixels differ from the REST render of frame ${r.frame} (t = ${r.time}): first ${JSON.stringify(r.first)}`);
    assert.equal(r.failed, 0);
    assert.deepEqual(page.problems, []);
    figures[view] = { frame: r.frame, colours: r.colours, rest_png_bytes: r.restBytes };
    await page.close();
  });
}

test('a client that asks for rgb gets RGB frames: the ramp8 frames through the hello\'s ramps, at any size; the scene view stays RGB', { timeout: TEST_TIMEOUT }, async () => {
  const page = await openPage(`pond=ramp-raw-${uniq}`);
  const pond = `ramp-raw-${uniq}`;
  const r = await page.evaluate(async ({ pond, scene }) => {
    const unpack = (buf) => {
      const n = new DataView(buf).getUint32(0, true);
      return { meta: JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 4, n))), png: new Blob([new Uint8Array(buf, 4 + n)]) };
    };
    const pixels = async (blob) => {
      const bmp = await createImageBitmap(blob, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
      const g = new OffscreenCanvas(bmp.width, bmp.height).getContext('2d');
      g.drawImage(bmp, 0, 0);
      return g.getImageData(0, 0, bmp.width, bmp.height).data;
    };
    // One viewer: its hello, then its frames by number.
    const viewer = (hello) => new Promise((resolve, reject) => {
      const ws = new WebSocket(`ws://${location.host}/ws?pond=${pond}`);
      ws.binaryType = 'arraybuffer';
      const v = { ws, hello: null, frames: new Map() };
      ws.onopen = () => ws.send(JSON.stringify({ type: 'hello', version: 1, ...hello }));
      ws.onmessage = (ev) => {
        if (typeof ev.data === 'string') {
          const m = JSON.parse(ev.data);
          if (m.type === 'hello') {
            v.hello = m;
            resolve(v);
          }
          if (m.type === 'error') reject(new Error(`${m.code} ${m.field}: ${m.message}`));
          return;
        }
        const f = unpack(ev.data);
        f.bytes = ev.data.byteLength;
        v.frames.set(f.meta.frame, f);
      };
      ws.onerror = () => reject(new Error('websocket error'));
    });
    const out = { sizes: {} };
    const bad = await new Promise((resolve) => {
      const ws = new WebSocket(`ws://${location.host}/ws?pond=${pond}`);
      ws.onopen = () => ws.send(JSON.stringify({ type: 'hello', version: 1, encoding: 'png' }));
      ws.onmessage = (ev) => {
        resolve(JSON.parse(ev.data));
        ws.close();
      };
    });
    out.refusal = bad;
    window.pond.send({ type: 'scene', scene });
    for (const size of [256, 200]) {
      const rgb = await viewer({ encoding: 'rgb', size });
      const idx = await viewer({ encoding: 'ramp8', size });
      const plain = await viewer({ size }); // says nothing: rgb, as protocol v1 always was
      const t0 = performance.now();
      let common = null;
      while (performance.now() - t0 < 15000 && common === null) {
        await new Promise((r) => setTimeout(r, 100));
        for (const n of idx.frames.keys()) if (rgb.frames.has(n) && plain.frames.has(n) && !idx.frames.get(n).meta.plan?.flat) common = n;
      }
      const res = { ramps: Object.keys(idx.hello.ramps || {}), rgbRamps: 'ramps' in rgb.hello, helloEncoding: [rgb.hello.view.encoding, idx.hello.view.encoding, plain.hello.view.encoding] };
      if (common !== null) {
        const a = rgb.frames.get(common);
        const b = idx.frames.get(common);
        const p = plain.frames.get(common);
        res.encodings = [a.meta.encoding, b.meta.encoding, p.meta.encoding];
        res.dims = [a.meta.width, b.meta.width];
        res.bytes = { rgb: a.bytes, ramp8: b.bytes };
        const want = await pixels(a.png);
        const grey = await pixels(b.png);
        const ramp = Uint8Array.from(atob(idx.hello.ramps.caustics), (c) => c.charCodeAt(0));
        let wrong = 0;
        let notGrey = 0;
        for (let k = 0; k < want.length; k += 4) {
          const i = grey[k];
          if (grey[k + 1] !== i || grey[k + 2] !== i) notGrey++;
          if (want[k] !== ramp[3 * i] || want[k + 1] !== ramp[3 * i + 1] || want[k + 2] !== ramp[3 * i + 2]) wrong++;
        }
        res.wrong = wrong;
        res.notGrey = notGrey;
        const pa = new Uint8Array(await p.png.arrayBuffer());
        const aa = new Uint8Array(await a.png.arrayBuffer());
        res.plainSame = pa.length === aa.length && pa.every((x, k) => x === aa[k]);
      }
      res.common = common;
      out.sizes[size] = res;
      if (size === 200) {
        // The scene view from a ramp8 viewer: RGB.
        idx.ws.send(JSON.stringify({ type: 'view', view: 'scene', size: 512 }));
        const t1 = performance.now();
        let sceneFrame = null;
        while (performance.now() - t1 < 15000 && !sceneFrame) {
          await new Promise((r) => setTimeout(r, 100));
          sceneFrame = [...idx.frames.values()].find((f) => f.meta.view === 'scene') || null;
        }
        out.scene = sceneFrame && { encoding: sceneFrame.meta.encoding, width: sceneFrame.meta.width };
      }
      for (const v of [rgb, idx, plain]) v.ws.close();
    }
    return out;
  }, { pond, scene: RIPPLES });
  assert.equal(r.refusal.type, 'error');
  assert.equal(r.refusal.field, 'encoding');
  assert.match(r.refusal.message, /^encoding: must be "rgb" or "ramp8", got/);
  for (const size of [256, 200]) {
    const s = r.sizes[size];
    assert.ok(s.common !== null, `size ${size}: no frame number all three viewers got`);
    assert.deepEqual(s.ramps, ['caustics', 'height'], 'a ramp8 hello carries the ramps');
    assert.equal(s.rgbRamps, false, 'an rgb hello does not');
    assert.deepEqual(s.helloEncoding, ['rgb', 'ramp8', 'rgb']);
    assert.deepEqual(s.encodings, ['rgb', 'ramp8', 'rgb']);
    assert.deepEqual(s.dims, [size, size]);
    assert.equal(s.notGrey, 0, 'a ramp8 frame decodes to grey');
    assert.equal(s.wrong, 0, `size ${size}: ${s.wrong} RGB pixels are not ramps[index] of the ramp8 frame ${s.common}`);
    assert.ok(s.plainSame, 'a hello without encoding gets the rgb frames, byte for byte');
    assert.ok(s.bytes.ramp8 < s.bytes.rgb, JSON.stringify(s.bytes));
    figures[`bytes_${size}`] = s.bytes;
  }
  assert.deepEqual(r.scene, { encoding: 'rgb', width: 512 });
  await page.close();
});

test('stats and /metrics count the bytes sent: per viewer, per second, by kind and encoding', { timeout: TEST_TIMEOUT }, async () => {
  const page = await openPage(`pond=ramp-bytes-${uniq}`);
  const pond = `ramp-bytes-${uniq}`;
  const r = await page.evaluate(async ({ pond, scene }) => {
    const enc = new TextEncoder();
    const ws = new WebSocket(`ws://${location.host}/ws?pond=${pond}`);
    ws.binaryType = 'arraybuffer';
    let received = 0; // payload bytes of every message before the one at hand
    let largest = 0;
    const stats = [];
    await new Promise((resolve, reject) => {
      ws.onopen = () => ws.send(JSON.stringify({ type: 'hello', version: 1, encoding: 'ramp8' }));
      ws.onerror = () => reject(new Error('websocket error'));
      ws.onmessage = (ev) => {
        const n = typeof ev.data === 'string' ? enc.encode(ev.data).length : ev.data.byteLength;
        if (typeof ev.data === 'string') {
          const m = JSON.parse(ev.data);
          if (m.type === 'hello') window.pond.send({ type: 'scene', scene });
          if (m.type === 'stats') stats.push({ bytes_sent: m.bytes_sent, bytes_per_second: m.bytes_per_second, received_before: received, fps: m.fps });
          if (stats.length >= 3) resolve();
        }
        received += n;
        largest = Math.max(largest, n);
      };
      setTimeout(() => reject(new Error(`3 stats did not come in 15 s (${stats.length})`)), 15000);
    });
    const metrics = await (await fetch('/metrics')).text();
    ws.close();
    return { stats, largest, metrics };
  }, { pond, scene: RIPPLES });
  for (const s of r.stats) {
    // Counted when a write completes, so at most the one write in flight when stats was made is not in it.
    const gap = s.received_before - s.bytes_sent;
    assert.ok(gap >= 0 && gap <= r.largest, `stats said ${s.bytes_sent} bytes sent; ${s.received_before} had arrived before it (largest message ${r.largest})`);
  }
  const last = r.stats[r.stats.length - 1];
  assert.ok(last.bytes_per_second > 1000, `bytes_per_second ${last.bytes_per_second} while frames flow at ${last.fps} fps`);
  const value = (re) => Number((r.metrics.match(re) || [])[1]);
  assert.ok(value(/^pond_ws_sent_bytes_total\{kind="frame"\} (\d+)$/m) >= last.bytes_sent / 2, 'pond_ws_sent_bytes_total{kind="frame"}');
  assert.ok(value(/^pond_ws_sent_bytes_total\{kind="text"\} (\d+)$/m) > 0, 'pond_ws_sent_bytes_total{kind="text"}');
  assert.ok(value(/^pond_ws_sent_bytes_per_second (\d+)$/m) > 0, 'pond_ws_sent_bytes_per_second');
  assert.ok(value(/^pond_ws_sent_bytes_per_viewer_per_second (\d+)$/m) > 0, 'pond_ws_sent_bytes_per_viewer_per_second');
  assert.ok(value(/^pond_frame_bytes_count\{encoding="ramp8"\} (\d+)$/m) > 0, 'pond_frame_bytes{encoding="ramp8"}');
  figures.stats = last;
  await page.close();
});
