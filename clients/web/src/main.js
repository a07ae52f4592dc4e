// hoi viewer: the room's local objects and every performer's live avatar (README "Viewer").
// Served by hoi-serverd at `/`; reads GET /v1/room for the objects (meshes from
// GET /v1/objects/{id}/mesh, placed by room_from_object) and subscribes over WebSocket
// /v1/stream. `window.hoiViewer.stats` exposes what arrived, for tests and for a console;
// `window.hoiViewer.ar` the AR mode's state (src/ar.js: "Enter AR", where the browser offers
// WebXR immersive-ar).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import { PLYLoader } from 'three/examples/jsm/loaders/PLYLoader.js';
import { ArMode } from './ar.js';
import { Avatar } from './avatar.js';
import { StreamClient, num, localNowUs } from './stream.js';
import './style.css';

const kPalette = [0x4f9dff, 0x7ed957, 0xc77dff, 0xffd23f, 0x3fd0c9, 0xff7eb6];
const kWindowUs = 1e6;  // rate and latency are averaged over the last second

const stats = {
  connected: false,
  connects: 0,       // WebSocket opens
  welcomes: 0,
  closes: 0,
  poses: 0,          // AvatarPoses drawn, all performers
  infos: 0,
  errors: [],        // Error messages from the daemon (and decode failures)
  room: null,        // GET /v1/room
  meshes: {},        // object id -> 'loading' | 'loaded' | 'failed: ...' | 'none'
  performers: {},    // name -> { pair, object, poses, sequence, rate_hz, latency_ms, daemon_ms, contacts, root, active }
  frames: 0,         // rendered frames
  render_hz: 0,      // rendered frames per second (a software-rendered page draws slowly, and
                     // its messages wait behind each frame: part of the end-to-end latency)
  webgl: true,
  // Round trip of the best heartbeat, ms: the clock offset behind latency_ms is known to
  // within half of it.
  clock_rtt_ms: null,
};
window.hoiViewer = { stats };

const app = document.getElementById('app');
const statusEl = document.getElementById('status');
const tableBody = document.querySelector('#performers tbody');

// --- scene ---------------------------------------------------------------------------------
let renderer;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true });
} catch (e) {
  stats.webgl = false;
  statusEl.textContent = `WebGL is not available in this browser: ${e.message}`;
  statusEl.className = 'down';
  throw e;
}
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.setSize(window.innerWidth, window.innerHeight);
renderer.xr.enabled = true;
app.appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1d2126);
const camera = new THREE.PerspectiveCamera(50, window.innerWidth / window.innerHeight, 0.01, 200);
camera.position.set(2.2, 1.7, 2.6);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 0.6, 0);
controls.enableDamping = true;
controls.update();

scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x30302a, 1.1));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(3, 6, 4);
scene.add(sun);
// Floor at y = 0, 1 m cells over 10 m, with 10 cm lines on the middle 2 m.
const grid = new THREE.GridHelper(10, 10, 0x8a9099, 0x4a5058);
scene.add(grid);
const fine = new THREE.GridHelper(2, 20, 0x3a4048, 0x3a4048);
fine.position.y = -0.001;
scene.add(fine);
const axes = new THREE.AxesHelper(0.25);
scene.add(axes);

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

// --- the room's objects ---------------------------------------------------------------------
const objectsGroup = new THREE.Group();
scene.add(objectsGroup);
const objectMaterial = new THREE.MeshStandardMaterial({ color: 0xb8a58c, roughness: 0.8, metalness: 0.0 });
// Object id -> { group (placed in the room), frontInObject: the middle of the front (+Z) edge of
// its mesh bounds, on the floor, in the object's frame: what the AR user taps }.
const objectInfo = new Map();

function meshFromResponse(format, response) {
  if (format === 'obj') {
    return response.text().then((text) => {
      const g = new OBJLoader().parse(text);
      g.traverse((c) => { if (c.isMesh) { c.material = objectMaterial; c.geometry.computeVertexNormals(); } });
      return g;
    });
  }
  if (format === 'stl' || format === 'ply') {
    return response.arrayBuffer().then((buf) => {
      const geom = format === 'stl' ? new STLLoader().parse(buf) : new PLYLoader().parse(buf);
      geom.computeVertexNormals();
      return new THREE.Mesh(geom, objectMaterial);
    });
  }
  return Promise.reject(new Error(`mesh format '${format}' is not one this viewer reads (obj, stl, ply)`));
}

