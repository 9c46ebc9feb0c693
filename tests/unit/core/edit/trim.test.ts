import { describe, expect, it } from 'vitest';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import type { Analysis } from '../../../../src/core/analysis/types';
import { editBase } from '../../../../src/core/edit/base';
import { applyEdit } from '../../../../src/core/edit/pipeline';
import { setUntouchedEnds, TRIM_BAND } from '../../../../src/core/edit/plan';
import { SHARED_STRIDE_BAND } from '../../../../src/core/edit/strides';
import { buildTimeline, wholeClipSpan } from '../../../../src/core/edit/timeline';
import { generateSampleWalk } from '../../../../src/core/sample/walk';
import { editDoc, sampleAnalysis } from './fixtures';

/** A straight walk of `frames` frames with no hop (two or three whole cycles). */
function shortWalk(frames: number): Analysis {
  return analyzeMotion(generateSampleWalk({ frames, hop: false, turnDeg: 0 }).motion);
}

/** The last handle moved along the last chord by `fraction` of the path length. */
function endPull(analysis: Analysis, fraction: number) {
  const p = analysis.path.controlPoints;
  const N = p.length >> 1;
  const dx = p[(N - 1) * 2] - p[(N - 2) * 2];
  const dz = p[(N - 1) * 2 + 1] - p[(N - 2) * 2 + 1];
  const n = Math.hypot(dx, dz);
  const d = fraction * analysis.path.segmentLengths.reduce((a, b) => a + b, 0);
  return [{ index: N - 1, dx: (dx / n) * d, dz: (dz / n) * d }];
}

describe('trim limits (steady locomotion only)', () => {
  it('never trims the sample’s hop and final step', () => {
    const analysis = sampleAnalysis();
    expect(editBase(analysis).trim.tailFrom).toBe(analysis.motion.frameCount);
  });

  it('a steady walk may lose at most a third at each end', () => {
    const analysis = shortWalk(150);
    const F = analysis.motion.frameCount;
    const { headTo, tailFrom } = editBase(analysis).trim;
    expect(headTo).toBeGreaterThan(0);
    expect(headTo).toBeLessThanOrEqual(Math.floor(F / 3));
    expect(tailFrom).toBeLessThan(F);
    expect(tailFrom).toBeGreaterThanOrEqual(F - Math.floor(F / 3));
  });
});

describe('buildTimeline with trims', () => {
  it('a head and a tail trim leave no seam and keep the travel between them', () => {
    const analysis = shortWalk(150);
    const base = editBase(analysis);
    const arc = analysis.path.arcLength;
    const F = base.frames;
    const H = 10,
      T = F - 12;
    const splices = [
      { kind: 'trimmed' as const, start: 0, end: H, copies: 1, travel: arc[H] - arc[0], cycles: 0 },
      {
        kind: 'trimmed' as const,
        start: T,
        end: F,
        copies: 1,
        travel: arc[F - 1] - arc[T - 1],
        cycles: 0,
      },
    ];
    const tl = buildTimeline(base, [{ splices, outFrames: T - H }], wholeClipSpan(base));
    expect(tl.count).toBe(T - H);
    expect(tl.seams).toHaveLength(0);
    for (let o = 0; o < tl.count; o++) {
      expect(tl.fa[o]).toBe(H + o);
      expect(tl.w[o]).toBe(0);
      expect(tl.jump[o]).toBe(0);
    }
    expect(tl.keptTravel[0]).toBeCloseTo(arc[T - 1] - arc[H], 9);
    expect(tl.phi[0]).toBeCloseTo(0, 12);
    expect(tl.phi[tl.count - 1]).toBeCloseTo(1, 12);
  });
});

