import { describe, expect, it } from 'vitest';
import { len2, len3 } from '../../../../src/core/math/vec';

describe('vec lengths', () => {
  it('agree with Math.hypot', () => {
    expect(len2(3, 4)).toBe(5);
    expect(len3(2, 3, 6)).toBe(7);
    for (let i = 1; i < 50; i++) {
      const x = Math.sin(i) * i,
        y = Math.cos(3 * i) * 0.1,
        z = -i / 7;
      expect(len2(x, z)).toBeCloseTo(Math.hypot(x, z), 12);
      expect(len3(x, y, z)).toBeCloseTo(Math.hypot(x, y, z), 12);
    }
    expect(len3(0, 0, 0)).toBe(0);
  });
});
