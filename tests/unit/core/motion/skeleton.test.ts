import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { poseFromMotion } from '../../../../src/core/motion/pose';
import {
  HIP_HEIGHT_CM,
  classifyName,
  estimateUnits,
  findFeet,
  findMotionRoot,
  nameWords,
  restPositions,
} from '../../../../src/core/motion/skeleton';
import type { Skeleton } from '../../../../src/core/motion/types';
import { makeMotion, makeSkeleton, type JointSpec } from './fixtures';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');
const HAVE_MOCAP = existsSync(MOCAP);
if (!HAVE_MOCAP) console.warn(`skipping skeleton tests on real clips: ${MOCAP} is absent`);

const R3 = ['Zrotation', 'Xrotation', 'Yrotation'];
const R6 = ['Xposition', 'Yposition', 'Zposition', ...R3];

/** A biped with the given names: [pelvis, lHipJoint?, lThigh, lShin, lFoot, lToe, right…, head, lHand, rHand]. */
function biped(n: {
  root: string;
  lHipJoint?: string;
  rHipJoint?: string;
  legs: [string, string, string, string][]; // per side [hip, knee, ankle, toe]
  head: string;
  hands: [string, string];
}): Skeleton {
  const specs: JointSpec[] = [{ name: n.root, parent: -1, offset: [0, 0, 0], channels: R6 }];
  n.legs.forEach((leg, s) => {
    const x = s === 0 ? 1 : -1;
    let parent = 0;
    const hj = s === 0 ? n.lHipJoint : n.rHipJoint;
    if (hj) {
      specs.push({ name: hj, parent: 0, offset: [0, 0, 0], channels: R3 });
      parent = specs.length - 1;
    }
    specs.push({ name: leg[0], parent, offset: [x, -0.5, 0], channels: R3 });
    specs.push({ name: leg[1], parent: specs.length - 1, offset: [0, -4, 0], channels: R3 });
    specs.push({ name: leg[2], parent: specs.length - 1, offset: [0, -4, 0], channels: R3 });
    specs.push({
      name: leg[3],
      parent: specs.length - 1,
      offset: [0, -0.8, 1.5],
      channels: R3,
      endSite: [0, 0, 0.6],
    });
  });
  specs.push({ name: n.head, parent: 0, offset: [0, 6, 0], channels: R3, endSite: [0, 1, 0] });
  specs.push({ name: n.hands[0], parent: 0, offset: [3, 4, 0], channels: R3 });
  specs.push({ name: n.hands[1], parent: 0, offset: [-3, 4, 0], channels: R3 });
  return makeSkeleton(specs);
}

const names = (sk: Skeleton, j: number) => (j >= 0 ? sk.joints[j].name : null);

describe('name parsing', () => {
  it('splits namespaces, camelCase, separators and digits', () => {
    expect(nameWords('mixamorig7:LeftToeBase')).toEqual(['left', 'toe', 'base']);
    expect(nameWords('LHipJoint')).toEqual(['l', 'hip', 'joint']);
    expect(nameWords('Bip01_L_Toe0')).toEqual(['bip', '01', 'l', 'toe', '0']);
    expect(nameWords('lFoot')).toEqual(['l', 'foot']);
  });
  it.each([
    ['LeftFoot', 'left', 'ankle'],
    ['RightAnkle', 'right', 'ankle'],
    ['mixamorig:LeftToeBase', 'left', 'toe'],
    ['Foot_L', 'left', 'ankle'],
    ['Toes_R', 'right', 'toe'],
    ['lShin', 'left', 'knee'],
    ['rThigh', 'right', 'hip'],
    ['UpperLeg_L', 'left', 'hip'],
    ['LowerLeg_R', 'right', 'knee'],
    ['Bip01 L Foot', 'left', 'ankle'],
    ['lhand', 'left', 'hand'],
    ['FOOT.R', 'right', 'ankle'],
    ['footl', 'left', 'ankle'],
  ])('%s → %s %s', (name, side, part) => {
    expect(classifyName(name)).toEqual({ side, part });
  });
  it.each(['LHipJoint', 'lowerback', 'LeftToe_End', 'LeftHandIndex1', 'Hips', 'joint_Root'])(
    '%s is not a leg part',
    (name) => {
      const c = classifyName(name);
      expect(c === null || !['ankle', 'toe', 'knee', 'hip'].includes(c.part)).toBe(true);
    },
  );
});

