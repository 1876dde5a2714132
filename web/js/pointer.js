// pointer.js: clicks, taps and drags on the canvas become impulses. A press
// sends one impulse where it lands; a drag sends a trail, at most `trailHz`
// impulses a second (the server allows 100/s per connection; we stay at 20).
// `locate` maps a pointer event to pond units: the canvas rectangle on the
// floor view; in the 3D view the water under the pointer (orbit.js's
// pickWater), null off the water, where a press drops nothing (it orbits).
// Where `deferTouch()` says so (the 3D view), a second finger ends the trail
// (two fingers orbit) and a finger's press drops its pebble only once it
// lifts or moves, so that the first finger of a two-finger orbit drops none;
// on the floor view every finger drops its pebble and the newest draws the
// trail. The keyboard works too: with the canvas focused, arrow keys move a
// cross hair and Enter or Space drops a pebble under it (`locateCursor` maps
// the cross hair, in canvas units, to the pond: null off the water).

import { toPond } from './protocol.js';

export class PointerInput {
  constructor(surface, { send, trailHz = 20, minStep = 0.01, marker, locate, locateCursor = (c) => c,
                         deferTouch = () => false }) {
    this.surface = surface; // the element the person touches (the canvas)
    this.send = send; // ({x, y, strength}) -> bool
    this.minIntervalMs = 1000 / trailHz;
    this.minStep = minStep; // pond units a drag must move before the next impulse
    this.marker = marker; // optional element showing the keyboard cross hair
    this.down = null; // pointerId while pressed
    this.pressed = new Set(); // every pointer down on the surface
    this.deferTouch = deferTouch;
    this.pending = null; // a deferred touch press's pebble
    this.locate = locate || ((e) => toPond(e.clientX, e.clientY, this.surface.getBoundingClientRect()));
    this.locateCursor = locateCursor;
    this.last = null; // {x, y, t} of the last impulse sent
    this.cursor = { x: 0.5, y: 0.5 };
    this.sentCount = 0;
    surface.addEventListener('pointerdown', (e) => this.onDown(e));
    surface.addEventListener('pointermove', (e) => this.onMove(e));
    for (const t of ['pointerup', 'pointercancel', 'lostpointercapture'])
      surface.addEventListener(t, (e) => this.onUp(e));
    surface.addEventListener('keydown', (e) => this.onKey(e));
    surface.addEventListener('blur', () => this.showMarker(false));
    surface.addEventListener('focus', () => this.showMarker(this.surface.matches(':focus-visible')));
  }

  fire(p, now = performance.now()) {
    if (this.send({ x: p.x, y: p.y })) {
      this.sentCount++;
      this.last = { ...p, t: now };
    }
  }

  onDown(e) {
    this.pressed.add(e.pointerId);
    if (this.pressed.size > 1 && this.deferTouch()) {
      this.down = null; // a second finger orbits: no trail, no deferred pebble
      this.pending = null;
      return;
    }
    if (e.button !== undefined && e.button !== 0) return;
    const p = this.locate(e);
    if (!p) return;
    e.preventDefault();
    this.surface.focus({ preventScroll: true });
    this.down = e.pointerId;
    try {
      this.surface.setPointerCapture(e.pointerId);
    } catch {}
    if (e.pointerType === 'touch' && this.deferTouch()) this.pending = p;
    else this.fire(p);
  }

  onMove(e) {
    if (this.down !== e.pointerId) return;
    const now = performance.now();
    // Coalesced events arrive in bursts; the rate limit keeps only what we may send.
    if (this.last && now - this.last.t < this.minIntervalMs) return;
    const p = this.locate(e);
    if (!p) return;
    if (this.pending) {
      if (Math.hypot(p.x - this.pending.x, p.y - this.pending.y) < this.minStep) return;
      this.fire(this.pending, now); // one finger that moves: its trail starts where it pressed
      this.pending = null;
      return;
    }
    if (this.last && Math.hypot(p.x - this.last.x, p.y - this.last.y) < this.minStep) return;
    this.fire(p, now);
  }

