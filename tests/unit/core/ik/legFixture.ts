/**
 * Hand-made skeletons and poses for the IK and metrics tests, plus a plain FK oracle written
 * from the BVH definition (world = parent world · T(lpos) · R(lrot)), independent of the code
 * under test.
 */
import { fromAxisAngle, multiply, normalize, rotateVec3 } from '../../../../src/core/math/quat';
import type { FootJoints } from '../../../../src/core/gait/types';
import type { ChannelId, Joint, Pose, Skeleton, Vec3 } from '../../../../src/core/motion/types';

export interface JointSpec {
  name: string;
  parent: number;
  offset: Vec3;
}

export function makeSkeleton(specs: readonly JointSpec[], endSites: JointSpec[] = []): Skeleton {
  let channelStart = 0;
  const joints: Joint[] = specs.map((s, i) => {
    const channels: ChannelId[] = s.parent < 0 ? [0, 1, 2, 5, 3, 4] : [5, 3, 4];
    const j: Joint = {
      name: s.name,
      parent: s.parent,
      offset: s.offset,
      channels,
      channelStart,
      line: i + 2,
    };
    channelStart += channels.length;
    return j;
  });
  return {
    joints,
    endSites: endSites.map((e, i) => ({
      parent: e.parent,
      offset: e.offset,
      name: e.name,
      line: 100 + i,
    })),
    order: joints.map((_, i) => ({ kind: 'joint' as const, index: i })),
    channelCount: channelStart,
  };
}

/** A pose with every frame at the skeleton's rest (identity rotations, lpos = OFFSET). */
export function restPose(skeleton: Skeleton, frames: number): Pose {
  const J = skeleton.joints.length;
  const lrot = new Float64Array(frames * J * 4); // F×J×4, i = (f*J + j)*4
  const lpos = new Float64Array(frames * J * 3); // F×J×3, i = (f*J + j)*3
  for (let f = 0; f < frames; f++) {
    for (let j = 0; j < J; j++) {
      lrot[(f * J + j) * 4 + 3] = 1;
      const o = skeleton.joints[j].offset;
      lpos.set(o, (f * J + j) * 3);
    }
  }
  return { frameCount: frames, jointCount: J, lrot, lpos };
}

/** Sets joint j's local rotation at frame f to an axis-angle (axis normalised here). */
export function setRot(pose: Pose, f: number, j: number, axis: Vec3, angle: number): void {
  const n = Math.hypot(axis[0], axis[1], axis[2]);
  fromAxisAngle(
    pose.lrot,
    (f * pose.jointCount + j) * 4,
    axis[0] / n,
    axis[1] / n,
    axis[2] / n,
    angle,
  );
}

/** Composes a further local rotation onto joint j at frame f: L = L · R(axis, angle). */
export function rotateLocal(pose: Pose, f: number, j: number, axis: Vec3, angle: number): void {
  const q = new Float64Array(4);
  const n = Math.hypot(axis[0], axis[1], axis[2]);
  fromAxisAngle(q, 0, axis[0] / n, axis[1] / n, axis[2] / n, angle);
  const o = (f * pose.jointCount + j) * 4;
  multiply(pose.lrot, o, pose.lrot, o, q, 0);
  normalize(pose.lrot, o, pose.lrot, o);
}

export function setPos(pose: Pose, f: number, j: number, p: Vec3): void {
  pose.lpos.set(p, (f * pose.jointCount + j) * 3);
}

/** World positions (J×3) and rotations (J×4) of every joint at one frame: the oracle. */
export function fkOracle(
  skeleton: Skeleton,
  pose: Pose,
  f: number,
): { gpos: Float64Array; grot: Float64Array } {
  const J = skeleton.joints.length;
  const gpos = new Float64Array(J * 3); // J×3
  const grot = new Float64Array(J * 4); // J×4
  for (let j = 0; j < J; j++) {
    const p = skeleton.joints[j].parent;
    const lr = (f * J + j) * 4;
    const lp = (f * J + j) * 3;
    if (p < 0) {
      gpos.set(pose.lpos.subarray(lp, lp + 3), j * 3);
      normalize(grot, j * 4, pose.lrot, lr);
    } else {
      rotateVec3(gpos, j * 3, grot, p * 4, pose.lpos, lp);
      for (let c = 0; c < 3; c++) gpos[j * 3 + c] += gpos[p * 3 + c];
      multiply(grot, j * 4, grot, p * 4, pose.lrot, lr);
    }
  }
  return { gpos, grot };
}

export function pos(fk: { gpos: Float64Array }, j: number): Vec3 {
  return [fk.gpos[j * 3], fk.gpos[j * 3 + 1], fk.gpos[j * 3 + 2]];
}

export const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const len = (a: Vec3): number => Math.hypot(a[0], a[1], a[2]);
export const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a: Vec3, b: Vec3): Vec3 => [
  a[1] * b[2] - a[2] * b[1],
  a[2] * b[0] - a[0] * b[2],
  a[0] * b[1] - a[1] * b[0],
];
export const unit = (a: Vec3): Vec3 => {
  const l = len(a);
  return [a[0] / l, a[1] / l, a[2] / l];
};

/**
 * A CMU-like two-legged skeleton: Hips (root) → LHipJoint (zero-length, above the hip) →
 * LeftUpLeg → LeftLeg → LeftLegRoll (zero-length, between knee and ankle) → LeftFoot →
 * LeftToeBase (+ End Site), and the right leg without the extra joints. Units: 1 = 5 cm.
 */
export const BIPED_SPECS: JointSpec[] = [
  { name: 'Hips', parent: -1, offset: [0, 0, 0] }, // 0
  { name: 'LHipJoint', parent: 0, offset: [0, 0, 0] }, // 1
  { name: 'LeftUpLeg', parent: 1, offset: [1.5, -1.8, 0.8] }, // 2 hip
  { name: 'LeftLeg', parent: 2, offset: [0.3, -7, 0] }, // 3 knee
  { name: 'LeftLegRoll', parent: 3, offset: [0, 0, 0] }, // 4 zero-length
  { name: 'LeftFoot', parent: 4, offset: [0.2, -7.1, 0] }, // 5 ankle
  { name: 'LeftToeBase', parent: 5, offset: [0.1, -0.4, 2.3] }, // 6 toe
  { name: 'RHipJoint', parent: 0, offset: [0, 0, 0] }, // 7
  { name: 'RightUpLeg', parent: 7, offset: [-1.5, -1.8, 0.8] }, // 8 hip
  { name: 'RightLeg', parent: 8, offset: [-0.3, -7, 0] }, // 9 knee
  { name: 'RightFoot', parent: 9, offset: [-0.2, -7.1, 0] }, // 10 ankle
  { name: 'RightToeBase', parent: 10, offset: [-0.1, -0.4, 2.3] }, // 11 toe
  { name: 'Spine', parent: 0, offset: [0, 2, 0] }, // 12
];
export const BIPED_END_SITES: JointSpec[] = [
  { name: 'LeftToeBase_End', parent: 6, offset: [0, 0, 1] },
  { name: 'RightToeBase_End', parent: 11, offset: [0, 0, 1] },
  { name: 'Spine_End', parent: 12, offset: [0, 3, 0] },
];
export const LEFT_LEG: FootJoints = { hip: 2, knee: 3, ankle: 5, toe: 6, toeEnd: 0 };
export const RIGHT_LEG: FootJoints = { hip: 8, knee: 9, ankle: 10, toe: 11, toeEnd: 1 };

export function biped(): Skeleton {
  return makeSkeleton(BIPED_SPECS, BIPED_END_SITES);
}