describe('findFeet on hand-made skeletons', () => {
  it.each([
    {
      style: 'CMU MotionBuilder',
      root: 'Hips',
      lHipJoint: 'LHipJoint',
      rHipJoint: 'RHipJoint',
      legs: [
        ['LeftUpLeg', 'LeftLeg', 'LeftFoot', 'LeftToeBase'],
        ['RightUpLeg', 'RightLeg', 'RightFoot', 'RightToeBase'],
      ],
    },
    {
      style: 'CMU 3dsMax',
      root: 'Hips',
      lHipJoint: 'LHipJoint',
      rHipJoint: 'RHipJoint',
      legs: [
        ['LeftHip', 'LeftKnee', 'LeftAnkle', 'LeftToe'],
        ['RightHip', 'RightKnee', 'RightAnkle', 'RightToe'],
      ],
    },
    {
      style: 'Mixamo',
      root: 'mixamorig7:Hips',
      legs: [
        [
          'mixamorig7:LeftUpLeg',
          'mixamorig7:LeftLeg',
          'mixamorig7:LeftFoot',
          'mixamorig7:LeftToeBase',
        ],
        [
          'mixamorig7:RightUpLeg',
          'mixamorig7:RightLeg',
          'mixamorig7:RightFoot',
          'mixamorig7:RightToeBase',
        ],
      ],
    },
    {
      style: 'Daz',
      root: 'hip',
      legs: [
        ['lThigh', 'lShin', 'lFoot', 'lToe'],
        ['rThigh', 'rShin', 'rFoot', 'rToe'],
      ],
    },
    {
      style: 'Bandai',
      root: 'Hips',
      legs: [
        ['UpperLeg_L', 'LowerLeg_L', 'Foot_L', 'Toes_L'],
        ['UpperLeg_R', 'LowerLeg_R', 'Foot_R', 'Toes_R'],
      ],
    },
  ] as const)('$style', (c) => {
    const sk = biped({
      ...c,
      legs: c.legs.map((l) => [...l]) as [string, string, string, string][],
      head: 'Head',
      hands: ['LeftHand', 'RightHand'],
    });
    const r = findFeet(sk);
    expect(r.reason).toBeNull();
    expect(r.feet).not.toBeNull();
    if (r.feet === null) return;
    for (const [s, side] of (['left', 'right'] as const).entries()) {
      const f = r.feet[side];
      expect([names(sk, f.hip), names(sk, f.knee), names(sk, f.ankle), names(sk, f.toe)]).toEqual(
        c.legs[s],
      );
      expect(sk.endSites[f.toeEnd].parent).toBe(f.toe);
    }
  });

  it('override by joint names; bad override names give a reason', () => {
    const sk = biped({
      root: 'pelvis',
      legs: [
        ['a1', 'a2', 'a3', 'a4'],
        ['b1', 'b2', 'b3', 'b4'],
      ],
      head: 'Head',
      hands: ['x', 'y'],
    });
    expect(findFeet(sk).feet).toBeNull();
    expect(findFeet(sk).reason).toMatch(/^no feet found: no left ankle/);
    const r = findFeet(sk, { left: { ankle: 'a3', toe: 'a4' }, right: { ankle: 'b3', toe: null } });
    expect(r.feet?.left.toe).toBe(sk.joints.findIndex((j) => j.name === 'a4'));
    expect(r.feet?.right.toe).toBe(-1);
    expect(r.feet?.right.toeEnd).toBe(sk.endSites.findIndex((e) => e.name === 'b4_End')); // End Site below the ankle
    expect(names(sk, r.feet?.left.hip ?? -1)).toBe('a1');
    expect(findFeet(sk, { left: { ankle: 'nope' }, right: { ankle: 'b3' } }).reason).toMatch(
      /no joint named "nope"/,
    );
  });
});

