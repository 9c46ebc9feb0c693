import { describe, expect, it } from 'vitest';
import {
  ancestorClosure,
  endSitePositions,
  forwardKinematics,
  jointChainPositions,
  nodePositions,
  worldPositions,
} from '../../../../src/core/motion/fk';
import { poseFromMotion } from '../../../../src/core/motion/pose';
import { MotionError } from '../../../../src/core/motion/errors';
import { chainFixture, makeMotion, makeSkeleton } from './fixtures';

const close = (a: ArrayLike<number>, b: ArrayLike<number>, eps = 1e-12) => {
  expect(a.length).toBe(b.length);
  for (let i = 0; i < a.length; i++) expect(Math.abs(a[i] - b[i])).toBeLessThan(eps);
};

describe('forwardKinematics (paper eq. 1) on a hand-made chain', () => {
  const motion = chainFixture();
  const pose = poseFromMotion(motion);
  const world = forwardKinematics(motion.skeleton, pose, 0, motion.frameCount);
  const J = 3;
  const at = (f: number, j: number) =>
    Array.from(world.gpos.subarray((f * J + j) * 3, (f * J + j) * 3 + 3));

  it('frame 0: no rotation, root translated', () => {
    close(at(0, 0), [1, 2, 3]);
    close(at(0, 1), [1, 4, 3]);
    close(at(0, 2), [2, 4, 3]);
  });

  it('frame 1: root Ry(90°), child Rz(90°) — positions by hand', () => {
    close(at(1, 1), [0, 2, 0]);
    // Ry90·Rz90·(1,0,0) = Ry90·(0,1,0) = (0,1,0)
    close(at(1, 2), [0, 3, 0]);
    const ends = endSitePositions(motion.skeleton, world);
    // Ry90·Rz90·(0,0,1) = Ry90·(0,0,1) = (1,0,0)
    close(ends.subarray(3, 6), [1, 3, 0]);
  });

  it('position channels REPLACE the OFFSET: the bone keeps |OFFSET| (three.js would double it)', () => {
    for (let f = 0; f < motion.frameCount; f++) {
      if (f === 2) continue; // frame 2 moves the position channel off the OFFSET on purpose
      const a = at(f, 1),
        b = at(f, 2);
      expect(Math.hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2])).toBeCloseTo(1, 12);
    }
    // Frame 2: Yposition 0.5 replaces the OFFSET's y = 0 (not added to it): local (1, 0.5, 0).
    close(at(2, 2), [1, 2.5, 0]);
  });

  it('worldPositions lists joints and End Sites in file order for a range', () => {
    const all = worldPositions(motion, 1, 3);
    expect(all.length).toBe(2 * 4 * 3);
    const ends = endSitePositions(motion.skeleton, world);
    for (let f = 1; f < 3; f++) {
      for (let j = 0; j < 3; j++)
        close(all.subarray(((f - 1) * 4 + j) * 3, ((f - 1) * 4 + j) * 3 + 3), at(f, j));
      close(
        all.subarray(((f - 1) * 4 + 3) * 3, ((f - 1) * 4 + 3) * 3 + 3),
        ends.subarray(f * 3, f * 3 + 3),
      );
    }
  });

  it('a sub-range and a reused out buffer give the same numbers', () => {
    const part = forwardKinematics(motion.skeleton, pose, 2, 4);
    close(part.gpos, world.gpos.subarray(2 * J * 3));
    close(part.grot, world.grot.subarray(2 * J * 4));
    const again = forwardKinematics(motion.skeleton, pose, 1, 3, part);
    expect(again.gpos).toBe(part.gpos);
    expect(again.start).toBe(1);
    close(again.gpos, world.gpos.subarray(1 * J * 3, 3 * J * 3));
    expect(() => forwardKinematics(motion.skeleton, pose, 0, 3, part)).toThrow(MotionError);
    expect(() => forwardKinematics(motion.skeleton, pose, 2, 9)).toThrow(/range/);
  });

  it('jointChainPositions and nodePositions equal the full pass', () => {
    const chain = jointChainPositions(
      motion.skeleton,
      pose,
      new Int32Array([2, 0]),
      0,
      4,
      undefined,
      new Float64Array(4 * 2 * 4),
    );
    for (let f = 0; f < 4; f++) {
      close(chain.subarray(f * 6, f * 6 + 3), at(f, 2));
      close(chain.subarray(f * 6 + 3, f * 6 + 6), at(f, 0));
    }
    const nodes = nodePositions(
      motion.skeleton,
      pose,
      [
        { kind: 'end', index: 0 },
        { kind: 'joint', index: 1 },
      ],
      0,
      4,
    );
    const ends = endSitePositions(motion.skeleton, world);
    for (let f = 0; f < 4; f++) {
      close(nodes.subarray(f * 6, f * 6 + 3), ends.subarray(f * 3, f * 3 + 3));
      close(nodes.subarray(f * 6 + 3, f * 6 + 6), at(f, 1));
    }
    // A caller's out buffer is filled in place when it fits, refused when it does not.
    const into = new Float64Array(4 * 2 * 3);
    const filled = nodePositions(
      motion.skeleton,
      pose,
      [
        { kind: 'joint', index: 1 },
        { kind: 'joint', index: 2 },
      ],
      0,
      4,
      into,
    );
    expect(filled).toBe(into);
    close(filled.subarray(3, 6), at(0, 2));
    const wrong = new Float64Array(5);
    const two = new Int32Array([2, 0]);
    expect(() => jointChainPositions(motion.skeleton, pose, two, 0, 4, wrong)).toThrow(MotionError);
    expect(() =>
      nodePositions(motion.skeleton, pose, [{ kind: 'joint', index: 1 }], 0, 4, wrong),
    ).toThrow(/out has 5 values, need 12/);
    expect(() => endSitePositions(motion.skeleton, world, wrong)).toThrow(MotionError);
  });

  it('inputs are unchanged', () => {
    const m = chainFixture();
    const before = Float64Array.from(m.data);
    const p = poseFromMotion(m);
    const lrot = Float64Array.from(p.lrot);
    forwardKinematics(m.skeleton, p, 0, m.frameCount);
    worldPositions(m, 0, m.frameCount);
    expect(m.data).toEqual(before);
    expect(p.lrot).toEqual(lrot);
  });
});

