// pond.test.mjs: web/ in a real browser (Debian's chromium) against the real
// `pond serve --backend cpu` on a free port. Run: node --test (see README in
// docs/web.md). Each test uses its own pond; a new pond starts at rest
// (server/pond.cpp calm_scene: no impulses), so every change seen is ours.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import path from 'node:path';
import {
  PondServer, freePort, launchBrowser, waitFor, within, goto, canvasLuma, diffCentroid, diffShareNear, sleep, ARTIFACTS,
  TEST_TIMEOUT,
} from './harness.mjs';

let server;
let browser;
const figures = {};
const uniq = `${process.pid}-${Date.now() % 100000}`;

before(async () => {
  server = new PondServer(await freePort());
  await server.start();
  console.log(`# server: ${server.cmd.via} on ${server.origin}`);
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.kill('SIGTERM');
  writeFileSync(path.join(ARTIFACTS, 'figures.json'), JSON.stringify(figures, null, 2));
  console.log(`# figures: ${JSON.stringify(figures)}`);
});

async function openPond(name, { viewport } = {}) {
  const page = await browser.context.newPage();
  if (viewport) await page.setViewportSize(viewport);
  const problems = [];
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`console: ${m.text()}`);
  });
  page.problems = problems;
  server.assertAlive('before opening the page');
  await goto(page, `${server.origin}/?pond=${encodeURIComponent(name)}`);
  try {
    await waitFor(page, () => window.pond?.state.connection === 'live' && window.pond.frames.drawn > 0, null, {
      what: 'the page to go live and draw a frame',
    });
  } catch (e) {
    server.assertAlive(e.message);
    throw e;
  }
  return page;
}

const drawn = (page) => page.evaluate(() => window.pond.frames.drawn);

test('the page loads, joins the pond and frames arrive (pixels change over time)', { timeout: TEST_TIMEOUT }, async () => {
  const page = await openPond(`a-${uniq}`);
  assert.equal(await page.textContent('#pond-name'), `a-${uniq}`);
  assert.equal(await page.getAttribute('#conn', 'data-state'), 'live');
  const first = await canvasLuma(page);
  // Two pebbles keep the pond moving; frames stream at the viewer's fps.
  await page.evaluate(() => {
    window.pond.impulse(0.35, 0.4);
    window.pond.impulse(0.7, 0.6);
  });
  const n0 = await drawn(page);
  const t0 = Date.now();
  const shots = [first];
  for (let i = 0; i < 4; i++) {
    await sleep(400);
    shots.push(await canvasLuma(page));
  }
  const n1 = await drawn(page);
  const fps = ((n1 - n0) * 1000) / (Date.now() - t0);
  figures.fps_two_pebbles = Number(fps.toFixed(1));
  figures.fps_shown = await page.evaluate(() => Number(window.pond.fps().toFixed(1)));
  const changes = shots.slice(1).map((s, i) => diffCentroid(s, shots[i]).mean);
  assert.ok(n1 - n0 >= 5, `only ${n1 - n0} frames in 1.6 s`);
  assert.ok(changes.every((m) => m > 0.05), `canvas did not change between samples: ${changes}`);
  assert.match(await page.textContent('#fps'), /^\d/);
  // The canvas keeps the frame's aspect (square pond).
  const box = await page.locator('#view').boundingBox();
  assert.ok(Math.abs(box.width - box.height) <= 2, `canvas is ${box.width} x ${box.height}`);
  assert.deepEqual(page.problems, []);
  await page.close();
});