describe('estimateUnits', () => {
  it('leg length from the OFFSET chain plus an ankle-height ratio; 90 cm hip height', () => {
    const sk = biped({
      root: 'Hips',
      legs: [
        ['LeftUpLeg', 'LeftLeg', 'LeftFoot', 'LeftToeBase'],
        ['RightUpLeg', 'RightLeg', 'RightFoot', 'RightToeBase'],
      ],
      head: 'Head',
      hands: ['LeftHand', 'RightHand'],
    });
    const feet = findFeet(sk).feet;
    const u = estimateUnits(sk, feet);
    expect(u.source).toBe('legs');
    expect(u.legLength).toBeGreaterThan(8); // thigh 4 + shank 4 + ankle height
    expect(u.legLength).toBeLessThan(9);
    expect(u.cmPerUnit * u.legLength).toBeCloseTo(HIP_HEIGHT_CM, 9);
    const none = estimateUnits(sk, null);
    expect(none.source).toBe('height');
    expect(Number.isFinite(none.cmPerUnit)).toBe(true);
    const rest = restPositions(sk);
    expect(rest[(sk.joints.length - 3) * 3 + 1]).toBe(6); // Head at +6
  });
});

describe('findMotionRoot on a hand-made clip', () => {
  it('skips a static ROOT and returns the travelling child', () => {
    const sk = makeSkeleton([
      { name: 'ground', parent: -1, offset: [0, 0, 0], channels: R6 },
      { name: 'Hips', parent: 0, offset: [0, 9, 0], channels: R6 },
      { name: 'Leg', parent: 1, offset: [0, -4, 0], channels: R3, endSite: [0, -4, 0] },
    ]);
    const rows = Array.from({ length: 10 }, (_, f) => [
      0,
      0,
      0,
      0,
      0,
      0,
      f * 3,
      9,
      0,
      0,
      0,
      0,
      0,
      0,
      0,
    ]);
    const m = makeMotion(sk, rows);
    expect(findMotionRoot(m, poseFromMotion(m))).toBe(1);
    const still = makeMotion(
      sk,
      rows.map((r) => r.map((v, c) => (c === 6 ? 0 : v))),
    );
    expect(findMotionRoot(still, poseFromMotion(still))).toBe(0); // nothing moves
  });
});

