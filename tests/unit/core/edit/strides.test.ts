/**
 * The direct stride layout (strides.layStrides) on a straight carried path without sway,
 * where every chord is its arc and the layout can be worked out by hand.
 */
import { describe, expect, it } from 'vitest';
import type { EditBase } from '../../../../src/core/edit/base';
import {
  SHARED_STRIDE_BAND,
  SHARED_STRIDE_BANDS,
  gapWeights,
  landByKnots,
  layStrides,
  mapScratch,
  type Knots,
  type StrideRuns,
} from '../../../../src/core/edit/strides';
import type { Timeline } from '../../../../src/core/edit/timeline';
import type { CycleRun } from '../../../../src/core/metrics/metrics';

/**
 * A straight carried path of `length` units over length + 1 frames, runs in kept travel; the
 * output frames (one per unit of kept travel unless `frames` maps kept travel to an output
 * frame) only set the runs' frames and so the gaps' speeds (gapWeights).
 */
function straight(
  length: number,
  totalKept: number,
  runs: { ks: number; ke: number; lambda: number }[],
  frames: (kept: number) => number = (k) => Math.round(k),
): { ctx: StrideRuns; knots: Knots } {
  const F = length + 1;
  const carried = new Float64Array(F * 2);
  const carriedArc = new Float64Array(F);
  const carriedCS = new Float64Array(F * 2);
  for (let f = 0; f < F; f++) {
    carried[f * 2] = f;
    carriedArc[f] = f;
    carriedCS[f * 2] = 1;
  }
  // No sway anywhere: every output frame's landed root is its landing point.
  const base = {
    frames: F,
    rel: new Float64Array(F * 3),
    relSlow: new Float64Array(F * 2),
  } as unknown as EditBase;
  const Fo = frames(totalKept) + 1;
  const tl = {
    count: Fo,
    fa: new Int32Array(Fo),
    fb: new Int32Array(Fo),
    w: new Float64Array(Fo),
  } as unknown as Timeline;
  const cycleRuns: CycleRun[] = runs.map((r) => ({
    sourceStart: 0,
    sourceEnd: 1,
    outputStart: frames(r.ks),
    outputEnd: frames(r.ke),
    lambda: r.lambda,
  }));
  const ctx: StrideRuns = {
    base,
    tl,
    carried,
    carriedArc,
    carriedCS,
    runs: cycleRuns,
    ks: Float64Array.from(runs, (r) => r.ks),
    ke: Float64Array.from(runs, (r) => r.ke),
    totalKept,
  };
  const R = runs.length;
  return {
    ctx,
    knots: { k: new Float64Array(2 * R), t: new Float64Array(2 * R), n: 0, end: 0 },
  };
}

