import { describe, expect, it } from 'vitest';
import { applyEdit } from '../../../../src/core/edit/pipeline';
import { computeMetrics } from '../../../../src/core/metrics/metrics';
import { editDoc, sampleAnalysis } from './fixtures';

/** Every middle handle moved sideways (a bend), as the bench does. */
function bendMoves(a: ReturnType<typeof sampleAnalysis>, fraction: number) {
  const p = a.path.controlPoints;
  const N = p.length >> 1;
  const L = a.path.segmentLengths.reduce((s, x) => s + x, 0);
  const moves = [];
  for (let i = 1; i < N - 1; i++) {
    const dx = p[(i + 1) * 2] - p[(i - 1) * 2],
      dz = p[(i + 1) * 2 + 1] - p[(i - 1) * 2 + 1];
    const n = Math.hypot(dx, dz) || 1;
    moves.push({ index: i, dx: (-dz / n) * fraction * L, dz: (dx / n) * fraction * L });
  }
  return moves;
}

describe('footpathPlants feet (the output feet from the solved ankles)', () => {
  it('give the same skate as FK of the written motion', () => {
    const analysis = sampleAnalysis();
    for (const fraction of [0.05, 0.15]) {
      const res = applyEdit(analysis, editDoc(analysis, 'footpath', bendMoves(analysis, fraction)));
      // Metrics from the written BVH channels alone (Euler → quaternion → FK of the feet).
      const viaFk = computeMetrics({
        motion: res.motion,
        analysis,
        frameMap: res.report.frameMap,
      });
      const planted = res.report.metrics.output.skate;
      expect(Math.abs(planted.meanCm - viaFk.skate.meanCm)).toBeLessThan(1e-6);
      expect(Math.abs(planted.p95Cm - viaFk.skate.p95Cm)).toBeLessThan(1e-6);
      expect(Math.abs(planted.cmPerMetre - viaFk.skate.cmPerMetre)).toBeLessThan(1e-4);
      for (const side of ['left', 'right'] as const) {
        expect(planted[side].frames).toBe(viaFk.skate[side].frames);
        expect(planted[side].frames).toBeGreaterThan(50);
        expect(Math.abs(planted[side].meanCm - viaFk.skate[side].meanCm)).toBeLessThan(1e-6);
      }
    }
  });
});
