import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { computeMetrics, poseDeltaPerFrame } from '../../../../src/core/metrics/metrics';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');
const CLIPS = [
  'cmu_16_11.bvh',
  'cmu_01_01.bvh',
  'bandai2_walk_normal_001.bvh',
  'mixamo_Walk-In-Circle.bvh',
];

describe.skipIf(!existsSync(MOCAP))('computeMetrics on real clips (../shared/mocap)', () => {
  for (const name of CLIPS) {
    it(`${name}: the input measures itself consistently`, () => {
      const { motion } = parseBvh(readFileSync(path.join(MOCAP, name), 'utf8'));
      const analysis = analyzeMotion(motion);
      expect(analysis.feet).not.toBeNull();
      const m = computeMetrics({ motion, analysis, targetCurve: analysis.path.points });

      // Every cycle of the input, measured on itself, runs at exactly its own λ.
      expect(m.cycleSpeeds!.length).toBe(
        analysis.cycles.filter((c) => c.lambda >= 0.05 * analysis.legLength).length,
      );
      expect(m.speedRatio!.min).toBeCloseTo(1, 12);
      expect(m.speedRatio!.max).toBeCloseTo(1, 12);
      // Bones: the input is its own reference.
      expect(m.boneLengthMaxError).toBeLessThan(1e-9);
      // Skate: the mocap noise floor, small but not zero (1 cm per contact frame is a lot).
      expect(m.skate.left.frames).toBeGreaterThan(0);
      expect(m.skate.meanCm).toBeGreaterThan(0);
      expect(m.skate.meanCm).toBeLessThan(1);
      // Pose continuity is the per-frame curve's max after the first motion frame.
      const per = poseDeltaPerFrame(new Float64Array(motion.frameCount), analysis.pose);
      const first = analysis.firstFrame ?? 0;
      let max = 0;
      for (let f = first + 1; f < per.length; f++) max = Math.max(max, per[f]);
      expect(m.poseMaxDeltaDeg).toBe(max);
      // The averaged path stays near the path it averages (within a few cm).
      expect(m.pathFidelity!.meanCm).toBeLessThan(5);

      // The FK route (no analysis reuse) measures the same feet as the analysis did.
      const copy = { ...motion, data: motion.data.slice() };
      const viaFk = computeMetrics({ motion: copy, pose: analysis.pose, analysis });
      expect(viaFk.skate.meanCm).toBeCloseTo(m.skate.meanCm, 9);
      expect(viaFk.skate.p95Cm).toBeCloseTo(m.skate.p95Cm, 9);
      expect(viaFk.travelCm).toBeCloseTo(m.travelCm, 6);
    });
  }
});