test('a click makes a ripple centred near the click; latency is measured', { timeout: TEST_TIMEOUT }, async () => {
  const page = await openPond(`b-${uniq}`);
  const before = await canvasLuma(page);
  const box = await page.locator('#view').boundingBox();
  const at = { x: 0.3, y: 0.7 }; // off-centre, and below the middle: catches a flipped y
  await page.mouse.click(box.x + at.x * box.width, box.y + at.y * box.height);
  await waitFor(page, () => window.pond.latency.samples.length > 0 && window.pond.latency.last.screen != null, null, {
    what: 'the impulse to come back in a frame',
  });
  const lat = await page.evaluate(() => window.pond.latency.last);
  // Let the ring open a little (it travels at 0.6 m/s on a 1 m pond).
  const f0 = await drawn(page);
  await waitFor(page, (f0) => window.pond.frames.drawn >= f0 + 2, f0, { what: 'two more frames' });
  const afterShot = await canvasLuma(page);
  const c = diffCentroid(afterShot, before);
  const share = diffShareNear(afterShot, before, at.x, at.y, 0.25);
  figures.ripple = { click: at, centroid: { x: +c.x.toFixed(3), y: +c.y.toFixed(3) }, share_within_0_25: +share.toFixed(3) };
  assert.ok(c.mean > 0.1, `the click changed nothing visible (mean |diff| ${c.mean})`);
  assert.ok(Math.hypot(c.x - at.x, c.y - at.y) < 0.1, `ripple centred at (${c.x.toFixed(3)}, ${c.y.toFixed(3)}), click at (${at.x}, ${at.y})`);
  assert.ok(share > 0.6, `only ${(share * 100).toFixed(0)} % of the change lies near the click`);
  assert.ok(lat.frame > 0 && lat.frame < 5000, `latency ${lat.frame} ms`);
  assert.match(await page.textContent('#latency'), /^\d+ ms$/);
  await page.close();
});

test('click-to-frame latency and frames/s over ten clicks', { timeout: TEST_TIMEOUT }, async () => {
  const page = await openPond(`lat-${uniq}`);
  const box = await page.locator('#view').boundingBox();
  for (let i = 0; i < 10; i++) {
    const x = 0.2 + 0.06 * i;
    const y = 0.3 + 0.04 * i;
    await page.mouse.click(box.x + x * box.width, box.y + y * box.height);
    await sleep(350);
  }
  await waitFor(page, () => window.pond.latency.samples.filter((s) => s.screen != null).length >= 10, null, { what: 'ten latency samples' });
  const r = await page.evaluate(() => ({
    frame: window.pond.latency.samples.map((s) => s.frame),
    screen: window.pond.latency.samples.map((s) => s.screen),
    fps: window.pond.fps(),
    skipped: window.pond.frames.skipped,
    stats: window.pond.state.stats,
  }));
  const med = (a) => [...a].sort((p, q) => p - q)[Math.floor(a.length / 2)];
  figures.latency_ms = {
    click_to_frame_median: +med(r.frame).toFixed(1),
    click_to_frame_max: +Math.max(...r.frame).toFixed(1),
    click_to_screen_median: +med(r.screen).toFixed(1),
    samples: r.frame.length,
  };
  figures.fps_while_clicking = +r.fps.toFixed(1);
  figures.server_stats = r.stats;
  assert.equal(r.frame.length, 10);
  // The stats panel says which render lane the pond is in and its share (issue 15).
  await waitFor(page, () => window.pond.state.stats && window.pond.state.stats.schedule, null, { what: 'stats with a schedule' });
  assert.match(await page.textContent('#lane'), /^(live|background) · \d+%$/);
  await page.close();
});

test('a drag sends a rate-limited trail (<= 20/s, no rate_limited errors)', { timeout: TEST_TIMEOUT }, async () => {
  const page = await openPond(`drag-${uniq}`);
  const box = await page.locator('#view').boundingBox();
  const n0 = await page.evaluate(() => window.pond.pointer.sentCount);
  await page.mouse.move(box.x + 0.2 * box.width, box.y + 0.5 * box.height);
  await page.mouse.down();
  const t0 = Date.now();
  for (let i = 0; i <= 100; i++) {
    await page.mouse.move(box.x + (0.2 + 0.006 * i) * box.width, box.y + (0.5 + 0.2 * Math.sin(i / 8)) * box.height);
    await sleep(10);
  }
  await page.mouse.up();
  const secs = (Date.now() - t0) / 1000;
  const sent = (await page.evaluate(() => window.pond.pointer.sentCount)) - n0;
  figures.drag = { impulses: sent, seconds: +secs.toFixed(2), per_second: +(sent / secs).toFixed(1) };
  assert.ok(sent >= 5, `only ${sent} impulses in the drag`);
  assert.ok(sent <= 20 * secs + 2, `${sent} impulses in ${secs} s`);
  await sleep(300);
  const errors = await page.evaluate(() => window.pond.state.errors.map((e) => e.code));
  assert.deepEqual(errors, []);
  await page.close();
});

