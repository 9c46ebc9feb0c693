import { describe, expect, it } from 'vitest';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import { EditError } from '../../../../src/core/edit/errors';
import { withRootTravel } from '../../../../src/core/edit/travel';
import { computeMetrics } from '../../../../src/core/metrics/metrics';
import { rootTrack } from '../../../../src/core/metrics/direction';
import type { ChannelId, Motion } from '../../../../src/core/motion/types';
import { generateSampleWalk } from '../../../../src/core/sample/walk';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { writeBvh } from '../../../../src/core/bvh/write';
import { inPlaceWalk } from './fixtures';

/** A straight walk (no turn, no hop) and the motion root it has. */
const straight = generateSampleWalk({ turnDeg: 0, hop: false }).motion;
const straightAnalysis = analyzeMotion(straight);

/** The motion with the root's x and z channels held at their first frame's (a treadmill). */
function pinned(motion: Motion, root: number): Motion {
  const joint = motion.skeleton.joints[root];
  const C = motion.skeleton.channelCount;
  const data = motion.data.slice();
  for (const axis of [0, 2] as ChannelId[]) {
    const col = joint.channelStart + joint.channels.indexOf(axis);
    for (let f = 1; f < motion.frameCount; f++) data[f * C + col] = data[col];
  }
  return { ...motion, data };
}

/** Frames [a, b] of the motion. */
function slice(motion: Motion, a: number, b: number): Motion {
  const C = motion.skeleton.channelCount;
  return { ...motion, frameCount: b - a + 1, data: motion.data.slice(a * C, (b + 1) * C) };
}

/** The largest distance between the matching points of two F×2 paths. */
function largestGap(a: Float64Array, b: Float64Array): number {
  let worst = 0;
  for (let i = 0; i < a.length; i += 2) {
    worst = Math.max(worst, Math.hypot(a[i] - b[i], a[i + 1] - b[i + 1]));
  }
  return worst;
}

function refusal(run: () => unknown): EditError {
  try {
    run();
  } catch (e) {
    expect(e).toBeInstanceOf(EditError);
    return e as EditError;
  }
  throw new Error('expected an EditError');
}

