// ctest web.ar: the viewer's AR mode (clients/web/src/ar.js) against the real daemon, in
// Debian's headless Chromium (playwright-core) with IWER, Meta's WebXR emulation runtime
// (npm `iwer`), as an emulated Quest 3. IWER is loaded into the page by this test only
// (page.addInitScript with its bundled build from node_modules); the production bundle never
// contains it.
//
//   node ar_test.mjs --serverd BIN --preprocess BIN --rig BIN --web-root DIR --web-dir DIR
//                    --artifacts DIR
//
// IWER emulates hit-test through a "synthetic environment module"; the room here is the
// simplest one, its floor: FloorEnvironment below answers every ray that points down with the
// point where it meets y = 0 (IWER's local-floor space is its global space, floor at y = 0).
//
// Checks: "Enter AR" is offered and an immersive-ar session starts with hit-test; the right
// controller, pointed at the floor, puts the reticle where its ray meets the floor; a select
// there places the object's front centre, pointing the controller elsewhere turns it (the
// handle), a second select sends SetObjectPlacement with the token from the URL fragment
// (which must leave the address bar); GET /v1/room and the daemon's store file have the
// placement; the avatar moves onto the placed chair (a seated pose's root over it) and is
// drawn in the XR frame (the avatar's pixels in a screenshot); then the daemon restarts on the
// same HTTP port: the page reconnects inside the same XR session, the placement is still there
// (persisted) and the avatar is drawn again. Exit 0 pass, 1 fail, 77 skip (no Chromium or no
// node_modules: scripts/setup.sh installs both).
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const kChromium = '/usr/bin/chromium';
const kBudgetMs = 80_000;  // ctest's timeout is 90 s
const started = Date.now();

function args() {
  const out = {};
  const a = process.argv.slice(2);
  for (let i = 0; i < a.length; i += 2) out[a[i].replace(/^--/, '')] = a[i + 1];
  for (const k of ['serverd', 'preprocess', 'rig', 'web-root', 'web-dir', 'artifacts']) {
    if (out[k]) out[k] = path.resolve(out[k]);
    if (!out[k]) {
      console.error(`ar_test: --${k} is required`);
      process.exit(2);
    }
  }
  return out;
}
const opt = args();
const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../..');

function skip(why) {
  console.log(`SKIP: ${why}`);
  process.exit(77);
}
if (!fs.existsSync(kChromium)) skip(`${kChromium} is missing (scripts/setup.sh installs Debian's chromium)`);
for (const m of ['playwright-core', 'pngjs', 'iwer']) {
  if (!fs.existsSync(path.join(opt['web-dir'], 'node_modules', m))) {
    skip(`clients/web/node_modules/${m} is missing (scripts/setup.sh runs npm ci)`);
  }
}
if (!fs.existsSync(path.join(opt['web-root'], 'index.html'))) {
  console.error(`FAIL: the viewer is not built in ${opt['web-root']} (cmake --build ... --target hoi-web)`);
  process.exit(1);
}
const require = createRequire(path.join(opt['web-dir'], 'package.json'));
const { chromium } = require('playwright-core');
const { PNG } = require('pngjs');
const kIwer = path.join(opt['web-dir'], 'node_modules', 'iwer', 'build', 'iwer.min.js');

const tmp = fs.mkdtempSync(path.join(process.env.TMPDIR || os.tmpdir(), 'hoi-ar-'));
fs.mkdirSync(opt.artifacts, { recursive: true });
const children = new Set();
let failed = false;

function log(msg) {
  console.log(`[${((Date.now() - started) / 1000).toFixed(1)} s] ${msg}`);
}
function check(ok, what) {
  if (!ok) throw new Error(`check failed: ${what}`);
  log(`ok: ${what}`);
}

