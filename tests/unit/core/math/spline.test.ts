import { describe, expect, it } from 'vitest';
import { CardinalSpline, SplineError } from '../../../../src/core/math/spline';

const pts = (...xz: number[]) => new Float64Array(xz);
const out = () => new Float64Array(2);

/** Composite Simpson of |p'| over every segment with n steps each: an independent reference. */
function simpsonLength(sp: CardinalSpline, n: number): number {
  const d = out();
  let total = 0;
  for (let k = 0; k < sp.segments; k++) {
    const f = (u: number) => Math.hypot(...sp.derivativeSegment(d, k, u));
    let sum = f(0) + f(1);
    for (let i = 1; i < n; i++) sum += (i % 2 === 1 ? 4 : 2) * f(i / n);
    total += sum / (3 * n);
  }
  return total;
}

describe('CardinalSpline eq. (4) by hand', () => {
  // p0..p3 = (0,0), (1,0), (2,1), (3,3); segment 1 runs p1 → p2 with p0, p3 as neighbours.
  const P = pts(0, 0, 1, 0, 2, 1, 3, 3);
  it.each([
    [0, 0.5, 0.375], // s = 1/2: p(½) = (−s·p0 + (4+s)·p1 + (4+s)·p2 − s·p3)/8
    [0.5, 0.25, 0.4375],
  ])('tension %s (s = %s): p(0) = p1, p(1) = p2, p(½) by hand', (t, s, zHalf) => {
    const sp = new CardinalSpline(P, t);
    expect(sp.s).toBe(s);
    expect(Array.from(sp.evaluateSegment(out(), 1, 0))).toEqual([1, 0]);
    const end = sp.evaluateSegment(out(), 1, 1);
    expect(end[0]).toBeCloseTo(2, 15);
    expect(end[1]).toBeCloseTo(1, 15);
    const mid = sp.evaluateSegment(out(), 1, 0.5);
    expect(mid[0]).toBeCloseTo(1.5, 15);
    expect(mid[1]).toBeCloseTo(zHalf, 15);
    // eq. (3): p'(0) = s(p2 − p0), p'(1) = s(p3 − p1)
    const d0 = sp.derivativeSegment(out(), 1, 0);
    expect(d0[0]).toBeCloseTo(s * 2, 15);
    expect(d0[1]).toBeCloseTo(s * 1, 15);
    const d1 = sp.derivativeSegment(out(), 1, 1);
    expect(d1[0]).toBeCloseTo(s * 2, 15);
    expect(d1[1]).toBeCloseTo(s * 3, 15);
    // global U = 1.5 is the same point
    expect(Array.from(sp.evaluate(out(), 1.5))).toEqual(Array.from(mid));
  });

  it('derivative matches a central difference of evaluate', () => {
    const sp = new CardinalSpline(P, 0.2);
    const a = out(),
      b = out(),
      d = out();
    for (const U of [0.1, 0.7, 1.3, 2.9]) {
      const h = 1e-6;
      sp.evaluate(a, U - h);
      sp.evaluate(b, U + h);
      sp.derivative(d, U);
      expect(d[0]).toBeCloseTo((b[0] - a[0]) / (2 * h), 8);
      expect(d[1]).toBeCloseTo((b[1] - a[1]) / (2 * h), 8);
    }
  });
});

describe('joins and ends', () => {
  it('C¹: position and tangent agree at every join', () => {
    const sp = new CardinalSpline(pts(0, 0, 2, 1, 3, 4, 1, 6, -2, 5, -3, 2), 0.3);
    for (let k = 0; k + 1 < sp.segments; k++) {
      const p1 = sp.evaluateSegment(out(), k, 1),
        p2 = sp.evaluateSegment(out(), k + 1, 0);
      const d1 = sp.derivativeSegment(out(), k, 1),
        d2 = sp.derivativeSegment(out(), k + 1, 0);
      for (let c = 0; c < 2; c++) {
        expect(p1[c]).toBeCloseTo(p2[c], 14);
        expect(d1[c]).toBeCloseTo(d2[c], 14);
      }
    }
  });

  it('reflected end phantoms: the end tangent is (1 − t) × the end chord', () => {
    const t = 0.2;
    const sp = new CardinalSpline(pts(0, 0, 2, 1, 3, 4), t);
    const d0 = sp.derivative(out(), 0);
    expect(d0[0]).toBeCloseTo((1 - t) * 2, 14);
    expect(d0[1]).toBeCloseTo((1 - t) * 1, 14);
    const dn = sp.derivative(out(), 2);
    expect(dn[0]).toBeCloseTo((1 - t) * 1, 14);
    expect(dn[1]).toBeCloseTo((1 - t) * 3, 14);
    expect(sp.heading(0)).toBeCloseTo(Math.atan2(2, 1), 14);
  });

  it('segment k depends only on points k−1 … k+2', () => {
    const a = pts(0, 0, 1, 0, 2, 1, 3, 3, 4, 2, 6, 0);
    const b = a.slice();
    b[10] = 9; // move the last point: segments 0 and 1 unchanged
    const sa = new CardinalSpline(a),
      sb = new CardinalSpline(b);
    for (const U of [0, 0.3, 1, 1.7])
      expect(Array.from(sb.evaluate(out(), U))).toEqual(Array.from(sa.evaluate(out(), U)));
    expect(sb.segmentLength(1)).toBe(sa.segmentLength(1));
    expect(Array.from(sb.evaluate(out(), 3.5))).not.toEqual(Array.from(sa.evaluate(out(), 3.5)));
  });

  it('one or two points, clamping, bad input', () => {
    const one = new CardinalSpline(pts(3, 4));
    expect(Array.from(one.evaluate(out(), 0.5))).toEqual([3, 4]);
    expect(one.length()).toBe(0);
    const two = new CardinalSpline(pts(0, 0, 3, 4));
    expect(two.length()).toBeCloseTo(5, 13); // straight, uniform
    const mid = two.evaluate(out(), 0.5);
    expect(mid[0]).toBeCloseTo(1.5, 15);
    expect(mid[1]).toBeCloseTo(2, 15);
    expect(Array.from(two.evaluate(out(), -1))).toEqual([0, 0]);
    expect(Array.from(two.evaluate(out(), 7))).toEqual(Array.from(two.evaluate(out(), 1)));
    expect(() => new CardinalSpline(pts())).toThrow(SplineError);
    expect(() => new CardinalSpline(pts(1, 2, 3))).toThrow(SplineError);
    expect(() => new CardinalSpline(pts(1, NaN))).toThrow(/non-finite/);
    const src = pts(0, 0, 1, 1);
    const sp = new CardinalSpline(src);
    src[0] = 5; // the spline keeps its own copy
    expect(sp.evaluate(out(), 0)[0]).toBe(0);
  });
});

