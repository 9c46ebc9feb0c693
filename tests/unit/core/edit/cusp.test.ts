import { describe, expect, it } from 'vitest';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import { headingDirector } from '../../../../src/core/edit/base';
import { applyEdit } from '../../../../src/core/edit/pipeline';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import type { Motion } from '../../../../src/core/motion/types';
import { generateSampleWalk } from '../../../../src/core/sample/walk';
import { editDoc, sample } from './fixtures';

describe('headingDirector (a reference heading through a cusp)', () => {
  it('turns the headings after a flip by π, so each step stays within π/2', () => {
    const raw = [0.1, 0.12, 0.15, 0.15 + Math.PI - 0.02, 0.15 + Math.PI - 0.01, 0.2 - Math.PI];
    const h = Float64Array.from(raw);
    headingDirector(h, 1, 0, h.length);
    for (let i = 1; i < h.length; i++) {
      const step = Math.atan2(Math.sin(h[i] - h[i - 1]), Math.cos(h[i] - h[i - 1]));
      expect(Math.abs(step)).toBeLessThan(0.1);
    }
    // The flipped ones moved by exactly ±π; the others kept their values bit for bit.
    expect(h.slice(0, 3)).toEqual(Float64Array.from(raw.slice(0, 3)));
    expect(h[3]).toBe(raw[3] - Math.PI);
    expect(Math.abs(h[5] - raw[5])).toBe(Math.PI);
  });

  it('leaves a smooth turn (even one past ±π) as it is', () => {
    const raw = Array.from({ length: 50 }, (_, i) =>
      Math.atan2(Math.sin(i * 0.2), Math.cos(i * 0.2)),
    );
    const h = Float64Array.from(raw);
    headingDirector(h, 1, 0, h.length);
    expect(h).toEqual(Float64Array.from(raw));
  });
});

/**
 * The sample walk played forwards, then backwards to its start (a walk back the same way,
 * facing forward): with 5 handles the middle one sits where the path doubles back, so the
 * spline's tangent flips there (a cusp).
 */
function thereAndBack(): Motion {
  const walk = generateSampleWalk({ frames: 301, hop: false, turnDeg: 0 }).motion;
  const C = walk.skeleton.channelCount,
    F = walk.frameCount;
  const data = new Float64Array((2 * F - 1) * C);
  for (let f = 0; f < 2 * F - 1; f++) {
    const s = f < F ? f : 2 * F - 2 - f;
    data.set(walk.data.subarray(s * C, (s + 1) * C), f * C);
  }
  return { ...walk, frameCount: 2 * F - 1, data };
}

describe('editing a path that doubles back (a cusp of the spline)', () => {
  const motion = thereAndBack();
  const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 5 });
  const length = analysis.path.segmentLengths.reduce((a, b) => a + b, 0);

  it('the cusp is there: the middle handle is the turning point', () => {
    const p = analysis.path.controlPoints;
    expect(Math.abs(analysis.path.controlFrames[2] - 300)).toBeLessThanOrEqual(1);
    expect(Math.hypot(p[6] - p[2], p[7] - p[3])).toBeLessThan(0.01 * length);
  });

  it('no handle moved: the output is the input exactly', () => {
    for (const method of ['footpath', 'naive'] as const) {
      const r = applyEdit(analysis, editDoc(analysis, method, []));
      let worst = 0;
      for (let i = 0; i < motion.data.length; i++)
        worst = Math.max(worst, Math.abs(r.motion.data[i] - motion.data[i]));
      expect(worst).toBe(0);
    }
  });

  // Handles 1–3 moved by 5–10 % of the path: the frames near the cusp slide across it, or
  // the edited spline's cusp moves off the original's; the body used to spin round there.
  it.each([
    [1, 0.05, 0],
    [1, 0.1, 0],
    [2, 0.05, 0],
    [3, -0.05, 0.02],
  ])(
    'handle %i moved by (%f, %f) × length: no joint turns faster than in the input',
    (i, dx, dz) => {
      for (const method of ['footpath', 'naive'] as const) {
        const moves = [{ index: i, dx: dx * length, dz: dz * length }];
        const m = applyEdit(analysis, editDoc(analysis, method, moves)).report.metrics;
        expect(m.output.poseMaxDeltaDeg).toBeLessThanOrEqual(m.input.poseMaxDeltaDeg + 1e-6);
        if (method === 'footpath')
          expect(m.output.skate.meanCm).toBeLessThanOrEqual(m.input.skate.meanCm * 1.25 + 0.01);
      }
    },
  );
});

describe('a heading that lags the tangent across a seam', () => {
  it('keeps its lag over an inserted cycle instead of snapping round at the seam', () => {
    // Handle 2 dragged 4 m out on the 6-handle sample: the edited curve turns faster than
    // the clip ever did, so the heading lags it (base.maxTurnStep); a cycle inserted there
    // used to let the hips snap 55° round in the seam's one frame.
    const walk = sample().sample.motion;
    const analysis = analyzeMotion(walk, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
    const moves = [
      { index: 3, dx: -83.375, dz: 89.546 },
      { index: 0, dx: 22.181, dz: -51.946 },
      { index: 2, dx: 283.558, dz: 319.274 },
    ];
    const r = applyEdit(analysis, editDoc(analysis, 'footpath', moves)).report;
    expect(r.splices.filter((s) => s.kind === 'inserted').length).toBeGreaterThan(0);
    expect(r.metrics.output.poseMaxDeltaDeg).toBeLessThanOrEqual(
      r.metrics.input.poseMaxDeltaDeg + 1e-6,
    );
  });
});
