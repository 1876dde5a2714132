// scene_view.test.mjs: the 3D view (issue 9) in a real browser against the
// real server: the toggle switches the stream to server-rendered scene
// frames, a drag orbits the camera and the wheel zooms (the frames that come
// back carry that camera and show something else), no pebble is dropped by
// an orbit; REST renders the same view with a camera, and refuses png16.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { PondServer, freePort, launchBrowser, waitFor, goto, fetchWithin, canvasLuma, TEST_TIMEOUT } from './harness.mjs';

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

  // Drag across the canvas: the camera turns.
  const box = await page.locator('#view').boundingBox();
  await page.mouse.move(box.x + 0.3 * box.width, box.y + 0.5 * box.height);
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) await page.mouse.move(box.x + (0.3 + 0.03 * i) * box.width, box.y + (0.5 - 0.01 * i) * box.height);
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
