// scene_view.test.mjs: the 3D view (issues 9 and 17) in a real browser
// against the real server: the toggle switches the stream to server-rendered
// scene frames, a drag that starts off the water orbits the camera and the
// wheel zooms (the frames that come back carry that camera and show
// something else), no pebble is dropped by an orbit; a press on the water
// drops a pebble that the next frames show under the pointer, from several
// cameras (the page's camera is the server's); a right drag and two fingers
// orbit; the light's arrow toggles;
// REST renders the same view with a camera, and refuses png16.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import {
  PondServer,
  freePort,
  launchBrowser,
  waitFor,
  goto,
  fetchWithin,
  canvasLuma,
  diffCentroid,
  TEST_TIMEOUT,
} from './harness.mjs';

let server;
let browser;
const uniq = `${process.pid}-${Date.now() % 100000}`;

before(async () => {
  server = new PondServer(await freePort());
  await server.start();
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.kill('SIGTERM');
});

const meanDiff = (a, b) => a.v.reduce((s, x, i) => s + Math.abs(x - b.v[i]), 0) / a.v.length;

test('the 3D toggle streams scene frames; drag orbits, wheel zooms, no pebble dropped', { timeout: TEST_TIMEOUT }, async () => {
  const page = await browser.context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  await goto(page, `${server.origin}/?pond=${encodeURIComponent(`sv-${uniq}`)}`);
  await waitFor(page, () => window.pond?.state.connection === 'live' && window.pond.frames.drawn > 0, null, {
    what: 'the page to go live',
  });
  await page.click('#view-3d');
  assert.equal(await page.getAttribute('#view-3d', 'aria-pressed'), 'true');
  await waitFor(page, () => window.pond.frames.lastMeta?.view === 'scene', null, { what: 'a scene frame' });
  const dims = await page.evaluate(() => [document.getElementById('view').width, document.getElementById('view').height]);
  assert.deepEqual(dims, [512, 384]);
  const before = await canvasLuma(page);
  const yaw0 = await page.evaluate(() => window.pond.frames.lastMeta.camera.yaw);
  const impulses0 = await page.evaluate(() => window.pond.pointer.sentCount);

  // Drag across the canvas from off the water (the sky above the pool): the camera turns.
  const box = await page.locator('#view').boundingBox();
  assert.equal(await page.evaluate(([x, y]) => window.pond.orbit.pick({ clientX: x, clientY: y }), [box.x + 0.3 * box.width, box.y + 0.05 * box.height]), null);
  await page.mouse.move(box.x + 0.3 * box.width, box.y + 0.05 * box.height);
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) await page.mouse.move(box.x + (0.3 + 0.03 * i) * box.width, box.y + (0.05 + 0.01 * i) * box.height);
  await page.mouse.up();
  const cam = await page.evaluate(() => window.pond.orbit.camera);
  assert.ok(Math.abs(cam.yaw - yaw0) > 10, `yaw ${yaw0} -> ${cam.yaw}`);
  await waitFor(page, (yaw) => Math.abs(window.pond.frames.lastMeta.camera.yaw - yaw) < 1e-9, cam.yaw, {
    what: 'a frame seen from the new camera',
  });
  const turned = await canvasLuma(page);
  assert.ok(meanDiff(turned, before) > 3, `orbiting changed the image by ${meanDiff(turned, before).toFixed(2)} levels`);
  assert.equal(await page.evaluate(() => window.pond.pointer.sentCount), impulses0, 'a drag in the 3D view dropped pebbles');

  // The wheel zooms out.
  await page.mouse.move(box.x + 0.5 * box.width, box.y + 0.5 * box.height);
  await page.mouse.wheel(0, 400);
  const far = await page.evaluate(() => window.pond.orbit.camera.distance);
  assert.ok(far > cam.distance * 1.2, `distance ${cam.distance} -> ${far}`);
  await waitFor(page, (d) => Math.abs(window.pond.frames.lastMeta.camera.distance - d) < 1e-9, far, {
    what: 'a frame from farther away',
  });
  const zoomed = await canvasLuma(page);
  assert.ok(meanDiff(zoomed, turned) > 3, 'zooming changed nothing');

  // The cut-away, then back to the floor.
  await page.check('#cutaway');
  await waitFor(page, () => window.pond.frames.lastMeta.camera.cutaway === true, null, { what: 'a cut-away frame' });
  await page.click('#view-3d');
  await waitFor(page, () => window.pond.frames.lastMeta?.view === 'caustics', null, { what: 'the floor again' });
  const errors = await page.evaluate(() => window.pond.state.errors);
  assert.deepEqual(errors, []);
  assert.deepEqual(problems, []);
  await page.close();
});

