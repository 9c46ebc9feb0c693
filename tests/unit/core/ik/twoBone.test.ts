import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { angleBetween, fromAxisAngle } from '../../../../src/core/math/quat';
import {
  IkError,
  LEG_IK_SLOTS,
  lastAnkle,
  legChainLengths,
  legIkJoints,
  solveLegIK,
  solveLegIKWorld,
  DEFAULT_MAX_STRETCH,
} from '../../../../src/core/ik/twoBone';
import { jointChainPositions } from '../../../../src/core/motion/fk';
import type { Pose, Vec3 } from '../../../../src/core/motion/types';
import {
  LEFT_LEG,
  RIGHT_LEG,
  biped,
  cross,
  dot,
  fkOracle,
  len,
  makeSkeleton,
  pos,
  restPose,
  rotateLocal,
  setPos,
  setRot,
  sub,
  unit,
} from './legFixture';

const skeleton = biped();
const { hip, knee, ankle } = LEFT_LEG;

/** Two frames; frame 1 has a turned, displaced root and a bent left leg. */
function bentPose(): Pose {
  const pose = restPose(skeleton, 2);
  setPos(pose, 1, 0, [3, 16, -2]);
  setRot(pose, 1, 0, [0.2, 1, 0.1], 0.7);
  setRot(pose, 1, 1, [0, 0, 1], 0.1); // LHipJoint tilts the pelvis bone
  setRot(pose, 1, hip, [1, 0.2, 0], -0.5);
  setRot(pose, 1, knee, [1, 0, 0], 0.8);
  setRot(pose, 1, 4, [0, 1, 0], 0.3); // twist on the zero-length LeftLegRoll
  setRot(pose, 1, ankle, [1, 0, 0.3], -0.2);
  return pose;
}

function boneLengths(p: Pose, f: number): number[] {
  const fk = fkOracle(skeleton, p, f);
  return skeleton.joints.map((j, i) =>
    j.parent < 0 ? 0 : len(sub(pos(fk, i), pos(fk, j.parent))),
  );
}

/** Unit normal of the plane through hip, knee, ankle. */
function bendNormal(p: Pose, f: number): Vec3 {
  const fk = fkOracle(skeleton, p, f);
  const h = pos(fk, hip),
    k = pos(fk, knee),
    a = pos(fk, ankle);
  return unit(cross(sub(h, k), sub(a, k)));
}

function legReach(p: Pose, f: number): number {
  const ab = legChainLengths(new Float64Array(2), skeleton, p, f, LEFT_LEG);
  return ab[0] + ab[1];
}

