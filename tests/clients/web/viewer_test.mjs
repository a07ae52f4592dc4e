// ctest web.viewer: the browser viewer against the real daemon, in Debian's headless Chromium
// driven by playwright-core (never a downloaded browser).
//
//   node viewer_test.mjs --serverd BIN --preprocess BIN --rig BIN --web-root DIR --web-dir DIR
//                        --artifacts DIR
//
// Builds the test room (scripts/lib/test_room.sh: the template chair, a lower, wider, reclined
// one and their map; every listener on port 0), serves the built viewer from --web-root,
// replays a sit-down with `hoi-rig --loop`, loads the page and checks: the room's mesh loads,
// poses arrive (window.hoiViewer.stats), contacts are reported, latency is measured, the
// avatar moves between two screenshots (pixels compared), and there are no console errors.
// Then the daemon is stopped and started again on the same HTTP port: the page must reconnect
// by itself and draw poses again. Screenshots are kept in --artifacts. Exit 0 pass, 1 fail,
// 77 skip (no Chromium or no node_modules: scripts/setup.sh installs both).
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const kChromium = '/usr/bin/chromium';
const kBudgetMs = 50_000;  // ctest's timeout is 60 s
const started = Date.now();

function args() {
  const out = {};
  const a = process.argv.slice(2);
  for (let i = 0; i < a.length; i += 2) out[a[i].replace(/^--/, '')] = a[i + 1];
  for (const k of ['serverd', 'preprocess', 'rig', 'web-root', 'web-dir', 'artifacts']) {
    if (out[k]) out[k] = path.resolve(out[k]);
    if (!out[k]) {
      console.error(`viewer_test: --${k} is required`);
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
if (!fs.existsSync(path.join(opt['web-dir'], 'node_modules', 'playwright-core'))) {
  skip('clients/web/node_modules is missing (scripts/setup.sh runs npm ci)');
}
if (!fs.existsSync(path.join(opt['web-root'], 'index.html'))) {
  console.error(`FAIL: the viewer is not built in ${opt['web-root']} (cmake --build ... --target hoi-web)`);
  process.exit(1);
}
// playwright-core and pngjs live in clients/web's node_modules.
const require = createRequire(path.join(opt['web-dir'], 'package.json'));
const { chromium } = require('playwright-core');
const { PNG } = require('pngjs');

const tmp = fs.mkdtempSync(path.join(process.env.TMPDIR || os.tmpdir(), 'hoi-web-'));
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
function remainingMs() {
  return Math.max(1000, kBudgetMs - (Date.now() - started));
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

// Starts hoi-serverd and waits (with a deadline) for its ready file; its endpoints.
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

// Pixels whose colour differs by more than `threshold` in any channel.
function changedPixels(a, b, threshold = 24) {
  const A = PNG.sync.read(a);
  const B = PNG.sync.read(b);
  if (A.width !== B.width || A.height !== B.height) throw new Error('screenshots differ in size');
  let n = 0;
  for (let i = 0; i < A.data.length; i += 4) {
    if (Math.abs(A.data[i] - B.data[i]) > threshold || Math.abs(A.data[i + 1] - B.data[i + 1]) > threshold ||
        Math.abs(A.data[i + 2] - B.data[i + 2]) > threshold) ++n;
  }
  return n;
}

// Pixels of the avatar's colours (bluish body, orange contacts) — the avatar is on screen.
function avatarPixels(png) {
  const P = PNG.sync.read(png);
  let n = 0;
  for (let i = 0; i < P.data.length; i += 4) {
    const [r, g, b] = [P.data[i], P.data[i + 1], P.data[i + 2]];
    if ((b > 150 && b > r + 60) || (r > 180 && g < 140 && b < 90)) ++n;
  }
  return n;
}

async function main() {
  // The room: template chairs and their map, every listener on port 0, our viewer build.
  await run('bash', ['-c', `. "${repo}/scripts/lib/test_room.sh" && hoi_test_room "$0" "$1" webtest`, tmp, opt.preprocess]);
  await run(opt.preprocess, ['template', 'sit-motion', '--out', path.join(tmp, 'sit.bvh'), '--seat-height', '0.45']);
  const config = path.join(tmp, 'room.yaml');
  fs.appendFileSync(config, `http:\n  web_root: ${opt['web-root']}\nthreads: {io: 1, workers: 2}\n`);
  let daemon = await startDaemon(config, 'a');
  const http = daemon.endpoints.http;
  const base = `http://${http}`;
  log(`hoi-serverd up: ${JSON.stringify(daemon.endpoints)}`);

  const index = await fetch(`${base}/`);
  check(index.status === 200 && index.headers.get('content-type').startsWith('text/html'), 'GET / serves the viewer (text/html)');
  const room = await (await fetch(`${base}/v1/room`)).json();
  check(room.objects.length === 1 && room.objects[0].mesh_url === '/v1/objects/local_chair/mesh', '/v1/room lists the chair and its mesh URL');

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
      // While the daemon is down on purpose, Chromium reports each refused reconnect.
      if (expectDisconnect && /WebSocket connection to .* failed/.test(m.text())) return;
      consoleErrors.push(m.text());
    });
    page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
    await page.goto(`${base}/`, { timeout: remainingMs() });
    await page.waitForFunction(() => window.hoiViewer?.stats.connected && window.hoiViewer.stats.meshes.local_chair === 'loaded',
      null, { timeout: 15_000 });
    check(true, 'page connected over /v1/stream and loaded the chair mesh');

    const rigArgs = ['--server', daemon.endpoints.ingest_tcp, '--motion', path.join(tmp, 'sit.bvh'),
      '--performer', 'web_person', '--loop', '--duration', '40'];
    let rig = start(opt.rig, rigArgs, path.join(tmp, 'rig.log'));
    await page.waitForFunction(() => (window.hoiViewer.stats.performers.web_person?.poses ?? 0) >= 30, null, { timeout: 15_000 });
    let s = await page.evaluate(() => window.hoiViewer.stats);
    const p = s.performers.web_person;
    log(`poses ${p.poses}, rate ${p.rate_hz.toFixed(1)} Hz, end-to-end ${p.latency_ms?.toFixed(2)} ms, daemon ${p.daemon_ms?.toFixed(2)} ms, pair ${p.pair}`);
    check(p.pair === 'chairs' && p.object === 'local_chair', 'PerformerInfo: pair chairs on local_chair');
    check(p.rate_hz > 5 && p.rate_hz < 200, `pose rate plausible (${p.rate_hz.toFixed(1)} Hz; the rig sends 30)`);
    check(Number.isFinite(p.latency_ms) && p.latency_ms > -5 && p.latency_ms < 1000, `end-to-end latency measured (${p.latency_ms?.toFixed(2)} ms)`);
    check(Number.isFinite(p.daemon_ms) && p.daemon_ms >= 0, 'daemon latency measured');
    // The sit-down puts the pelvis (and feet) in contact at some point of the loop.
    await page.waitForFunction(() => window.hoiViewer.stats.performers.web_person.contacts.length > 0, null, { timeout: 10_000 });
    s = await page.evaluate(() => window.hoiViewer.stats);
    check(true, `contacts reported (${s.performers.web_person.contacts.join(', ')})`);

    // Two screenshots with the avatar moved in between.
    const rootA = s.performers.web_person.root;
    const shotA = await page.screenshot({ path: path.join(opt.artifacts, 'viewer_a.png') });
    await page.waitForFunction((a) => {
      const r = window.hoiViewer.stats.performers.web_person.root;
      return Math.hypot(r[0] - a[0], r[1] - a[1], r[2] - a[2]) > 0.08;
    }, rootA, { timeout: 10_000 });
    // Let a frame render with the new pose.
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const shotB = await page.screenshot({ path: path.join(opt.artifacts, 'viewer_b.png') });
    const moved = changedPixels(shotA, shotB);
    const bodyA = avatarPixels(shotA);
    log(`avatar pixels in A: ${bodyA}; pixels changed A -> B: ${moved}`);
    check(bodyA > 500, 'the avatar is on screen');
    check(moved > 300, `the avatar moved between the screenshots (${moved} pixels changed)`);
    check(consoleErrors.length === 0, `no console errors (${consoleErrors.join(' | ')})`);

    // The daemon restarts on the same HTTP port: the page reconnects by itself.
    await stopChild(rig);
    expectDisconnect = true;
    const code = await stopChild(daemon.proc);
    check(code === 0, 'hoi-serverd exits 0 on SIGTERM with the page connected');
    await page.waitForFunction(() => !window.hoiViewer.stats.connected, null, { timeout: 10_000 });
    check(true, 'the page noticed the daemon going away');
    const posesBefore = await page.evaluate(() => window.hoiViewer.stats.poses);
    fs.writeFileSync(config, fs.readFileSync(config, 'utf8').replace(/http: 127\.0\.0\.1:0/, `http: ${http}`));
    daemon = await startDaemon(config, 'b');
    check(daemon.endpoints.http === http, `the daemon is back on ${http}`);
    await page.waitForFunction(() => window.hoiViewer.stats.connected && window.hoiViewer.stats.welcomes >= 2, null, { timeout: 15_000 });
    expectDisconnect = false;
    check(true, 'the page reconnected');
    rigArgs[1] = daemon.endpoints.ingest_tcp;
    rig = start(opt.rig, rigArgs, path.join(tmp, 'rig.log'));
    await page.waitForFunction((n) => window.hoiViewer.stats.poses >= n + 20, posesBefore, { timeout: 15_000 });
    await page.screenshot({ path: path.join(opt.artifacts, 'viewer_after_restart.png') });
    check(true, 'poses are drawn again after the restart');
    check(consoleErrors.length === 0, `no console errors after the restart (${consoleErrors.join(' | ')})`);
    await stopChild(rig);
  } finally {
    await context.close();
  }
  const code = await stopChild(daemon.proc);
  check(code === 0, 'hoi-serverd exits 0');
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
    fs.copyFileSync(daemonLog, path.join(opt.artifacts, 'daemon.log'));
    console.error(`--- daemon log (tail) ---\n${fs.readFileSync(daemonLog, 'utf8').split('\n').slice(-30).join('\n')}`);
  }
} finally {
  clearTimeout(watchdog);
  for (const c of children) c.kill('SIGKILL');
  fs.rmSync(tmp, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
