// main.js: wires the page together: the connection, the canvas, pointer
// input, the controls and the feedback panel. Exposes `window.pond` (the
// state the browser tests read; handy in the console too).

import { PondConnection } from './connection.js';
import { FrameView } from './frames.js';
import { PointerInput, LatencyMeter } from './pointer.js';
import { Controls } from './controls.js';
import { FpsMeter, PassChart, describePlan } from './stats.js';
import { fmt, toPond } from './protocol.js';
import { OrbitInput, DEFAULT_CAMERA, pickWater } from './orbit.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const pondName = params.get('pond') || 'default';
// The token: from ?token= in the address the server printed, kept for this
// tab in sessionStorage and taken out of the address bar at once, so that it
// leaks through no Referer, history entry, bookmark or screenshot.
const TOKEN_KEY = 'pond.token';
function takeToken() {
  const fromUrl = params.get('token');
  if (fromUrl) {
    try {
      sessionStorage.setItem(TOKEN_KEY, fromUrl);
    } catch {}
    params.delete('token');
    const q = params.toString();
    history.replaceState(history.state, '', `${location.pathname}${q ? `?${q}` : ''}${location.hash}`);
    return fromUrl;
  }
  try {
    return sessionStorage.getItem(TOKEN_KEY) || undefined;
  } catch {
    return undefined;
  }
}
const token = takeToken();
const initialView = ['height', 'scene'].includes(params.get('view')) ? params.get('view') : 'caustics';
const initialFps = Math.min(60, Math.max(1, Number(params.get('fps')) || 30));

$('pond-name').textContent = pondName;
document.title = `${pondName} · Pond`;

const state = {
  pond: pondName,
  viewer: null,
  scene: null,
  limits: null,
  renderer: null,
  connection: 'connecting',
  errors: [], // every server error, newest last
  stats: null,
  paused: false,
  view: initialView,
};

const latency = new LatencyMeter();
const fps = new FpsMeter();
const chart = new PassChart($('passes'));

// ramp8: frames as the tone ramp's index, coloured by frames.js (docs/frames.md).
const conn = new PondConnection({
  pond: pondName,
  token,
  prefs: { view: initialView, fps: initialFps, encoding: 'ramp8' },
});

const frames = new FrameView($('view'), {
  onMeta: (meta, at) => latency.onFrameMeta(meta, at),
  onDrawn: (meta, receivedAt, drawnAt) => {
    latency.onDrawn(meta, receivedAt, drawnAt);
    fps.tick(drawnAt);
    showFrame(meta);
    showLatency();
  },
  ack: (frame) => conn.send({ type: 'ack', frame }),
});

const controls = new Controls($('control-form'), {
  sendScene: (scene) => conn.send({ type: 'scene', scene }),
  sendView: (v) => setView(v),
});
controls.setView({ view: initialView, fps: initialFps });
controls.setEnabled(false);

function sendImpulse(x, y, strength) {
  const msg = { type: 'impulse', x, y, tag: latency.tag() };
  if (strength !== undefined) msg.strength = strength;
  return conn.send(msg);
}

// In the 3D view a press on the water drops a pebble under the pointer
// (orbit.pick: the server's camera); one off the water, with the secondary
// button or with two fingers orbits the camera.
const pointer = new PointerInput($('view'), {
  send: ({ x, y }) => sendImpulse(x, y),
  locate: (e) =>
    state.view === 'scene' ? orbit.pick(e) : toPond(e.clientX, e.clientY, $('view').getBoundingClientRect()),
  locateCursor: (c) => (state.view === 'scene' ? pickWater(orbit.geometry(), c.x, c.y) : c),
  deferTouch: () => state.view === 'scene',
  trailHz: 20,
  marker: $('marker'),
});
const orbit = new OrbitInput($('view'), {
  send: (camera) => conn.send({ type: 'view', view: 'scene', camera }),
  scene: () => state.scene,
});