describe('ancestorClosure', () => {
  it('computes only the ancestors of the requested joints', () => {
    const sk = makeSkeleton([
      {
        name: 'Hips',
        parent: -1,
        offset: [0, 0, 0],
        channels: ['Xposition', 'Yposition', 'Zposition', 'Zrotation', 'Yrotation', 'Xrotation'],
      },
      {
        name: 'LUp',
        parent: 0,
        offset: [1, 0, 0],
        channels: ['Zrotation', 'Yrotation', 'Xrotation'],
      },
      {
        name: 'LLow',
        parent: 1,
        offset: [0, -4, 0],
        channels: ['Zrotation', 'Yrotation', 'Xrotation'],
      },
      {
        name: 'Spine',
        parent: 0,
        offset: [0, 1, 0],
        channels: ['Zrotation', 'Yrotation', 'Xrotation'],
      },
      {
        name: 'Head',
        parent: 3,
        offset: [0, 3, 0],
        channels: ['Zrotation', 'Yrotation', 'Xrotation'],
      },
    ]);
    expect(Array.from(ancestorClosure(sk, [2]))).toEqual([0, 1, 2]);
    expect(Array.from(ancestorClosure(sk, [4, 2]))).toEqual([0, 1, 2, 3, 4]);
    expect(() => ancestorClosure(sk, [7])).toThrow(MotionError);
    // and FK of the leg ignores the spine's channels entirely
    const rows = [[0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]];
    const m1 = makeMotion(sk, rows);
    const m2 = makeMotion(sk, [rows[0].map((v, c) => (c >= 12 ? 77 : v))]);
    const a = jointChainPositions(sk, poseFromMotion(m1), new Int32Array([2]), 0, 1);
    const b = jointChainPositions(sk, poseFromMotion(m2), new Int32Array([2]), 0, 1);
    close(a, [1, -4, 0]);
    expect(b).toEqual(a);
  });
});
