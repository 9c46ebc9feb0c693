import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { legChainLengths, solveLegIK } from '../../../../src/core/ik/twoBone';
import { jointChainPositions } from '../../../../src/core/motion/fk';
import { poseFromMotion } from '../../../../src/core/motion/pose';
import { findFeet } from '../../../../src/core/motion/skeleton';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');
const CLIPS = [
  'cmu_16_11.bvh',
  'cmu_131_01.bvh',
  'bandai2_walk_normal_001.bvh',
  'mixamo_Walk-In-Circle.bvh',
];

describe.skipIf(!existsSync(MOCAP))('solveLegIK on real clips (../shared/mocap)', () => {
  for (const name of CLIPS) {
    it(`${name}: identity targets change nothing; moved targets are reached or clamped`, () => {
      const { motion } = parseBvh(readFileSync(path.join(MOCAP, name), 'utf8'));
      const feet = findFeet(motion.skeleton, undefined, motion).feet;
      expect(feet).not.toBeNull();
      const legs = [feet!.left, feet!.right];
      const pose = poseFromMotion(motion);
      const F = pose.frameCount;
      const ankles = Int32Array.of(legs[0].ankle, legs[1].ankle);
      const before = jointChainPositions(motion.skeleton, pose, ankles, 0, F); // F×2×3
      const lrot0 = pose.lrot.slice();

      // Identity: every frame, both legs, target = own ankle, rotation kept.
      let unreached = 0;
      for (let f = 0; f < F; f++) {
        for (let s = 0; s < 2; s++) {
          const o = (f * 2 + s) * 3;
          const r = solveLegIK(motion.skeleton, pose, f, legs[s], before.subarray(o, o + 3), null);
          if (!r.reached) unreached++;
        }
      }
      expect(unreached).toBe(0);
      let maxDiff = 0;
      for (let i = 0; i < lrot0.length; i++) {
        maxDiff = Math.max(maxDiff, Math.abs(pose.lrot[i] - lrot0[i]));
      }
      expect(maxDiff).toBeLessThan(1e-12);

      // Moved: 3 % of the leg forward-ish and up; reached → on target, else on the hip line.
      const ab = legChainLengths(new Float64Array(2), motion.skeleton, pose, 0, legs[0]);
      const step = 0.03 * (ab[0] + ab[1]);
      const misses = new Float64Array(F * 2);
      const targets = new Float64Array(F * 6);
      for (let f = 0; f < F; f++) {
        for (let s = 0; s < 2; s++) {
          const o = (f * 2 + s) * 3;
          targets[o] = before[o] + step;
          targets[o + 1] = before[o + 1] + step;
          targets[o + 2] = before[o + 2] - step;
          const r = solveLegIK(motion.skeleton, pose, f, legs[s], targets.subarray(o, o + 3), null);
          misses[f * 2 + s] = r.miss;
        }
      }
      const after = jointChainPositions(motion.skeleton, pose, ankles, 0, F);
      let reached = 0;
      let worst = 0;
      for (let i = 0; i < F * 2; i++) {
        const o = i * 3;
        const err = Math.hypot(
          after[o] - targets[o],
          after[o + 1] - targets[o + 1],
          after[o + 2] - targets[o + 2],
        );
        // The ankle is `miss` from the target: 0 when reached, else clamped on the hip line.
        worst = Math.max(worst, Math.abs(err - misses[i]));
        if (misses[i] === 0) reached++;
      }
      expect(misses.every(Number.isFinite)).toBe(true);
      expect(worst).toBeLessThan(1e-9 * (ab[0] + ab[1]));
      expect(reached).toBeGreaterThan(F); // most frames reachable
      expect(pose.lrot.every(Number.isFinite)).toBe(true);
    });
  }
});