async function loadRoom() {
  const res = await fetch('/v1/room', { cache: 'no-store' });
  if (!res.ok) throw new Error(`GET /v1/room: ${res.status}`);
  const room = await res.json();
  stats.room = room;
  for (const c of [...objectsGroup.children]) objectsGroup.remove(c);
  objectInfo.clear();
  await Promise.all(room.objects.map(async (o) => {
    if (!o.mesh_url) {
      stats.meshes[o.id] = 'none';
      return;
    }
    stats.meshes[o.id] = 'loading';
    try {
      const r = await fetch(o.mesh_url);
      if (!r.ok) throw new Error(`${o.mesh_url}: ${r.status}`);
      const mesh = await meshFromResponse(o.mesh_format, r);
      const bounds = new THREE.Box3().setFromObject(mesh);
      const frontInObject = new THREE.Vector3((bounds.min.x + bounds.max.x) / 2, 0, bounds.max.z);
      const placed = new THREE.Group();
      placed.name = `object:${o.id}`;
      placed.add(mesh);
      placed.position.fromArray(o.room_from_object.position);
      placed.rotation.y = THREE.MathUtils.degToRad(o.room_from_object.yaw_deg);
      objectsGroup.add(placed);
      objectInfo.set(o.id, { group: placed, frontInObject });
      stats.meshes[o.id] = 'loaded';
    } catch (e) {
      stats.meshes[o.id] = `failed: ${e.message}`;
      console.warn(`object ${o.id}: ${e.message}`);
    }
  }));
  ar.roomLoaded();
}

// --- AR (src/ar.js) -------------------------------------------------------------------------
const ar = new ArMode({
  renderer,
  scene,
  hideInAr: [grid, fine, axes],
  objectsRoot: objectsGroup,
  room: () => stats.room,
  object: (id) => objectInfo.get(id) ?? null,
  reloadRoom: () => loadRoom(),
  visibleAvatars: () => [...avatars.values()].filter((e) => e.avatar.group.visible).length,
});
window.hoiViewer.ar = ar.stats;

// --- performers -----------------------------------------------------------------------------
const avatars = new Map();  // name -> { avatar, info, times: [localUs], latencies: [ms], daemon: [ms] }

// A performer keeps its colour across reconnects: picked by its name.
function colorOf(name) {
  let h = 0;
  for (let i = 0; i < name.length; ++i) h = (h * 31 + name.charCodeAt(i)) >>> 0;
  return new THREE.Color(kPalette[h % kPalette.length]);
}

function performerStats(name) {
  if (!stats.performers[name]) {
    stats.performers[name] = {
      pair: '', object: '', poses: 0, sequence: 0, rate_hz: 0, latency_ms: null, daemon_ms: null,
      contacts: [], root: null, active: true, solved: true,
    };
  }
  return stats.performers[name];
}

function onInfo(info) {
  stats.infos += 1;
  const name = info.performer;
  const s = performerStats(name);
  s.pair = info.pair_id;
  s.object = info.object_id;
  s.active = info.active;
  let entry = avatars.get(name);
  if (!info.active) {
    if (entry) {
      scene.remove(entry.avatar.group);
      entry.avatar.dispose();
      avatars.delete(name);
    }
    return;
  }
  if (entry) {
    entry.avatar.setSkeleton(info);  // a resumed rig: the skeleton may be the same or new
    entry.info = info;
    entry.times.length = 0;
    entry.latencies.length = 0;
    entry.daemon.length = 0;
  } else {
    entry = { avatar: new Avatar(info, colorOf(name)), info, times: [], latencies: [], daemon: [] };
    avatars.set(name, entry);
    scene.add(entry.avatar.group);
  }
}

function onPose(pose, localUs) {
  const entry = avatars.get(pose.performer);
  if (!entry) return;  // a pose always follows its PerformerInfo; ignore strays
  if (!entry.avatar.update(pose)) return;
  // A frame that posed its source object (a lifted glass) moves the target object with it.
  const op = pose.target_object_pose;
  if (op && op.position_m?.length === 3 && op.rotation?.length === 4) {
    const placed = objectsGroup.getObjectByName(`object:${entry.info.object_id}`);
    if (placed) {
      placed.position.fromArray(op.position_m);
      placed.quaternion.set(op.rotation[0], op.rotation[1], op.rotation[2], op.rotation[3]);
    }
    stats.objectPoses = (stats.objectPoses ?? 0) + 1;
  }
  stats.poses += 1;
  const s = performerStats(pose.performer);
  s.poses += 1;
  s.sequence = num(pose.source_sequence);
  s.contacts = Avatar.contactNames(pose.contact_roles >>> 0);
  s.root = entry.avatar.root();
  s.solved = pose.solved;
  // End to end: capture stamp (the rig's clock, the daemon's steady clock on one host) to
  // arrival here, read on the daemon's clock through the measured offset. Daemon: receive
  // to send, both on its clock (AvatarPose.server_*_time_us).
  const serverNow = client.serverUs(localUs);
  stats.clock_rtt_ms = Number.isFinite(client.bestRttUs) ? client.bestRttUs / 1000 : null;
  const latencyMs = serverNow === null ? null : (serverNow - num(pose.capture_time_us)) / 1000;
  const daemonMs = (num(pose.server_send_time_us) - num(pose.server_receive_time_us)) / 1000;
  entry.times.push(localUs);
  entry.latencies.push(latencyMs);
  entry.daemon.push(daemonMs);
  while (entry.times.length > 0 && entry.times[0] < localUs - kWindowUs) {
    entry.times.shift();
    entry.latencies.shift();
    entry.daemon.shift();
  }
  const n = entry.times.length;
  s.rate_hz = n > 1 ? ((n - 1) * 1e6) / (entry.times[n - 1] - entry.times[0]) : 0;
  const valid = entry.latencies.filter((x) => x !== null);
  s.latency_ms = valid.length ? valid.reduce((a, b) => a + b, 0) / valid.length : null;
  s.daemon_ms = entry.daemon.reduce((a, b) => a + b, 0) / n;
}

