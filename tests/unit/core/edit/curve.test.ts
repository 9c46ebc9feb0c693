import { describe, expect, it } from 'vitest';
import {
  buildCurve,
  pointAtFraction,
  sameSegment,
  sampleCurve,
  segmentParameter,
} from '../../../../src/core/edit/curve';

// Control points spaced unevenly so that u is far from proportional to arc length.
const P = Float64Array.of(0, 0, 1, 0, 6, 2, 7, 8, 7.5, 12);

describe('edit curve (arc-length placement, design §2.2)', () => {
  const curve = buildCurve(P, 0);

  it('fraction 0 and 1 are the segment ends', () => {
    const out = new Float64Array(3);
    for (let k = 0; k < 4; k++) {
      pointAtFraction(out, 0, curve, k, 0);
      expect(out[0]).toBeCloseTo(P[k * 2], 12);
      expect(out[1]).toBeCloseTo(P[k * 2 + 1], 12);
      pointAtFraction(out, 0, curve, k, 1);
      expect(out[0]).toBeCloseTo(P[k * 2 + 2], 12);
      expect(out[1]).toBeCloseTo(P[k * 2 + 3], 12);
    }
  });

  it('maps an arc-length fraction to the point that far along the segment', () => {
    for (let k = 0; k < 4; k++) {
      const L = curve.spline.segmentLength(k);
      expect(curve.lengths[k]).toBe(L);
      for (const phi of [0.1, 0.25, 0.5, 0.8]) {
        const u = segmentParameter(curve, k, phi);
        const s = curve.spline.segmentArcLength(k, 0, u);
        expect(Math.abs(s / L - phi)).toBeLessThan(2e-4);
      }
    }
  });

  it('heading is the tangent direction (sin h, cos h)', () => {
    const out = new Float64Array(3);
    const d = new Float64Array(2);
    pointAtFraction(out, 0, curve, 2, 0.5);
    const u = segmentParameter(curve, 2, 0.5);
    curve.spline.derivativeSegment(d, 2, u);
    const n = Math.hypot(d[0], d[1]);
    expect(Math.sin(out[2])).toBeCloseTo(d[0] / n, 12);
    expect(Math.cos(out[2])).toBeCloseTo(d[1] / n, 12);
  });

  it('reuses untouched segments bit for bit after a move', () => {
    const moved = P.slice();
    moved[8] += 3; // last point: segments 2 and 3 depend on it
    const edited = buildCurve(moved, 0, curve);
    expect(sameSegment(P, moved, 5, 0)).toBe(true);
    expect(sameSegment(P, moved, 5, 2)).toBe(false);
    const a = new Float64Array(3),
      b = new Float64Array(3);
    for (const phi of [0, 0.3, 0.77, 1]) {
      pointAtFraction(a, 0, curve, 0, phi);
      pointAtFraction(b, 0, edited, 0, phi);
      expect(Array.from(b)).toEqual(Array.from(a));
    }
    expect(edited.lengths[2]).not.toBe(curve.lengths[2]);
  });

  it('samples densely through every control point', () => {
    const m = sampleCurve(curve, 8);
    expect(m.length).toBe((4 * 8 + 1) * 2);
    for (let k = 0; k < 5; k++) {
      expect(m[k * 16]).toBeCloseTo(P[k * 2], 12);
      expect(m[k * 16 + 1]).toBeCloseTo(P[k * 2 + 1], 12);
    }
  });
});
