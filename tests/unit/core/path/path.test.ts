import { describe, expect, it } from 'vitest';
import { PathError } from '../../../../src/core/path/errors';
import {
  buildPath,
  buildPathDetail,
  controlFrames,
  slopeFromHeading,
  slopeSignTest,
  slopeZeroFrames,
} from '../../../../src/core/path/path';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';

const params = DEFAULT_ANALYSIS_PARAMS;

function line(F: number, dx: number, dz: number): Float64Array {
  const p = new Float64Array(F * 2); // F×2, i = f*2
  for (let f = 0; f < F; f++) {
    p[f * 2] = f * dx;
    p[f * 2 + 1] = f * dz;
  }
  return p;
}

describe('controlFrames (paper §3.2)', () => {
  it("reproduces the paper's frames: n = 740, N = 4 → 1, 247, 494, 740 (1-based)", () => {
    const frames = controlFrames(740, 4);
    expect(frames).toEqual([0, 246, 493, 739]);
    expect(frames.map((f) => f + 1)).toEqual([1, 247, 494, 740]);
  });

  it('follows n_i = (i−1)·⌈n/(N−1)⌉ (1-based) for other sizes', () => {
    expect(controlFrames(534, 5).map((f) => f + 1)).toEqual([1, 134, 268, 402, 534]);
    expect(controlFrames(100, 4).map((f) => f + 1)).toEqual([1, 34, 68, 100]);
  });

  it('stays strictly increasing when the formula would overrun (many controls, few frames)', () => {
    for (const [n, N] of [
      [10, 8],
      [4, 4],
      [5, 4],
      [30, 30],
      [31, 16],
    ]) {
      const frames = controlFrames(n, N);
      expect(frames.length).toBe(N);
      expect(frames[0]).toBe(0);
      expect(frames[N - 1]).toBe(n - 1);
      for (let i = 1; i < N; i++) expect(frames[i]).toBeGreaterThan(frames[i - 1]);
    }
  });

  it('rejects impossible requests with a typed error', () => {
    expect(() => controlFrames(3, 4)).toThrow(PathError);
    expect(() => controlFrames(100, 1)).toThrow(/at least 2/);
    try {
      controlFrames(3, 4);
    } catch (e) {
      expect((e as PathError).kind).toBe('tooFewFrames');
    }
  });
});

