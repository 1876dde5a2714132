// orbit.js: the 3D view's camera from the pointer. While the canvas shows the
// scene view, a press on the water drops a pebble where the camera's ray
// through the pointer meets the water's rest plane z = 0 (pickWater; the
// pebble itself is pointer.js's); a drag that starts off the water, or with
// the secondary button, or with two fingers, orbits the camera about the pond
// (yaw across, pitch up and down) and the wheel zooms (the camera's
// distance); each camera change is sent as a `view` message, at most `hz` a
// second. The server renders the view (render/core/view.cpp); sceneCamera()
// is the same camera (docs/scene-view.md "The camera's matrices"), so that a
// pebble lands under the pointer.

export const CAMERA_LIMITS = { pitch: [2, 90], distance: [0.3, 20], yaw: [-360, 360] };
export const DEFAULT_CAMERA = { yaw: -60, pitch: 35, distance: 1.8, fov: 45, cutaway: false, light_arrow: false };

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

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a) => {
  const l = Math.hypot(a[0], a[1], a[2]);
  return [a[0] / l, a[1] / l, a[2] / l];
};

// The scene view's camera for camera `c` of a pond `scene` ({width, depth} in
// metres; the defaults 1 and 0.3) and an image of width x height pixels, as
// make_view_setup() in render/core/view.cpp makes it: eye, forward, right, up
// (world, metres), tanHalf, aspect, and the matrices of docs/scene-view.md:
// view (world -> camera, looking down -z) and proj (OpenGL's perspective,
// near 0.01 W, far 100 W), both 4 x 4, row-major.
export function sceneCamera(c, scene = {}, width = 512, height = 384) {
  const W = scene.width ?? 1, D = scene.depth ?? 0.3;
  const rad = Math.PI / 180, yaw = c.yaw * rad, pitch = c.pitch * rad;
  const target = [W / 2, W / 2, -Math.min(D, W) / 4];
  const r = c.distance * W;
  const eye = [
    target[0] + r * Math.cos(pitch) * Math.cos(yaw),
    target[1] + r * Math.cos(pitch) * Math.sin(yaw),
    Math.max(target[2] + r * Math.sin(pitch), 0.05 * W), // the deck (0.04 W) + 0.01 W
  ];
  const forward = unit(sub(target, eye));
  const right = [-Math.sin(yaw), Math.cos(yaw), 0];
  const up = unit(cross(right, forward));
  const tanHalf = Math.tan((c.fov * rad) / 2), aspect = width / height;
  const back = forward.map((x) => -x);
  const view = [
    [...right, -dot(right, eye)],
    [...up, -dot(up, eye)],
    [...back, -dot(back, eye)],
    [0, 0, 0, 1],
  ];
  const near = 0.01 * W, far = 100 * W;
  const proj = [
    [1 / (aspect * tanHalf), 0, 0, 0],
    [0, 1 / tanHalf, 0, 0],
    [0, 0, (far + near) / (near - far), (2 * far * near) / (near - far)],
    [0, 0, -1, 0],
  ];
  return { W, D, eye, forward, right, up, tanHalf, aspect, view, proj, cutaway: Boolean(c.cutaway), deck: 0.04 * W };
}

// The ray through the point (u, v) of the image (u from the left, v from the
// top, each in [0, 1]; the pixel centre of column i is u = (i + 0.5) / width).
export function rayThrough(cam, u, v) {
  const x = (2 * u - 1) * cam.tanHalf * cam.aspect, y = (1 - 2 * v) * cam.tanHalf;
  return unit([0, 1, 2].map((k) => cam.forward[k] + x * cam.right[k] + y * cam.up[k]));
}