describe('solveLegIK', () => {
  it('brings the ankle to a reachable target to 1e-9 and reports reached', () => {
    const pose = bentPose();
    const before = fkOracle(skeleton, pose, 1);
    const target: Vec3 = [
      pos(before, ankle)[0] + 1.2,
      pos(before, ankle)[1] + 2.5,
      pos(before, ankle)[2] - 0.8,
    ];
    const res = solveLegIK(skeleton, pose, 1, LEFT_LEG, target, null);
    expect(res.reached).toBe(true);
    expect(res.miss).toBe(0);
    const after = fkOracle(skeleton, pose, 1);
    expect(len(sub(pos(after, ankle), target))).toBeLessThan(1e-9);
  });

  it('keeps the knee in its original bend plane for a target in that plane', () => {
    const pose = bentPose();
    const fk = fkOracle(skeleton, pose, 1);
    const h = pos(fk, hip),
      k = pos(fk, knee),
      a = pos(fk, ankle);
    const n = bendNormal(pose, 1);
    // A target in the plane: move the ankle towards the hip and along the thigh direction.
    const toHip = sub(h, a);
    const alongThigh = sub(k, h);
    const target: Vec3 = [
      a[0] + 0.25 * toHip[0] + 0.1 * alongThigh[0],
      a[1] + 0.25 * toHip[1] + 0.1 * alongThigh[1],
      a[2] + 0.25 * toHip[2] + 0.1 * alongThigh[2],
    ];
    expect(Math.abs(dot(sub(target, h), n))).toBeLessThan(1e-12);
    const res = solveLegIK(skeleton, pose, 1, LEFT_LEG, target, null);
    expect(res.reached).toBe(true);
    const after = fkOracle(skeleton, pose, 1);
    const k2 = pos(after, knee);
    expect(Math.abs(dot(sub(k2, h), n))).toBeLessThan(1e-9);
    // Same side of the hip→ankle line as before (the knee did not flip).
    const n2 = bendNormal(pose, 1);
    expect(dot(n, n2)).toBeGreaterThan(1 - 1e-9);
    expect(len(sub(pos(after, ankle), target))).toBeLessThan(1e-9);
  });

  it('turns the bend plane as little as possible for a target out of it', () => {
    const pose = bentPose();
    const fk = fkOracle(skeleton, pose, 1);
    const h = pos(fk, hip),
      a = pos(fk, ankle);
    const n = bendNormal(pose, 1);
    const target: Vec3 = [a[0] + 1.5 * n[0] + 0.5, a[1] + 1 + 1.5 * n[1], a[2] + 1.5 * n[2]];
    solveLegIK(skeleton, pose, 1, LEFT_LEG, target, null);
    const t = unit(sub(target, h));
    const along = dot(n, t);
    const expected = unit([n[0] - along * t[0], n[1] - along * t[1], n[2] - along * t[2]]);
    const n2 = bendNormal(pose, 1);
    expect(dot(n2, expected)).toBeGreaterThan(1 - 1e-9);
    expect(len(sub(pos(fkOracle(skeleton, pose, 1), ankle), target))).toBeLessThan(1e-9);
  });

  it('approaches an out-of-reach target along the hip→target line, without NaN', () => {
    const pose = bentPose();
    const fk = fkOracle(skeleton, pose, 1);
    const h = pos(fk, hip);
    const full = legReach(pose, 1);
    const target: Vec3 = [h[0] + 30, h[1] - 25, h[2] + 4];
    const res = solveLegIK(skeleton, pose, 1, LEFT_LEG, target, null);
    expect(res.reached).toBe(false);
    const a = pos(fkOracle(skeleton, pose, 1), ankle);
    expect(pose.lrot.every(Number.isFinite)).toBe(true);
    const dirA = unit(sub(a, h));
    const dirT = unit(sub(target, h));
    expect(len(cross(dirA, dirT))).toBeLessThan(1e-9);
    expect(dot(dirA, dirT)).toBeGreaterThan(0);
    expect(len(sub(a, h))).toBeCloseTo(DEFAULT_MAX_STRETCH * full, 9);
    expect(res.miss).toBeCloseTo(len(sub(target, a)), 9);
  });

  it('honours maxStretch', () => {
    const pose = bentPose();
    setRot(pose, 1, knee, [1, 0, 0], 1.5); // bent more than maxStretch allows
    const h = pos(fkOracle(skeleton, pose, 1), hip);
    const full = legReach(pose, 1);
    const target: Vec3 = [h[0], h[1] - 0.95 * full, h[2] + 0.1];
    const a0 = pos(fkOracle(skeleton, pose, 1), ankle);
    expect(len(sub(a0, h))).toBeLessThan(0.9 * full);
    const res = solveLegIK(skeleton, pose, 1, LEFT_LEG, target, null, { maxStretch: 0.9 });
    expect(res.reached).toBe(false);
    const a = pos(fkOracle(skeleton, pose, 1), ankle);
    expect(len(sub(a, h))).toBeCloseTo(0.9 * full, 9);
    expect(res.miss).toBeCloseTo(len(target.map((v, i) => v - h[i]) as Vec3) - 0.9 * full, 9);
  });

  it('handles a target at the hip itself (no direction) without NaN', () => {
    const pose = bentPose();
    const h = pos(fkOracle(skeleton, pose, 1), hip);
    const res = solveLegIK(skeleton, pose, 1, LEFT_LEG, h, null);
    expect(res.reached).toBe(false);
    expect(Number.isFinite(res.miss)).toBe(true);
    expect(pose.lrot.every(Number.isFinite)).toBe(true);
  });

  it('sets the ankle world rotation to the requested one', () => {
    const pose = bentPose();
    const a = pos(fkOracle(skeleton, pose, 1), ankle);
    const want = fromAxisAngle(new Float64Array(4), 0, 0.6, 0, 0.8, 0.9);
    solveLegIK(skeleton, pose, 1, LEFT_LEG, [a[0] + 1, a[1] + 1, a[2]], want);
    const fk = fkOracle(skeleton, pose, 1);
    expect(angleBetween(fk.grot, ankle * 4, want, 0)).toBeLessThan(1e-9);
  });

  it('keeps the ankle world rotation when ankleWorldRot is null', () => {
    const pose = bentPose();
    const fk0 = fkOracle(skeleton, pose, 1);
    const a = pos(fk0, ankle);
    solveLegIK(skeleton, pose, 1, LEFT_LEG, [a[0] - 0.7, a[1] + 2, a[2] + 1], null);
    const fk1 = fkOracle(skeleton, pose, 1);
    expect(angleBetween(fk1.grot, ankle * 4, fk0.grot, ankle * 4)).toBeLessThan(1e-9);
    // The toe therefore keeps its orientation relative to the ankle: rigid foot.
    const toe0 = sub(pos(fk0, LEFT_LEG.toe), a);
    const toe1 = sub(pos(fk1, LEFT_LEG.toe), pos(fk1, ankle));
    expect(len(sub(toe0, toe1))).toBeLessThan(1e-9);
  });

  it('keepKnee: leaves the knee as it is and swings the ankle onto the hip→target line', () => {
    const pose = bentPose();
    const J = pose.jointCount;
    const fk0 = fkOracle(skeleton, pose, 1);
    const h = pos(fk0, hip),
      a = pos(fk0, ankle);
    const kneeBefore = pose.lrot.slice((J + knee) * 4, (J + knee) * 4 + 4);
    const want = fromAxisAngle(new Float64Array(4), 0, 0.6, 0, 0.8, 0.9);
    // A target further than the ankle: the full solve would straighten the knee.
    const target: Vec3 = [a[0] + 1.5, a[1] - 2, a[2] + 0.5];
    const res = solveLegIK(skeleton, pose, 1, LEFT_LEG, target, want, { keepKnee: true });
    expect(Array.from(pose.lrot.slice((J + knee) * 4, (J + knee) * 4 + 4))).toEqual(
      Array.from(kneeBefore),
    );
    const fk1 = fkOracle(skeleton, pose, 1);
    const a1 = pos(fk1, ankle);
    // Same hip→ankle distance, now along hip→target; the miss is the distance's difference.
    expect(Math.abs(len(sub(a1, h)) - len(sub(a, h)))).toBeLessThan(1e-9);
    expect(len(cross(unit(sub(a1, h)), unit(sub(target, h))))).toBeLessThan(1e-9);
    expect(dot(unit(sub(a1, h)), unit(sub(target, h)))).toBeGreaterThan(0);
    expect(Math.abs(res.miss - Math.abs(len(sub(target, h)) - len(sub(a, h))))).toBeLessThan(1e-9);
    expect(res.reached).toBe(false);
    expect(angleBetween(fk1.grot, ankle * 4, want, 0)).toBeLessThan(1e-9);
  });

  it('changes no bone length, no lpos, no other joint and no other frame', () => {
    const pose = bentPose();
    const lengths = boneLengths(pose, 1);
    const lpos = pose.lpos.slice();
    const lrot = pose.lrot.slice();
    const a = pos(fkOracle(skeleton, pose, 1), ankle);
    solveLegIK(skeleton, pose, 1, LEFT_LEG, [a[0] + 2, a[1] + 3, a[2] - 1], null);
    const after = boneLengths(pose, 1);
    for (let j = 0; j < lengths.length; j++) expect(after[j]).toBeCloseTo(lengths[j], 12);
    expect(pose.lpos).toEqual(lpos);
    const J = pose.jointCount;
    for (let f = 0; f < 2; f++) {
      for (let j = 0; j < J; j++) {
        const changed = [0, 1, 2, 3].some(
          (c) => pose.lrot[(f * J + j) * 4 + c] !== lrot[(f * J + j) * 4 + c],
        );
        const allowed = f === 1 && (j === hip || j === knee || j === ankle);
        if (!allowed) expect(changed).toBe(false);
      }
    }
    // The hip and knee did change (the test would pass vacuously otherwise).
    expect(pose.lrot[(J + hip) * 4 + 3]).not.toBe(lrot[(J + hip) * 4 + 3]);
  });

  it('returns the pose unchanged for a target at the current ankle (identity)', () => {
    const pose = bentPose();
    const lrot = pose.lrot.slice();
    const fk = fkOracle(skeleton, pose, 1);
    const res = solveLegIK(skeleton, pose, 1, LEFT_LEG, pos(fk, ankle), null);
    expect(res.reached).toBe(true);
    for (let i = 0; i < lrot.length; i++)
      expect(Math.abs(pose.lrot[i] - lrot[i])).toBeLessThan(1e-12);
  });

  it('keeps identity for a straighter-than-maxStretch leg whose target is its own ankle', () => {
    const pose = restPose(skeleton, 1); // rest legs are nearly straight: d0 > 0.999·(a+b)?
    const ab = legChainLengths(new Float64Array(2), skeleton, pose, 0, RIGHT_LEG);
    const fk = fkOracle(skeleton, pose, 0);
    const d0 = len(sub(pos(fk, RIGHT_LEG.ankle), pos(fk, RIGHT_LEG.hip)));
    expect(d0).toBeGreaterThan(DEFAULT_MAX_STRETCH * (ab[0] + ab[1]));
    const lrot = pose.lrot.slice();
    const res = solveLegIK(skeleton, pose, 0, RIGHT_LEG, pos(fk, RIGHT_LEG.ankle), null);
    expect(res.reached).toBe(true);
    for (let i = 0; i < lrot.length; i++)
      expect(Math.abs(pose.lrot[i] - lrot[i])).toBeLessThan(1e-12);
  });

  it('bends a straight leg forward, towards the toes', () => {
    // A perfectly straight vertical leg with the foot pointing +Z.
    const sk = makeSkeleton([
      { name: 'Hips', parent: -1, offset: [0, 0, 0] },
      { name: 'UpLeg', parent: 0, offset: [1, -1, 0] },
      { name: 'Leg', parent: 1, offset: [0, -5, 0] },
      { name: 'Foot', parent: 2, offset: [0, -5, 0] },
      { name: 'Toe', parent: 3, offset: [0, -0.5, 2] },
    ]);
    const leg = { hip: 1, knee: 2, ankle: 3, toe: 4, toeEnd: -1 };
    const pose = restPose(sk, 1);
    setPos(pose, 0, 0, [0, 11, 0]);
    const res = solveLegIK(sk, pose, 0, leg, [1, 2, 0], null);
    expect(res.reached).toBe(true);
    const fk = fkOracle(sk, pose, 0);
    const k = pos(fk, 2);
    expect(k[2]).toBeGreaterThan(1); // the knee went forward (+Z) ...
    expect(Math.abs(k[0] - 1)).toBeLessThan(1e-9); // ... in the sagittal plane
    expect(len(sub(pos(fk, 3), [1, 2, 0]))).toBeLessThan(1e-9);
  });

  it('reaches to 1e-9 from an almost straight leg (T-pose: knee 179.99997°)', () => {
    const sk = makeSkeleton([
      { name: 'Hips', parent: -1, offset: [0, 0, 0] },
      { name: 'UpLeg', parent: 0, offset: [1, -1, 0] },
      { name: 'Leg', parent: 1, offset: [0, -7, 0] },
      { name: 'Foot', parent: 2, offset: [0, -7, 0] },
      { name: 'Toe', parent: 3, offset: [0, -0.5, 2] },
    ]);
    const leg = { hip: 1, knee: 2, ankle: 3, toe: 4, toeEnd: -1 };
    // Micro-bends in and across the sagittal plane: the leg's own plane is noise there and
    // the fallback plane (towards the toes) differs from it.
    for (const [axis, bend] of [
      [[1, 0, 0], 5.8e-7],
      [[0, 0, 1], 5.8e-7],
      [[0.6, 0, 0.8], 1e-6],
      [[0, 0, 1], 2e-6],
      [[1, 0, 0], 0],
    ] as [Vec3, number][]) {
      const pose = restPose(sk, 1);
      setRot(pose, 0, 1, [0.3, 0, 1], 0.2);
      setRot(pose, 0, 2, axis, bend);
      const a = pos(fkOracle(sk, pose, 0), 3);
      const target: Vec3 = [a[0] + 0.3, a[1] + 0.2, a[2] - 0.4];
      const res = solveLegIK(sk, pose, 0, leg, target, null);
      expect(res.reached).toBe(true);
      expect(len(sub(pos(fkOracle(sk, pose, 0), 3), target))).toBeLessThan(1e-9);
    }
  });

  it("uses a nearly straight leg's own plane from 2° of bend, and leans to the toes below", () => {
    const sk = makeSkeleton([
      { name: 'Hips', parent: -1, offset: [0, 0, 0] },
      { name: 'UpLeg', parent: 0, offset: [1, -1, 0] },
      { name: 'Leg', parent: 1, offset: [0, -7, 0] },
      { name: 'Foot', parent: 2, offset: [0, -7, 0] },
      { name: 'Toe', parent: 3, offset: [0, -0.5, 2] },
    ]);
    const leg = { hip: 1, knee: 2, ankle: 3, toe: 4, toeEnd: -1 };
    const deg = Math.PI / 180;
    /** Sideways (about Z) knee bend → the knee's x after pulling the ankle 2 units up. */
    const kneeSideAfter = (bend: number): { x: number; z: number } => {
      const pose = restPose(sk, 1);
      setRot(pose, 0, 2, [0, 0, 1], bend);
      const a = pos(fkOracle(sk, pose, 0), 3);
      const res = solveLegIK(sk, pose, 0, leg, [a[0], a[1] + 2, a[2]], null);
      expect(res.reached).toBe(true);
      const fk = fkOracle(sk, pose, 0);
      expect(len(sub(pos(fk, 3), [a[0], a[1] + 2, a[2]]))).toBeLessThan(1e-9);
      return { x: pos(fk, 2)[0] - 1, z: pos(fk, 2)[2] };
    };
    const own = kneeSideAfter(3 * deg); // clearly bent sideways: stays sideways
    expect(Math.abs(own.z)).toBeLessThan(1e-9);
    expect(Math.abs(own.x)).toBeGreaterThan(1);
    const tiny = kneeSideAfter(1e-4 * deg); // noise-level bend: goes forward (+Z, the toes)
    expect(tiny.z).toBeGreaterThan(1);
    expect(Math.abs(tiny.x)).toBeLessThan(0.05 * tiny.z);
    // Continuous across the 2° threshold: no jump of the knee between 1.99° and 2.01°.
    const below = kneeSideAfter(1.99 * deg),
      above = kneeSideAfter(2.01 * deg);
    expect(Math.hypot(below.x - above.x, below.z - above.z)).toBeLessThan(0.01);
  });

  it('bends a straight leg with no toe joint towards its End Site, then the pelvis +Z', () => {
    const specs = [
      { name: 'Hips', parent: -1, offset: [0, 0, 0] as Vec3 },
      { name: 'UpLeg', parent: 0, offset: [1, -1, 0] as Vec3 },
      { name: 'Leg', parent: 1, offset: [0, -5, 0] as Vec3 },
      { name: 'Foot', parent: 2, offset: [0, -5, 0] as Vec3 },
    ];
    const withEnd = makeSkeleton(specs, [{ name: 'Foot_End', parent: 3, offset: [0, -0.5, -2] }]);
    const p1 = restPose(withEnd, 1);
    solveLegIK(withEnd, p1, 0, { hip: 1, knee: 2, ankle: 3, toe: -1, toeEnd: 0 }, [1, -9, 0], null);
    expect(pos(fkOracle(withEnd, p1, 0), 2)[2]).toBeLessThan(-1e-3); // End Site points −Z here
    const bare = makeSkeleton(specs);
    const p2 = restPose(bare, 1);
    setRot(p2, 0, 0, [0, 1, 0], Math.PI / 2); // pelvis +Z now faces +X
    solveLegIK(bare, p2, 0, { hip: 1, knee: 2, ankle: 3, toe: -1, toeEnd: -1 }, [0, -9, -1], null);
    const fk = fkOracle(bare, p2, 0);
    const h = pos(fk, 1);
    expect(pos(fk, 2)[0] - h[0]).toBeGreaterThan(1e-3);
    expect(p2.lrot.every(Number.isFinite)).toBe(true);
  });

  it('handles zero-length joints above the hip, between hip and knee and at the knee', () => {
    // Hips → HipJoint (0) → UpLeg → UpLegRoll (0) → Leg → LegRoll (0) → Foot; and a knee
    // that sits on the hip (zero-length thigh) in a second skeleton.
    const sk = makeSkeleton([
      { name: 'Hips', parent: -1, offset: [0, 0, 0] },
      { name: 'HipJoint', parent: 0, offset: [0, 0, 0] },
      { name: 'UpLeg', parent: 1, offset: [1, -1, 0.5] },
      { name: 'UpLegRoll', parent: 2, offset: [0, 0, 0] },
      { name: 'Leg', parent: 3, offset: [0, -5, 0] },
      { name: 'LegRoll', parent: 4, offset: [0, 0, 0] },
      { name: 'Foot', parent: 5, offset: [0, -5, 0] },
    ]);
    const pose = restPose(sk, 1);
    setRot(pose, 0, 1, [0, 0, 1], 0.3);
    setRot(pose, 0, 3, [0, 1, 0], 0.4);
    setRot(pose, 0, 4, [1, 0, 0], 0.6);
    setRot(pose, 0, 5, [0, 1, 0], -0.2);
    const leg = { hip: 2, knee: 4, ankle: 6, toe: -1, toeEnd: -1 };
    const target: Vec3 = [2, -8, 1.5];
    const res = solveLegIK(sk, pose, 0, leg, target, null);
    expect(res.reached).toBe(true);
    expect(len(sub(pos(fkOracle(sk, pose, 0), 6), target))).toBeLessThan(1e-9);

    const thighless = makeSkeleton([
      { name: 'Hips', parent: -1, offset: [0, 0, 0] },
      { name: 'UpLeg', parent: 0, offset: [1, -1, 0] },
      { name: 'Leg', parent: 1, offset: [0, 0, 0] },
      { name: 'Foot', parent: 2, offset: [0, -8, 0] },
    ]);
    const p2 = restPose(thighless, 1);
    const r2 = solveLegIK(
      thighless,
      p2,
      0,
      { hip: 1, knee: 2, ankle: 3, toe: -1, toeEnd: -1 },
      [4, -3, 0],
      null,
    );
    expect(p2.lrot.every(Number.isFinite)).toBe(true);
    const a = pos(fkOracle(thighless, p2, 0), 3);
    // Single bone of length 8 swung towards the target: on the hip→target line at distance 8.
    expect(len(sub(a, [1, -1, 0]))).toBeCloseTo(8, 9);
    expect(len(cross(unit(sub(a, [1, -1, 0])), unit([3, -2, 0])))).toBeLessThan(1e-9);
    expect(r2.reached).toBe(false);
    expect(r2.miss).toBeCloseTo(8 - Math.hypot(3, 2), 9);
  });

  it('throws IkError for a broken chain or a bad frame', () => {
    const pose = bentPose();
    const swapped = { ...LEFT_LEG, hip: LEFT_LEG.knee, knee: LEFT_LEG.hip };
    expect(() => solveLegIK(skeleton, pose, 1, swapped, [0, 0, 0], null)).toThrow(IkError);
    const other = { ...LEFT_LEG, knee: RIGHT_LEG.knee };
    try {
      solveLegIK(skeleton, pose, 1, other, [0, 0, 0], null);
      expect.unreachable();
    } catch (e) {
      expect(e).toBeInstanceOf(IkError);
      expect((e as IkError).kind).toBe('invalidChain');
    }
    try {
      solveLegIK(skeleton, pose, 2, LEFT_LEG, [0, 0, 0], null);
      expect.unreachable();
    } catch (e) {
      expect((e as IkError).kind).toBe('frameOutOfRange');
    }
  });

  it('reaches random reachable targets from random poses (property)', () => {
    const angle = fc.double({ min: -1.2, max: 1.2, noNaN: true });
    const axis = fc.tuple(
      fc.double({ min: -1, max: 1, noNaN: true }),
      fc.double({ min: -1, max: 1, noNaN: true }),
      fc.double({ min: 0.1, max: 1, noNaN: true }),
    );
    fc.assert(
      fc.property(
        fc.array(fc.tuple(axis, angle), { minLength: 5, maxLength: 5 }),
        fc.tuple(
          fc.double({ min: 0.15, max: 0.99, noNaN: true }),
          fc.double({ min: -1, max: 1, noNaN: true }),
          fc.double({ min: -1, max: 1, noNaN: true }),
          fc.double({ min: -1, max: 1, noNaN: true }),
        ),
        (rots, [frac, dx, dy, dz]) => {
          const pose = restPose(skeleton, 1);
          const joints = [0, 1, hip, knee, 4];
          rots.forEach(([ax, an], i) => setRot(pose, 0, joints[i], ax as Vec3, an));
          rotateLocal(pose, 0, ankle, [0, 1, 0], 0.2);
          const h = pos(fkOracle(skeleton, pose, 0), hip);
          const dir = unit([dx + 1e-3, dy - 1, dz]);
          const full = legReach(pose, 0);
          const target: Vec3 = [
            h[0] + frac * full * dir[0],
            h[1] + frac * full * dir[1],
            h[2] + frac * full * dir[2],
          ];
          const lengths = boneLengths(pose, 0);
          const res = solveLegIK(skeleton, pose, 0, LEFT_LEG, target, null);
          expect(res.reached).toBe(true);
          expect(len(sub(pos(fkOracle(skeleton, pose, 0), ankle), target))).toBeLessThan(1e-9);
          const after = boneLengths(pose, 0);
          for (let j = 0; j < lengths.length; j++) {
            expect(Math.abs(after[j] - lengths[j])).toBeLessThan(1e-9);
          }
        },
      ),
      { numRuns: 200, seed: 4242 },
    );
  });
});

