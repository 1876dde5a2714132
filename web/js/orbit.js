// orbit.js: the 3D view's camera from the pointer. While the canvas shows the
// scene view, a drag orbits the camera about the pond (yaw across, pitch up
// and down) and the wheel zooms (the camera's distance); each change is sent
// as a `view` message with the camera, at most `hz` a second. The server
// renders the view (server/pond.cpp), so the camera is all the page keeps.

export const CAMERA_LIMITS = { pitch: [2, 90], distance: [0.3, 20], yaw: [-360, 360] };
export const DEFAULT_CAMERA = { yaw: -60, pitch: 35, distance: 1.8, fov: 45, cutaway: false };

const clamp = (x, [lo, hi]) => Math.min(hi, Math.max(lo, x));

// A drag of (dx, dy) CSS pixels and a wheel of `wheel` units applied to camera `c`.
export function orbit(c, { dx = 0, dy = 0, wheel = 0 } = {}) {
  let yaw = c.yaw - dx * 0.4;
  yaw = ((((yaw + 180) % 360) + 360) % 360) - 180; // stays in [-180, 180)
  return {
    ...c,
    yaw,
    pitch: clamp(c.pitch + dy * 0.3, CAMERA_LIMITS.pitch),
    distance: clamp(c.distance * Math.exp(wheel * 0.001), CAMERA_LIMITS.distance),
  };
}

export class OrbitInput {
  constructor(surface, { send, hz = 30, camera = DEFAULT_CAMERA }) {
    this.surface = surface;
    this.send = send; // (camera) -> bool
    this.minIntervalMs = 1000 / hz;
    this.camera = { ...camera };
    this.enabled = false;
    this.drag = null; // {id, x, y}
    this.lastSent = 0;
    this.timer = null;
    this.sentCount = 0;
    surface.addEventListener('pointerdown', (e) => {
      if (!this.enabled || (e.button !== undefined && e.button !== 0)) return;
      this.drag = { id: e.pointerId, x: e.clientX, y: e.clientY };
    });
    surface.addEventListener('pointermove', (e) => {
      if (!this.enabled || !this.drag || this.drag.id !== e.pointerId) return;
      const dx = e.clientX - this.drag.x, dy = e.clientY - this.drag.y;
      this.drag.x = e.clientX;
      this.drag.y = e.clientY;
      this.update(orbit(this.camera, { dx, dy }));
    });
    for (const t of ['pointerup', 'pointercancel', 'lostpointercapture'])
      surface.addEventListener(t, (e) => {
        if (this.drag && this.drag.id === e.pointerId) this.drag = null;
      });
    surface.addEventListener(
      'wheel',
      (e) => {
        if (!this.enabled) return;
        e.preventDefault();
        const unit = e.deltaMode === 1 ? 33 : e.deltaMode === 2 ? 400 : 1; // lines, pages -> pixels
        this.update(orbit(this.camera, { wheel: e.deltaY * unit }));
      },
      { passive: false },
    );
  }

  setCamera(c) {
    this.camera = { ...this.camera, ...c };
    this.flush();
  }

  update(c) {
    this.camera = c;
    const wait = this.lastSent + this.minIntervalMs - performance.now();
    if (wait <= 0) return this.flush();
    if (!this.timer) this.timer = setTimeout(() => this.flush(), wait);
  }

  flush() {
    clearTimeout(this.timer);
    this.timer = null;
    this.lastSent = performance.now();
    if (this.enabled && this.send({ ...this.camera })) this.sentCount++;
  }
}