describe('footpath: trimming the ends when whole cycles cannot absorb the change', () => {
  it('a 20 % shorter path on a two-cycle walk trims the tail and keeps the stride', () => {
    const analysis = shortWalk(150);
    const F = analysis.motion.frameCount;
    const r = applyEdit(analysis, editDoc(analysis, 'footpath', endPull(analysis, -0.2)));
    const trims = r.report.splices.filter((s) => s.trim !== undefined);
    expect(trims).toHaveLength(1);
    expect(trims[0].trim).toBe('tail');
    expect(trims[0].sourceEnd).toBe(F);
    expect(r.report.framesOut).toBe(trims[0].sourceStart);
    expect(trims[0].outputFrame).toBe(r.report.framesOut - 1); // drawn beside the cut
    // The kept frames are the source frames, unwarped.
    for (let o = 0; o < r.report.framesOut; o++) expect(r.report.frameMap[o]).toBe(o);
    const speeds = r.report.metrics.output.cycleSpeeds ?? [];
    expect(speeds.length).toBeGreaterThan(0);
    for (const c of speeds) expect(Math.abs(c.ratio - 1)).toBeLessThan(0.03);
    // Without trimming the stride would be 20 % short: the cut is what keeps it.
    expect(r.report.warnings.join(' ')).not.toMatch(/stride stretched/);
    // The walk still ends at the moved end handle (within a couple of cm).
    const o = r.report.framesOut - 1;
    const c = r.editedCurve;
    const end = c.length - 2;
    expect(Math.hypot(r.rootPath[o * 2] - c[end], r.rootPath[o * 2 + 1] - c[end + 1])).toBeLessThan(
      5,
    );
  });

  it('a 20 % longer path inserts a cycle and trims back the excess', () => {
    const analysis = shortWalk(150);
    const r = applyEdit(analysis, editDoc(analysis, 'footpath', endPull(analysis, 0.2)));
    const inserted = r.report.splices.find((s) => s.kind === 'inserted');
    expect(inserted).toBeDefined();
    // The whole-clip timeline splices across a handle's control frame (per-segment could not).
    const cf = analysis.path.controlFrames;
    expect(cf.some((f) => f > inserted!.sourceStart && f < inserted!.sourceEnd)).toBe(true);
    expect(r.report.splices.some((s) => s.trim !== undefined)).toBe(true);
    for (const c of r.report.metrics.output.cycleSpeeds ?? [])
      expect(Math.abs(c.ratio - 1)).toBeLessThan(0.03);
  });

  it('no trim where whole cycles already leave the stride within the band (whole clip)', () => {
    const analysis = shortWalk(260);
    setUntouchedEnds(false);
    try {
      const r = applyEdit(analysis, editDoc(analysis, 'footpath', endPull(analysis, -0.2)));
      expect(r.report.splices.some((s) => s.trim !== undefined)).toBe(false);
      expect(r.report.splices.some((s) => s.kind === 'deleted')).toBe(true);
      const speeds = r.report.metrics.output.cycleSpeeds ?? [];
      for (const c of speeds) expect(Math.abs(Math.log(c.ratio))).toBeLessThan(TRIM_BAND + 0.01);
    } finally {
      setUntouchedEnds(true);
    }
  });

  it('the same edit with its first segment untouched: planned after it, the tail is trimmed', () => {
    // The deletion the whole clip picks leaves the part after the first segment 8–12 % too
    // long for its path, so keeping that segment put needs the plan of that part alone.
    const analysis = shortWalk(260);
    const cf = analysis.path.controlFrames;
    const source = applyEdit(analysis, editDoc(analysis, 'footpath', [])).rootPath;
    const r = applyEdit(analysis, editDoc(analysis, 'footpath', endPull(analysis, -0.2)));
    const trims = r.report.splices.filter((s) => s.trim !== undefined);
    expect(trims.map((s) => s.trim)).toEqual(['tail']);
    // Exact up to the cycle that runs into the changed part: it is laid with the change, at
    // a ratio within the shared band, so its frames before the segment's end move by at most
    // that part of their travel.
    const crossing = analysis.cycles.find((c) => c.start < cf[1] && c.end > cf[1])!;
    const arc = analysis.path.arcLength;
    const length = arc[analysis.motion.frameCount - 1];
    const band = Math.exp(SHARED_STRIDE_BAND) - 1;
    for (let o = 0; o < cf[1]; o++) {
      expect(r.report.frameMap[o]).toBe(o);
      const d = Math.hypot(
        r.rootPath[o * 2] - source[o * 2],
        r.rootPath[o * 2 + 1] - source[o * 2 + 1],
      );
      if (o <= crossing.start) expect(d).toBeLessThan(1e-9 * length);
      else expect(d).toBeLessThan(band * (arc[o] - arc[crossing.start]) + 1e-6 * length);
    }
    for (const c of r.report.metrics.output.cycleSpeeds ?? [])
      expect(Math.abs(Math.log(c.ratio))).toBeLessThan(SHARED_STRIDE_BAND + 0.01);
  });

  it('with no handle moved nothing is trimmed (identity)', () => {
    const analysis = shortWalk(150);
    const r = applyEdit(analysis, editDoc(analysis, 'footpath', []));
    expect(r.report.framesOut).toBe(analysis.motion.frameCount);
    expect(r.report.splices).toHaveLength(0);
  });
});

describe('spline fit warning', () => {
  it('the sample walks along its spline: no warning', () => {
    const analysis = sampleAnalysis();
    const r = applyEdit(analysis, editDoc(analysis, 'footpath', []));
    expect(r.report.warnings.some((w) => w.includes('handle spline passes'))).toBe(false);
    expect(editBase(analysis).maxSlowOffset).toBeLessThan(0.3 * analysis.legLength);
  });
});