  onUp(e) {
    this.pressed.delete(e.pointerId);
    if (this.down === e.pointerId) {
      if (this.pending && e.type === 'pointerup') this.fire(this.pending); // a tap
      this.pending = null;
      this.down = null;
    }
  }

  onKey(e) {
    const step = e.shiftKey ? 0.1 : 0.025;
    const moves = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
    if (moves[e.key]) {
      const [dx, dy] = moves[e.key];
      this.cursor.x = Math.min(1, Math.max(0, this.cursor.x + dx));
      this.cursor.y = Math.min(1, Math.max(0, this.cursor.y + dy));
      this.showMarker(true);
      e.preventDefault();
    } else if (e.key === 'Enter' || e.key === ' ') {
      e.preventDefault();
      this.showMarker(true);
      const p = this.locateCursor({ ...this.cursor });
      if (p) this.fire(p);
    }
  }

  showMarker(on) {
    if (!this.marker) return;
    this.marker.hidden = !on;
    this.marker.style.left = `${this.cursor.x * 100}%`;
    this.marker.style.top = `${this.cursor.y * 100}%`;
  }
}

// Click-to-frame latency. Each impulse we send carries a fresh tag; the
// server's `impulse` broadcast maps the tag to an id; the first frame whose
// metadata lists that id ends the measurement. Two figures per impulse:
// `frame` (the frame message arrived) and `screen` (its pixels were drawn).
export class LatencyMeter {
  constructor(keep = 50) {
    this.keep = keep;
    this.nextTag = 1 + Math.floor(Math.random() * 1e6);
    this.byTag = new Map(); // tag -> sentAt
    this.byId = new Map(); // id -> sentAt, waiting for a frame
    this.waitDraw = new Map(); // id -> {sentAt, frameAt}
    this.samples = []; // {id, frame, screen}
    this.recentFrames = []; // [{ids:Set, at}] for an id whose frame beat its reply
  }

  tag(now = performance.now()) {
    const t = this.nextTag++;
    this.byTag.set(t, now);
    if (this.byTag.size > 500) this.byTag.delete(this.byTag.keys().next().value);
    return t;
  }

  // The server's impulse broadcast; only our own tags count.
  onImpulse(msg, myViewer) {
    if (msg.tag === undefined || msg.viewer !== myViewer) return;
    const sentAt = this.byTag.get(msg.tag);
    if (sentAt === undefined) return;
    this.byTag.delete(msg.tag);
    const early = this.recentFrames.find((f) => f.ids.has(msg.id));
    if (early) this.record(msg.id, sentAt, early.at);
    else this.byId.set(msg.id, sentAt);
  }

  onFrameMeta(meta, at) {
    const ids = new Set(meta.impulses || []);
    this.recentFrames.unshift({ ids, at, frame: meta.frame });
    this.recentFrames.length = Math.min(this.recentFrames.length, 4);
    for (const [id, sentAt] of this.byId) {
      if (ids.has(id)) {
        this.byId.delete(id);
        this.record(id, sentAt, at, meta.frame);
      }
    }
  }

  record(id, sentAt, frameAt, frameNo) {
    this.waitDraw.set(id, { sentAt, frameAt, frameNo });
    this.samples.push({ id, frame: frameAt - sentAt, screen: null });
    if (this.samples.length > this.keep) this.samples.shift();
  }

  onDrawn(meta, receivedAt, drawnAt) {
    const ids = new Set(meta.impulses || []);
    for (const [id, w] of this.waitDraw) {
      if (ids.has(id) || (w.frameNo !== undefined && meta.frame >= w.frameNo)) {
        this.waitDraw.delete(id);
        const s = this.samples.findLast((x) => x.id === id);
        if (s) s.screen = drawnAt - w.sentAt;
      }
    }
  }

  // A new connection: ids and frame numbers start again.
  reset() {
    this.byTag.clear();
    this.byId.clear();
    this.waitDraw.clear();
    this.recentFrames = [];
  }

  get last() {
    return this.samples[this.samples.length - 1] || null;
  }

  median(key = 'frame') {
    const v = this.samples.map((s) => s[key]).filter((x) => x != null).sort((a, b) => a - b);
    return v.length ? v[Math.floor(v.length / 2)] : null;
  }
}
