// One performer's avatar: a capsule body (a sphere at every joint, a cylinder along every
// bone) posed directly from AvatarPose.joint_positions_m (room frame, metres, +Y up — the
// same convention as three.js, so no conversion). Joints whose SMPL-22 role is in contact
// (AvatarPose.contact_roles, read through PerformerInfo.role_joints) are drawn larger and in
// the contact colour, as are the bones that end in them.
import * as THREE from 'three';

/** SMPL-22 role names, in the order of the contact bitmask (DESIGN.md "Conventions"). */
export const kSmplRoles = [
  'pelvis', 'left_hip', 'right_hip', 'spine1', 'left_knee', 'right_knee', 'spine2', 'left_ankle',
  'right_ankle', 'spine3', 'left_foot', 'right_foot', 'neck', 'left_collar', 'right_collar', 'head',
  'left_shoulder', 'right_shoulder', 'left_elbow', 'right_elbow', 'left_wrist', 'right_wrist',
];

const kJointRadius = 0.035;
const kBoneRadius = 0.028;
const kContactColor = new THREE.Color(0xff5a1f);
const kUp = new THREE.Vector3(0, 1, 0);

const sphereGeometry = new THREE.SphereGeometry(1, 16, 12);
const cylinderGeometry = new THREE.CylinderGeometry(1, 1, 1, 12, 1);

export class Avatar {
  /**
   * @param {object} info PerformerInfo (skeleton.names, skeleton.parents, role_joints)
   * @param {THREE.Color} color body colour
   */
  constructor(info, color) {
    this.group = new THREE.Group();
    this.group.name = `avatar:${info.performer}`;
    this.color = color;
    this.bodyMaterial = new THREE.MeshStandardMaterial({ color, roughness: 0.6, metalness: 0.05 });
    this.contactMaterial = new THREE.MeshStandardMaterial({
      color: kContactColor, emissive: kContactColor, emissiveIntensity: 0.45, roughness: 0.5,
    });
    this.setSkeleton(info);
    this.group.visible = false;  // until the first pose
  }

  setSkeleton(info) {
    for (const m of [...this.group.children]) this.group.remove(m);
    const names = info.skeleton?.names ?? [];
    this.parents = info.skeleton?.parents ?? [];
    this.names = names;
    this.count = names.length;
    // joint index -> SMPL role index (or -1), and role -> joint.
    this.roleOfJoint = new Array(this.count).fill(-1);
    this.roleJoints = info.role_joints ?? [];
    this.roleJoints.forEach((j, r) => {
      if (j >= 0 && j < this.count) this.roleOfJoint[j] = r;
    });
    this.joints = [];
    this.bones = [];  // { mesh, joint, parent }
    for (let j = 0; j < this.count; ++j) {
      const s = new THREE.Mesh(sphereGeometry, this.bodyMaterial);
      s.scale.setScalar(this.names[j] && /head/i.test(this.names[j]) ? kJointRadius * 2.4 : kJointRadius);
      this.group.add(s);
      this.joints.push(s);
      const p = this.parents[j];
      if (p >= 0 && p < this.count) {
        const c = new THREE.Mesh(cylinderGeometry, this.bodyMaterial);
        this.group.add(c);
        this.bones.push({ mesh: c, joint: j, parent: p });
      }
    }
    this.positions = new Float32Array(3 * this.count);
  }

  /** Contact role names of a bitmask. */
  static contactNames(mask) {
    const out = [];
    for (let r = 0; r < kSmplRoles.length; ++r) if (mask & (1 << r)) out.push(kSmplRoles[r]);
    return out;
  }

  /** Poses the body from a pose's world joint positions; false if the pose does not fit. */
  update(pose) {
    const p = pose.joint_positions_m;
    if (!p || p.length !== 3 * this.count) return false;
    this.positions.set(p);
    const mask = pose.contact_roles >>> 0;
    const inContact = (j) => {
      const r = this.roleOfJoint[j];
      return r >= 0 && (mask & (1 << r)) !== 0;
    };
    for (let j = 0; j < this.count; ++j) {
      const s = this.joints[j];
      s.position.set(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
      const contact = inContact(j);
      s.material = contact ? this.contactMaterial : this.bodyMaterial;
      const base = this.names[j] && /head/i.test(this.names[j]) ? kJointRadius * 2.4 : kJointRadius;
      s.scale.setScalar(contact ? base * 1.6 : base);
    }
    const a = new THREE.Vector3();
    const b = new THREE.Vector3();
    const d = new THREE.Vector3();
    for (const bone of this.bones) {
      a.fromArray(p, 3 * bone.parent);
      b.fromArray(p, 3 * bone.joint);
      d.subVectors(b, a);
      const len = d.length();
      if (len < 1e-4) {
        bone.mesh.visible = false;
        continue;
      }
      bone.mesh.visible = true;
      bone.mesh.position.addVectors(a, b).multiplyScalar(0.5);
      bone.mesh.quaternion.setFromUnitVectors(kUp, d.divideScalar(len));
      bone.mesh.scale.set(kBoneRadius, len, kBoneRadius);
      bone.mesh.material = inContact(bone.joint) ? this.contactMaterial : this.bodyMaterial;
    }
    this.group.visible = true;
    return true;
  }

  /** The root joint's position (x, y, z), for tests and the overlay. */
  root() {
    return [this.positions[0], this.positions[1], this.positions[2]];
  }

  dispose() {
    this.bodyMaterial.dispose();
    this.contactMaterial.dispose();
  }
}
