// frames.js: turns binary frame messages into pixels on the canvas.
//
// At most ONE decode is in flight. A frame that arrives meanwhile waits in a
// single slot, and a newer one replaces it (the older is skipped): decodes are
// never queued, so a slow device shows the newest frame it can, not a backlog.
// After each frame is drawn (or skipped) the view acks it, which puts the
// server in ack mode: it keeps at most two frames in flight past our ack, so
// a slow viewer is not sent frames it would only throw away.

import { unpackFrame } from './protocol.js';

export class FrameView {
  constructor(canvas, { onMeta, onDrawn, ack }) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d', { alpha: false });
    this.onMeta = onMeta; // (meta, receivedAt) as soon as a frame arrives
    this.onDrawn = onDrawn; // (meta, receivedAt, drawnAt) once it is on screen
    this.ack = ack; // (frameNo) -> sends {type:'ack'}
    this.busy = false;
    this.pending = null;
    this.received = 0;
    this.drawn = 0;
    this.skipped = 0;
    this.failed = 0;
    this.lastMeta = null;
    this.generation = 0; // bumped on every new connection: acks never cross it
  }

  push(buffer) {
    const receivedAt = performance.now();
    let f;
    try {
      f = unpackFrame(buffer);
    } catch (e) {
      this.failed++;
      console.warn('pond:', e.message);
      return;
    }
    this.received++;
    f.receivedAt = receivedAt;
    f.generation = this.generation;
    this.onMeta?.(f.meta, receivedAt);
    if (this.busy) {
      if (this.pending) this.skipped++;
      this.pending = f; // latest wins
      return;
    }
    this.decode(f);
  }

  async decode(f) {
    this.busy = true;
    try {
      const bmp = await createImageBitmap(f.png);
      const { width, height } = bmp;
      if (this.canvas.width !== width || this.canvas.height !== height) {
        this.canvas.width = width;
        this.canvas.height = height;
        this.canvas.style.setProperty('--aspect', `${width} / ${height}`);
      }
      this.ctx.drawImage(bmp, 0, 0);
      bmp.close();
      this.drawn++;
      this.lastMeta = f.meta;
      this.onDrawn?.(f.meta, f.receivedAt, performance.now());
    } catch (e) {
      this.failed++;
      console.warn('pond: frame', f.meta?.frame, 'did not decode:', e.message || e);
    }
    const next = this.pending;
    this.pending = null;
    // Ack the newest frame we have dealt with (a pending one counts: it is next).
    const newest = next || f;
    if (newest.generation === this.generation) this.ack?.(newest.meta.frame);
    this.busy = false;
    if (next) this.decode(next);
  }

  // A new connection: frame numbers start again, drop what the old one sent.
  reset() {
    this.generation++;
    if (this.pending) this.skipped++;
    this.pending = null;
  }
}