describe('legChainLengths', () => {
  it('measures hip→knee and knee→ankle through the zero-length roll joint', () => {
    const pose = bentPose();
    const ab = legChainLengths(new Float64Array(2), skeleton, pose, 1, LEFT_LEG);
    expect(ab[0]).toBeCloseTo(Math.hypot(0.3, 7), 12);
    expect(ab[1]).toBeCloseTo(Math.hypot(0.2, 7.1), 12);
  });
});

/** World slots of legIkJoints(leg) at frame f from the test's FK oracle (slot layout n*3 / n*4). */
function oracleSlots(sk: typeof skeleton, p: Pose, f: number, joints: Int32Array) {
  const fk = fkOracle(sk, p, f);
  const gpos = new Float64Array(LEG_IK_SLOTS * 3);
  const grot = new Float64Array(LEG_IK_SLOTS * 4);
  for (let n = 0; n < LEG_IK_SLOTS; n++) {
    gpos.set(fk.gpos.subarray(joints[n] * 3, joints[n] * 3 + 3), n * 3);
    grot.set(fk.grot.subarray(joints[n] * 4, joints[n] * 4 + 4), n * 4);
  }
  return { gpos, grot };
}

describe('legIkJoints', () => {
  it('lists hip parent, hip, knee parent, knee, ankle parent, ankle (the roll joint sits above the ankle)', () => {
    const joints = Array.from(legIkJoints(skeleton, LEFT_LEG));
    expect(joints).toEqual([
      skeleton.joints[hip].parent,
      hip,
      skeleton.joints[knee].parent,
      knee,
      skeleton.joints[ankle].parent,
      ankle,
    ]);
    expect(skeleton.joints[ankle].parent).not.toBe(knee);
  });

  it('throws invalidChain when the ankle is not below the knee', () => {
    const bad = { ...LEFT_LEG, knee: RIGHT_LEG.knee };
    expect(() => legIkJoints(skeleton, bad)).toThrow(IkError);
    try {
      legIkJoints(skeleton, bad);
    } catch (e) {
      expect((e as IkError).kind).toBe('invalidChain');
    }
  });
});