function run(cmd, argv) {
  return new Promise((resolve, reject) => {
    const p = spawn(cmd, argv, { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    p.stdout.on('data', (d) => { out += d; });
    p.stderr.on('data', (d) => { out += d; });
    p.on('error', reject);
    p.on('exit', (code) => (code === 0 ? resolve(out) : reject(new Error(`${cmd} ${argv.join(' ')}: exit ${code}\n${out}`))));
  });
}

function start(cmd, argv, logFile) {
  const fd = fs.openSync(logFile, 'a');
  const p = spawn(cmd, argv, { stdio: ['ignore', fd, fd] });
  fs.closeSync(fd);
  p.exited = new Promise((resolve) => p.on('exit', (code, signal) => { children.delete(p); resolve(code ?? 128 + (signal === 'SIGKILL' ? 9 : 15)); }));
  children.add(p);
  return p;
}

async function stopChild(p, timeoutMs = 10_000) {
  if (!children.has(p)) return p.exited;
  p.kill('SIGTERM');
  const t = setTimeout(() => p.kill('SIGKILL'), timeoutMs);
  const code = await p.exited;
  clearTimeout(t);
  return code;
}

async function startDaemon(config, tag) {
  const ready = path.join(tmp, `ready-${tag}`);
  const p = start(opt.serverd, ['--config', config, '--ready-file', ready], path.join(tmp, 'daemon.log'));
  let exited = false;
  p.exited.then(() => { exited = true; });
  const deadline = Date.now() + 15_000;
  while (!fs.existsSync(ready)) {
    if (exited) throw new Error(`hoi-serverd exited before it was ready:\n${fs.readFileSync(path.join(tmp, 'daemon.log'), 'utf8')}`);
    if (Date.now() > deadline) throw new Error('hoi-serverd was not ready within 15 s');
    await new Promise((r) => setTimeout(r, 20));
  }
  const endpoints = {};
  for (const line of fs.readFileSync(ready, 'utf8').trim().split('\n')) {
    const [role, ep] = line.split(' ');
    endpoints[role] = ep;
  }
  return { proc: p, endpoints };
}

// Pixels of the avatar's colours: its body (the performer's blue, shaded: the ghost of the chair
// is a lighter blue, red above 110, and is not counted) and its contacts (orange).
function avatarPixels(png) {
  const P = PNG.sync.read(png);
  let body = 0;
  let contacts = 0;
  for (let i = 0; i < P.data.length; i += 4) {
    const [r, g, b] = [P.data[i], P.data[i + 1], P.data[i + 2]];
    if (b > 150 && b > r + 60 && r < 110) ++body;
    if (r > 180 && g < 140 && b < 90) ++contacts;
  }
  return { body, contacts };
}

// In the page, before the viewer's script: IWER as a Quest 3 over Chromium's own navigator.xr,
// with the floor as its synthetic environment. `window.hoiTest` points the right controller.
function installEmulatedHeadset() {
  const { XRDevice, metaQuest3 } = window.IWER;
  const device = new XRDevice(metaQuest3);
  class FloorEnvironment {
    constructor() {
      this.version = 'hoi-test-floor';
      this.planesVisible = false;
      this.boundingBoxesVisible = false;
      this.meshesVisible = false;
      this.canvas = document.createElement('canvas');
      this.canvas.width = 1;
      this.canvas.height = 1;
      this.planes = new Set();
      this.meshes = new Set();
    }
    render() {}
    loadEnvironment() {}
    loadDefaultEnvironment() {}
    get environmentCanvas() { return this.canvas; }
    get trackedPlanes() { return this.planes; }
    get trackedMeshes() { return this.meshes; }
    deleteAll() {}
    computeDepthBuffer() { return null; }
    // `ray`: column-major 4x4 from a ray at the origin along -Z to the ray (global space).
    computeHitTestResults(ray) {
      const o = [ray[12], ray[13], ray[14]];
      const d = [-ray[8], -ray[9], -ray[10]];
      if (d[1] > -1e-6 || o[1] <= 0) return [];
      const t = -o[1] / d[1];
      const hit = new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, o[0] + t * d[0], 0, o[2] + t * d[2], 1]);
      return [hit];
    }
  }
  device.installRuntime({ forceInstall: true });
  device.installSEM(FloorEnvironment);
  // The right controller at `from`, its ray (-Z) towards `to`.
  function point(from, to) {
    const c = device.controllers.right;
    const d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
    const n = Math.hypot(...d);
    const v = d.map((x) => x / n);
    // The rotation taking u = (0, 0, -1) to v: q = (u × v, 1 + u · v), normalized.
    const q = [v[1], -v[0], 0, 1 - v[2]];
    const qn = Math.hypot(...q);
    c.position.set(...from);
    c.quaternion.set(q[0] / qn, q[1] / qn, q[2] / qn, q[3] / qn);
  }
  window.hoiTest = {
    device,
    point,
    trigger: (v) => device.controllers.right.updateButtonValue('trigger', v),
  };
}