const HINTS = {
  floor: 'Click or tap to drop a pebble · drag for a trail · everyone in this pond sees the same water.',
  scene: 'Click or tap the water to drop a pebble · drag off the water, with the right button or two fingers to orbit · wheel to zoom · the camera is yours alone; the water is everyone\'s.',
};
// The one place the view changes: the select, the 3D toggle, the hello.
function setView(v, { send = true } = {}) {
  if (v.view) {
    state.view = v.view;
    const scene = v.view === 'scene';
    orbit.enabled = scene;
    $('view-3d').setAttribute('aria-pressed', String(scene));
    $('cutaway-label').hidden = !scene;
    $('light-arrow-label').hidden = !scene;
    $('hint').textContent = scene ? HINTS.scene : HINTS.floor;
    controls.setView({ view: v.view });
  }
  if (v.camera) orbit.camera = { ...orbit.camera, ...v.camera };
  if (!send) return true;
  const msg = { type: 'view', ...v };
  if (state.view === 'scene') msg.camera = orbit.camera;
  return conn.send(msg);
}
setView({ view: initialView }, { send: false });
$('view-3d').addEventListener('click', () => setView({ view: state.view === 'scene' ? 'caustics' : 'scene' }));
$('cutaway').addEventListener('change', (e) => setView({ camera: { cutaway: e.target.checked } }));
$('light-arrow').addEventListener('change', (e) => setView({ camera: { light_arrow: e.target.checked } }));

// --- connection state ------------------------------------------------------
let countdown = null;
conn.on('state', (s) => {
  state.connection = s.state;
  const el = $('conn');
  el.dataset.state = s.state;
  clearInterval(countdown);
  $('retry').hidden = s.state !== 'reconnecting' || !s.delay;
  if (s.state === 'live') {
    $('conn-text').textContent = 'live';
    $('veil').hidden = true;
    controls.setEnabled(true);
  } else {
    controls.setEnabled(false);
    $('veil').hidden = false;
    if (s.state === 'reconnecting' && s.delay) {
      const tick = () => {
        const left = Math.max(0, (s.at - performance.now()) / 1000);
        $('conn-text').textContent = `reconnecting in ${left.toFixed(1)} s (try ${s.attempt})`;
        $('veil-text').textContent = `connection lost (${s.why}) — reconnecting…`;
      };
      tick();
      countdown = setInterval(tick, 200);
    } else {
      const text = s.state === 'reconnecting' ? 'reconnecting…' : s.state === 'closed' ? 'closed' : 'connecting…';
      $('conn-text').textContent = text;
      if (s.state !== 'reconnecting') $('veil-text').textContent = text;
    }
  }
});
$('retry').addEventListener('click', () => conn.retryNow());

conn.on('hello', (h) => {
  state.viewer = h.viewer;
  state.scene = h.scene;
  state.limits = h.limits;
  state.renderer = h.renderer;
  frames.reset();
  frames.setRamps(h.ramps);
  latency.reset();
  controls.setLimits(h.limits);
  controls.setScene(h.scene, { force: true });
  if (h.view) {
    controls.setView(h.view);
    setView({ view: h.view.view, camera: h.view.camera }, { send: false });
  }
  const r = h.renderer || {};
  $('renderer').textContent = `renderer ${r.name || '?'} on ${r.backend || '?'} · viewer ${h.viewer}`;
  if (state.paused) conn.send({ type: 'pause' });
});

conn.on('scene', (m) => {
  state.scene = m.scene;
  controls.setScene(m.scene, { force: m.by !== state.viewer });
});

conn.on('impulse', (m) => latency.onImpulse(m, state.viewer));

conn.on('stats', (s) => {
  state.stats = s;
  $('pond-fps').textContent = fmt(s.pond_fps, 3);
  $('viewers').textContent = String(s.viewers);
  $('render-ms').textContent = `${fmt(s.render_ms, 3)} ms`;
  // Why this pond gets fewer frames than asked, when it does (docs/server.md "Fair shares").
  const sch = s.schedule;
  if (sch) {
    const lane = $('lane');
    lane.textContent = `${sch.lane} · ${Math.round(100 * sch.share)}%`;
    lane.title = sch.why_lower || `${fmt(sch.fps, 3)} of ${sch.fps_asked} fps asked`;
    lane.classList.toggle('lower', Boolean(sch.why_lower));
  }
});