describe('buildPath (paper §3.1)', () => {
  it('has the fine path, heading, arc length, controls and segment lengths of a straight walk', () => {
    const F = 301;
    const pts = line(F, 0.6, 0.8); // 1 unit per frame, heading atan2(0.6, 0.8)
    const path = buildPath(pts, F, 1 / 60, params);
    expect(Array.from(path.points)).toEqual(Array.from(pts));
    for (let f = 0; f < F; f++) expect(path.heading[f]).toBeCloseTo(Math.atan2(0.6, 0.8), 12);
    expect(path.arcLength[0]).toBe(0);
    expect(path.arcLength[F - 1]).toBeCloseTo(F - 1, 9);
    expect(path.controlFrames).toEqual(controlFrames(F, 4));
    path.controlFrames.forEach((f, k) => {
      expect(path.controlPoints[k * 2]).toBe(pts[f * 2]);
      expect(path.controlPoints[k * 2 + 1]).toBe(pts[f * 2 + 1]);
    });
    expect(path.segmentLengths.length).toBe(3);
    path.segmentLengths.forEach((len, k) => {
      const frames = path.controlFrames[k + 1] - path.controlFrames[k];
      expect(len).toBeCloseTo(frames, 3);
    });
    expect(path.slopeZeroFrames).toEqual([]);
  });

  it('leaves its input unchanged', () => {
    const pts = line(50, 1, 0);
    const copy = pts.slice();
    buildPath(pts, 50, 1 / 30, params, { firstFrame: 1 });
    expect(pts).toEqual(copy);
  });

  it('smooths the pelvis sway out of the heading of a straight walk', () => {
    const F = 600;
    const fps = 120;
    const pts = new Float64Array(F * 2);
    for (let f = 0; f < F; f++) {
      const t = f / fps;
      pts[f * 2] = 3 * Math.sin(2 * Math.PI * 0.9 * t); // ±3 cm sway at stride frequency
      pts[f * 2 + 1] = 130 * t; // 1.3 m/s forward
    }
    const raw = buildPath(pts, F, 1 / fps, params, { headingHalfWindowS: 0 });
    const smooth = buildPath(pts, F, 1 / fps, params);
    let rawMax = 0;
    let smoothMax = 0;
    for (let f = 60; f < F - 60; f++) {
      rawMax = Math.max(rawMax, Math.abs(raw.heading[f]));
      smoothMax = Math.max(smoothMax, Math.abs(smooth.heading[f]));
    }
    expect(rawMax * (180 / Math.PI)).toBeGreaterThan(5);
    expect(smoothMax * (180 / Math.PI)).toBeLessThan(1);
  });

  it('follows a circle: heading = tangent, slope 0 where the path runs along x', () => {
    const F = 720;
    const R = 100;
    const pts = new Float64Array(F * 2);
    for (let f = 0; f < F; f++) {
      const a = (2 * Math.PI * f) / F; // counter-clockwise from above: +z then −x
      pts[f * 2] = R * (1 - Math.cos(a));
      pts[f * 2 + 1] = R * Math.sin(a);
    }
    const path = buildPath(pts, F, 1 / 60, params, { headingHalfWindowS: 0 });
    for (let f = 1; f < F - 1; f++) {
      const a = (2 * Math.PI * f) / F;
      const expected = Math.atan2(Math.sin(a), Math.cos(a));
      expect(Math.abs(Math.sin(path.heading[f] - expected))).toBeLessThan(1e-3);
    }
    // dz = 0 at a = 90° and 270° (frames 180 and 540)
    expect(path.slopeZeroFrames.length).toBe(2);
    expect(Math.abs(path.slopeZeroFrames[0] - 180)).toBeLessThanOrEqual(1);
    expect(Math.abs(path.slopeZeroFrames[1] - 540)).toBeLessThanOrEqual(1);
    expect(path.arcLength[F - 1]).toBeCloseTo(2 * Math.PI * R * ((F - 1) / F), 1);
    expect(path.slope?.[180]).toBeCloseTo(slopeFromHeading(path.heading[180]), 12);
  });

  it('uses the facing where the root does not travel (walking in place)', () => {
    const F = 31;
    const pts = new Float64Array(F * 2);
    for (let f = 0; f < F; f++) pts[f * 2] = 0.5 * Math.sin(f); // sway only
    const facing = new Float64Array(F).fill(0.25);
    const detail = buildPathDetail(pts, F, 1 / 30, params, { minSpeed: 10, facing });
    expect(Array.from(detail.travelling).every((t) => t === 0)).toBe(true);
    expect(Array.from(detail.path.heading).every((h) => h === 0.25)).toBe(true);
    expect(detail.path.slopeZeroFrames).toEqual([]);
    const held = buildPath(pts, F, 1 / 30, params, { minSpeed: 10 });
    expect(Array.from(held.heading).every((h) => Number.isFinite(h))).toBe(true);
  });

  it('fills a standing pause with the nearest travelling heading', () => {
    const F = 200;
    const pts = new Float64Array(F * 2);
    for (let f = 0; f < F; f++) {
      pts[f * 2] = f < 80 ? f : f < 120 ? 80 : 80; // +x, stop
      pts[f * 2 + 1] = f < 120 ? 0 : f - 120; // then +z
    }
    const path = buildPath(pts, F, 1 / 30, params, { minSpeed: 5, headingHalfWindowS: 0.1 });
    expect(path.heading[40]).toBeCloseTo(Math.PI / 2, 9);
    expect(path.heading[190]).toBeCloseTo(0, 9);
    expect(path.heading[100]).toBeCloseTo(Math.PI / 2, 9);
    expect(path.heading[112]).toBeCloseTo(0, 9);
  });

  it('copies the first motion frame over a T-pose frame 0', () => {
    const pts = line(40, 0, 1);
    pts[0] = 500;
    const path = buildPath(pts, 40, 1 / 120, params, { firstFrame: 1 });
    expect(path.points[0]).toBe(0);
    expect(path.points[1]).toBe(1);
  });

  it('gives a static root (an idle clip away from the origin) zero-length segments', () => {
    const F = 201;
    const pts = new Float64Array(F * 2);
    for (let f = 0; f < F; f++) pts[f * 2] = -0.63847;
    const path = buildPath(pts, F, 1 / 30, params, { minSpeed: 0.1 });
    expect(path.segmentLengths).toEqual([0, 0, 0]);
    expect(path.arcLength[F - 1]).toBe(0);
    expect(Array.from(path.heading).every((h) => Number.isFinite(h))).toBe(true);
  });

  it('handles clips shorter than N frames', () => {
    const p3 = buildPath(line(3, 1, 0), 3, 1 / 30, params);
    expect(p3.controlFrames).toEqual([0, 1, 2]);
    expect(p3.segmentLengths.length).toBe(2);
    const p1 = buildPath(line(1, 1, 0), 1, 1 / 30, params);
    expect(p1.controlFrames).toEqual([0]);
    expect(p1.segmentLengths).toEqual([]);
  });
});

describe('slope-sign test (paper §3.4 step 2)', () => {
  it('fires when the edited slopes at ±m have opposite signs and both changed', () => {
    const original = (f: number) => (f < 100 ? 0.5 : -0.5);
    const edited = (f: number) => (f < 100 ? 2 : -3);
    const t = slopeSignTest(original, edited, 100, 5);
    expect(t.frames).toEqual([95, 105]);
    expect(t.original).toEqual([0.5, -0.5]);
    expect(t.edited).toEqual([2, -3]);
    expect(t.fires).toBe(true);
  });

  it('does not fire when a slope is unchanged or the signs agree', () => {
    const original = (f: number) => (f < 100 ? 0.5 : -0.5);
    expect(slopeSignTest(original, original, 100, 5).fires).toBe(false);
    expect(slopeSignTest(original, (f) => (f < 100 ? 0.5 : -2), 100, 5).fires).toBe(false);
    expect(slopeSignTest(original, () => 1, 100, 5).fires).toBe(false);
    expect(slopeSignTest(original, (f) => (f < 100 ? Infinity : -1), 100, 5).fires).toBe(true);
  });

  it('finds slope-zero frames only where dz crosses 0, not where dx does', () => {
    const F = 10;
    const heading = new Float64Array(F);
    const travelling = new Uint8Array(F).fill(1);
    // headings 80°, 85°, 95°, 100° (dz crosses 0 between 2 and 3), then 170°, −170° (dx crosses)
    [80, 85, 89, 95, 100, 140, 170, -170, -150, -120].forEach(
      (d, f) => (heading[f] = (d * Math.PI) / 180),
    );
    expect(slopeZeroFrames(heading, travelling)).toEqual([2]);
  });
});
