// frames.js: turns binary frame messages into pixels on the canvas.
//
// At most ONE decode is in flight. A frame that arrives meanwhile waits in a
// single slot, and a newer one replaces it (the older is skipped): decodes are
// never queued, so a slow device shows the newest frame it can, not a backlog.
// After each frame is drawn (or skipped) the view acks it, which puts the
// server in ack mode: it keeps at most two frames in flight past our ack, so
// a slow viewer is not sent frames it would only throw away.
//
// Frames come in two encodings (meta.encoding, proto/ws/README.md): "rgb", a
// colour PNG drawn as it is, and "ramp8", an 8-bit grey PNG of the tone
// ramp's index that the hello's ramps colour here (ramps[meta.view][index]):
// the same pixels as the rgb frame, a quarter of the bytes (docs/frames.md).

import { rampLut, unpackFrame } from './protocol.js';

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
    this.luts = {}; // view -> Uint32Array(256) of RGBA, from the hello's ramps
    this.scratch = null; // where a ramp8 frame's indices are read back
  }

  // The hello's `ramps` ({caustics, height}: base64 of 256 RGB triplets).
  setRamps(ramps) {
    this.luts = {};
    for (const [view, b64] of Object.entries(ramps || {})) this.luts[view] = rampLut(b64);
  }

  // A ramp8 frame: its grey indices through the view's ramp into the canvas.
  drawRamp8(bmp, meta) {
    const lut = this.luts[meta.view];
    if (!lut) throw new Error(`no ramp for view ${meta.view} (the hello carried none)`);
    const { width, height } = bmp;
    if (!this.scratch || this.scratch.canvas.width !== width || this.scratch.canvas.height !== height) {
      const c = new OffscreenCanvas(width, height);
      this.scratch = c.getContext('2d', { willReadFrequently: true });
    }
    this.scratch.drawImage(bmp, 0, 0);
    const grey = this.scratch.getImageData(0, 0, width, height).data; // R = G = B = index
    const out = new ImageData(width, height);
    const px = new Uint32Array(out.data.buffer);
    for (let k = 0; k < px.length; k++) px[k] = lut[grey[4 * k]];
    this.ctx.putImageData(out, 0, 0);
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
      // No colour conversion: a ramp8 frame's samples are indices, not colours.
      const bmp = await createImageBitmap(f.png, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
      const { width, height } = bmp;
      if (this.canvas.width !== width || this.canvas.height !== height) {
        this.canvas.width = width;
        this.canvas.height = height;
        this.canvas.style.setProperty('--aspect', `${width} / ${height}`);
      }
      if (f.meta.encoding === 'ramp8') this.drawRamp8(bmp, f.meta);
      else this.ctx.drawImage(bmp, 0, 0);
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
