/**
 * The skeleton drawn from world positions: joints as instanced spheres, bones as instanced
 * unit cylinders stretched between parent and child. `setPose` runs every frame with no
 * allocation (module-level scratch, matrices written straight into the instance buffers).
 */
import * as THREE from 'three';
import type { Skeleton } from '../../core/motion/types';
import { COLORS } from './colors';

const _from = new THREE.Vector3();
const _to = new THREE.Vector3();
const _dir = new THREE.Vector3();
const _mid = new THREE.Vector3();
const _scale = new THREE.Vector3();
const _quat = new THREE.Quaternion();
const _matrix = new THREE.Matrix4();
const _up = new THREE.Vector3(0, 1, 0);
const _color = new THREE.Color();

export interface SkeletonStyle {
  /** Joint sphere radius and bone radius in clip units. */
  readonly jointRadius: number;
  readonly boneRadius: number;
  /** Ghost: one flat translucent colour for everything. */
  readonly ghost: boolean;
}

/**
 * Node indices: joints are 0..J-1, End Sites J..J+E-1 — the layout of the positions buffer
 * passed to `setPose` ((J+E)×3, i = node*3).
 */
export class SkeletonView {
  readonly group = new THREE.Group();
  private readonly joints: THREE.InstancedMesh;
  private readonly bones: THREE.InstancedMesh;
  /** Bone b runs from node boneFrom[b] to node boneTo[b]. */
  private readonly boneFrom: Int32Array;
  private readonly boneTo: Int32Array;
  private readonly nodeCount: number;
  private readonly jointRadius: number;
  private readonly boneRadius: number;

  constructor(skeleton: Skeleton, footNodes: ReadonlySet<number>, style: SkeletonStyle) {
    const J = skeleton.joints.length;
    const E = skeleton.endSites.length;
    this.nodeCount = J + E;
    this.jointRadius = style.jointRadius;
    this.boneRadius = style.boneRadius;
    const from: number[] = [];
    const to: number[] = [];
    for (let j = 0; j < J; j++) {
      const joint = skeleton.joints[j];
      if (joint.parent < 0) continue;
      const o = joint.offset;
      if (o[0] === 0 && o[1] === 0 && o[2] === 0 && joint.channels.length <= 3) continue;
      from.push(joint.parent);
      to.push(j);
    }
    for (let e = 0; e < E; e++) {
      from.push(skeleton.endSites[e].parent);
      to.push(J + e);
    }
    this.boneFrom = Int32Array.from(from);
    this.boneTo = Int32Array.from(to);

    const ghost = style.ghost;
    const jointMaterial = ghost
      ? new THREE.MeshBasicMaterial({
          color: COLORS.ghost,
          transparent: true,
          opacity: 0.35,
          depthWrite: false,
        })
      : new THREE.MeshLambertMaterial({ color: 0xffffff });
    const boneMaterial = ghost
      ? new THREE.MeshBasicMaterial({
          color: COLORS.ghost,
          transparent: true,
          opacity: 0.35,
          depthWrite: false,
        })
      : new THREE.MeshBasicMaterial({ color: 0xffffff });
    this.joints = new THREE.InstancedMesh(
      new THREE.SphereGeometry(1, 12, 8),
      jointMaterial,
      Math.max(1, this.nodeCount),
    );
    this.bones = new THREE.InstancedMesh(
      new THREE.CylinderGeometry(1, 1, 1, 8, 1, true),
      boneMaterial,
      Math.max(1, this.boneFrom.length),
    );
    this.joints.count = this.nodeCount;
    this.bones.count = this.boneFrom.length;
    this.joints.name = 'joints';
    this.bones.name = 'bones';
    // Bounds change every frame; skip culling rather than recomputing spheres per frame.
    this.joints.frustumCulled = false;
    this.bones.frustumCulled = false;
    this.joints.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
    this.bones.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
    if (!ghost) {
      for (let n = 0; n < this.nodeCount; n++) {
        this.joints.setColorAt(n, _color.setHex(footNodes.has(n) ? COLORS.foot : COLORS.joint));
      }
      for (let b = 0; b < this.boneFrom.length; b++) {
        const foot = footNodes.has(this.boneTo[b]) && footNodes.has(this.boneFrom[b]);
        this.bones.setColorAt(b, _color.setHex(foot ? COLORS.foot : COLORS.bone));
      }
    }
    this.group.add(this.bones, this.joints);
  }

  /** positions: (J+E)×3 world positions, i = node*3 (joints first, then End Sites). */
  setPose(positions: ArrayLike<number>): void {
    const r = this.jointRadius;
    _scale.set(r, r, r);
    for (let n = 0; n < this.nodeCount; n++) {
      _from.set(positions[n * 3], positions[n * 3 + 1], positions[n * 3 + 2]);
      _matrix.compose(_from, _quat.identity(), _scale);
      this.joints.setMatrixAt(n, _matrix);
    }
    const br = this.boneRadius;
    for (let b = 0; b < this.boneFrom.length; b++) {
      const a = this.boneFrom[b] * 3;
      const c = this.boneTo[b] * 3;
      _from.set(positions[a], positions[a + 1], positions[a + 2]);
      _to.set(positions[c], positions[c + 1], positions[c + 2]);
      _dir.subVectors(_to, _from);
      const length = _dir.length();
      if (length > 1e-9) _quat.setFromUnitVectors(_up, _dir.multiplyScalar(1 / length));
      else _quat.identity();
      _mid.addVectors(_from, _to).multiplyScalar(0.5);
      _scale.set(br, Math.max(length, 1e-6), br);
      _matrix.compose(_mid, _quat, _scale);
      this.bones.setMatrixAt(b, _matrix);
    }
    this.joints.instanceMatrix.needsUpdate = true;
    this.bones.instanceMatrix.needsUpdate = true;
  }

  dispose(): void {
    this.joints.geometry.dispose();
    this.bones.geometry.dispose();
    (this.joints.material as THREE.Material).dispose();
    (this.bones.material as THREE.Material).dispose();
    this.joints.dispose();
    this.bones.dispose();
  }
}