describe.skipIf(!HAVE_MOCAP)('skeleton understanding on every shared clip', () => {
  const expected: Record<
    string,
    | {
        root: string;
        left: [string, string, string, string];
        right: [string, string, string, string];
        cm: [number, number];
      }
    | { root: string; feet: null }
  > = {
    'cmu_16_11.bvh': {
      root: 'Hips',
      left: ['LeftUpLeg', 'LeftLeg', 'LeftFoot', 'LeftToeBase'],
      right: ['RightUpLeg', 'RightLeg', 'RightFoot', 'RightToeBase'],
      cm: [5.4, 6.0],
    },
    'cmu_141_16.bvh': {
      root: 'Hips',
      left: ['LeftUpLeg', 'LeftLeg', 'LeftFoot', 'LeftToeBase'],
      right: ['RightUpLeg', 'RightLeg', 'RightFoot', 'RightToeBase'],
      cm: [5.4, 6.0],
    },
    'cmu_01_01.bvh': {
      root: 'Hips',
      left: ['LeftUpLeg', 'LeftLeg', 'LeftFoot', 'LeftToeBase'],
      right: ['RightUpLeg', 'RightLeg', 'RightFoot', 'RightToeBase'],
      cm: [5.4, 6.0],
    },
    'cmu_131_01.bvh': {
      root: 'Hips',
      left: ['LeftHip', 'LeftKnee', 'LeftAnkle', 'LeftToe'],
      right: ['RightHip', 'RightKnee', 'RightAnkle', 'RightToe'],
      cm: [5.4, 6.0],
    },
    'bandai2_walk_normal_001.bvh': {
      root: 'Hips',
      left: ['UpperLeg_L', 'LowerLeg_L', 'Foot_L', 'Toes_L'],
      right: ['UpperLeg_R', 'LowerLeg_R', 'Foot_R', 'Toes_R'],
      cm: [0.9, 1.15],
    },
    'bandai2_walk-turn-left_normal_001.bvh': {
      root: 'Hips',
      left: ['UpperLeg_L', 'LowerLeg_L', 'Foot_L', 'Toes_L'],
      right: ['UpperLeg_R', 'LowerLeg_R', 'Foot_R', 'Toes_R'],
      cm: [0.9, 1.15],
    },
    'bandai2_run_normal_001.bvh': {
      root: 'Hips',
      left: ['UpperLeg_L', 'LowerLeg_L', 'Foot_L', 'Toes_L'],
      right: ['UpperLeg_R', 'LowerLeg_R', 'Foot_R', 'Toes_R'],
      cm: [0.9, 1.15],
    },
    'mixamo_Walk-In-Circle.bvh': {
      root: 'mixamorig7:Hips',
      left: [
        'mixamorig7:LeftUpLeg',
        'mixamorig7:LeftLeg',
        'mixamorig7:LeftFoot',
        'mixamorig7:LeftToeBase',
      ],
      right: [
        'mixamorig7:RightUpLeg',
        'mixamorig7:RightLeg',
        'mixamorig7:RightFoot',
        'mixamorig7:RightToeBase',
      ],
      cm: [0.9, 1.15],
    },
    'mixamo_walking_inplace.bvh': {
      root: 'Hips',
      left: ['LeftUpLeg', 'LeftLeg', 'LeftFoot', 'LeftToeBase'],
      right: ['RightUpLeg', 'RightLeg', 'RightFoot', 'RightToeBase'],
      cm: [0.85, 1.15],
    },
    'truebones_elephant_idle1.bvh': { root: 'Hips', feet: null },
  };

  it.each(Object.keys(expected))('%s', (file) => {
    const { motion } = parseBvh(readFileSync(path.join(MOCAP, file), 'utf8'));
    const sk = motion.skeleton;
    const exp = expected[file];
    expect(names(sk, findMotionRoot(motion, poseFromMotion(motion)))).toBe(exp.root);
    const r = findFeet(sk, undefined, motion);
    if ('feet' in exp) {
      expect(r.feet).toBeNull();
      expect(r.reason).toMatch(/^no feet found: /);
      expect(estimateUnits(sk, null).cmPerUnit).toBeGreaterThan(0);
      return;
    }
    expect(r.reason).toBeNull();
    expect(r.feet).not.toBeNull();
    if (r.feet === null) return;
    for (const side of ['left', 'right'] as const) {
      const f = r.feet[side];
      expect([names(sk, f.hip), names(sk, f.knee), names(sk, f.ankle), names(sk, f.toe)]).toEqual(
        exp[side],
      );
      expect(f.toeEnd).toBeGreaterThanOrEqual(0);
    }
    const u = estimateUnits(sk, r.feet);
    expect(u.cmPerUnit).toBeGreaterThan(exp.cm[0]);
    expect(u.cmPerUnit).toBeLessThan(exp.cm[1]);
  });

  it('Bandai: the BVH ROOT joint_Root is static, the motion root is its child Hips', () => {
    const { motion } = parseBvh(
      readFileSync(path.join(MOCAP, 'bandai2_walk_normal_001.bvh'), 'utf8'),
    );
    expect(motion.skeleton.joints[0].name).toBe('joint_Root');
    expect(findMotionRoot(motion, poseFromMotion(motion))).toBe(1);
  });
});
