// controls.js: the scene and view controls, built from one table. A change
// becomes a `scene` patch (coalesced, at most one message per 100 ms) or a
// `view` message; a `scene` broadcast from the server sets every control, so
// everyone in the pond sees the same settings. A control the person is
// dragging right now is left alone until they let go.

import { getPath, patchFor, mergePatch, logScale, linScale, fmt } from './protocol.js';

const METHODS = [
  { value: 'splat', label: 'splat — footprint splatting' },
  { value: 'exact', label: 'exact — per-pair lobes' },
  { value: 'paper', label: 'paper — K×K kernel' },
  { value: 'paper8', label: 'paper8 — 8-bit paper' },
  { value: 'reference', label: 'reference (offline only)', disabled: true },
];
const GRIDS = [64, 128, 192, 256, 384, 512, 768, 1024];

export const SCENE_CONTROLS = [
  { group: 'Light', path: 'light.elevation', label: 'Elevation', kind: 'range', min: 1, max: 90, step: 1, unit: '°' },
  { group: 'Light', path: 'light.azimuth', label: 'Azimuth', kind: 'range', min: -180, max: 180, step: 1, unit: '°' },
  {
    group: 'Light', path: 'light.pattern', label: 'Pattern', kind: 'select',
    options: [{ value: 'none', label: 'none (uniform sun)' }, { value: 'spot', label: 'spot' }, { value: 'leaves', label: 'leaves' }],
  },
  { group: 'Water', path: 'depth', label: 'Depth', kind: 'range', min: 0.02, max: 2, step: 0.01, unit: 'm' },
  { group: 'Water', path: 'water.scattering', label: 'Scattering a', kind: 'log', min: 1, max: 5, step: 0.05, unit: '' },
  { group: 'Water', path: 'water.extinction', label: 'Extinction ε', kind: 'range', min: 0, max: 10, step: 0.1, unit: '/m' },
  { group: 'Effects', path: 'effects.fresnel', label: 'Fresnel', kind: 'check' },
  { group: 'Effects', path: 'effects.scattering', label: 'Scattering', kind: 'check' },
  { group: 'Effects', path: 'effects.absorption', label: 'Absorption', kind: 'check' },
  { group: 'Effects', path: 'effects.reflections', label: 'Wall reflections', kind: 'check' },
  { group: 'Effects', path: 'effects.light_pattern', label: 'Light pattern', kind: 'check' },
  { group: 'Render', path: 'method', label: 'Method', kind: 'select', options: METHODS },
  { group: 'Render', path: 'grid', label: 'Resolution', kind: 'select', options: GRIDS.map((g) => ({ value: g, label: `${g} × ${g}` })), number: true },
];

export const VIEW_CONTROLS = [
  {
    group: 'View', path: 'view', label: 'Show', kind: 'select', target: 'view',
    options: [{ value: 'caustics', label: 'caustic floor' }, { value: 'height', label: 'heightfield' }, { value: 'scene', label: '3D view' }],
  },
  { group: 'View', path: 'fps', label: 'Frame rate', kind: 'range', min: 1, max: 60, step: 1, unit: 'fps', target: 'view' },
];

const idFor = (path) => `c-${path.replace(/\./g, '-')}`;

export class Controls {
  constructor(root, { sendScene, sendView }) {
    this.root = root;
    this.sendScene = sendScene;
    this.sendView = sendView;
    this.inputs = new Map(); // path -> {spec, input, out}
    this.pendingPatch = null;
    this.flushTimer = null;
    this.lastSent = 0;
    this.touched = new Map(); // path -> time of the last local edit
    this.build([...SCENE_CONTROLS, ...VIEW_CONTROLS]);
  }

  build(specs) {
    const groups = new Map();
    for (const spec of specs) {
      if (!groups.has(spec.group)) {
        const fs = document.createElement('fieldset');
        fs.className = `group group-${spec.group.toLowerCase()}`;
        const lg = document.createElement('legend');
        lg.textContent = spec.group;
        fs.append(lg);
        groups.set(spec.group, fs);
        this.root.append(fs);
      }
      groups.get(spec.group).append(this.make(spec));
    }
  }

