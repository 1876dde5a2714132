// stats.js: the feedback panel: frames/s drawn here, click-to-frame latency,
// the server's own figures, the plan of the frame on screen and its passes
// as a small live bar chart.

import { fmt } from './protocol.js';

export class FpsMeter {
  constructor(windowMs = 2000) {
    this.windowMs = windowMs;
    this.times = [];
  }
  tick(now = performance.now()) {
    this.times.push(now);
    while (this.times.length && now - this.times[0] > this.windowMs) this.times.shift();
  }
  value(now = performance.now()) {
    while (this.times.length && now - this.times[0] > this.windowMs) this.times.shift();
    if (this.times.length < 2) return this.times.length ? 1000 / this.windowMs : 0;
    return ((this.times.length - 1) * 1000) / Math.max(1, now - this.times[0]);
  }
}

// Horizontal bars, one per pass, widths relative to a slowly decaying
// maximum so the chart does not jump about from frame to frame.
export class PassChart {
  constructor(root) {
    this.root = root;
    this.rows = new Map();
    this.scale = 1;
  }
  update(passes) {
    if (!Array.isArray(passes)) return;
    const total = passes.reduce((s, p) => s + (p.ms || 0), 0);
    const peak = Math.max(...passes.map((p) => p.ms || 0), 0.001);
    this.scale = Math.max(peak, this.scale * 0.97);
    const seen = new Set();
    for (const p of passes) {
      seen.add(p.name);
      let r = this.rows.get(p.name);
      if (!r) {
        r = document.createElement('li');
        r.className = 'pass';
        r.innerHTML = '<span class="pass-name"></span><span class="pass-bar"><span class="pass-fill"></span></span><span class="pass-ms"></span>';
        r.querySelector('.pass-name').textContent = p.name;
        this.rows.set(p.name, r);
      }
      this.root.append(r); // keeps the server's order
      r.querySelector('.pass-fill').style.width = `${Math.min(100, (100 * p.ms) / this.scale)}%`;
      r.querySelector('.pass-ms').textContent = `${fmt(p.ms, 2)} ms`;
      r.title = `${p.name}: ${fmt(p.ms, 3)} ms of ${fmt(total, 3)} ms`;
    }
    for (const [name, r] of this.rows) {
      if (!seen.has(name)) {
        r.remove();
        this.rows.delete(name);
      }
    }
    this.root.dataset.total = total.toFixed(3);
  }
}

// A one-line, human description of the plan: method, grid, the effects it
// really applies (a switch that changes nothing is off in the plan) and the
// passes with their variants.
export function describePlan(plan) {
  if (!plan) return { head: '–', effects: [], passes: '' };
  const e = plan.effects || {};
  const effects = [
    ['fresnel', e.fresnel],
    ['scattering', e.scattering],
    ['absorption', e.absorption],
    ['light pattern', e.light_pattern],
    [`reflections ×${e.reflection_order ?? 0}`, (e.reflection_order ?? 0) > 0],
  ];
  const head = `${plan.method} · ${plan.grid}² · ${plan.flat ? 'flat (at rest)' : `${plan.live_impulses ?? 0} live impulses, ${plan.wave_sources ?? 0} sources`}`;
  const passes = (plan.passes || []).map((p) => (p.variant ? `${p.name}(${p.variant})` : p.name)).join(' → ');
  return { head, effects, passes };
}
