/**
 * The sample's CMU-like skeleton (MotionBuilder-friendly names), in centimetres, Y-up,
 * facing +Z in the rest pose (left = +X). Legs hang straight down and the arms are out
 * sideways (T-pose), like the CMU files. Every joint has 3 rotation channels in CMU's
 * `Zrotation Yrotation Xrotation` order; the root has 6.
 *
 * Proportions (≈ 175 cm tall): hip joints 91 cm above the ground when standing, thigh 42,
 * shin 41, ankle 8 cm above the ground, ball of the foot 13 cm ahead of the ankle.
 */
import type { Feet } from '../gait/types';
import {
  XPOS,
  XROT,
  YPOS,
  YROT,
  ZPOS,
  ZROT,
  type ChannelId,
  type EndSite,
  type Joint,
  type NodeRef,
  type Skeleton,
  type Vec3,
} from '../motion/types';

interface JointSpec {
  readonly name: string;
  readonly parent: string | null;
  readonly offset: Vec3;
  readonly end?: Vec3;
}

export const THIGH = 42;
export const SHIN = 41;
/** Ankle joint height above the ground with the foot flat. */
export const ANKLE_HEIGHT = 8;
/** Hip joint relative to the pelvis (Hips) centre, left side; the right mirrors x. */
export const HIP_OFFSET: Vec3 = [9, -5, 0];
/** Ball of the foot (toe joint) relative to the ankle, rest pose. */
export const TOE_OFFSET: Vec3 = [0, -6, 13];
/** Toe tip (End Site) relative to the toe joint. */
export const TOE_END_OFFSET: Vec3 = [0, -1, 5];
/** Heel point on the sole relative to the ankle (not a joint). */
export const HEEL_POINT: Vec3 = [0, -ANKLE_HEIGHT, -5];
/** Root height standing straight: ankle + shin + thigh − hip offset. */
export const STANDING_ROOT_HEIGHT = ANKLE_HEIGHT + SHIN + THIGH - HIP_OFFSET[1];

const SPECS: readonly JointSpec[] = [
  { name: 'Hips', parent: null, offset: [0, 0, 0] },
  { name: 'LHipJoint', parent: 'Hips', offset: [0, 0, 0] },
  { name: 'LeftUpLeg', parent: 'LHipJoint', offset: HIP_OFFSET },
  { name: 'LeftLeg', parent: 'LeftUpLeg', offset: [0, -THIGH, 0] },
  { name: 'LeftFoot', parent: 'LeftLeg', offset: [0, -SHIN, 0] },
  { name: 'LeftToeBase', parent: 'LeftFoot', offset: TOE_OFFSET, end: TOE_END_OFFSET },
  { name: 'RHipJoint', parent: 'Hips', offset: [0, 0, 0] },
  { name: 'RightUpLeg', parent: 'RHipJoint', offset: [-HIP_OFFSET[0], HIP_OFFSET[1], 0] },
  { name: 'RightLeg', parent: 'RightUpLeg', offset: [0, -THIGH, 0] },
  { name: 'RightFoot', parent: 'RightLeg', offset: [0, -SHIN, 0] },
  { name: 'RightToeBase', parent: 'RightFoot', offset: TOE_OFFSET, end: TOE_END_OFFSET },
  { name: 'LowerBack', parent: 'Hips', offset: [0, 0, 0] },
  { name: 'Spine', parent: 'LowerBack', offset: [0, 11, 0] },
  { name: 'Spine1', parent: 'Spine', offset: [0, 11, 0] },
  { name: 'Neck', parent: 'Spine1', offset: [0, 26, -1] },
  { name: 'Neck1', parent: 'Neck', offset: [0, 5, 1] },
  { name: 'Head', parent: 'Neck1', offset: [0, 6, 1], end: [0, 20, 1] },
  { name: 'LeftShoulder', parent: 'Spine1', offset: [2, 20, -1] },
  { name: 'LeftArm', parent: 'LeftShoulder', offset: [16, 3, 0] },
  { name: 'LeftForeArm', parent: 'LeftArm', offset: [28, 0, 0] },
  { name: 'LeftHand', parent: 'LeftForeArm', offset: [26, 0, 0], end: [16, 0, 0] },
  { name: 'RightShoulder', parent: 'Spine1', offset: [-2, 20, -1] },
  { name: 'RightArm', parent: 'RightShoulder', offset: [-16, 3, 0] },
  { name: 'RightForeArm', parent: 'RightArm', offset: [-28, 0, 0] },
  { name: 'RightHand', parent: 'RightForeArm', offset: [-26, 0, 0], end: [-16, 0, 0] },
];