conn.on('error', (e) => showError(e));
conn.on('frame', (buf) => frames.push(buf));

// --- errors ----------------------------------------------------------------
function showError(e) {
  if (e.code === 'unauthorized')
    e = { ...e, message: `${e.message || ''} — this server needs its token: open the address it printed when it started (…/?token=…)` };
  state.errors.push(e);
  if (state.errors.length > 50) state.errors.shift();
  const box = $('errors');
  const item = document.createElement('div');
  item.className = 'error';
  const label = controls.markInvalid(e.field);
  const code = document.createElement('strong');
  code.textContent = e.code || 'error';
  const msg = document.createElement('span');
  msg.className = 'error-message';
  msg.textContent = e.message || '';
  item.append(code, ' ', msg);
  if (e.field) {
    const f = document.createElement('span');
    f.className = 'error-field';
    f.textContent = label ? `field ${e.field} (${label})` : `field ${e.field}`;
    item.append(' ', f);
  }
  const close = document.createElement('button');
  close.type = 'button';
  close.className = 'link-button';
  close.textContent = 'dismiss';
  close.addEventListener('click', () => item.remove());
  item.append(close);
  // Rate-limit errors come in runs; keep one of each kind on screen.
  for (const old of box.querySelectorAll('.error')) if (old.dataset.key === `${e.code}|${e.field}`) old.remove();
  item.dataset.key = `${e.code}|${e.field}`;
  box.append(item);
  while (box.children.length > 3) box.firstElementChild.remove();
  setTimeout(() => item.remove(), 10000);
}

// --- frames and the feedback panel -----------------------------------------
function showFrame(meta) {
  const d = describePlan(meta.plan);
  $('plan').textContent = d.head;
  $('plan-passes').textContent = d.passes;
  const chips = $('plan-effects');
  chips.replaceChildren(
    ...d.effects.map(([name, on]) => {
      const li = document.createElement('li');
      li.className = on ? 'chip on' : 'chip off';
      li.textContent = name;
      li.title = on ? `${name}: applied` : `${name}: off in this plan`;
      return li;
    }),
  );
  chart.update(meta.passes);
  $('pass-total').textContent = meta.render_ms != null ? `${fmt(meta.render_ms, 3)} ms` : '';
  $('view').dataset.frame = meta.frame;
  // A still pond's refined frame says so until the water moves again.
  const badge = $('refined');
  badge.hidden = !meta.refined;
  if (meta.refined) badge.textContent = `refined · ${meta.method} · ${Math.round(meta.render_ms ?? 0)} ms`;
}

// The latency figures change only as frames arrive, so they are shown when
// one is drawn: a click's figure appears with the frame that carries it.
function showLatency() {
  const last = latency.last;
  $('latency').textContent = last ? `${Math.round(last.frame)} ms` : '–';
  $('latency-screen').textContent = last && last.screen != null ? `${Math.round(last.screen)} ms` : '–';
  const med = latency.median('frame');
  $('latency').title = med != null ? `median of the last ${latency.samples.length}: ${Math.round(med)} ms` : '';
}

setInterval(() => {
  $('fps').textContent = state.connection === 'live' ? fmt(fps.value(), 3) : '–';
  $('skipped').textContent = String(frames.skipped);
}, 250);

// --- buttons ---------------------------------------------------------------
$('calm').addEventListener('click', () => conn.send({ type: 'scene', scene: { impulses: [] } }));
$('pause').addEventListener('click', () => {
  state.paused = !state.paused;
  conn.send({ type: state.paused ? 'pause' : 'resume' });
  $('pause').setAttribute('aria-pressed', String(state.paused));
  $('pause').textContent = state.paused ? 'Resume frames' : 'Pause frames';
});

document.addEventListener('visibilitychange', () => {
  // A hidden tab asks for no frames; it gets the current one on return.
  if (state.paused) return;
  conn.send({ type: document.hidden ? 'pause' : 'resume' });
});

window.pond = {
  state,
  conn,
  frames,
  latency,
  pointer,
  orbit,
  controls,
  fps: () => fps.value(),
  impulse: sendImpulse,
  send: (m) => conn.send(m),
};

conn.open();
