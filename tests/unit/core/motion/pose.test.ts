import { existsSync, readdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { channelLayout, motionFromPose, poseFromMotion } from '../../../../src/core/motion/pose';
import { MotionError } from '../../../../src/core/motion/errors';
import { eulerToQuat, DEG2RAD } from '../../../../src/core/math/euler';
import { angleBetween, fromYaw, multiply } from '../../../../src/core/math/quat';
import type { Pose } from '../../../../src/core/motion/types';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { chainFixture, makeMotion, makeSkeleton } from './fixtures';

function clonePose(p: Pose): Pose {
  return {
    frameCount: p.frameCount,
    jointCount: p.jointCount,
    lrot: Float64Array.from(p.lrot),
    lpos: Float64Array.from(p.lpos),
  };
}

describe('channelLayout', () => {
  it('records each joint’s columns and order', () => {
    const m = chainFixture();
    const L = channelLayout(m.skeleton);
    expect(channelLayout(m.skeleton)).toBe(L); // cached
    expect(Array.from(L.posCol.subarray(0, 3))).toEqual([0, 1, 2]);
    expect(Array.from(L.posCol.subarray(3, 6))).toEqual([-1, -1, -1]);
    expect(Array.from(L.rotCol.subarray(0, 3))).toEqual([3, 4, 5]);
    expect(L.order).toEqual(['ZXY', 'ZXY', 'ZYX']);
    expect(Array.from(L.parents)).toEqual([-1, 0, 1]);
  });
});

describe('poseFromMotion', () => {
  it('lrot is the product of rotation channels in listed order; lpos replaces OFFSET axes', () => {
    const m = chainFixture();
    const pose = poseFromMotion(m);
    expect(pose.frameCount).toBe(4);
    expect(pose.jointCount).toBe(3);
    const J = 3;
    const q = new Float64Array(4);
    // frame 3, Grand: Zrotation 15, Yrotation -25, Xrotation 35 → Rz·Ry·Rx
    eulerToQuat(q, 0, 15 * DEG2RAD, -25 * DEG2RAD, 35 * DEG2RAD, 'ZYX');
    expect(angleBetween(pose.lrot, (3 * J + 2) * 4, q, 0)).toBeLessThan(1e-14);
    // Child has no position channels: lpos = OFFSET
    expect(Array.from(pose.lpos.subarray((3 * J + 1) * 3, (3 * J + 1) * 3 + 3))).toEqual([0, 2, 0]);
    // Root: absolute position channels
    expect(Array.from(pose.lpos.subarray(3 * J * 3, 3 * J * 3 + 3))).toEqual([5, 1, -2]);
    // Grand frame 2: Yposition 0.5 replaces OFFSET y
    expect(Array.from(pose.lpos.subarray((2 * J + 2) * 3, (2 * J + 2) * 3 + 3))).toEqual([
      1, 0.5, 0,
    ]);
  });

  it('a frame range gives the same frames', () => {
    const m = chainFixture();
    const all = poseFromMotion(m);
    const part = poseFromMotion(m, 1, 3);
    expect(part.frameCount).toBe(2);
    expect(part.lrot).toEqual(all.lrot.subarray(1 * 3 * 4, 3 * 3 * 4));
    expect(() => poseFromMotion(m, 3, 1)).toThrow(MotionError);
  });

  it('joints with fewer than three rotation channels use the generic path', () => {
    const sk = makeSkeleton([
      {
        name: 'R',
        parent: -1,
        offset: [0, 0, 0],
        channels: ['Xposition', 'Yposition', 'Zposition', 'Yrotation'],
      },
      { name: 'C', parent: 0, offset: [0, 1, 0], channels: ['Xrotation', 'Zrotation'] },
    ]);
    const m = makeMotion(sk, [[0, 0, 0, 30, 20, -40]]);
    const pose = poseFromMotion(m);
    const q = new Float64Array(4);
    eulerToQuat(q, 0, 30 * DEG2RAD, 0, 0, 'YXZ');
    expect(angleBetween(pose.lrot, 0, q, 0)).toBeLessThan(1e-14);
    eulerToQuat(q, 0, 20 * DEG2RAD, -40 * DEG2RAD, 0, 'XZY');
    expect(angleBetween(pose.lrot, 4, q, 0)).toBeLessThan(1e-14);
    // and they write back
    const back = motionFromPose(m, pose);
    for (let c = 0; c < 6; c++) expect(back.data[c]).toBeCloseTo(m.data[c], 10);
  });
});

describe('motionFromPose', () => {
  it('round trip reproduces the channels (1e-9) and does not mutate inputs', () => {
    const m = chainFixture();
    const before = Float64Array.from(m.data);
    const pose = poseFromMotion(m);
    const p0 = clonePose(pose);
    const back = motionFromPose(m, pose);
    expect(back.skeleton).toBe(m.skeleton);
    expect(back.frameCount).toBe(m.frameCount);
    expect(back.frameTime).toBe(m.frameTime);
    for (let i = 0; i < m.data.length; i++)
      expect(Math.abs(back.data[i] - m.data[i])).toBeLessThan(1e-9);
    expect(m.data).toEqual(before);
    expect(pose.lrot).toEqual(p0.lrot);
    expect(pose.lpos).toEqual(p0.lpos);
  });

  it('reproduces input angles beyond ±180° and on the twin branch', () => {
    const m0 = chainFixture();
    const rows: number[][] = [];
    for (let f = 0; f < 40; f++) {
      const row = Array.from(m0.data.subarray(3 * 15, 4 * 15));
      row[5] = 150 + f * 3; // root Y rotation winding past 180°
      row[4] = 80 + f * 0.6; // root X past 90° (the twin branch ZXY prefers |b| ≤ 90)
      rows.push(row);
    }
    const m = makeMotion(m0.skeleton, rows);
    const back = motionFromPose(m, poseFromMotion(m));
    for (let i = 0; i < m.data.length; i++)
      expect(Math.abs(back.data[i] - m.data[i])).toBeLessThan(1e-9);
  });

  it('changedJoints copies unchanged joints bit for bit from the mapped source frames', () => {
    const m = chainFixture();
    const pose = poseFromMotion(m);
    const sourceFrames = new Int32Array([3, 3, 0, 1]);
    // Build a pose for the mapped frames, then rotate the root of every frame by a yaw.
    const J = 3;
    const lrot = new Float64Array(4 * J * 4);
    const lpos = new Float64Array(4 * J * 3);
    for (let f = 0; f < 4; f++) {
      lrot.set(
        pose.lrot.subarray(sourceFrames[f] * J * 4, (sourceFrames[f] + 1) * J * 4),
        f * J * 4,
      );
      lpos.set(
        pose.lpos.subarray(sourceFrames[f] * J * 3, (sourceFrames[f] + 1) * J * 3),
        f * J * 3,
      );
      const yaw = fromYaw(new Float64Array(4), 0, 0.5);
      multiply(lrot, f * J * 4, yaw, 0, lrot, f * J * 4);
      lpos[f * J * 3] += 10;
    }
    const edited: Pose = { frameCount: 4, jointCount: J, lrot, lpos };
    const changedJoints = new Uint8Array([1, 0, 0]);
    const out = motionFromPose(m, edited, { sourceFrames, changedJoints });
    const C = m.skeleton.channelCount;
    for (let f = 0; f < 4; f++) {
      for (let c = 6; c < C; c++) expect(out.data[f * C + c]).toBe(m.data[sourceFrames[f] * C + c]);
      expect(out.data[f * C]).toBeCloseTo(m.data[sourceFrames[f] * C] + 10, 12);
      // the root rotation is the edited one
      const back = poseFromMotion(out);
      expect(angleBetween(back.lrot, f * J * 4, lrot, f * J * 4)).toBeLessThan(1e-12);
    }
  });

  it("recovers a winding from continuity; 'source' follows the source angles", () => {
    const m0 = chainFixture();
    const rows: number[][] = [];
    for (let f = 0; f < 20; f++) {
      const row = Array.from(m0.data.subarray(0, 15));
      row[5] = 170 + f * 2; // root Y: 170 … 208
      rows.push(row);
    }
    const m = makeMotion(m0.skeleton, rows);
    // The pose alone does not know the winding: motionFromPose must recover it by continuity.
    const pose = poseFromMotion(m);
    const out = motionFromPose(m, pose);
    for (let f = 0; f < 20; f++) expect(out.data[f * 15 + 5]).toBeCloseTo(170 + f * 2, 9);
    // Source mode with a source whose angles are principal (wrapped) reproduces the wraps.
    const wrapped = makeMotion(
      m0.skeleton,
      rows.map((r) => r.map((v, c) => (c === 5 && v > 180 ? v - 360 : v))),
    );
    const src = motionFromPose(wrapped, pose, { reference: 'source' });
    for (let f = 0; f < 20; f++)
      expect(src.data[f * 15 + 5]).toBeCloseTo(wrapped.data[f * 15 + 5], 9);
  });

  it("default 'track': reproduces the input's own wraps, and stays continuous under a growing edit", () => {
    const m0 = chainFixture();
    const rows: number[][] = [];
    for (let f = 0; f < 40; f++) {
      const row = Array.from(m0.data.subarray(3 * 15, 4 * 15));
      const y = 160 + f * 2;
      row[5] = y > 180 ? y - 360 : y; // the file wraps at ±180 like real exports do
      rows.push(row);
    }
    const m = makeMotion(m0.skeleton, rows);
    const pose = poseFromMotion(m);
    const same = motionFromPose(m, pose);
    for (let i = 0; i < m.data.length; i++)
      expect(Math.abs(same.data[i] - m.data[i])).toBeLessThan(1e-9);
    const prevMode = motionFromPose(m, pose, { reference: 'previous' });
    expect(prevMode.data[39 * 15 + 5]).toBeCloseTo(160 + 39 * 2, 9); // 'previous' unwraps instead
    // Turn the root by a yaw growing to 390°: the written curve must not jump.
    const J = 3;
    const lrot = Float64Array.from(pose.lrot);
    const yaw = new Float64Array(4);
    for (let f = 0; f < 40; f++) {
      fromYaw(yaw, 0, f * 10 * DEG2RAD);
      multiply(lrot, f * J * 4, yaw, 0, lrot, f * J * 4);
    }
    const turned: Pose = { ...pose, lrot };
    for (const reference of ['track', 'previous'] as const) {
      const out = motionFromPose(m, turned, { reference });
      for (let f = 1; f < 40; f++) {
        for (const c of [3, 4, 5]) {
          const step = Math.abs(out.data[f * 15 + c] - out.data[(f - 1) * 15 + c]);
          // the input itself jumps 360° once; track follows it there, previous never jumps
          if (reference === 'previous' || Math.abs(rows[f][c] - rows[f - 1][c]) < 180)
            expect(step).toBeLessThan(30);
        }
      }
    }
  });

  it('rejects mismatched shapes and out-of-range source frames with typed errors', () => {
    const m = chainFixture();
    const pose = poseFromMotion(m);
    const bad = { ...pose, jointCount: 2 };
    expect(() => motionFromPose(m, bad)).toThrow(MotionError);
    try {
      motionFromPose(m, pose, { sourceFrames: new Int32Array([0, 1, 2, 9]) });
      expect.unreachable();
    } catch (e) {
      expect((e as MotionError).kind).toBe('frameOutOfRange');
      expect((e as MotionError).frame).toBe(3);
    }
    expect(() => motionFromPose(m, pose, { changedJoints: new Uint8Array(2) })).toThrow(
      /changedJoints/,
    );
  });
});

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');
describe.skipIf(!existsSync(MOCAP))('identity round trip on every shared clip', () => {
  const files = existsSync(MOCAP) ? readdirSync(MOCAP).filter((f) => f.endsWith('.bvh')) : [];
  it.each(files)(
    '%s: motionFromPose(poseFromMotion(m)) reproduces every channel to 1e-9',
    (file) => {
      const { motion } = parseBvh(readFileSync(path.join(MOCAP, file), 'utf8'));
      const back = motionFromPose(motion, poseFromMotion(motion));
      let max = 0;
      for (let i = 0; i < motion.data.length; i++)
        max = Math.max(max, Math.abs(back.data[i] - motion.data[i]));
      expect(max).toBeLessThan(1e-9);
    },
  );
});