async function main() {
  await run('bash', ['-c', `. "${repo}/scripts/lib/test_room.sh" && hoi_test_room "$0" "$1" artest`, tmp, opt.preprocess]);
  await run(opt.preprocess, ['template', 'sit-motion', '--out', path.join(tmp, 'sit.bvh'), '--seat-height', '0.45']);
  const config = path.join(tmp, 'room.yaml');
  fs.appendFileSync(config, `http:\n  web_root: ${opt['web-root']}\nthreads: {io: 1, workers: 2}\n`);
  let daemon = await startDaemon(config, 'a');
  const http = daemon.endpoints.http;
  const base = `http://${http}`;
  log(`hoi-serverd up: ${JSON.stringify(daemon.endpoints)}`);
  const token = fs.readFileSync(path.join(tmp, 'store', 'admin.token'), 'utf8').trim();
  const roomObject = async () => (await (await fetch(`${base}/v1/room`)).json()).objects[0];
  check((await roomObject()).placement_origin === 'config', '/v1/room: the chair stands where room.yaml puts it');

  const rigArgs = ['--server', daemon.endpoints.ingest_tcp, '--motion', path.join(tmp, 'sit.bvh'),
    '--performer', 'web_person', '--loop', '--duration', '70'];
  let rig = start(opt.rig, rigArgs, path.join(tmp, 'rig.log'));

  const profile = fs.mkdtempSync(path.join(tmp, 'chromium-profile-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: kChromium,
    headless: true,
    viewport: { width: 960, height: 640 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = context.pages()[0] ?? (await context.newPage());
    const consoleErrors = [];
    let expectDisconnect = false;
    page.on('console', (m) => {
      if (m.type() !== 'error') return;
      if (expectDisconnect && /WebSocket connection to .* failed|Failed to load resource/.test(m.text())) return;
      consoleErrors.push(m.text());
    });
    page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
    await page.addInitScript({ path: kIwer });
    await page.addInitScript(installEmulatedHeadset);
    // The admin token in the fragment: never sent to a server, moved to localStorage.
    await page.goto(`${base}/#token=${token}`);
    await page.waitForFunction(() => window.hoiViewer?.stats.connected && window.hoiViewer.stats.meshes.local_chair === 'loaded' &&
      window.hoiViewer.ar.supported, null, { timeout: 15_000 });
    check(true, 'page connected, chair mesh loaded, immersive-ar offered (IWER Quest 3)');
    check(!(await page.evaluate(() => location.href)).includes('token'), 'the token left the address bar');
    check(await page.evaluate(() => localStorage.getItem('hoi.adminToken')) === token, 'the token is kept in localStorage');
    check(await page.isVisible('#ar-enter'), '"Enter AR" is shown');
    await page.waitForFunction(() => (window.hoiViewer.stats.performers.web_person?.poses ?? 0) >= 10, null, { timeout: 15_000 });

    await page.click('#ar-enter');
    await page.waitForFunction(() => window.hoiViewer.ar.active && window.hoiViewer.ar.state === 'aim' &&
      window.hoiViewer.ar.xr_frames > 5, null, { timeout: 10_000 });
    check(true, 'the immersive-ar session started with hit-test (state aim, XR frames rendering)');

    // Tap 1: the chair's front centre on the floor at A.
    const A = [0.6, 0, -1.4];
    await page.evaluate((a) => window.hoiTest.point([0.25, 1.2, -0.3], a), A);
    await page.waitForFunction((a) => {
      const h = window.hoiViewer.ar.hit;
      return h && Math.hypot(h[0] - a[0], h[1] - a[1], h[2] - a[2]) < 0.01;
    }, A, { timeout: 5000 });
    check(true, `the reticle is where the controller's ray meets the floor (${JSON.stringify(await page.evaluate(() => window.hoiViewer.ar.hit))})`);
    const select = async () => {
      const n = await page.evaluate(() => window.hoiViewer.ar.selects);
      await page.evaluate(() => window.hoiTest.trigger(1));
      await page.evaluate(() => new Promise((r) => setTimeout(r, 150)));
      await page.evaluate(() => window.hoiTest.trigger(0));
      await page.waitForFunction((k) => window.hoiViewer.ar.selects > k, n, { timeout: 5000 });
    };
    await select();
    await page.waitForFunction(() => window.hoiViewer.ar.state === 'turn', null, { timeout: 5000 });
    check(true, 'select placed the front centre (state turn)');
    // The handle: point 1 m along +X of A, so the chair's front faces +X (yaw 90°).
    const B = [A[0] + 1, 0, A[2]];
    await page.evaluate((b) => window.hoiTest.point([0.25, 1.2, -0.3], b), B);
    await page.waitForFunction(() => Math.abs((window.hoiViewer.ar.pending?.yaw_deg ?? 0) - 90) < 0.5, null, { timeout: 5000 });
    const pending = await page.evaluate(() => window.hoiViewer.ar.pending);
    check(true, `the handle turned the chair to yaw ${pending.yaw_deg.toFixed(2)}°`);
    await select();
    await page.waitForFunction(() => ['placed', 'error'].includes(window.hoiViewer.ar.state), null, { timeout: 10_000 });
    const ar = await page.evaluate(() => window.hoiViewer.ar);
    check(ar.state === 'placed' && ar.sent === 1, `SetObjectPlacement accepted (${ar.error || JSON.stringify(ar.placed)})`);

    // The round trip: the daemon's room and its store have the placement the page sent.
    const obj = await roomObject();
    const [x, y, z] = obj.room_from_object.position;
    log(`/v1/room: ${JSON.stringify(obj.room_from_object)} (${obj.placement_origin}); sent ${JSON.stringify(ar.placed.placement)}`);
    check(obj.placement_origin === 'store', '/v1/room: the placement is the stored one');
    check(Math.abs(x - ar.placed.placement.x) < 1e-9 && Math.abs(z - ar.placed.placement.z) < 1e-9 &&
      Math.abs(obj.room_from_object.yaw_deg - 90) < 0.5 && Math.abs(y) < 1e-3, '/v1/room: position and yaw as placed');
    // The front centre (the tapped point A) is in front of the origin, along the chair's +Z (now +X).
    check(Math.abs(z - A[2]) < 0.02 && x < A[0] && A[0] - x < 0.6, `the chair's origin lies behind the tapped front centre (x ${x.toFixed(3)} < ${A[0]})`);
    const stored = JSON.parse(fs.readFileSync(path.join(tmp, 'store', 'placements.json'), 'utf8'));
    const entry = stored.placements.find((p) => p.object_id === 'local_chair');
    check(entry && Math.abs(entry.x - x) < 1e-9 && Math.abs(entry.z - z) < 1e-9 && Math.abs(entry.yaw_deg - obj.room_from_object.yaw_deg) < 1e-9,
      'the store file (placements.json) has the placement');

    // The avatar sits on the placed chair: a pose with the seat in contact (pelvis or thighs: the
    // hips' joints), its root over the new place.
    const sitsAt = async (cx, cz) => {
      // Every pose's root and contacts on the way, to say what happened if it never sits there.
      await page.evaluate(() => { window.hoiTest.seen = []; });
      try {
        await page.waitForFunction(([px, pz]) => {
          const p = window.hoiViewer.stats.performers.web_person;
          if (p?.root) window.hoiTest.seen.push([p.root.map((v) => +v.toFixed(2)), p.contacts.join('+')]);
          const seated = ['pelvis', 'left_hip', 'right_hip'].some((r) => p?.contacts.includes(r));
          return seated && Math.hypot(p.root[0] - px, p.root[2] - pz) < 0.5;
        }, [cx, cz], { timeout: 20_000, polling: 50 });
      } catch (e) {
        const seen = await page.evaluate(() => window.hoiTest.seen.filter((_, i) => i % 10 === 0).slice(-40));
        throw new Error(`${e.message}; root and contacts seen: ${JSON.stringify(seen)}`);
      }
    };
    await sitsAt(x, z);
    check(true, 'the avatar sits at the placed chair (seated contacts, root within 0.5 m of its origin)');
    await page.waitForFunction(() => window.hoiViewer.ar.avatars_in_xr >= 1, null, { timeout: 5000 });
    // Look at the chair, then read the XR frame's pixels.
    await page.evaluate(([cx, cz]) => {
      const d = window.hoiTest.device;
      d.position.set(cx - 1.6, 1.4, cz + 0.2);
      const yaw = Math.atan2(-(cx - d.position.x), -(cz - d.position.z));
      d.quaternion.set(0, Math.sin(yaw / 2), 0, Math.cos(yaw / 2));
    }, [x, z]);
    await page.evaluate(() => new Promise((r) => setTimeout(r, 300)));
    const shot = await page.screenshot({ path: path.join(opt.artifacts, 'ar_placed.png') });
    const pixels = avatarPixels(shot);
    log(`avatar pixels in the XR frame: ${JSON.stringify(pixels)}`);
    check(pixels.body > 300 && pixels.contacts > 100, 'the avatar (body and contacts) is drawn in the XR frame');
    check(consoleErrors.length === 0, `no console errors (${consoleErrors.join(' | ')})`);

    // The daemon restarts on the same HTTP port: the page reconnects within the XR session.
    await stopChild(rig);
    expectDisconnect = true;
    check(await stopChild(daemon.proc) === 0, 'hoi-serverd exits 0 on SIGTERM with an AR page connected');
    await page.waitForFunction(() => !window.hoiViewer.stats.connected, null, { timeout: 10_000 });
    const posesBefore = await page.evaluate(() => window.hoiViewer.stats.poses);
    fs.writeFileSync(config, fs.readFileSync(config, 'utf8').replace(/http: 127\.0\.0\.1:0/, `http: ${http}`));
    daemon = await startDaemon(config, 'b');
    check(daemon.endpoints.http === http, `the daemon is back on ${http}`);
    const again = await roomObject();
    check(again.placement_origin === 'store' && again.room_from_object.position[0] === x && again.room_from_object.position[2] === z,
      'after the restart /v1/room has the stored placement');
    await page.waitForFunction(() => window.hoiViewer.stats.connected && window.hoiViewer.stats.welcomes >= 2, null, { timeout: 15_000 });
    expectDisconnect = false;
    const frames = await page.evaluate(() => window.hoiViewer.ar.xr_frames);
    check(await page.evaluate(() => window.hoiViewer.ar.active), 'the page reconnected inside the same XR session');
    rigArgs[1] = daemon.endpoints.ingest_tcp;
    rig = start(opt.rig, rigArgs, path.join(tmp, 'rig.log'));
    await page.waitForFunction((n) => window.hoiViewer.stats.poses >= n + 20, posesBefore, { timeout: 15_000 });
    await sitsAt(x, z);
    check(await page.evaluate((f) => window.hoiViewer.ar.xr_frames > f, frames), 'XR frames go on');
    await page.evaluate(() => new Promise((r) => setTimeout(r, 300)));
    const shot2 = await page.screenshot({ path: path.join(opt.artifacts, 'ar_after_restart.png') });
    const pixels2 = avatarPixels(shot2);
    log(`avatar pixels after the restart: ${JSON.stringify(pixels2)}`);
    check(pixels2.body > 300 && pixels2.contacts > 100, 'the avatar is drawn in the XR frame after the restart, on the stored placement');
    check(consoleErrors.length === 0, `no console errors after the restart (${consoleErrors.join(' | ')})`);
    await stopChild(rig);
  } finally {
    await context.close();
  }
  check(await stopChild(daemon.proc) === 0, 'hoi-serverd exits 0');
}

const watchdog = setTimeout(() => {
  console.error(`FAIL: over the ${kBudgetMs / 1000} s budget`);
  for (const c of children) c.kill('SIGKILL');
  process.exit(1);
}, kBudgetMs + 5000);

try {
  await main();
  console.log(`PASS (${((Date.now() - started) / 1000).toFixed(1)} s); screenshots in ${opt.artifacts}`);
} catch (e) {
  failed = true;
  console.error(`FAIL: ${e.message}`);
  const daemonLog = path.join(tmp, 'daemon.log');
  if (fs.existsSync(daemonLog)) {
    fs.copyFileSync(daemonLog, path.join(opt.artifacts, 'ar_daemon.log'));
    console.error(`--- daemon log (tail) ---\n${fs.readFileSync(daemonLog, 'utf8').split('\n').slice(-30).join('\n')}`);
  }
} finally {
  clearTimeout(watchdog);
  for (const c of children) c.kill('SIGKILL');
  fs.rmSync(tmp, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