// Where the ray through (u, v) meets the water's rest plane z = 0, in pond
// units ({x, y} in [0, 1]^2, as an impulse takes them), or null when it
// meets no water there: it points up, it lands outside the pool, or (no
// cut-away) the deck hides that water.
export function pickWater(cam, u, v) {
  const d = rayThrough(cam, u, v);
  if (d[2] >= -1e-9) return null;
  const inside = (p) => p[0] >= 0 && p[0] <= cam.W && p[1] >= 0 && p[1] <= cam.W;
  const at = (z) => {
    const t = (z - cam.eye[2]) / d[2];
    return [cam.eye[0] + t * d[0], cam.eye[1] + t * d[1]];
  };
  const p = at(0);
  if (!inside(p)) return null;
  if (!cam.cutaway && !inside(at(cam.deck))) return null; // through the deck
  return { x: p[0] / cam.W, y: p[1] / cam.W };
}

// The point (u, v) of the image where world point p (metres) is seen; null behind the eye.
export function projectPoint(cam, p) {
  const q = sub(p, cam.eye);
  const z = dot(q, cam.forward);
  if (z <= 0) return null;
  return {
    u: (dot(q, cam.right) / (z * cam.tanHalf * cam.aspect) + 1) / 2,
    v: (1 - dot(q, cam.up) / (z * cam.tanHalf)) / 2,
  };
}

export class OrbitInput {
  // scene: () => the pond's scene ({width, depth}), for the camera's geometry.
  constructor(surface, { send, hz = 30, camera = DEFAULT_CAMERA, scene = () => ({}) }) {
    this.surface = surface;
    this.send = send; // (camera) -> bool
    this.scene = scene;
    this.minIntervalMs = 1000 / hz;
    this.camera = { ...camera };
    this.enabled = false;
    this.drag = null; // {id}: the pointer that orbits
    this.pointers = new Map(); // id -> {x, y}: every pointer down on the view
    this.lastSent = 0;
    this.timer = null;
    this.sentCount = 0;
    surface.addEventListener('pointerdown', (e) => {
      if (!this.enabled) return;
      this.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
      const secondary = e.button !== undefined && e.button !== 0;
      if (secondary || this.pointers.size >= 2 || !this.pick(e)) {
        this.drag = { id: e.pointerId };
        e.preventDefault();
        try {
          surface.setPointerCapture(e.pointerId);
        } catch {}
      }
    });
    surface.addEventListener('pointermove', (e) => {
      const last = this.pointers.get(e.pointerId);
      if (!last) return;
      const dx = e.clientX - last.x, dy = e.clientY - last.y;
      last.x = e.clientX;
      last.y = e.clientY;
      // One pointer orbits by its own motion; two by the motion of their midpoint.
      if (!this.enabled || !this.drag || (this.pointers.size < 2 && this.drag.id !== e.pointerId)) return;
      const share = 1 / this.pointers.size;
      this.update(orbit(this.camera, { dx: dx * share, dy: dy * share }));
    });
    for (const t of ['pointerup', 'pointercancel', 'lostpointercapture'])
      surface.addEventListener(t, (e) => {
        this.pointers.delete(e.pointerId);
        if (this.drag && (this.drag.id === e.pointerId || this.pointers.size === 0)) this.drag = null;
      });
    // The secondary button orbits: no context menu over the 3D view.
    surface.addEventListener('contextmenu', (e) => {
      if (this.enabled) e.preventDefault();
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

  // The camera the server renders the current frame with (the canvas holds that frame).
  geometry() {
    return sceneCamera(this.camera, this.scene() || {}, this.surface.width || 512, this.surface.height || 384);
  }

  // The water under a pointer event, in pond units, or null.
  pick(e) {
    const r = this.surface.getBoundingClientRect();
    return pickWater(this.geometry(), (e.clientX - r.left) / r.width, (e.clientY - r.top) / r.height);
  }

  // Where pond point (x, y) (pond units, on the water's rest plane) is on the
  // page, in client (CSS) pixels.
  toClient(x, y) {
    const cam = this.geometry();
    const q = projectPoint(cam, [x * cam.W, y * cam.W, 0]);
    const r = this.surface.getBoundingClientRect();
    return q && { x: r.left + q.u * r.width, y: r.top + q.v * r.height };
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