function clearPerformers() {
  for (const entry of avatars.values()) {
    scene.remove(entry.avatar.group);
    entry.avatar.dispose();
  }
  avatars.clear();
  for (const s of Object.values(stats.performers)) s.active = false;
}

// --- connection -----------------------------------------------------------------------------
const wsUrl = `${location.protocol === 'https:' ? 'wss:' : 'ws:'}//${location.host}/v1/stream`;
let roomName = '';
const client = new StreamClient(wsUrl, {
  onOpen: () => { stats.connects += 1; },
  onWelcome: (w) => {
    stats.welcomes += 1;
    stats.connected = true;
    roomName = w.room;
    // After a reconnect the daemon may serve another room.yaml: read the room again.
    if (stats.welcomes > 1 || !stats.room) loadRoom().catch((e) => console.warn(`room: ${e.message}`));
  },
  onInfo,
  onPose,
  onError: (e) => {
    stats.errors.push(`${e.code}: ${e.message}`);
    console.warn(`daemon: ${e.code}: ${e.message}`);
  },
  onClose: (reason) => {
    if (stats.connected) stats.closes += 1;
    stats.connected = false;
    clearPerformers();
    console.info(`stream closed (${reason}); reconnecting`);
  },
});

// --- overlay --------------------------------------------------------------------------------
const fmt = (x, digits = 1) => (x === null || x === undefined || !Number.isFinite(x) ? '–' : x.toFixed(digits));

function drawOverlay() {
  if (stats.connected) {
    statusEl.textContent = `room ${roomName} · ${wsUrl} · ${avatars.size} performer(s) · ${stats.poses} poses · ` +
      `drawing at ${fmt(stats.render_hz, 0)} fps`;
    statusEl.className = '';
  } else {
    statusEl.textContent = `disconnected from ${wsUrl}; reconnecting…`;
    statusEl.className = 'down';
  }
  const rows = [];
  for (const [name, entry] of avatars) {
    const s = stats.performers[name];
    const swatch = `<span class="swatch" style="background:#${entry.avatar.color.getHexString()}"></span>`;
    rows.push(
      `<tr><td>${swatch}${escapeHtml(name)}</td><td>${escapeHtml(s.pair)} → ${escapeHtml(s.object)}</td>` +
        `<td>${fmt(s.rate_hz)} Hz</td>` +
        `<td>${fmt(s.latency_ms, 1)} ms${stats.clock_rtt_ms === null ? '' : ` ±${fmt(stats.clock_rtt_ms / 2, 1)}`}</td>` +
        `<td>${fmt(s.daemon_ms, 2)} ms</td>` +
        `<td class="contacts">${s.contacts.length ? escapeHtml(s.contacts.join(', ')) : '–'}` +
        `${s.solved ? '' : ' (solve failed: last good pose)'}</td></tr>`,
    );
  }
  tableBody.innerHTML = rows.join('');
}

function escapeHtml(text) {
  return String(text).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

let lastOverlayUs = 0;
let framesAtOverlay = 0;
// The renderer's loop: the window's animation frames, or the XR session's while in AR.
function frame(time, xrFrame) {
  if (xrFrame) {
    ar.update(xrFrame, renderer.xr.getCamera());
  } else {
    controls.update();
  }
  renderer.render(scene, camera);
  stats.frames += 1;
  const now = localNowUs();
  if (now - lastOverlayUs > 250e3) {
    if (lastOverlayUs > 0) stats.render_hz = ((stats.frames - framesAtOverlay) * 1e6) / (now - lastOverlayUs);
    lastOverlayUs = now;
    framesAtOverlay = stats.frames;
    drawOverlay();
  }
}

loadRoom()
  .catch((e) => console.warn(`room: ${e.message}`))
  .finally(() => client.start());
ar.probe();
renderer.setAnimationLoop(frame);