test('a still pond shows its refined frame with a label, gone once the water moves', { timeout: TEST_TIMEOUT }, async () => {
  const page = await openPond(`r-${uniq}`);
  const label = page.locator('#refined');
  // A new pond is still water: its refined frame comes at once.
  await waitFor(page, () => !document.getElementById('refined').hidden, null, { what: 'the refined label on a new pond' });
  assert.match(await label.textContent(), /^refined · exact · \d+ ms$/);
  // Damped waves: a pebble dies in about 1.3 s (docs/live.md).
  const f0 = await page.evaluate(() => window.pond.frames.lastMeta.frame);
  await page.evaluate(() => window.pond.send({ type: 'scene', scene: { waves: { beta: 8 } } }));
  await waitFor(page, (f0) => window.pond.frames.lastMeta.refined && window.pond.frames.lastMeta.frame > f0 + 1, f0, {
    what: 'the refined frame of the changed scene',
  });
  await page.evaluate(() => window.pond.impulse(0.5, 0.5));
  await waitFor(page, () => document.getElementById('refined').hidden, null, { what: 'the label to go when the water moves' });
  const moving = await page.evaluate(() => window.pond.frames.lastMeta);
  assert.equal(moving.refined, false);
  await waitFor(page, () => !document.getElementById('refined').hidden, null, {
    what: 'the refined label once the water is still', timeout: 15000,
  });
  const still = await page.evaluate(() => window.pond.frames.lastMeta);
  assert.equal(still.refined, true);
  assert.equal(still.method, 'exact');
  assert.match(await label.textContent(), new RegExp(`^refined · exact · ${Math.round(still.render_ms)} ms$`));
  figures.refined = { method: still.method, render_ms: still.render_ms, refined_on: still.refined_on };
  assert.deepEqual(page.problems, []);
  await page.close();
});

test('toggling an effect changes the plan shown, and every viewer of the pond follows', { timeout: TEST_TIMEOUT }, async () => {
  const name = `c-${uniq}`;
  const page = await openPond(name);
  const other = await openPond(name);
  await page.evaluate(() => window.pond.impulse(0.5, 0.5)); // a moving pond: the plan has passes
  await waitFor(page, () => !document.getElementById('plan').textContent.includes('flat'), null, { what: 'a non-flat plan' });
  const chip = page.locator('#plan-effects li', { hasText: /^scattering$/ });
  assert.equal(await chip.getAttribute('class'), 'chip on');
  const passesBefore = await page.textContent('#plan-passes');
  const box = page.locator('#c-effects-scattering');
  assert.equal(await box.isChecked(), true);
  await page.click('label[for="c-effects-scattering"]');
  await waitFor(page, () => document.querySelector('#plan-effects li.off')?.textContent === 'scattering', null, {
    what: 'the plan to show scattering off',
  });
  const passesAfter = await page.textContent('#plan-passes');
  figures.plan_toggle = { before: passesBefore, after: passesAfter };
  // The other viewer's control follows the broadcast.
  await waitFor(other, () => document.getElementById('c-effects-scattering').checked === false, null, {
    what: 'the second viewer to see scattering off',
  });
  // Back on with the keyboard: focus the checkbox and press Space.
  await box.focus();
  await page.keyboard.press('Space');
  await waitFor(other, () => document.getElementById('c-effects-scattering').checked === true, null, {
    what: 'scattering back on for the second viewer',
  });
  await waitFor(page, () => document.querySelector('#plan-effects li.on')?.textContent === 'fresnel' &&
    [...document.querySelectorAll('#plan-effects li.on')].some((l) => l.textContent === 'scattering'), null, { what: 'scattering back in the plan' });
  // A server error is shown plainly, with its field.
  await page.evaluate(() => window.pond.send({ type: 'scene', scene: { water: { scattering: -1 } } }));
  await within("the server's error to be shown (#errors .error)", 5000, (timeout) => page.waitForSelector('#errors .error', { timeout }));
  const err = await page.textContent('#errors .error');
  assert.match(err, /bad_request/);
  assert.match(err, /scene\.water\.scattering/);
  assert.equal(await page.getAttribute('#c-water-scattering', 'aria-invalid'), 'true');
  await page.close();
  await other.close();
});

