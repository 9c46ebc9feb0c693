import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { quantile } from '../../../../src/core/math/quantile';

/** Oracle: sort a copy and interpolate linearly at q·(n−1). */
function sortedQuantile(values: Float64Array, q: number): number {
  if (values.length === 0) return 0;
  const sorted = Float64Array.from(values).sort();
  const pos = Math.min(Math.max(q, 0), 1) * (sorted.length - 1);
  const lo = Math.floor(pos);
  const hi = Math.min(lo + 1, sorted.length - 1);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo);
}

describe('quantile', () => {
  it('gives the order statistics of a small sample without reordering it', () => {
    const v = Float64Array.from([5, 1, 4, 2, 3]);
    expect(quantile(v, 0)).toBe(1);
    expect(quantile(v, 0.5)).toBe(3);
    expect(quantile(v, 1)).toBe(5);
    expect(quantile(v, 0.125)).toBe(1.5); // pos 0.5 between 1 and 2
    expect(quantile(v, -1)).toBe(1); // q clamped
    expect(quantile(v, 2)).toBe(5);
    expect(Array.from(v)).toEqual([5, 1, 4, 2, 3]);
    expect(quantile(new Float64Array(0), 0.5)).toBe(0);
    expect(quantile([7], 0.95)).toBe(7);
  });

  it('equals the sort-based quantile, duplicates included, and leaves its input alone', () => {
    fc.assert(
      fc.property(
        fc.array(fc.integer({ min: 0, max: 20 }), { minLength: 0, maxLength: 60 }),
        fc.double({ min: 0, max: 1, noNaN: true }),
        (ints, q) => {
          const v = Float64Array.from(ints, (i) => i * 0.37);
          const copy = v.slice();
          expect(quantile(v, q)).toBe(sortedQuantile(v, q));
          expect(v).toEqual(copy);
        },
      ),
      { numRuns: 300, seed: 7 },
    );
  });

  it('equals the sort-based quantile on mostly-zero samples, with and without negatives', () => {
    // The foot slides of planted feet: mostly exact zeros, so the quantile often falls on
    // them, on the first non-zero value, or between the two.
    fc.assert(
      fc.property(
        fc.array(fc.integer({ min: -3, max: 12 }), { minLength: 1, maxLength: 80 }),
        fc.boolean(),
        fc.double({ min: 0, max: 1, noNaN: true }),
        (ints, signed, q) => {
          const v = Float64Array.from(ints, (i) =>
            i > 4 ? (i - 4) * 0.61 : i < 0 && signed ? i : 0,
          );
          expect(quantile(v, q)).toBe(sortedQuantile(v, q));
        },
      ),
      { numRuns: 500, seed: 11 },
    );
    const v = Float64Array.from([0, 0, 0, 0, 2, 0, 0, 0, 0, 0]); // pos 8.55: between 0 and 2
    expect(quantile(v, 0.95)).toBeCloseTo(1.1, 12);
    expect(quantile(v, 0.5)).toBe(0);
  });

  it('works after a larger call grew its scratch (no stale values leak in)', () => {
    const big = Float64Array.from({ length: 500 }, (_, i) => 1000 - i);
    expect(quantile(big, 0)).toBe(501);
    expect(quantile([3, 1, 2], 1)).toBe(3);
  });
});
