// protocol.js: the pure parts of protocol v1 (server/protocol.h): frame
// unpacking, coordinate mapping, slider scales and scene-path helpers. No DOM,
// no sockets, so every function here is easy to reason about on its own.

export const PROTOCOL_VERSION = 1;

const utf8 = new TextDecoder('utf-8');

// A frame is ONE binary message: 4-byte little-endian length L, L bytes of
// UTF-8 JSON metadata, then the PNG. Returns {meta, png: Blob}; throws on a
// malformed message.
export function unpackFrame(buffer) {
  if (!(buffer instanceof ArrayBuffer) || buffer.byteLength < 4) throw new Error('frame: shorter than its 4-byte header');
  const len = new DataView(buffer).getUint32(0, true);
  if (4 + len > buffer.byteLength) throw new Error(`frame: metadata length ${len} runs past the message (${buffer.byteLength} bytes)`);
  const meta = JSON.parse(utf8.decode(new Uint8Array(buffer, 4, len)));
  const type = meta.format === 'png' || meta.format === undefined ? 'image/png' : `image/${meta.format}`;
  const png = new Blob([new Uint8Array(buffer, 4 + len)], { type });
  return { meta, png };
}

// A ramp of the hello (base64 of 256 RGB triplets, index 0 first) as 256
// RGBA pixels packed for a Uint32Array over ImageData (little-endian: R in
// the low byte, alpha 255). Throws unless it is exactly 768 bytes.
export function rampLut(b64) {
  const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
  if (bytes.length !== 768) throw new Error(`ramp: ${bytes.length} bytes, expected 768 (256 RGB)`);
  const lut = new Uint32Array(256);
  for (let i = 0; i < 256; i++) lut[i] = (0xff << 24) | (bytes[3 * i + 2] << 16) | (bytes[3 * i + 1] << 8) | bytes[3 * i];
  return lut;
}

// Client (CSS pixel) coordinates on an element -> pond coordinates in [0,1]^2.
// y = 0 is the TOP row of the image, as in the server's pond coordinates.
export function toPond(clientX, clientY, rect) {
  const clamp = (v) => Math.min(1, Math.max(0, v));
  return {
    x: clamp((clientX - rect.left) / rect.width),
    y: clamp((clientY - rect.top) / rect.height),
  };
}

// Log slider: the <input type=range> holds log10(value).
export const logScale = {
  toSlider: (v) => Math.log10(Math.max(v, 1e-12)),
  fromSlider: (s) => Math.round(10 ** s * 1000) / 1000,
};
export const linScale = { toSlider: (v) => v, fromSlider: (s) => s };

// get(obj, "water.scattering")
export function getPath(obj, path) {
  return path.split('.').reduce((o, k) => (o == null ? undefined : o[k]), obj);
}

// {water:{scattering:5}} from ("water.scattering", 5)
export function patchFor(path, value) {
  const keys = path.split('.');
  const out = {};
  let o = out;
  keys.forEach((k, i) => {
    if (i === keys.length - 1) o[k] = value;
    else o = o[k] = {};
  });
  return out;
}

// Deep merge of plain objects (b wins), for coalescing patches.
export function mergePatch(a, b) {
  const out = { ...a };
  for (const [k, v] of Object.entries(b)) {
    out[k] = v && typeof v === 'object' && !Array.isArray(v) && a[k] && typeof a[k] === 'object' ? mergePatch(a[k], v) : v;
  }
  return out;
}

// Short number formatting for readouts.
export function fmt(v, digits = 3) {
  if (v == null || !Number.isFinite(v)) return '–';
  const a = Math.abs(v);
  if (a >= 1000) return Math.round(v).toString();
  return Number(v.toPrecision(digits)).toString();
}

// Backoff for reconnects: 0.5 s, 1 s, 2 s, ... capped, with +-20 % jitter.
export function backoffMs(attempt, baseMs = 500, capMs = 10000, rand = Math.random) {
  const d = Math.min(capMs, baseMs * 2 ** attempt);
  return Math.round(d * (0.8 + 0.4 * rand()));
}