test('a token from the address is kept for the tab and taken out of the address bar; a wrong one says so', { timeout: TEST_TIMEOUT }, async () => {
  const guarded = new PondServer(await freePort(), undefined, ['--token', 'sEcr3t-t0ken']);
  await guarded.start();
  try {
    const page = await browser.context.newPage();
    await goto(page, `${guarded.origin}/?pond=tok-${uniq}&token=sEcr3t-t0ken`);
    await waitFor(page, () => window.pond?.state.connection === 'live' && window.pond.frames.drawn > 0, null, {
      what: 'the page to go live with the token',
    });
    const seen = await page.evaluate(() => ({ search: location.search, kept: sessionStorage.getItem('pond.token') }));
    assert.equal(seen.kept, 'sEcr3t-t0ken');
    assert.ok(!seen.search.includes('token'), `the address bar still holds the token: ${seen.search}`);
    assert.ok(seen.search.includes(`pond=tok-${uniq}`), seen.search);
    // A reload (the address now without the token) joins again from sessionStorage.
    await page.reload();
    await waitFor(page, () => window.pond?.state.connection === 'live' && window.pond.frames.drawn > 0, null, {
      what: 'the reloaded page to go live from the kept token',
    });
    await page.close();

    const wrong = await browser.context.newPage();
    await goto(wrong, `${guarded.origin}/?pond=tok-${uniq}&token=wrong`);
    await waitFor(wrong, () => window.pond?.state.errors.some((e) => e.code === 'unauthorized'), null, {
      what: 'the unauthorized error',
    });
    const text = await wrong.textContent('#errors');
    assert.match(text, /unauthorized/);
    assert.match(text, /needs its token/);
    await wrong.close();
  } finally {
    await guarded.kill('SIGTERM');
  }
});

test('after a server restart on the same port the page reconnects and frames flow again', { timeout: TEST_TIMEOUT }, async () => {
  const page = await openPond(`d-${uniq}`);
  const connects0 = await page.evaluate(() => window.pond.conn.connects);
  const drawn0 = await drawn(page);
  await server.kill('SIGKILL');
  await waitFor(page, () => document.getElementById('conn').dataset.state === 'reconnecting', null, { what: 'the page to notice' });
  const txt = await page.textContent('#conn-text');
  assert.match(txt, /reconnect/);
  // A couple of failed tries while the server is down (the first back-off is 0.4-0.6 s).
  await waitFor(page, () => window.pond.conn.attempt >= 2, null, { timeout: 5000, what: 'two reconnect attempts' });
  const t0 = Date.now();
  await server.start();
  await waitFor(page, (c) => window.pond.conn.connects > c && window.pond.state.connection === 'live', connects0, {
    timeout: 20000, what: 'the reconnect',
  });
  figures.reconnect_ms_after_restart = Date.now() - t0;
  await page.evaluate(() => window.pond.impulse(0.5, 0.5));
  await waitFor(page, (d) => window.pond.frames.drawn > d + 3, drawn0, { what: 'frames after the reconnect' });
  assert.equal(await page.getAttribute('#conn', 'data-state'), 'live');
  // No ack crossed the restart (it would have come back as a bad_request).
  const errors = await page.evaluate(() => window.pond.state.errors.map((e) => `${e.code}: ${e.message}`));
  assert.deepEqual(errors, []);
  await page.close();
});

test('screenshots, wide and phone-narrow; no horizontal scroll on the phone', { timeout: TEST_TIMEOUT }, async () => {
  for (const [tag, viewport] of [['wide', { width: 1280, height: 860 }], ['phone', { width: 390, height: 844 }]]) {
    const page = await openPond(`e-${tag}-${uniq}`, { viewport });
    await page.evaluate(() => {
      window.pond.impulse(0.3, 0.35);
      window.pond.impulse(0.68, 0.42);
      window.pond.impulse(0.45, 0.72);
    });
    const d0 = await drawn(page);
    await waitFor(page, (d) => window.pond.frames.drawn >= d + 5, d0, { what: 'five frames of moving water' });
    await sleep(300);
    const file = path.join(ARTIFACTS, `pond-${tag}.png`);
    await page.screenshot({ path: file, fullPage: true });
    figures[`screenshot_${tag}`] = file;
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert.ok(overflow <= 0, `${tag}: ${overflow} px of horizontal overflow`);
    assert.deepEqual(page.problems, []);
    await page.close();
  }
});