/** Joint indices of the sample skeleton (file order). */
export const J = {
  hips: 0,
  lHipJoint: 1,
  leftUpLeg: 2,
  leftLeg: 3,
  leftFoot: 4,
  leftToe: 5,
  rHipJoint: 6,
  rightUpLeg: 7,
  rightLeg: 8,
  rightFoot: 9,
  rightToe: 10,
  lowerBack: 11,
  spine: 12,
  spine1: 13,
  neck: 14,
  neck1: 15,
  head: 16,
  leftShoulder: 17,
  leftArm: 18,
  leftForeArm: 19,
  leftHand: 20,
  rightShoulder: 21,
  rightArm: 22,
  rightForeArm: 23,
  rightHand: 24,
} as const;

export const JOINT_COUNT = SPECS.length;

const ROOT_CHANNELS: readonly ChannelId[] = [XPOS, YPOS, ZPOS, ZROT, YROT, XROT];
const JOINT_CHANNELS: readonly ChannelId[] = [ZROT, YROT, XROT];

/**
 * Builds the skeleton. Line numbers are those of the usual BVH layout (one keyword per line,
 * tab-indented): `HIERARCHY`, then per joint `ROOT|JOINT name`, `{`, `OFFSET`, `CHANNELS`.
 */
export function sampleSkeleton(): Skeleton {
  const joints: Joint[] = [];
  const endSites: EndSite[] = [];
  const order: NodeRef[] = [];
  const index = new Map<string, number>();
  const children = SPECS.map((s) => SPECS.filter((c) => c.parent === s.name).map((c) => c.name));
  let line = 2; // line 1 is HIERARCHY
  let col = 0;
  // Depth-first in SPECS order (SPECS is already depth-first), tracking closing braces.
  const visit = (name: string): void => {
    const j = SPECS.findIndex((s) => s.name === name);
    const spec = SPECS[j];
    const channels = spec.parent === null ? ROOT_CHANNELS : JOINT_CHANNELS;
    const parent = spec.parent === null ? -1 : (index.get(spec.parent) as number);
    index.set(spec.name, joints.length);
    order.push({ kind: 'joint', index: joints.length });
    joints.push({
      name: spec.name,
      parent,
      offset: [spec.offset[0], spec.offset[1], spec.offset[2]],
      channels,
      channelStart: col,
      line,
    });
    col += channels.length;
    line += 4; // keyword, {, OFFSET, CHANNELS
    for (const c of children[j]) visit(c);
    if (spec.end) {
      order.push({ kind: 'end', index: endSites.length });
      endSites.push({
        parent: index.get(spec.name) as number,
        offset: [spec.end[0], spec.end[1], spec.end[2]],
        name: `${spec.name}_End`,
        line,
      });
      line += 4; // End Site, {, OFFSET, }
    }
    line += 1; // }
  };
  visit('Hips');
  return { joints, endSites, order, channelCount: col };
}

/** The sample's foot joints (FootJoints per side). */
export function sampleFeet(): Feet {
  return {
    left: { ankle: J.leftFoot, toe: J.leftToe, toeEnd: 0, hip: J.leftUpLeg, knee: J.leftLeg },
    right: { ankle: J.rightFoot, toe: J.rightToe, toeEnd: 1, hip: J.rightUpLeg, knee: J.rightLeg },
  };
}