// A press on the water drops a pebble where the camera's ray
// through the pointer meets the water. The page picks with its own copy of
// the server's camera (web/js/orbit.js); the frames that follow are the
// server's rendering, so the ripple they show must sit under the pointer:
// its centroid (of the change against the calm frame before, on the water
// plane through the page's camera), within 2 % of the pond's width of
// the point aimed at. A shallow pond with no light pattern: the change is the
// surface, not caustics shifted by refraction; no refined frame of the
// still pond (issue 16), whose floor differs from the live frames'.
test('a press on the water drops a pebble under the pointer, from several cameras', { timeout: 4 * TEST_TIMEOUT }, async () => {
  const page = await browser.context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  await goto(page, `${server.origin}/?pond=${encodeURIComponent(`sv-pick-${uniq}`)}`);
  await waitFor(page, () => window.pond?.state.connection === 'live' && window.pond.frames.drawn > 0, null, {
    what: 'the page to go live',
  });
  await page.evaluate(() =>
    window.pond.send({ type: 'scene', scene: { impulses: [], depth: 0.01, grid: 128, light: { pattern: 'none' }, waves: { amplitude: 0.012 }, refine: 'none' } }),
  );
  await waitFor(page, () => window.pond.state.scene?.depth === 0.01, null, { what: 'the shallow pond' });
  await page.click('#view-3d');
  await waitFor(page, () => window.pond.frames.lastMeta?.view === 'scene', null, { what: 'a scene frame' });
  const cameras = [
    { yaw: -60, pitch: 35, distance: 1.8, fov: 45, cutaway: false, aim: [0.2, 0.75] },
    { yaw: 30, pitch: 55, distance: 1.5, fov: 45, cutaway: false, aim: [0.8, 0.25] },
    { yaw: 135, pitch: 25, distance: 2.2, fov: 40, cutaway: false, aim: [0.3, 0.3] },
    { yaw: -100, pitch: 70, distance: 1.3, fov: 60, cutaway: true, aim: [0.75, 0.7] },
  ];
  const report = [];
  for (const { aim, ...cam } of cameras) {
    await page.evaluate(() => window.pond.send({ type: 'scene', scene: { impulses: [] } }));
    await page.evaluate((c) => window.pond.orbit.setCamera(c), cam);
    // A calm frame from this camera (a still pond sends no more): the baseline.
    await waitFor(
      page,
      (c) => {
        const m = window.pond.frames.lastMeta;
        return m.camera && Math.abs(m.camera.yaw - c.yaw) < 1e-9 && m.camera.pitch === c.pitch && m.impulses.length === 0;
      },
      cam,
      { what: `a calm frame from yaw ${cam.yaw}` },
    );
    const calm = await canvasLuma(page, 128);
    if (process.env.I17_DEBUG) await page.locator('#view').screenshot({ path: `/tmp/i17/calm_${cam.yaw}.png` });
    const at = await page.evaluate(([x, y]) => window.pond.orbit.toClient(x, y), aim);
    assert.ok(at, `the aim ${aim} is in front of the camera`);
    const sent0 = await page.evaluate(() => window.pond.pointer.sentCount);
    await page.mouse.click(at.x, at.y);
    assert.equal(await page.evaluate(() => window.pond.pointer.sentCount), sent0 + 1, 'a press on the water sends one pebble');
    assert.equal(await page.evaluate(() => window.pond.orbit.camera.yaw), cam.yaw, 'a press on the water orbits nothing');
    const sent = await page.evaluate(() => window.pond.pointer.last);
    assert.ok(Math.hypot(sent.x - aim[0], sent.y - aim[1]) < 0.005, `sent (${sent.x}, ${sent.y}) for ${aim}`);
    // The frames with the pebble: its ripple against the calm frame.
    const f1 = await waitFor(page, () => window.pond.frames.lastMeta.impulses.length > 0 && window.pond.frames.lastMeta.frame, null, {
      what: 'the first frame with the pebble',
    });
    // A tenth of a second on: a ring about 0.07 W across, short of every wall
    // (the larger the ring, the more the slant's uneven shading of its near
    // and far sides moves its centroid: 2 % at pitch 25 for a 0.15 W ring).
    await new Promise((r) => setTimeout(r, 100));
    const f2 = await page.evaluate(() => window.pond.frames.lastMeta.frame);
    await waitFor(page, (f) => window.pond.frames.lastMeta.frame > f, f2, { what: 'a frame a tenth of a second on' });
    const rippled = await canvasLuma(page, 128);
    if (process.env.I17_DEBUG) await page.locator('#view').screenshot({ path: `/tmp/i17/rip_${cam.yaw}.png` });
    const c = diffCentroid(rippled, calm);
    assert.ok(c.mean > 0.002, `the pebble changed the image (mean ${c.mean.toFixed(3)} levels)`);
    // The change's centroid on the water plane (each cell of the image taken
    // there by the page's camera: a ring is symmetric about its centre there,
    // not in the image, where its near half looks bigger).
    const seen = await page.evaluate(
      async ([a, b, n]) => {
        const m = await import('/js/orbit.js');
        const cam = window.pond.orbit.geometry();
        let sx = 0, sy = 0, s = 0;
        for (let j = 0; j < n; j++)
          for (let i = 0; i < n; i++) {
            const d = Math.abs(a[j * n + i] - b[j * n + i]);
            if (d < 0.5) continue;
            const p = m.pickWater(cam, (i + 0.5) / n, (j + 0.5) / n);
            const pu = m.pickWater(cam, (i + 1) / n, (j + 0.5) / n), pv = m.pickWater(cam, (i + 0.5) / n, (j + 1) / n);
            if (!p || !pu || !pv) continue;
            // Weighed by the water the cell covers (a near cell covers less).
            const area = 2 * Math.abs((pu.x - p.x) * (pv.y - p.y) - (pu.y - p.y) * (pv.x - p.x));
            sx += d * area * p.x, sy += d * area * p.y, s += d * area;
          }
        return s > 0 ? { x: sx / s, y: sy / s } : null;
      },
      [rippled.v, calm.v, rippled.n],
    );
    assert.ok(seen, 'the ripple is on the water');
    const off = Math.hypot(seen.x - aim[0], seen.y - aim[1]);
    report.push(`yaw ${cam.yaw} pitch ${cam.pitch}${cam.cutaway ? ' cut away' : ''}: ${(100 * off).toFixed(2)}% of W`);
    assert.ok(off < 0.02, `camera ${JSON.stringify(cam)}: the ripple is ${(100 * off).toFixed(2)}% of the pond's width from the pointer (${seen.x.toFixed(3)}, ${seen.y.toFixed(3)} for ${aim})`);
  }
  console.log(`pebble under the pointer: ${report.join('; ')}`);

  // The secondary button orbits, even on the water, and drops nothing.
  const sent1 = await page.evaluate(() => window.pond.pointer.sentCount);
  const yaw1 = await page.evaluate(() => window.pond.orbit.camera.yaw);
  const mid = await page.evaluate(() => window.pond.orbit.toClient(0.5, 0.5));
  await page.mouse.move(mid.x, mid.y);
  await page.mouse.down({ button: 'right' });
  for (let i = 1; i <= 8; i++) await page.mouse.move(mid.x + 6 * i, mid.y);
  await page.mouse.up({ button: 'right' });
  assert.ok(Math.abs((await page.evaluate(() => window.pond.orbit.camera.yaw)) - yaw1) > 5, 'a right drag turns the camera');
  assert.equal(await page.evaluate(() => window.pond.pointer.sentCount), sent1, 'a right drag drops no pebble');

  // Touch (synthetic pointer events, as a touchscreen sends them): a tap on
  // the water drops one pebble when the finger lifts; two fingers orbit by
  // their midpoint and drop none.
  const touch = await page.evaluate(async () => {
    const view = document.getElementById('view');
    const at = window.pond.orbit.toClient(0.5, 0.5);
    const send = (type, id, x, y) =>
      view.dispatchEvent(
        new PointerEvent(type, { pointerId: id, pointerType: 'touch', isPrimary: id === 21, clientX: x, clientY: y, button: type === 'pointermove' ? -1 : 0, bubbles: true, cancelable: true }),
      );
    const sent0 = window.pond.pointer.sentCount;
    send('pointerdown', 21, at.x, at.y);
    const afterPress = window.pond.pointer.sentCount - sent0;
    send('pointerup', 21, at.x, at.y);
    const afterTap = window.pond.pointer.sentCount - sent0;
    const yaw0 = window.pond.orbit.camera.yaw;
    send('pointerdown', 21, at.x - 20, at.y);
    send('pointerdown', 22, at.x + 20, at.y);
    for (let i = 1; i <= 10; i++) {
      send('pointermove', 21, at.x - 20 + 6 * i, at.y);
      send('pointermove', 22, at.x + 20 + 6 * i, at.y);
    }
    send('pointerup', 21, at.x + 40, at.y);
    send('pointerup', 22, at.x + 80, at.y);
    return { afterPress, afterTap, afterPinch: window.pond.pointer.sentCount - sent0, turned: window.pond.orbit.camera.yaw - yaw0 };
  });
  assert.equal(touch.afterPress, 0, 'a finger on the water waits to see whether a second follows');
  assert.equal(touch.afterTap, 1, 'a tap on the water drops one pebble');
  assert.equal(touch.afterPinch, 1, 'two fingers drop no pebble');
  assert.ok(Math.abs(touch.turned) > 10, `two fingers turn the camera (yaw by ${touch.turned})`);

  // The light's arrow: off by default, on with its toggle, in the frames' camera.
  assert.equal(await page.evaluate(() => window.pond.frames.lastMeta.camera.light_arrow), false);
  assert.equal(await page.isHidden('#light-arrow-label'), false);
  await page.check('#light-arrow');
  await waitFor(page, () => window.pond.frames.lastMeta.camera.light_arrow === true, null, { what: 'a frame with the arrow' });
  assert.match(await page.textContent('#hint'), /water to drop a pebble/);
  assert.deepEqual(await page.evaluate(() => window.pond.state.errors), []);
  assert.deepEqual(problems, []);
  await page.close();
});

