import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { editBase, holdOverStands } from '../../../../src/core/edit/base';
import { applyEdit, setStandBodies, setStrideAims } from '../../../../src/core/edit/pipeline';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import { inSpeedBand } from '../../../../src/core/metrics/metrics';
import { QUALITY_EDITS, standTurnSpread } from '../../../../bench/qualityEdits';
import { generateSampleWalk } from '../../../../src/core/sample/walk';
import { yawOf } from '../../../../src/core/math/quat';
import { rootTrack } from '../../../../src/core/metrics/direction';
import type { Motion } from '../../../../src/core/motion/types';
import type { EditResult } from '../../../../src/core/edit/types';
import { editDoc } from './fixtures';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');

describe('holdOverStands (a turn held where both feet stay planted)', () => {
  it('runs linearly between the values either side of a stand, the shorter way round', () => {
    const v = Float64Array.from([0.1, 0.2, 3, -2.9, 1.5, 3.0, 0.4, 0.5]);
    const bridged = new Uint8Array(v.length);
    holdOverStands(v, Int32Array.of(2, 6), bridged);
    // Between 0.2 (frame 1) and 0.4 (frame 6): five steps of 0.04.
    for (let f = 2; f < 6; f++) expect(v[f]).toBeCloseTo(0.2 + (f - 1) * 0.04, 12);
    expect([v[0], v[1], v[6], v[7]]).toEqual([0.1, 0.2, 0.4, 0.5]);
    expect(Array.from(bridged)).toEqual([0, 0, 1, 1, 1, 1, 0, 0]);
    // Across ±π: from 3.0 to −3.0 is 0.28 rad the short way, not 6 rad back round.
    const w = Float64Array.from([3.0, 1, 1, -3.0]);
    holdOverStands(w, Int32Array.of(1, 3), new Uint8Array(4));
    expect(Math.abs(w[2] - w[1])).toBeLessThan(0.1);
  });

  it('holds the value inside where the stand reaches an end, and keeps zero exactly', () => {
    const v = Float64Array.from([0.3, 0.6, 2, -1, 0]);
    holdOverStands(v, Int32Array.of(2, 5), new Uint8Array(5));
    expect(Array.from(v)).toEqual([0.3, 0.6, 0.6, 0.6, 0.6]);
    const head = Float64Array.from([5, 5, 0.7, 0.8]);
    holdOverStands(head, Int32Array.of(0, 2), new Uint8Array(4));
    expect(Array.from(head)).toEqual([0.7, 0.7, 0.7, 0.8]);
    const zero = new Float64Array(6);
    holdOverStands(zero, Int32Array.of(1, 4), new Uint8Array(6));
    expect(zero.every((x) => Object.is(x, 0))).toBe(true);
  });
});

describe('standTurnSpread (npm run random: a body turned within a stand)', () => {
  it('is null for a clip without stands (the sample walks from its first frame to its last)', () => {
    const motion = generateSampleWalk().motion;
    const analysis = analyzeMotion(motion);
    expect(editBase(analysis).stands.length).toBe(0);
    expect(
      standTurnSpread(
        analysis,
        motion,
        Array.from({ length: motion.frameCount }, (_, f) => f),
      ),
    ).toBeNull();
  });
});

/** Yaw (radians) of the motion root's world rotation at every frame. */
function rootYaw(motion: Motion, root: number): Float64Array {
  const { rot } = rootTrack(motion, root);
  return Float64Array.from({ length: motion.frameCount }, (_, f) => yawOf(rot, f * 4));
}

describe.skipIf(!existsSync(MOCAP))('a stand keeps its heading (../shared/mocap)', () => {
  it('cmu_131_01, 6 handles, the end handle moved 18 cm: the closing stand does not spin', () => {
    // The closing stand sways 2 cm along a 26 cm segment whose spline turns 142° in 4
    // frames; the move put that turn 40 frames earlier on the edited spline. Until
    // 2026-12-21 the standing body turned 135° away and back (19° a frame, the turn limit)
    // while both feet stayed planted.
    const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_131_01.bvh'), 'utf8')).motion;
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
    const stands = editBase(analysis).stands;
    const closing = stands[stands.length - 2];
    expect(stands[stands.length - 1]).toBe(motion.frameCount);
    expect(motion.frameCount - closing).toBeGreaterThan(100);
    const r = applyEdit(
      analysis,
      editDoc(analysis, 'footpath', [{ index: 5, dx: -2.85, dz: -1.61 }]),
    );
    const yawIn = rootYaw(motion, analysis.motionRoot);
    const yawOut = rootYaw(r.motion, analysis.motionRoot);
    // The turn the edit adds to the body at each output frame of the stand.
    const added: number[] = [];
    r.report.frameMap.forEach((f, o) => {
      if (f < closing) return;
      const d = yawOut[o] - yawIn[f];
      added.push(Math.atan2(Math.sin(d), Math.cos(d)));
    });
    expect(added.length).toBeGreaterThan(100);
    const spread = Math.max(...added) - Math.min(...added);
    expect(spread).toBeLessThan((5 * Math.PI) / 180);
    expect(r.report.metrics.output.reach.frames).toBe(0);
    // npm run random's measure of it (the largest spread over the four stands, degrees), and
    // of the same edit with nothing moved.
    expect(standTurnSpread(analysis, r.motion, r.report.frameMap)).toBeLessThan(5);
    const none = applyEdit(analysis, editDoc(analysis, 'footpath', []));
    expect(standTurnSpread(analysis, none.motion, none.report.frameMap)).toBeLessThan(1e-9);
  });

  it('cmu_131_01, 8 handles, the middle ones bent aside: a stand the edit stretches is not held', () => {
    // Handles 6 and 7 lie in the closing stand, and the bend pulls handle 6 62 cm aside: that
    // stand must travel. Held like a stand left standing, its body faced off the path and
    // 26 leg-frames missed their foot target (every stand held, 2026-12-21).
    const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_131_01.bvh'), 'utf8')).motion;
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 8 });
    const bend = QUALITY_EDITS.find((e) => e.name === 'bend 15%')!;
    const r = applyEdit(analysis, editDoc(analysis, 'footpath', bend.moves(analysis)));
    const out = r.report.metrics.output;
    expect(out.reach.frames).toBe(0);
    expect(out.cycleSpeeds!.every((c) => inSpeedBand(c.ratio))).toBe(true);
  });
});

