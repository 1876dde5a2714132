// connection.js: one WebSocket to /ws?pond=NAME speaking protocol v1, with
// hello on every (re)connect and exponential backoff after a close. Emits
// events; knows nothing about the DOM.
//
//   const c = new PondConnection({pond, token, prefs: {view, fps}});
//   c.on('state', ({state, detail}) => ...)   connecting | live | reconnecting | closed
//   c.on('hello' | 'impulse' | 'scene' | 'error' | 'stats', msg => ...)
//   c.on('frame', buffer => ...)              the raw binary frame message
//   c.send({type: 'impulse', x, y, tag})

import { PROTOCOL_VERSION, backoffMs } from './protocol.js';

export class PondConnection {
  constructor({ pond, token, prefs, url }) {
    this.pond = pond;
    this.token = token;
    this.prefs = { ...prefs }; // {view, fps, size?, encoding?}: re-sent in every hello
    this.url = url || PondConnection.urlFor(pond);
    this.handlers = new Map();
    this.attempt = 0;
    this.state = 'idle';
    this.ws = null;
    this.timer = null;
    this.stopped = false;
    this.connects = 0; // successful hellos, for the page's debug object
  }

  // The token travels in the hello, never in a URL (which proxies and logs
  // keep); a wrong one is then answered with an `unauthorized` error.
  static urlFor(pond) {
    const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
    const q = new URLSearchParams({ pond });
    return `${scheme}://${location.host}/ws?${q}`;
  }

  on(event, fn) {
    if (!this.handlers.has(event)) this.handlers.set(event, []);
    this.handlers.get(event).push(fn);
    return this;
  }

  emit(event, arg) {
    for (const fn of this.handlers.get(event) || []) {
      try {
        fn(arg);
      } catch (e) {
        console.error(`pond: ${event} handler failed`, e);
      }
    }
  }

  setState(state, detail = {}) {
    this.state = state;
    this.emit('state', { state, ...detail });
  }

  open() {
    this.stopped = false;
    clearTimeout(this.timer);
    this.setState(this.attempt === 0 ? 'connecting' : 'reconnecting', { attempt: this.attempt });
    let ws;
    try {
      ws = new WebSocket(this.url);
    } catch (e) {
      this.scheduleReconnect(`cannot open: ${e.message}`);
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      const hello = { type: 'hello', version: PROTOCOL_VERSION, view: this.prefs.view, fps: this.prefs.fps };
      if (this.prefs.size) hello.size = this.prefs.size;
      if (this.prefs.encoding) hello.encoding = this.prefs.encoding;
      if (this.prefs.camera) hello.camera = this.prefs.camera;
      if (this.token) hello.token = this.token;
      ws.send(JSON.stringify(hello));
    };
    ws.onmessage = (ev) => {
      if (ws !== this.ws) return;
      if (typeof ev.data !== 'string') return this.emit('frame', ev.data);
      let msg;
      try {
        msg = JSON.parse(ev.data);
      } catch {
        return this.emit('error', { code: 'bad_json', message: 'server sent text that is not JSON', field: '' });
      }
      if (msg.type === 'hello') {
        this.attempt = 0;
        this.connects++;
        this.setState('live');
      }
      // A wrong or missing token: retrying would only be refused again.
      if (msg.type === 'error' && msg.code === 'unauthorized') this.stopped = true;
      this.emit(msg.type, msg);
    };
    ws.onclose = (ev) => {
      if (ws !== this.ws) return;
      this.ws = null;
      if (this.stopped) return this.setState('closed');
      const why = ev.reason ? `${ev.code} ${ev.reason}` : `code ${ev.code}`;
      this.scheduleReconnect(why);
    };
    ws.onerror = () => {}; // onclose follows and carries the story
  }

  scheduleReconnect(why) {
    const delay = backoffMs(this.attempt);
    this.attempt++;
    this.setState('reconnecting', { attempt: this.attempt, delay, why, at: performance.now() + delay });
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.open(), delay);
  }

  // Skip the wait (the "retry now" button).
  retryNow() {
    if (this.state === 'live' || this.ws) return;
    clearTimeout(this.timer);
    this.open();
  }

  close() {
    this.stopped = true;
    clearTimeout(this.timer);
    if (this.ws) this.ws.close(1000, 'bye');
  }

  get live() {
    return this.state === 'live' && this.ws && this.ws.readyState === WebSocket.OPEN;
  }

  send(msg) {
    if (!this.live) return false;
    if (msg.type === 'view') {
      for (const k of ['view', 'fps', 'size', 'camera']) if (msg[k] !== undefined) this.prefs[k] = msg[k];
    }
    this.ws.send(JSON.stringify(msg));
    return true;
  }
}