describe('withRootTravel (in-place motion walked on a still floor)', () => {
  const root = straightAnalysis.motionRoot;

  it('gives a treadmill walk back its own travel: every root within 2 cm over 16 m', () => {
    const still = analyzeMotion(pinned(straight, root));
    expect(still.inPlace).toBe(true);
    const { motion, travel } = withRootTravel(still);
    expect(motion.frameCount).toBe(straight.frameCount);
    const worst = largestGap(rootTrack(motion, root).xz, rootTrack(straight, root).xz);
    // The toe-offs leave a millimetre each (the stance foot hands over to one still settling).
    expect(worst * straightAnalysis.cmPerUnit).toBeLessThan(2);
    const walked = analyzeMotion(motion);
    expect(walked.inPlace).toBe(false);
    const skate = computeMetrics({ motion, analysis: walked }).skate.meanCm;
    expect(skate).toBeLessThanOrEqual(
      computeMetrics({ motion: straight, analysis: straightAnalysis }).skate.meanCm + 0.01,
    );
    expect(travel).toBeCloseTo(straightAnalysis.path.arcLength.at(-1)!, -1);
    // Only the root's x and z translation changed.
    const C = straight.skeleton.channelCount;
    const joint = straight.skeleton.joints[root];
    const moved = [0, 2].map(
      (axis) => joint.channelStart + joint.channels.indexOf(axis as ChannelId),
    );
    for (let c = 0; c < C; c++) {
      if (moved.includes(c)) continue;
      for (let f = 0; f < straight.frameCount; f += 37)
        expect(motion.data[f * C + c]).toBe(straight.data[f * C + c]);
    }
  });

  it('loops one seamless cycle K times into a walk with cycles of the source λ and no skate', () => {
    const cycles = straightAnalysis.cycles.filter((c) => c.general);
    // One cycle from a left lift to the next: its last frame is the first's pose.
    const a = cycles[2].start,
      b = cycles[3].start;
    const loop = analyzeMotion(pinned(slice(straight, a, b), root));
    expect(loop.inPlace).toBe(true);
    const loops = 5;
    const { motion, travel } = withRootTravel(loop, { loops });
    expect(motion.frameCount).toBe(b - a + 1 + (loops - 1) * (b - a));
    const walked = analyzeMotion(motion);
    expect(walked.inPlace).toBe(false);
    const cycleTravel = straightAnalysis.path.arcLength[b] - straightAnalysis.path.arcLength[a];
    expect(travel / (loops * cycleTravel)).toBeGreaterThan(0.97);
    expect(travel / (loops * cycleTravel)).toBeLessThan(1.03);
    expect(walked.cycles.filter((c) => c.general).length).toBeGreaterThanOrEqual(loops - 2);
    expect(walked.lambda! / straightAnalysis.lambda!).toBeGreaterThan(0.97);
    expect(walked.lambda! / straightAnalysis.lambda!).toBeLessThan(1.03);
    const metrics = computeMetrics({ motion, analysis: walked });
    const source = computeMetrics({ motion: straight, analysis: straightAnalysis });
    expect(metrics.skate.meanCm).toBeLessThanOrEqual(source.skate.meanCm + 0.05);
  });

  it('loops a cycle whose last frame is the step before its first: every frame, no slip', () => {
    const cycles = straightAnalysis.cycles.filter((c) => c.general);
    const a = cycles[2].start,
      b = cycles[3].start - 1; // the frame before the pose repeats
    const loop = analyzeMotion(pinned(slice(straight, a, b), root));
    const loops = 5;
    const { motion, travel } = withRootTravel(loop, { loops });
    expect(motion.frameCount).toBe(loops * (b - a + 1));
    const cycleTravel = straightAnalysis.path.arcLength[b + 1] - straightAnalysis.path.arcLength[a];
    expect(travel / (loops * cycleTravel)).toBeGreaterThan(0.97);
    expect(travel / (loops * cycleTravel)).toBeLessThan(1.03);
    // The roots across each seam step as the source's did there (its frame b → b + 1).
    const xz = rootTrack(motion, root).xz,
      src = rootTrack(straight, root).xz;
    const want = Math.hypot(src[(b + 1) * 2] - src[b * 2], src[(b + 1) * 2 + 1] - src[b * 2 + 1]);
    for (let k = 1; k < loops; k++) {
      const o = k * (b - a + 1);
      const got = Math.hypot(xz[o * 2] - xz[o * 2 - 2], xz[o * 2 + 1] - xz[o * 2 - 1]);
      expect(Math.abs(got - want) * straightAnalysis.cmPerUnit).toBeLessThan(0.5);
    }
  });

  it('carries the travel into the frame of a rotated parent above the motion root', () => {
    // The straight walk under a static Armature joint turned 90° about +Y.
    const lines = writeBvh(straight).split('\n');
    const rootLine = lines.findIndex((l) => l.startsWith('ROOT '));
    const motionLine = lines.findIndex((l) => l.startsWith('MOTION'));
    const framesStart = lines.findIndex((l) => l.startsWith('Frame Time')) + 1;
    const wrapped = [
      ...lines.slice(0, rootLine),
      'ROOT Armature',
      '{',
      '  OFFSET 0 0 0',
      '  CHANNELS 3 Zrotation Xrotation Yrotation',
      lines[rootLine].replace(/^ROOT/, 'JOINT'),
      ...lines.slice(rootLine + 1, motionLine),
      '}',
      ...lines.slice(motionLine, framesStart),
      ...lines.slice(framesStart).map((l) => (l.trim() === '' ? l : `0 0 90 ${l}`)),
    ].join('\n');
    const walk = parseBvh(wrapped).motion;
    const walkAnalysis = analyzeMotion(walk);
    const hips = walkAnalysis.motionRoot;
    expect(walk.skeleton.joints[hips].parent).toBe(0);
    const still = analyzeMotion(pinned(walk, hips));
    expect(still.inPlace).toBe(true);
    const worst = largestGap(
      rootTrack(withRootTravel(still).motion, hips).xz,
      rootTrack(walk, hips).xz,
    );
    expect(worst * walkAnalysis.cmPerUnit).toBeLessThan(2);
  });

  it('refuses a clip that travels, a stand, a clip that is no loop and a bad loop count', () => {
    expect(refusal(() => withRootTravel(straightAnalysis)).kind).toBe('notInPlace');
    // Two seconds standing on one frame's pose: planted feet that never slide.
    const C = straight.skeleton.channelCount;
    const row = straight.data.subarray(100 * C, 101 * C);
    const data = new Float64Array(120 * C);
    for (let f = 0; f < 120; f++) data.set(row, f * C);
    const stand = analyzeMotion({ ...straight, frameCount: 120, data });
    expect(stand.inPlace).toBe(true);
    expect(stand.contacts!.left.intervals.length).toBeGreaterThan(0);
    expect(refusal(() => withRootTravel(stand)).message).toMatch(/do not slide/);
    const curving = analyzeMotion(inPlaceWalk());
    expect(refusal(() => withRootTravel(curving, { loops: 3 })).message).toMatch(
      /not one seamless cycle/,
    );
    expect(refusal(() => withRootTravel(curving, { loops: 0 })).kind).toBe('badLoops');
    expect(refusal(() => withRootTravel(curving, { loops: 1.5 })).kind).toBe('badLoops');
  });
});
