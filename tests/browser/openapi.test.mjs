// openapi.test.mjs: proto/openapi.yaml checked by a real OpenAPI validator
// (@apidevtools/swagger-parser), then the real server's answers checked
// against it: every status it gives is one the spec lists for that path and
// method, every Content-Type one the spec lists for that status, and every
// JSON body valid against the spec's schema (ajv, draft 2020-12, as
// proto/*.schema.json are written). Run by CTest as `api.openapi`.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import SwaggerParser from '@apidevtools/swagger-parser';
import Ajv2020 from 'ajv/dist/2020.js';
import { PondServer, fetchWithin, freePort, goto, launchBrowser, sleep, within } from './harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const SPEC = path.resolve(here, '../../proto/openapi.yaml');
const TOKEN = 'openapi-test-token';

test('proto/openapi.yaml is a valid OpenAPI 3.1 document, its $refs resolved', async () => {
  const api = await SwaggerParser.validate(SPEC);
  assert.equal(api.openapi, '3.1.0');
  console.log(`valid: ${Object.keys(api.paths).length} paths, ${Object.values(api.paths)
    .flatMap((p) => Object.keys(p).filter((m) => m !== 'parameters')).length} operations`);
});

test('the validator refuses a broken copy (it does check)', async () => {
  // The same file with one response's required description removed: a
  // validator that accepts this checks nothing.
  const dir = mkdtempSync(path.join(os.tmpdir(), 'pond-openapi-'));
  try {
    const text = readFileSync(SPEC, 'utf8');
    const broken = text.replace('"201": {description: The impulse as broadcast, ', '"201": {');
    assert.notEqual(broken, text, 'the line the broken copy changes is gone from the spec');
    copyProto(dir);
    writeFileSync(path.join(dir, 'proto', 'openapi.yaml'), broken);
    await assert.rejects(SwaggerParser.validate(path.join(dir, 'proto', 'openapi.yaml')), /description/);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

// The spec's relative $refs (../proto/...) need their files beside the copy.
function copyProto(dir) {
  const proto = path.resolve(here, '../../proto');
  const out = path.join(dir, 'proto');
  mkdirSync(path.join(out, 'ws'), { recursive: true });
  for (const f of readdirSync(proto)) if (f.endsWith('.json')) copyFileSync(path.join(proto, f), path.join(out, f));
  for (const f of readdirSync(path.join(proto, 'ws')))
    if (f.endsWith('.json')) copyFileSync(path.join(proto, 'ws', f), path.join(out, 'ws', f));
}

// --- the server's answers against the spec

let server;
let api;
const ajv = new Ajv2020({ strict: false, allErrors: true, validateFormats: false });
const seen = [];

before(async () => {
  api = await SwaggerParser.dereference(SPEC);
  server = new PondServer(await freePort(), undefined, ['--token', TOKEN]);
  await server.start();
});

after(async () => {
  await server?.kill('SIGTERM');
  console.log(`checked against the spec:\n  ${seen.join('\n  ')}`);
});

// The spec's path template that names `p` (/api/v1/ponds/{name} for /api/v1/ponds/a).
function operation(method, url) {
  const p = new URL(url, 'http://x').pathname;
  const exact = api.paths[p];
  const templated = Object.keys(api.paths).filter((t) => t.includes('{')).find((t) => {
    const re = new RegExp('^' + t.replace(/\{[^}]+\}/g, t === '/{path}' ? '.+' : '[^/]+') + '$');
    return re.test(p);
  });
  const item = exact || api.paths[templated];
  assert.ok(item, `${p}: no path of the spec names it`);
  const op = item[method.toLowerCase()];
  assert.ok(op, `${method} ${p}: the spec has no such operation`);
  return { op, name: exact ? p : templated };
}

function schemaOf(s) {
  // proto/*.schema.json carry $schema and $id; inside the dereferenced spec
  // they are plain subschemas.
  return JSON.parse(JSON.stringify(s, (k, v) => (k === '$schema' || k === '$id' ? undefined : v)));
}

async function check(method, url, { body, headers = {}, auth = true, want } = {}) {
  const h = { ...headers };
  if (auth) h.Authorization = `Bearer ${TOKEN}`;
  if (body !== undefined) h['Content-Type'] = 'application/json';
  const { res: r, body: bytes } = await fetchWithin(server.origin + url, {
    method,
    headers: h,
    body: body === undefined ? undefined : typeof body === 'string' ? body : JSON.stringify(body),
  });
  const { op, name } = operation(method, url);
  if (want !== undefined) assert.equal(r.status, want, `${method} ${url}: ${r.status}, wanted ${want}: ${bytes.toString().slice(0, 200)}`);
  const res = op.responses[String(r.status)] || op.responses.default;
  assert.ok(res, `${method} ${url}: status ${r.status} is not among the spec's ${Object.keys(op.responses)} for ${method} ${name}`);
  const type = (r.headers.get('content-type') || '').split(';')[0].trim();
  if (res.content) {
    assert.ok(res.content[type], `${method} ${url}: Content-Type ${type} is not among the spec's ${Object.keys(res.content)}`);
    const schema = res.content[type].schema;
    if (type === 'application/json' && schema) {
      const validate = ajv.compile(schemaOf(schema));
      const doc = JSON.parse(bytes.toString('utf8'));
      assert.ok(validate(doc), `${method} ${url}: the body does not match the spec's schema: ${ajv.errorsText(validate.errors)}\n${bytes.toString().slice(0, 300)}`);
    }
  }
  for (const [hn, hd] of Object.entries(res.headers || {}))
    if (hd.required) assert.ok(r.headers.get(hn) !== null, `${method} ${url}: header ${hn} is required by the spec`);
  if (method === 'HEAD') assert.equal(bytes.length, 0, `${method} ${url}: a body`);
  seen.push(`${method} ${url.slice(0, 48)} -> ${r.status} ${type || '(no type)'} (${method} ${name})`);
  return { r, bytes };
}

const pebbles = (n) => Array.from({ length: n }, (_, i) => ({ x: (i * 0.618) % 1, y: (i * 0.383) % 1, t: (i % 50) / 10 }));

test('renders: GET, HEAD and POST, every format the spec names', async () => {
  await check('GET', '/api/v1/render?grid=32', { want: 200 });
  await check('GET', '/api/v1/render?grid=32&format=npy', { want: 200 });
  await check('GET', '/api/v1/render?grid=32&format=png16', { want: 200 });
  const idx = await check('GET', '/api/v1/render?grid=32&format=png-index', { want: 200 });
  assert.match(idx.r.headers.get('x-pond-ramp') || '', /^[A-Za-z0-9+/]{1024}$/, 'png-index: X-Pond-Ramp as the spec says');
  await check('POST', '/api/v1/render', { body: { grid: 32, view: 'height', format: 'png-index' }, want: 200 });
  await check('GET', '/api/v1/render?grid=32&format=png-index&view=scene', { want: 400 });
  await check('HEAD', '/api/v1/render?grid=32', { want: 200 });
  await check('POST', '/api/v1/render', { body: { grid: 32, view: 'height' }, want: 200 });
  await check('POST', '/api/v1/render', { body: { grid: 32, format: 'npy' }, want: 200 });
});

test('refusals: each status and its error body as the spec says', async () => {
  await check('GET', '/api/v1/render?grid=32', { auth: false, want: 401 });
  await check('GET', '/api/v1/render?grid=abc', { want: 400 });
  await check('POST', '/api/v1/render', { body: '{"grid": ', want: 400 });
  await check('POST', '/api/v1/render', { body: { light: { elevation: 100 } }, want: 400 });
  await check('POST', '/api/v1/render', { body: { grid: 2048, time: 5, impulses: pebbles(16384) }, want: 413 });
  await check('GET', '/api/v1/ponds/no-such-pond', { want: 404 });
  await check('GET', '/api/v1/ponds/bad%20name', { want: 400 });
  await check('POST', '/api/v1/ponds/no-such-pond/impulses', { body: { x: 0.5, y: 0.5 }, want: 404 });
});

test('ponds, probes, metrics and the web client', async () => {
  // A live pond: the web client itself, in chromium, joins `default`.
  const browser = await launchBrowser();
  try {
    const page = await browser.context.newPage();
    await goto(page, `${server.origin}/?token=${TOKEN}`);
    await within('the pond to be listed', 15000, async () => {
      for (;;) {
        const { body } = await fetchWithin(`${server.origin}/api/v1/ponds`, { headers: { Authorization: `Bearer ${TOKEN}` } });
        if (JSON.parse(body.toString()).ponds.some((p) => p.name === 'default')) return;
        await sleep(100);
      }
    });
    await check('GET', '/api/v1/ponds', { want: 200 });
    await check('HEAD', '/api/v1/ponds', { want: 200 });
    await check('GET', '/api/v1/ponds/default', { want: 200 });
    await check('POST', '/api/v1/ponds/default/impulses', { body: { x: 0.3, y: 0.6, strength: 0.5 }, want: 201 });
    await check('POST', '/api/v1/ponds/default/impulses', { body: { x: 3, y: 0.6 }, want: 400 });
  } finally {
    await browser.close();
  }
  await check('GET', '/livez', { auth: false, want: 200 });
  await check('HEAD', '/readyz', { auth: false, want: 200 });
  await check('GET', '/readyz', { auth: false, want: 200 });
  await check('GET', '/metrics', { want: 200 });
  await check('HEAD', '/metrics', { want: 200 });
  await check('GET', '/index.html', { auth: false, want: 200 });
  await check('HEAD', '/index.html', { auth: false, want: 200 });
  await check('GET', '/no-such-file.js', { auth: false, want: 404 });
});
