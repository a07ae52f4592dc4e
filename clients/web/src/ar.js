// "Enter AR": the viewer in a headset's (or phone's) passthrough, WebXR `immersive-ar` with
// hit-test (README "AR in a headset's browser"). The user places the local object where the
// real one stands and the daemon stores it (admin RPC SetObjectPlacement); the avatars, which
// the daemon poses in the room frame, then sit on the real chair.
//
// Frames. The session's `local-floor` reference space *is* the room frame: +Y up, the floor at
// y = 0, metres — the room frame's own convention (DESIGN.md "Conventions"), so XR poses and
// room coordinates need no transform, and the placement measured here is the object's
// room_from_object. A new session (or a headset recentred) may put the floor origin somewhere
// else: place the object again and the avatars follow it.
//
// Gestures, so that a headset without DOM overlay works with its controller alone:
//   1st select: the object's front centre goes where the reticle (the hit-test on the floor)
//               is — the front centre is the middle of the front edge of the object's mesh
//               bounds at floor level, in the object's frame (its +Z is its front);
//   then:       a handle runs from there to the reticle: the object turns so its front faces
//               the handle (the ghost follows);
//   2nd select: sends the placement to the daemon; a later select starts over.
// With DOM overlay (phones) the panel's buttons do the same.
//
// The admin token: asked for once in the panel (kept in localStorage), or given in the URL's
// fragment (`#token=...`, which never reaches a server or its logs; the page moves it to
// localStorage and drops it from the address bar). Never in a query string.
import * as THREE from 'three';

const kTokenKey = 'hoi.adminToken';
const kMinHandleM = 0.05;  // a shorter handle does not say a direction: face the viewer