describe('stride layout (layStrides)', () => {
  it('on its own λ: one cycle gets its λ, the frames around it share the rest at one stretch', () => {
    // 100 units of path for 100 of kept travel; the cycle covers 20 of travel, λ = 15.
    const { ctx, knots } = straight(100, 100, [{ ks: 10, ke: 30, lambda: 15 }]);
    expect(layStrides(ctx, knots, false)).toBeLessThan(1e-9);
    expect(knots.n).toBe(2);
    expect(Array.from(knots.k)).toEqual([10, 30]);
    // The gaps' 80 of travel take the other 85 units: g = 85 / 80.
    const g = 85 / 80;
    expect(knots.t[0]).toBeCloseTo(10 * g, 2);
    expect(knots.t[1] - knots.t[0]).toBeCloseTo(15, 9);
    expect(knots.t[1] + g * 70).toBeCloseTo(100, 1);
    expect(knots.end).toBe(100); // the frames after it reach the path's end
  });

  it('too little path at the gaps’ bound: the cycles share the ratio nearest 1 that fits', () => {
    // Two cycles of λ = 45 and 60 of gap travel at no less than half the uniform stretch (30
    // units) leave 70 units for 90 of λ: ρ = 7/9 for both.
    const { ctx, knots } = straight(100, 100, [
      { ks: 10, ke: 30, lambda: 45 },
      { ks: 50, ke: 70, lambda: 45 },
    ]);
    const rho = 7 / 9;
    expect(layStrides(ctx, knots)).toBeCloseTo(-Math.log(rho), 2);
    const first = knots.t[1] - knots.t[0],
      second = knots.t[3] - knots.t[2];
    expect(first).toBeCloseTo(second, 9);
    expect(first / 45).toBeLessThanOrEqual(rho + 1e-9); // it fits
    expect(first / 45).toBeGreaterThan(rho - 2e-3);
    expect(knots.t[0]).toBeCloseTo(5, 9); // 10 of travel at stretch ½
    expect(knots.t[2] - knots.t[1]).toBeCloseTo(10, 9);
  });

  it('stops short of the path’s end rather than let the frames after the last cycle glide', () => {
    // One cycle over kept travel 0–98 (uniform arc 98), λ = 10: even at ρ = 2 its chord is
    // held at the stretch bound, 49 units. The 2 of travel after it may take 2 × 2 units (the
    // gaps' upper bound, twice the uniform stretch), not the 51 left: they would glide.
    const { ctx, knots } = straight(100, 100, [{ ks: 0, ke: 98, lambda: 10 }]);
    layStrides(ctx, knots);
    expect(knots.t[1]).toBeCloseTo(49, 9);
    expect(knots.end).toBeCloseTo(49 + 2 * 2, 9);
    const Fo = 1001;
    const sc = mapScratch(Fo, 101);
    for (let o = 0; o < Fo; o++) sc.kept[o] = o / 10;
    landByKnots({ ...ctx, tl: { ...ctx.tl, count: Fo } }, sc, knots, 2);
    const t = (o: number) => sc.landF[o] + sc.landU[o];
    expect(t(980)).toBeCloseTo(49, 9);
    expect(t(1000)).toBeCloseTo(53, 9);
    // (the cubic turning the stretch at the knot may pass the bound by a little on its way)
    for (let o = 981; o <= 1000; o++) expect(t(o) - t(o - 1)).toBeLessThan(0.1 * 2.5);
  });

  it('the frames after the last cycle glide no more than twice their own travel, however long the path', () => {
    // 200 units of path for 100 of kept travel (uniform stretch 2). One cycle over kept
    // 0–98, λ = 10: its chord is held at the stretch bound. The 2 of travel after it may
    // take 2 × 2 units, as on a path of their own length, not 2 × (2 × uniform).
    const { ctx, knots } = straight(200, 100, [{ ks: 0, ke: 98, lambda: 10 }]);
    layStrides(ctx, knots);
    expect(knots.end).toBeCloseTo(knots.t[1] + 2 * 2, 9);
    expect(knots.end).toBeLessThan(200);
  });

  it('shared: the cycle and the frames around it change by one ratio', () => {
    // λ = 19 for 20 of travel, 80 of gaps at their source speed: 99 units for 100 of path.
    // One ratio ρ for all: 19ρ + 80ρ = 100.
    const { ctx, knots } = straight(100, 100, [{ ks: 10, ke: 30, lambda: 19 }]);
    const rho = 100 / 99;
    expect(layStrides(ctx, knots)).toBeCloseTo(Math.log(rho), 4);
    expect(knots.t[0]).toBeCloseTo(10 * rho, 2);
    expect(knots.t[1] - knots.t[0]).toBeCloseTo(19 * rho, 2);
    expect(knots.gapCost).toBeCloseTo(Math.log(rho), 4);
    // On its own λ the gaps alone take the 1 unit: 80g = 81.
    const own = straight(100, 100, [{ ks: 10, ke: 30, lambda: 19 }]);
    expect(layStrides(own.ctx, own.knots, false)).toBeLessThan(1e-9);
    expect(own.knots.t[0]).toBeCloseTo((10 * 81) / 80, 2);
    expect(own.knots.gapCost).toBeCloseTo(Math.log(81 / 80), 4);
  });

  it('shared: the cycles stop at the band’s edge, the gaps take the rest', () => {
    // λ = 15 for 20 of travel: one ratio would be 100/95 (beyond 5 %); the cycle stays at
    // 1.05 (15.75 units) and the 80 of gaps take the other 84.25.
    const { ctx, knots } = straight(100, 100, [{ ks: 10, ke: 30, lambda: 15 }]);
    const band = SHARED_STRIDE_BANDS[1];
    expect(Math.exp(band)).toBeCloseTo(1.05, 12);
    expect(layStrides(ctx, knots, true, band)).toBeCloseTo(band, 4);
    expect(knots.t[1] - knots.t[0]).toBeCloseTo(15.75, 2);
    const g = 84.25 / 80;
    expect(knots.t[0]).toBeCloseTo(10 * g, 2);
    expect(knots.gapCost).toBeCloseTo(Math.log(g), 3);
    // Within the default 7 % one ratio fits: 15ρ + 80ρ = 100.
    expect(Math.exp(SHARED_STRIDE_BAND)).toBeCloseTo(1.07, 12);
    const wide = straight(100, 100, [{ ks: 10, ke: 30, lambda: 15 }]);
    expect(layStrides(wide.ctx, wide.knots)).toBeCloseTo(Math.log(100 / 95), 4);
    expect(wide.knots.t[1] - wide.knots.t[0]).toBeCloseTo((15 * 100) / 95, 2);
  });

  it('shared: a slow gap (a stand) stretches by its weight more than the walk', () => {
    // Kept travel 0–10 plays over output frames 0–40 (a quarter of the walk's speed, weight
    // ¼), the cycle 10–30 and the rest one frame per unit. Level c: the cycle's ratio e^c,
    // the walking tail's e^c, the slow head's e^4c: 10·e^4c + 19·e^c + 70·e^c = 100.
    const frames = (k: number) => (k <= 10 ? Math.round(4 * k) : Math.round(k + 30));
    const { ctx, knots } = straight(100, 100, [{ ks: 10, ke: 30, lambda: 19 }], frames);
    expect(Array.from(gapWeights(ctx))).toEqual([0.25, 1]);
    let lo = 0,
      hi = 0.1;
    for (let it = 0; it < 60; it++) {
      const c = 0.5 * (lo + hi);
      if (10 * Math.exp(4 * c) + 89 * Math.exp(c) > 100) hi = c;
      else lo = c;
    }
    const c = lo;
    expect(layStrides(ctx, knots)).toBeCloseTo(c, 4);
    expect(knots.t[0]).toBeCloseTo(10 * Math.exp(4 * c), 2);
    expect(knots.t[1] - knots.t[0]).toBeCloseTo(19 * Math.exp(c), 2);
    // The weighted stretch is the same for both gaps: ¼·4c = 1·c.
    expect(knots.gapCost).toBeCloseTo(c, 4);
  });

  it('a cycle starting inside the one before starts where the map laid so far puts it', () => {
    // A: travel 10–30, λ 24; B: travel 25–45, λ 20 (they share 25–30).
    const { ctx, knots } = straight(100, 100, [
      { ks: 10, ke: 30, lambda: 24 },
      { ks: 25, ke: 45, lambda: 20 },
    ]);
    expect(layStrides(ctx, knots, false)).toBeLessThan(1e-9);
    expect(knots.n).toBe(4);
    expect(Array.from(knots.k)).toEqual([10, 25, 30, 45]);
    const t0 = knots.t[0];
    // B starts 15/20 of the way through A's 24 units; the gaps (65 of travel) take the rest.
    expect(knots.t[1] - t0).toBeCloseTo(18, 9);
    expect(knots.t[2] - t0).toBeCloseTo(24, 9);
    expect(knots.t[3] - knots.t[1]).toBeCloseTo(20, 9);
    const g = 62 / 65; // 10·g + 38 + 55·g = 100
    expect(t0).toBeCloseTo(10 * g, 2);
    for (let j = 1; j < knots.n; j++) expect(knots.t[j]).toBeGreaterThan(knots.t[j - 1]);
  });
});