  make(spec) {
    const row = document.createElement('div');
    row.className = `ctl ctl-${spec.kind}`;
    const id = idFor(spec.path);
    const label = document.createElement('label');
    label.htmlFor = id;
    label.textContent = spec.label;
    let input;
    let out = null;
    if (spec.kind === 'select') {
      input = document.createElement('select');
      for (const o of spec.options) {
        const opt = new Option(o.label, String(o.value));
        opt.disabled = !!o.disabled;
        input.append(opt);
      }
    } else {
      input = document.createElement('input');
      input.type = spec.kind === 'check' ? 'checkbox' : 'range';
      if (spec.kind !== 'check') {
        input.min = spec.min;
        input.max = spec.max;
        input.step = spec.step;
        out = document.createElement('output');
        out.htmlFor = id;
        out.id = `${id}-out`;
      }
    }
    input.id = id;
    input.name = spec.path;
    input.dataset.path = spec.path;
    const event = spec.kind === 'check' || spec.kind === 'select' ? 'change' : 'input';
    input.addEventListener(event, () => this.changed(spec));
    if (spec.kind === 'check') row.append(input, label);
    else row.append(label, input);
    if (out) row.append(out);
    this.inputs.set(spec.path, { spec, input, out });
    return row;
  }

  read(spec) {
    const { input } = this.inputs.get(spec.path);
    if (spec.kind === 'check') return input.checked;
    if (spec.kind === 'select') return spec.number ? Number(input.value) : input.value;
    const s = Number(input.value);
    return (spec.kind === 'log' ? logScale : linScale).fromSlider(s);
  }

  write(spec, value) {
    const { input, out } = this.inputs.get(spec.path);
    if (value === undefined) return;
    if (spec.kind === 'check') input.checked = !!value;
    else if (spec.kind === 'select') {
      if (value === null) value = spec.options[0].value; // light.pattern null: none
      if (![...input.options].some((o) => o.value === String(value))) input.append(new Option(String(value), String(value)));
      input.value = String(value);
    } else input.value = (spec.kind === 'log' ? logScale : linScale).toSlider(value);
    if (out) out.value = `${fmt(value)}${spec.unit ? ` ${spec.unit}` : ''}`;
    input.removeAttribute('aria-invalid');
  }

  changed(spec) {
    const value = this.read(spec);
    this.touched.set(spec.path, performance.now());
    const { out } = this.inputs.get(spec.path);
    if (out) out.value = `${fmt(value)}${spec.unit ? ` ${spec.unit}` : ''}`;
    if (spec.target === 'view') return this.sendView({ [spec.path]: value });
    this.queue(patchFor(spec.path, value));
  }

  // Coalesce slider drags into one patch per 100 ms.
  queue(patch) {
    this.pendingPatch = this.pendingPatch ? mergePatch(this.pendingPatch, patch) : patch;
    if (this.flushTimer) return;
    const wait = Math.max(0, 100 - (performance.now() - this.lastSent));
    this.flushTimer = setTimeout(() => this.flush(), wait);
  }

  flush() {
    this.flushTimer = null;
    if (!this.pendingPatch) return;
    const p = this.pendingPatch;
    this.pendingPatch = null;
    this.lastSent = performance.now();
    this.sendScene(p);
  }

  // A scene from the server (hello or a broadcast).
  setScene(scene, { force = false } = {}) {
    const now = performance.now();
    for (const spec of SCENE_CONTROLS) {
      const { input } = this.inputs.get(spec.path);
      const busy = !force && (now - (this.touched.get(spec.path) || -1e9) < 600 || (input.matches(':active') && spec.kind !== 'check'));
      if (busy) continue;
      this.write(spec, getPath(scene, spec.path));
    }
  }

  setView(view) {
    for (const spec of VIEW_CONTROLS) this.write(spec, view[spec.path]);
  }

  setLimits(limits) {
    const grid = this.inputs.get('grid').input;
    for (const opt of grid.options) opt.disabled = limits?.live_max_grid ? Number(opt.value) > limits.live_max_grid : false;
    const fps = this.inputs.get('fps').input;
    if (limits?.max_fps) fps.max = limits.max_fps;
  }

  // Mark the control a server error names ("scene.water.scattering").
  markInvalid(field) {
    const path = (field || '').replace(/^scene\./, '');
    const c = this.inputs.get(path);
    if (!c) return null;
    c.input.setAttribute('aria-invalid', 'true');
    return c.spec.label;
  }

  setEnabled(on) {
    for (const { input } of this.inputs.values()) input.disabled = !on;
  }
}