test('REST renders the scene view with a camera and a size, and only as png', { timeout: TEST_TIMEOUT }, async () => {
  const url = `${server.origin}/api/v1/render?view=scene&size=320x240&grid=64&camera.yaw=30&camera.cutaway=true`;
  const { res: r, body: png } = await fetchWithin(url);
  assert.equal(r.status, 200);
  assert.equal(r.headers.get('content-type'), 'image/png');
  assert.equal(r.headers.get('x-pond-view'), 'scene');
  assert.equal(png.readUInt32BE(16), 320); // IHDR width, height
  assert.equal(png.readUInt32BE(20), 240);
  const { res: post, body: postPng } = await fetchWithin(`${server.origin}/api/v1/render`, {
    method: 'POST',
    body: JSON.stringify({ view: 'scene', grid: 64, camera: { pitch: 90 } }),
  });
  assert.equal(post.status, 200);
  assert.equal(postPng.readUInt32BE(16), 512);
  assert.equal(postPng.readUInt32BE(20), 384);
  const bad = await fetchWithin(`${server.origin}/api/v1/render?view=scene&format=png16`);
  assert.equal(bad.res.status, 400);
  assert.equal(JSON.parse(bad.body).error.field, 'format');
  const badCam = await fetchWithin(`${server.origin}/api/v1/render?view=scene&camera.pitch=0`);
  assert.equal(badCam.res.status, 400);
  assert.equal(JSON.parse(badCam.body).error.field, 'camera.pitch');
  const badSize = await fetchWithin(`${server.origin}/api/v1/render?view=scene&size=9x9`);
  assert.equal(badSize.res.status, 400);
  assert.equal(JSON.parse(badSize.body).error.field, 'size');
});