describe.skipIf(!existsSync(MOCAP))(
  'a standing body faces as its own stand frames say (../shared/mocap)',
  () => {
    const load = (controls: number) => {
      const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_131_01.bvh'), 'utf8')).motion;
      return analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls });
    };
    /** Issue 4's targets (cycles, skate, joint step) met and every foot reached. */
    const expectTargetsMet = (r: EditResult) => {
      const { input, output } = r.report.metrics;
      expect(inSpeedBand(output.speedRatio!.min) && inSpeedBand(output.speedRatio!.max)).toBe(true);
      expect(output.skate.meanCm).toBeLessThanOrEqual(input.skate.meanCm);
      expect(output.poseMaxDeltaDeg).toBeLessThanOrEqual(input.poseMaxDeltaDeg + 1e-6);
      expect(output.pathFidelity!.meanCm).toBeLessThan(5);
      expect(output.reach.frames).toBe(0);
    };
    const spread = (analysis: ReturnType<typeof load>, r: EditResult) =>
      standTurnSpread(analysis, r.motion, r.report.frameMap) ?? NaN;
    const plainAndTurned = (analysis: ReturnType<typeof load>, doc: ReturnType<typeof editDoc>) => {
      try {
        setStandBodies(false);
        const plain = applyEdit(analysis, doc);
        setStandBodies(true);
        return { plain, turned: applyEdit(analysis, doc) };
      } finally {
        setStandBodies(true);
      }
    };

    it('cmu_131_01, 6 handles, handle 2 moved 43 cm: the turn on the spot turns when the body does', () => {
      // The landing raced 30–76 source frames ahead through the turn on the spot (352–445),
      // and the slide heading, held over it from the walk out to the walk back, turned the
      // standing body up to 100° ahead of its own turn.
      const analysis = load(6);
      const doc = editDoc(analysis, 'footpath', [{ index: 2, dx: 3.41, dz: -6.47 }]);
      const { plain, turned } = plainAndTurned(analysis, doc);
      expect(spread(analysis, plain)).toBeGreaterThan(90);
      expect(spread(analysis, turned)).toBeLessThan(30);
      expectTargetsMet(turned);
    });

    it('cmu_131_01, 6 handles, the end handle moved 43 cm: the stretched closing stand keeps the turn it walked in with', () => {
      // The move stretches the closing stand's spline (it must travel), and its body turned
      // with the stretched tangent: 186° within the stand, both feet planted.
      const analysis = load(6);
      const doc = editDoc(analysis, 'footpath', [
        { index: 3, dx: 0.43, dz: -0.1 },
        { index: 5, dx: -5.65, dz: -4.76 },
      ]);
      const { plain, turned } = plainAndTurned(analysis, doc);
      expect(spread(analysis, plain)).toBeGreaterThan(150);
      expect(spread(analysis, turned)).toBeLessThan(10);
      expectTargetsMet(turned);
    });

    it('cmu_131_01, 8 handles, S-curve: where turning the bodies misses a target, the plain placement stays', () => {
      // Turning the body turns the plants' contacts with it: here a cycle strode 1.106.
      // Without the second landing (setStrideAims), which strides that cycle within the band.
      const analysis = load(8);
      const edit = QUALITY_EDITS.find((e) => e.name === 'S-curve')!;
      const doc = editDoc(analysis, 'footpath', edit.moves(analysis));
      try {
        setStrideAims(false);
        const { plain, turned } = plainAndTurned(analysis, doc);
        const { min, max } = turned.report.metrics.output.speedRatio!;
        expect(inSpeedBand(min) && inSpeedBand(max)).toBe(true);
        expect(Array.from(turned.motion.data)).toEqual(Array.from(plain.motion.data));
      } finally {
        setStrideAims(true);
      }
      // With it the turned bodies meet every target, and turn less within the stands.
      const { plain, turned } = plainAndTurned(analysis, doc);
      expectTargetsMet(turned);
      expect(spread(analysis, turned)).toBeLessThan(spread(analysis, plain));
    });
  },
);