describe('arc length', () => {
  it('straight line, equal spacing: exact; uneven spacing: still the distance', () => {
    const even = new CardinalSpline(pts(0, 0, 1, 2, 2, 4, 3, 6, 4, 8));
    expect(Math.abs(even.length() - Math.hypot(4, 8)) / Math.hypot(4, 8)).toBeLessThan(1e-13);
    const uneven = new CardinalSpline(pts(0, 0, 1, 1, 2.5, 2.5, 3, 3, 4.2, 4.2));
    expect(Math.abs(uneven.length() - 4.2 * Math.SQRT2) / (4.2 * Math.SQRT2)).toBeLessThan(1e-12);
    for (let k = 0; k < 4; k++) expect(uneven.segmentLength(k)).toBeGreaterThan(0);
  });

  it('quadrature agrees with a 20000-step Simpson integration of the same spline to 1e-10', () => {
    const sp = new CardinalSpline(pts(0, 0, 2, 1, 3, 4, 1, 6, -2, 5, -3, 2, -8, 0), 0);
    const ref = simpsonLength(sp, 20000);
    expect(Math.abs(sp.length() - ref) / ref).toBeLessThan(1e-10);
  });

  it('a circular arc sampled every 0.5°: length = r·θ within 1e-6 relative', () => {
    // Catmull–Rom reproduces a circle to O(Δ⁴) in radius; with Δ = 0.5° the length error
    // (mostly from the chord-direction end tangents) is ~1e-8 relative.
    const r = 7,
      theta = 2.5;
    const n = Math.ceil(theta / ((0.5 * Math.PI) / 180));
    const P = new Float64Array((n + 1) * 2);
    for (let i = 0; i <= n; i++) {
      P[i * 2] = r * Math.cos((i * theta) / n);
      P[i * 2 + 1] = r * Math.sin((i * theta) / n);
    }
    const sp = new CardinalSpline(P, 0);
    expect(Math.abs(sp.length() - r * theta) / (r * theta)).toBeLessThan(1e-6);
    // and the high-accuracy comparison on the same spline
    const ref = simpsonLength(sp, 200);
    expect(Math.abs(sp.length() - ref) / ref).toBeLessThan(1e-10);
  });

  it('paramAtLength inverts arcLengthAt; pointAtLength walks the curve', () => {
    const sp = new CardinalSpline(pts(0, 0, 2, 1, 3, 4, 1, 6, -2, 5, -3, 2), 0.1);
    const L = sp.length();
    for (let i = 0; i <= 50; i++) {
      const s = (L * i) / 50;
      const U = sp.paramAtLength(s);
      expect(U).toBeGreaterThanOrEqual(0);
      expect(U).toBeLessThanOrEqual(5);
      expect(Math.abs(sp.arcLengthAt(U) - s)).toBeLessThan(1e-10 * L);
    }
    expect(sp.paramAtLength(-1)).toBe(0);
    expect(sp.paramAtLength(L * 2)).toBe(5);
    const p = sp.pointAtLength(out(), sp.segmentLength(0));
    expect(p[0]).toBeCloseTo(2, 9);
    expect(p[1]).toBeCloseTo(1, 9);
  });

  it('handles coincident control points (a stop) without NaN', () => {
    // p1 = p2 = p3: Catmull–Rom overshoots and returns inside the zero-chord segments (a small
    // loop), so the length is a little more than the polyline's 2 — but finite and invertible.
    const sp = new CardinalSpline(pts(0, 0, 1, 0, 1, 0, 1, 0, 2, 0));
    const L = sp.length();
    expect(L).toBeGreaterThanOrEqual(2);
    expect(L).toBeLessThan(3);
    for (let i = 0; i <= 20; i++) {
      const U = sp.paramAtLength((L * i) / 20);
      expect(Number.isFinite(U)).toBe(true);
      expect(Math.abs(sp.arcLengthAt(U) - (L * i) / 20)).toBeLessThan(1e-10);
      expect(Number.isFinite(sp.heading(U))).toBe(true);
    }
  });

  it('is fast enough for thousands of frames per edit', () => {
    const N = 10;
    const P = new Float64Array(N * 2);
    for (let i = 0; i < N; i++) {
      P[i * 2] = i * 3;
      P[i * 2 + 1] = Math.sin(i) * 2;
    }
    const sp = new CardinalSpline(P);
    const L = sp.length();
    const o = out();
    const t0 = performance.now();
    for (let i = 0; i < 10000; i++) sp.pointAtLength(o, (L * i) / 10000);
    const ms = performance.now() - t0;
    expect(ms).toBeLessThan(2000); // ~ tens of ms expected; generous for a loaded machine
  });
});