describe('heading rate limit at a cusp of the edited curve', () => {
  it('the body turns no faster per frame than the source plus maxTurnStep', () => {
    const analysis = sampleAnalysis();
    const base = editBase(analysis);
    const p = analysis.path.controlPoints;
    const N = p.length >> 1;
    // The last handle pulled back behind its neighbour: the curve doubles back in a hook.
    const back = [
      {
        index: N - 1,
        dx: 1.3 * (p[(N - 2) * 2] - p[(N - 1) * 2]),
        dz: 1.3 * (p[(N - 2) * 2 + 1] - p[(N - 1) * 2 + 1]) + 30,
      },
    ];
    const r = applyEdit(analysis, editDoc(analysis, 'footpath', back));
    const yawRate = (xz: Float64Array, from: number) => {
      let worst = 0;
      for (let f = from + 2; f < xz.length >> 1; f++) {
        const h0 = Math.atan2(
          xz[(f - 1) * 2] - xz[(f - 2) * 2],
          xz[(f - 1) * 2 + 1] - xz[(f - 2) * 2 + 1],
        );
        const h1 = Math.atan2(xz[f * 2] - xz[(f - 1) * 2], xz[f * 2 + 1] - xz[(f - 1) * 2 + 1]);
        let d = Math.abs(h1 - h0);
        if (d > Math.PI) d = 2 * Math.PI - d;
        worst = Math.max(worst, d);
      }
      return worst;
    };
    // The target path does turn sharply somewhere …
    expect(yawRate(r.editedCurve, 0)).toBeGreaterThan(3 * base.maxTurnStep);
    // … but the root's world yaw never changes by more than the source's + the limit per frame.
    const srcRot = base.rootRot;
    const yawOf = (q: Float64Array, i: number) =>
      Math.atan2(
        2 * (q[i + 3] * q[i + 1] + q[i] * q[i + 2]),
        1 - 2 * (q[i + 1] ** 2 + q[i + 2] ** 2),
      );
    let srcMax = 0;
    for (let f = 1; f < base.frames; f++) {
      let d = Math.abs(yawOf(srcRot, f * 4) - yawOf(srcRot, (f - 1) * 4));
      if (d > Math.PI) d = 2 * Math.PI - d;
      srcMax = Math.max(srcMax, d);
    }
    const out = analyzeMotion(r.motion);
    const outRot = editBase(out).rootRot;
    let outMax = 0;
    for (let f = 1; f < out.motion.frameCount; f++) {
      if (r.report.splices.some((s) => s.outputFrame === f)) continue;
      let d = Math.abs(yawOf(outRot, f * 4) - yawOf(outRot, (f - 1) * 4));
      if (d > Math.PI) d = 2 * Math.PI - d;
      outMax = Math.max(outMax, d);
    }
    expect(outMax).toBeLessThanOrEqual(srcMax + base.maxTurnStep + 1e-6);
  });
});

describe('whole-clip splice candidates', () => {
  it('flag the ones that touch a control frame (chosen only when nothing else fits)', () => {
    const analysis = shortWalk(400);
    const base = editBase(analysis);
    const cf = analysis.path.controlFrames;
    expect(base.globalCandidates.length).toBeGreaterThan(0);
    expect(base.globalCandidates.some((c) => c.nearControl)).toBe(true);
    expect(base.globalCandidates.some((c) => !c.nearControl)).toBe(true);
    for (const c of base.globalCandidates) {
      const touches = cf.some((f) => f > c.start - 1 - base.margin && f < c.end + base.margin);
      expect(c.nearControl).toBe(touches);
    }
    // A 20 % shorter path deletes a cycle that keeps clear of every control frame.
    const r = applyEdit(analysis, editDoc(analysis, 'footpath', endPull(analysis, -0.2)));
    const cut = r.report.splices.filter((s) => s.kind === 'deleted' && s.trim === undefined);
    expect(cut.length).toBeGreaterThan(0);
    for (const s of cut)
      expect(
        cf.some((f) => f > s.sourceStart - 1 - base.margin && f < s.sourceEnd + base.margin),
      ).toBe(false);
  });
});

describe('footpath: a synthetic T-pose before the motion', () => {
  it('the time warp plays it as it is and starts the motion on its own first frame', () => {
    // cgspeed's CMU conversions add a T-pose as frame 0; the warp used to blend it into the
    // first output frames of the motion.
    const walk = generateSampleWalk({ frames: 150, hop: false, turnDeg: 0 }).motion;
    const C = walk.skeleton.channelCount;
    const data = new Float64Array((walk.frameCount + 1) * C);
    data.set(walk.data, C);
    for (const j of walk.skeleton.joints) {
      j.channels.forEach((ch, n) => {
        if (ch < 3) data[j.channelStart + n] = walk.data[j.channelStart + n]; // rotations 0
      });
    }
    const analysis = analyzeMotion({ ...walk, frameCount: walk.frameCount + 1, data });
    expect(analysis.firstFrame).toBe(1);
    // The whole clip shares the change (as when the first segment moves too).
    setUntouchedEnds(false);
    let r;
    try {
      r = applyEdit(analysis, editDoc(analysis, 'footpath', endPull(analysis, 0.04)));
    } finally {
      setUntouchedEnds(true);
    }
    expect(r.report.segments[0].timeScale).toBeGreaterThan(1.02);
    expect(r.report.frameMap.slice(0, 2)).toEqual([0, 1]);
    // An arm (no edit reaches it) shows source frames 0 and 1 as they are.
    const arm = walk.skeleton.joints.find((j) => /arm/i.test(j.name))!;
    for (const o of [0, 1]) {
      for (let n = 0; n < arm.channels.length; n++) {
        const c = arm.channelStart + n;
        expect(r.motion.data[o * C + c]).toBe(data[o * C + c]);
      }
    }
  });
});
