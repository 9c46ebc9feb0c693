import { describe, expect, it } from 'vitest';
import { angleDifference } from '../../../../src/core/math/angle';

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
});