describe('solveLegIKWorld', () => {
  it('matches solveLegIK (to rounding) with the world slots from a batch FK', () => {
    const joints = legIkJoints(skeleton, LEFT_LEG);
    fc.assert(
      fc.property(
        fc.double({ min: -4, max: 4, noNaN: true }),
        fc.double({ min: -4, max: 4, noNaN: true }),
        fc.double({ min: -4, max: 4, noNaN: true }),
        fc.boolean(),
        (dx, dy, dz, withRot) => {
          const a = bentPose();
          const b = bentPose();
          const c = bentPose();
          const fk = fkOracle(skeleton, a, 1);
          const t: Vec3 = [
            fk.gpos[ankle * 3] + dx,
            fk.gpos[ankle * 3 + 1] + dy,
            fk.gpos[ankle * 3 + 2] + dz,
          ];
          const rot = withRot ? fromAxisAngle(new Float64Array(4), 0, 0, 1, 0, dx) : null;
          const gpos = new Float64Array(2 * LEG_IK_SLOTS * 3);
          const grot = new Float64Array(2 * LEG_IK_SLOTS * 4);
          jointChainPositions(skeleton, b, joints, 0, 2, gpos, grot);
          const ra = solveLegIK(skeleton, a, 1, LEFT_LEG, t, rot);
          const rb = solveLegIKWorld(skeleton, b, 1, LEFT_LEG, gpos, grot, LEG_IK_SLOTS, t, rot);
          // Plain arrays are copied, typed ones read in place: the same solution.
          const [pa, ra2] = [Array.from(gpos), Array.from(grot)];
          const rc = solveLegIKWorld(skeleton, c, 1, LEFT_LEG, pa, ra2, LEG_IK_SLOTS, t, rot);
          expect(rc).toEqual(rb);
          expect(c.lrot).toEqual(b.lrot);
          expect(rb.reached).toBe(ra.reached);
          expect(Math.abs(rb.miss - ra.miss)).toBeLessThan(1e-12);
          for (let i = 0; i < a.lrot.length; i++) {
            expect(Math.abs(a.lrot[i] - b.lrot[i])).toBeLessThan(1e-12);
          }
        },
      ),
      { numRuns: 200, seed: 77 },
    );
  });

  it('solves a leg whose hip is the ROOT (no parent rotation)', () => {
    const sk = makeSkeleton([
      { name: 'Hip', parent: -1, offset: [0, 10, 0] },
      { name: 'Knee', parent: 0, offset: [0, -5, 0] },
      { name: 'Ankle', parent: 1, offset: [0, -5, 0.2] },
    ]);
    const leg = { hip: 0, knee: 1, ankle: 2, toe: -1, toeEnd: -1 };
    const joints = legIkJoints(sk, leg);
    expect(Array.from(joints)).toEqual([0, 0, 0, 1, 1, 2]);
    const a = restPose(sk, 1);
    setRot(a, 0, 0, [0, 1, 0], 0.4);
    setRot(a, 0, 1, [1, 0, 0], 0.5);
    const b = { ...a, lrot: a.lrot.slice() };
    const { gpos, grot } = oracleSlots(sk, b, 0, joints);
    const t: Vec3 = [1, 2, 3];
    const ra = solveLegIK(sk, a, 0, leg, t, null);
    const rb = solveLegIKWorld(sk, b, 0, leg, gpos, grot, 0, t, null);
    expect(ra.reached).toBe(true);
    expect(rb.reached).toBe(true);
    expect(len(sub(pos(fkOracle(sk, b, 0), 2), t))).toBeLessThan(1e-9);
    for (let i = 0; i < a.lrot.length; i++)
      expect(Math.abs(a.lrot[i] - b.lrot[i])).toBeLessThan(1e-12);
  });

  it('leaves the pose bit for bit when the target is where the ankle is', () => {
    const pose = bentPose();
    const before = pose.lrot.slice();
    const joints = legIkJoints(skeleton, LEFT_LEG);
    const { gpos, grot } = oracleSlots(skeleton, pose, 1, joints);
    const res = solveLegIKWorld(
      skeleton,
      pose,
      1,
      LEFT_LEG,
      gpos,
      grot,
      0,
      gpos.subarray(15, 18),
      null,
    );
    expect(res.reached).toBe(true);
    for (let i = 0; i < before.length; i++)
      expect(Math.abs(pose.lrot[i] - before[i])).toBeLessThan(1e-15);
  });

  it('lastAnkle is where FK puts the solved ankle (reached, out of reach, unmoved)', () => {
    const joints = legIkJoints(skeleton, LEFT_LEG);
    for (const [dx, dy, dz] of [
      [0.5, 0.3, -0.2],
      [40, -30, 10],
      [0, 0, 0],
    ]) {
      const pose = bentPose();
      const { gpos, grot } = oracleSlots(skeleton, pose, 1, joints);
      const t: Vec3 = [gpos[15] + dx, gpos[16] + dy, gpos[17] + dz];
      solveLegIKWorld(skeleton, pose, 1, LEFT_LEG, gpos, grot, 0, t, null);
      const got = lastAnkle(new Float64Array(3), 0);
      const fk = pos(fkOracle(skeleton, pose, 1), ankle);
      expect(len(sub([got[0], got[1], got[2]], fk))).toBeLessThan(1e-9);
    }
  });

  it('throws frameOutOfRange for a frame outside the pose', () => {
    const pose = bentPose();
    const slots = new Float64Array(LEG_IK_SLOTS * 4);
    expect(() =>
      solveLegIKWorld(skeleton, pose, 2, LEFT_LEG, slots, slots, 0, [0, 0, 0], null),
    ).toThrow(IkError);
  });
});