describe('landing through the knots (landByKnots)', () => {
  it('passes through every knot, never runs back, and turns the stretch smoothly near a knot only', () => {
    // Knots (kept → carried): (10, 5), (30, 40) — stretch ½ before, 1.75 between, 6/7 after;
    // the stretch turns within 2 of kept travel of each knot.
    const { ctx } = straight(100, 100, []);
    const knots: Knots = {
      k: Float64Array.of(10, 30),
      t: Float64Array.of(5, 40),
      n: 2,
      end: 100,
    };
    const Fo = 1001; // kept travel 0, 0.1, … 100
    const sc = mapScratch(Fo, 101);
    for (let o = 0; o < Fo; o++) sc.kept[o] = o / 10;
    landByKnots({ ...ctx, tl: { ...ctx.tl, count: Fo } }, sc, knots, 2);
    const t = (o: number) => sc.landF[o] + sc.landU[o]; // carriedArc[f] = f
    expect(t(0)).toBe(0);
    expect(t(100)).toBeCloseTo(5, 9);
    expect(t(300)).toBeCloseTo(40, 9);
    expect(t(1000)).toBeCloseTo(100, 9);
    for (let o = 1; o < Fo; o++) expect(t(o)).toBeGreaterThanOrEqual(t(o - 1));
    const stretch = (o: number) => (t(o + 1) - t(o)) * 10;
    // No step at a knot: a piecewise-linear map steps from ½ to 1.75 at kept 10 and from 1.75
    // to 6/7 at kept 30; here the stretch turns over ±2, by < 0.25 a sample of 0.1 …
    for (let o = 1; o < Fo - 1; o++)
      expect(Math.abs(stretch(o) - stretch(o - 1))).toBeLessThan(0.25);
    // … and away from the knots each interval keeps its own stretch.
    for (let o = 125; o < 275; o++) expect(stretch(o)).toBeCloseTo(1.75, 9);
    for (let o = 325; o < 990; o++) expect(stretch(o)).toBeCloseTo(60 / 70, 9);
  });
});
