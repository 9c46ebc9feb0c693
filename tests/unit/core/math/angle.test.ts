import { describe, expect, it } from 'vitest';
import { angleDifference, headingOf } from '../../../../src/core/math/angle';

describe('angleDifference', () => {
  it('measures turns across ±180° (signed, left turn positive)', () => {
    expect(angleDifference(Math.PI - 0.1, -Math.PI + 0.1)).toBeCloseTo(-0.2, 12);
    expect(angleDifference(-Math.PI + 0.1, Math.PI - 0.1)).toBeCloseTo(0.2, 12);
    expect(angleDifference(0.3, 0.1)).toBeCloseTo(0.2, 12);
    expect(angleDifference(0.1 + 6 * Math.PI, 0.3)).toBeCloseTo(-0.2, 12);
  });

  it('stays in (−π, π]', () => {
    expect(angleDifference(Math.PI, 0)).toBe(Math.PI);
    expect(angleDifference(0, Math.PI)).toBe(Math.PI);
    for (let a = -10; a <= 10; a += 0.37) {
      for (let b = -10; b <= 10; b += 0.53) {
        const d = angleDifference(a, b);
        expect(d).toBeGreaterThan(-Math.PI);
        expect(d).toBeLessThanOrEqual(Math.PI);
        expect(Math.cos(d)).toBeCloseTo(Math.cos(a - b), 12);
        expect(Math.sin(d)).toBeCloseTo(Math.sin(a - b), 12);
      }
    }
  });

  it('gives the bits of the plain remainder formula, also at and beyond ±2π', () => {
    // The remainder is skipped below 2π in magnitude; the result must not change.
    const reference = (a: number, b: number): number => {
      let d = (a - b) % (2 * Math.PI);
      if (d > Math.PI) d -= 2 * Math.PI;
      else if (d <= -Math.PI) d += 2 * Math.PI;
      return d;
    };
    const tau = 2 * Math.PI;
    const values = [
      0,
      -0,
      1e-300,
      Math.PI,
      -Math.PI,
      tau,
      -tau,
      tau - 1e-15,
      7,
      -13.5,
      1e6,
      Infinity,
      NaN,
    ];
    for (const a of values) {
      for (const b of values) expect(Object.is(angleDifference(a, b), reference(a, b))).toBe(true);
    }
  });
});

describe('headingOf', () => {
  it('measures from +Z towards +X, and gives 0 for no direction', () => {
    expect(headingOf(0, 1)).toBe(0);
    expect(headingOf(1, 0)).toBeCloseTo(Math.PI / 2, 15);
    expect(headingOf(-1, 0)).toBeCloseTo(-Math.PI / 2, 15);
    expect(Math.abs(headingOf(0, -1))).toBeCloseTo(Math.PI, 15);
    expect(headingOf(0, 0)).toBe(0);
    expect(headingOf(-0, -0)).toBe(0);
  });
});
