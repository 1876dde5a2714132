// unit.test.mjs: the DOM-free modules of web/ under node (no browser).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { unpackFrame, toPond, backoffMs, patchFor, mergePatch, logScale, getPath } from '../../web/js/protocol.js';
import { LatencyMeter, PointerInput } from '../../web/js/pointer.js';

function pack(meta, bytes) {
  const m = new TextEncoder().encode(JSON.stringify(meta));
  const out = new Uint8Array(4 + m.length + bytes.length);
  new DataView(out.buffer).setUint32(0, m.length, true);
  out.set(m, 4);
  out.set(bytes, 4 + m.length);
  return out.buffer;
}

test('unpackFrame splits the length-prefixed metadata from the PNG', async () => {
  const png = new Uint8Array([0x89, 0x50, 0x4e, 0x47, 1, 2, 3]);
  const { meta, png: blob } = unpackFrame(pack({ type: 'frame', frame: 7, impulses: [3], note: 'é' }, png));
  assert.equal(meta.frame, 7);
  assert.equal(meta.note, 'é');
  assert.deepEqual(new Uint8Array(await blob.arrayBuffer()), png);
  assert.equal(blob.type, 'image/png');
  assert.throws(() => unpackFrame(new ArrayBuffer(2)), /header/);
  const bad = new ArrayBuffer(8);
  new DataView(bad).setUint32(0, 100, true);
  assert.throws(() => unpackFrame(bad), /runs past/);
});

test('toPond maps client coordinates to [0,1]^2 with y = 0 at the top', () => {
  const rect = { left: 100, top: 50, width: 400, height: 400 };
  assert.deepEqual(toPond(100, 50, rect), { x: 0, y: 0 });
  assert.deepEqual(toPond(300, 350, rect), { x: 0.5, y: 0.75 });
  assert.deepEqual(toPond(0, 9999, rect), { x: 0, y: 1 });
});

test('backoff doubles up to its cap, with bounded jitter', () => {
  const mid = () => 0.5;
  assert.deepEqual([0, 1, 2, 3, 10].map((a) => backoffMs(a, 500, 10000, mid)), [500, 1000, 2000, 4000, 10000]);
  assert.equal(backoffMs(0, 500, 10000, () => 0), 400);
  assert.equal(backoffMs(0, 500, 10000, () => 1), 600);
});

test('scene patches: paths, merging, the log slider', () => {
  assert.deepEqual(patchFor('water.scattering', 5), { water: { scattering: 5 } });
  assert.deepEqual(mergePatch({ light: { elevation: 10 } }, { light: { azimuth: 5 }, depth: 1 }), {
    light: { elevation: 10, azimuth: 5 },
    depth: 1,
  });
  assert.equal(getPath({ a: { b: 2 } }, 'a.b'), 2);
  assert.equal(getPath({}, 'a.b'), undefined);
  assert.equal(logScale.fromSlider(logScale.toSlider(1000)), 1000);
});

test('latency: tag -> id -> first frame listing the id, own tags only', () => {
  const m = new LatencyMeter();
  const tag = m.tag(1000);
  m.onImpulse({ id: 5, tag: 999999999, viewer: 2 }, 2); // not ours
  m.onImpulse({ id: 4, tag, viewer: 3 }, 2); // another viewer's
  assert.equal(m.byId.size, 0);
  m.onImpulse({ id: 5, tag, viewer: 2 }, 2);
  m.onFrameMeta({ frame: 1, impulses: [1, 2] }, 1010);
  assert.equal(m.samples.length, 0);
  m.onFrameMeta({ frame: 2, impulses: [1, 5] }, 1042);
  assert.equal(m.samples.length, 1);
  assert.equal(m.last.frame, 42);
  m.onDrawn({ frame: 2, impulses: [1, 5] }, 1042, 1050);
  assert.equal(m.last.screen, 50);
  // A frame that beat the impulse reply still counts.
  const t2 = m.tag(2000);
  m.onFrameMeta({ frame: 3, impulses: [6] }, 2030);
  m.onImpulse({ id: 6, tag: t2, viewer: 2 }, 2);
  assert.equal(m.last.frame, 30);
});

// A stand-in for the canvas: the events PointerInput listens to, a 100 x 100 box.
class Surface extends EventTarget {
  getBoundingClientRect() { return { left: 0, top: 0, width: 100, height: 100 }; }
  focus() {}
  setPointerCapture() {}
  matches() { return false; }
}
function press(surface, type, pointerId, x, y, pointerType = 'touch') {
  const e = new Event(type);
  Object.assign(e, { pointerId, clientX: x, clientY: y, button: 0, pointerType });
  surface.dispatchEvent(e);
}

test('pointer: every finger drops a pebble on the floor view; in the 3D view two fingers orbit', () => {
  for (const view of ['floor', 'scene']) {
    const surface = new Surface();
    const sent = [];
    new PointerInput(surface, { send: (p) => sent.push(p) || true, deferTouch: () => view === 'scene' });
    press(surface, 'pointerdown', 1, 20, 30);
    press(surface, 'pointerdown', 2, 70, 80);
    press(surface, 'pointerup', 2, 70, 80);
    press(surface, 'pointerup', 1, 20, 30);
    if (view === 'floor') assert.deepEqual(sent, [{ x: 0.2, y: 0.3 }, { x: 0.7, y: 0.8 }]);
    else assert.deepEqual(sent, [], 'a two-finger orbit dropped a pebble');
    // One finger's tap drops one pebble in either view.
    sent.length = 0;
    press(surface, 'pointerdown', 3, 50, 40);
    press(surface, 'pointerup', 3, 50, 40);
    assert.deepEqual(sent, [{ x: 0.5, y: 0.4 }], view);
  }
});

test('pointer: Enter drops a pebble where locateCursor puts the cross hair, none off the water', () => {
  const surface = new Surface();
  const sent = [];
  let water = null;
  new PointerInput(surface, { send: (p) => sent.push(p) || true, locateCursor: (c) => water && water(c) });
  const key = (k) => {
    const e = new Event('keydown');
    Object.assign(e, { key: k, shiftKey: false });
    surface.dispatchEvent(e);
  };
  key('ArrowRight');
  key('Enter');
  assert.deepEqual(sent, [], 'a pebble off the water');
  water = (c) => ({ x: c.x / 2, y: c.y / 2 });
  key('Enter');
  assert.deepEqual(sent, [{ x: 0.2625, y: 0.25 }]);
});