/** The admin token from the URL fragment (moved to localStorage) or localStorage. */
function adminToken() {
  const m = /(?:^#|&)token=([^&]+)/.exec(location.hash);
  if (m) {
    localStorage.setItem(kTokenKey, decodeURIComponent(m[1]));
    history.replaceState(null, '', location.pathname + location.search);
  }
  return localStorage.getItem(kTokenKey) ?? '';
}

/** Yaw (degrees, about +Y) that turns the object's front, +Z, along (dx, dz). */
export function yawFacing(dx, dz) {
  return THREE.MathUtils.radToDeg(Math.atan2(dx, dz));
}

/**
 * The object's origin for its front centre `front` (room frame) and yaw, given where the front
 * centre lies in the object's own frame (`frontInObject`): origin = front − R_y(yaw)·frontInObject.
 */
export function originFor(front, yawDeg, frontInObject) {
  const off = frontInObject.clone().setY(0).applyAxisAngle(new THREE.Vector3(0, 1, 0), THREE.MathUtils.degToRad(yawDeg));
  return new THREE.Vector3(front.x - off.x, front.y, front.z - off.z);
}

export class ArMode {
  /**
   * @param {object} o
   * @param {THREE.WebGLRenderer} o.renderer with xr.enabled
   * @param {THREE.Scene} o.scene
   * @param {THREE.Object3D[]} o.hideInAr the grid and axes: passthrough shows the real floor
   * @param {THREE.Object3D} o.objectsRoot the room's objects (ghosts in AR)
   * @param {() => object|null} o.room the last GET /v1/room
   * @param {(id: string) => {group: THREE.Object3D, frontInObject: THREE.Vector3}|null} o.object
   * @param {() => Promise<void>} o.reloadRoom re-reads /v1/room after a placement
   * @param {() => number} o.visibleAvatars avatars drawn this frame
   */
  constructor(o) {
    Object.assign(this, o);
    this.stats = {
      supported: false, active: false, state: 'off', hit: null, hits: 0, selects: 0,
      pending: null, sent: 0, placed: null, error: '', xr_frames: 0, avatars_in_xr: 0,
      object: '',
    };
    this.session = null;
    this.hitSources = new Map();  // 'viewer' | XRInputSource → XRHitTestSource
    this.front = null;            // THREE.Vector3: the placed front centre (room frame)
    this.panel = document.getElementById('ar-panel');
    this.button = document.getElementById('ar-enter');
    this.objectSelect = document.getElementById('ar-object');
    this.tokenInput = document.getElementById('ar-token');
    this.message = document.getElementById('ar-message');
    this.tokenInput.value = adminToken();
    this.tokenInput.addEventListener('change', () => localStorage.setItem(kTokenKey, this.tokenInput.value.trim()));
    this.button.addEventListener('click', () => { this.start().catch((e) => this.fail(`AR: ${e.message}`)); });
    document.getElementById('ar-confirm').addEventListener('click', () => this.onSelect());
    document.getElementById('ar-exit').addEventListener('click', () => this.session?.end());

    // Floor marker of the hit-test, the handle and its knob.
    const ringMaterial = new THREE.MeshBasicMaterial({ color: 0xffffff, side: THREE.DoubleSide });
    this.reticle = new THREE.Mesh(new THREE.RingGeometry(0.06, 0.08, 32).rotateX(-Math.PI / 2), ringMaterial);
    this.reticle.name = 'ar:reticle';
    this.reticle.visible = false;
    this.handle = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
      new THREE.LineBasicMaterial({ color: 0xffd23f }));
    this.handle.name = 'ar:handle';
    this.handle.visible = false;
    this.scene.add(this.reticle, this.handle);
    this.ghostMaterial = new THREE.MeshBasicMaterial({ color: 0x9fd0ff, transparent: true, opacity: 0.25, wireframe: true, depthWrite: false });
    this.tmp = new THREE.Vector3();
  }

  /** Shows the panel's "Enter AR" when the browser offers immersive-ar. */
  async probe() {
    this.panel.hidden = false;
    let ok = false;
    try {
      ok = navigator.xr ? await navigator.xr.isSessionSupported('immersive-ar') : false;
    } catch {
      ok = false;
    }
    this.stats.supported = ok;
    this.button.hidden = !ok;
    if (!ok) {
      this.say(window.isSecureContext
        ? 'this browser offers no immersive-ar session'
        : 'AR needs a secure origin: open the viewer over https:// (README)');
    }
    this.fillObjects();
  }

  /** The object list of the room (after every /v1/room). */
  fillObjects() {
    const room = this.room();
    if (!room) return;
    const previous = this.objectSelect.value;
    const targeted = new Set((room.pairs ?? []).map((p) => p.target_object));
    const ids = room.objects.map((o) => o.id).sort((a, b) => targeted.has(b) - targeted.has(a));
    this.objectSelect.innerHTML = '';
    for (const id of ids) this.objectSelect.add(new Option(id, id));
    if (ids.includes(previous)) this.objectSelect.value = previous;
  }

  say(text, isError = false) {
    this.message.textContent = text;
    this.message.className = isError ? 'error' : '';
  }

  fail(text) {
    this.stats.error = text;
    this.say(text, true);
    console.warn(text);
  }

  async start() {
    const objectId = this.objectSelect.value;
    if (!objectId) throw new Error('the room has no object to place');
    this.stats.object = objectId;
    const session = await navigator.xr.requestSession('immersive-ar', {
      // local-floor: the room frame has its floor at y = 0 (header).
      requiredFeatures: ['hit-test', 'local-floor'],
      optionalFeatures: ['dom-overlay'],
      domOverlay: { root: document.getElementById('ar-overlay') },
    });
    this.session = session;
    this.renderer.xr.setReferenceSpaceType('local-floor');
    await this.renderer.xr.setSession(session);
    this.hitSources.set('viewer', await session.requestHitTestSource({ space: await session.requestReferenceSpace('viewer') }));
    session.addEventListener('inputsourceschange', (e) => this.onInputSources(e));
    this.onInputSources({ added: session.inputSources, removed: [] });
    session.addEventListener('select', () => this.onSelect());
    session.addEventListener('end', () => this.onEnd());
    this.savedBackground = this.scene.background;
    this.scene.background = null;
    for (const o of this.hideInAr) o.visible = false;
    document.getElementById('ar-overlay').hidden = false;
    this.button.hidden = true;
    this.stats.active = true;
    this.setState('aim');
  }

  onInputSources(e) {
    for (const src of e.removed) {
      this.hitSources.get(src)?.cancel();
      this.hitSources.delete(src);
    }
    for (const src of e.added) {
      // A controller's ray (a headset) beats the head's gaze; a screen tap uses the viewer's.
      if (src.targetRayMode !== 'tracked-pointer' || this.hitSources.has(src)) continue;
      this.session.requestHitTestSource({ space: src.targetRaySpace })
        .then((h) => { if (this.session) this.hitSources.set(src, h); })
        .catch((err) => console.warn(`hit-test source: ${err.message}`));
    }
  }

  onEnd() {
    for (const h of this.hitSources.values()) h.cancel?.();
    this.hitSources.clear();
    this.session = null;
    this.scene.background = this.savedBackground;
    for (const o of this.hideInAr) o.visible = true;
    this.reticle.visible = false;
    this.handle.visible = false;
    this.showGhost(false);
    document.getElementById('ar-overlay').hidden = true;
    this.button.hidden = !this.stats.supported;
    this.stats.active = false;
    this.setState('off');
    this.reloadRoom().catch(() => {});  // the real placement again, not a half-turned ghost
  }

  setState(state) {
    this.stats.state = state;
    const text = {
      aim: 'point at the floor below the middle of the object\'s front edge and select',
      turn: 'point where the object faces (its front) and select to send the placement',
      sending: 'sending the placement…',
      placed: 'placed: the avatar now sits on the real object (select to place again)',
      off: '',
    }[state];
    if (text !== undefined && state !== 'error') this.say(text);
  }

  /** The object's scene group and where its front centre is in its frame (or null). */
  target() {
    return this.object(this.stats.object);
  }

  /** After every GET /v1/room: the object list, and in AR the new meshes as ghosts. */
  roomLoaded() {
    this.fillObjects();
    if (this.session) this.showGhost(true);
  }

  /** The room's objects drawn as see-through ghosts (the real ones show through) or solid. */
  showGhost(on) {
    this.objectsRoot.traverse((c) => {
      if (!c.isMesh) return;
      if (on && !c.userData.solidMaterial) {
        c.userData.solidMaterial = c.material;
        c.material = this.ghostMaterial;
      } else if (!on && c.userData.solidMaterial) {
        c.material = c.userData.solidMaterial;
        delete c.userData.solidMaterial;
      }
    });
  }

  /** Where the placement stands now: front centre at this.front, front facing the reticle. */
  pendingPlacement(camera) {
    const t = this.target();
    const frontInObject = t ? t.frontInObject : new THREE.Vector3();
    let dx = 0;
    let dz = 0;
    if (this.stats.hit) {
      dx = this.stats.hit[0] - this.front.x;
      dz = this.stats.hit[2] - this.front.z;
    }
    if (Math.hypot(dx, dz) < kMinHandleM) {
      // No handle yet: face the viewer.
      camera.getWorldPosition(this.tmp);
      dx = this.tmp.x - this.front.x;
      dz = this.tmp.z - this.front.z;
    }
    const yaw = yawFacing(dx, dz);
    const origin = originFor(this.front, yaw, frontInObject);
    return { object_id: this.stats.object, x: origin.x, y: origin.y, z: origin.z, yaw_deg: yaw };
  }

  onSelect() {
    if (!this.session) return;
    this.stats.selects += 1;
    const state = this.stats.state;
    if (state === 'aim' || state === 'placed' || state === 'error') {
      if (!this.stats.hit) {
        this.say('no floor under the reticle yet: look at (or point at) the floor');
        return;
      }
      this.front = new THREE.Vector3().fromArray(this.stats.hit);
      this.showGhost(true);
      this.setState('turn');
    } else if (state === 'turn' && this.stats.pending) {
      this.send(this.stats.pending);
    }
  }

  async send(placement) {
    this.setState('sending');
    const token = this.tokenInput.value.trim() || adminToken();
    if (!token) {
      this.setState('error');
      this.fail('the admin token is needed to place the object: enter it in the panel (or open the page with #token=...)');
      return;
    }
    try {
      const res = await fetch('/twirp/hoi.v1.Admin/SetObjectPlacement', {
        method: 'POST',
        headers: { 'Content-Type': 'application/json', Authorization: `Bearer ${token}` },
        body: JSON.stringify({ placement }),
      });
      const body = await res.json().catch(() => ({}));
      if (!res.ok) throw new Error(`${body.code ?? res.status}: ${body.msg ?? res.statusText}`);
      this.stats.sent += 1;
      this.stats.placed = body;
      this.stats.error = '';
      await this.reloadRoom();  // the object where the daemon now has it
      this.showGhost(true);
      this.setState('placed');
    } catch (e) {
      this.setState('error');
      this.fail(`placement not stored: ${e.message}`);
    }
  }

  /** Per XR frame, before rendering: hit-test, reticle, handle, ghost. */
  update(frame, camera) {
    if (!frame || !this.session) return;
    this.stats.xr_frames += 1;
    const space = this.renderer.xr.getReferenceSpace();
    let pose = null;
    // A controller's hit first (the newest source), then the gaze's.
    for (const [key, source] of [...this.hitSources].reverse()) {
      const results = frame.getHitTestResults(source);
      if (results.length > 0) {
        pose = results[0].getPose(space);
        if (pose && key !== 'viewer') break;
      }
    }
    if (pose) {
      this.stats.hits += 1;
      const p = pose.transform.position;
      this.stats.hit = [p.x, p.y, p.z];
      this.reticle.visible = true;
      this.reticle.position.set(p.x, p.y, p.z);
    } else {
      this.stats.hit = null;
      this.reticle.visible = false;
    }
    if (this.stats.state === 'turn') {
      const placement = this.pendingPlacement(camera);
      this.stats.pending = placement;
      const t = this.target();
      if (t) {
        t.group.position.set(placement.x, placement.y, placement.z);
        t.group.rotation.y = THREE.MathUtils.degToRad(placement.yaw_deg);
      }
      const end = this.stats.hit ? this.reticle.position : this.front;
      this.handle.geometry.setFromPoints([this.front, end]);
      this.handle.visible = true;
    } else {
      this.handle.visible = false;
    }
    this.stats.avatars_in_xr = this.visibleAvatars();
  }
}
