import { describe, expect, it } from 'vitest';
import {
  cyclesToDelete,
  lengthShrank,
  paperDeletion,
  paperFrames,
  paperParameter,
  paperStep,
  retimeAfter,
  retimeBefore,
} from '../../../../src/core/edit/paper';
import { editBase } from '../../../../src/core/edit/base';
import { editDoc, sampleAnalysis } from './fixtures';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import { applyEdit } from '../../../../src/core/edit/pipeline';
import { generateSampleWalk } from '../../../../src/core/sample/walk';

describe('paper equations', () => {
  it('eq. (2) on the worked example: |531 − 510| / 100 = 0.21 → one cycle', () => {
    expect(Math.abs(531 - 510) / 100).toBeCloseTo(0.21, 12);
    expect(cyclesToDelete(531, 510, 100)).toBe(1);
    expect(cyclesToDelete(531, 531, 100)).toBe(0);
    expect(cyclesToDelete(531, 300, 100)).toBe(3);
    expect(cyclesToDelete(531, 510, 0)).toBe(0); // no λ: nothing to count
  });

  it('§3.4 step 4: a segment fires only when it got shorter', () => {
    expect(lengthShrank(531, 510)).toBe(true);
    expect(lengthShrank(531, 531)).toBe(false);
    expect(lengthShrank(531, 600)).toBe(false);
  });

  it('§3.3: u advances by (N − 1)/n per frame', () => {
    const step = paperStep(740, 4);
    expect(step).toBeCloseTo(3 / 740, 15);
    expect(paperParameter(0, step, 4)).toBe(0);
    expect(paperParameter(370, step, 4)).toBeCloseTo(1.5, 12);
    expect(paperParameter(10_000, step, 4)).toBe(3); // clamped to the spline's end
  });

  it('eq. (5) and (6) give the hand-computed j_i and l_k', () => {
    // n_C′E = 4, n_EF = 2, n_FD′ = 3 at Δt = 1/60:
    // j_i = ⌊i·(4 + 1)/4⌋ = 1, 2, 3, 5; l_k = ⌊(k+1)·(3 + 1)/3⌋ + 5 = 6, 7, 9, 10.
    const dt = 1 / 60;
    const j = [1, 2, 3, 4].map((i) => retimeBefore(i, 4 * dt, 2 * dt, 4, dt));
    expect(j).toEqual([1, 2, 3, 5]);
    const l = [0, 1, 2, 3].map((k) => retimeAfter(k, 3 * dt, 2 * dt, 3, dt, j[3]));
    expect(l).toEqual([6, 7, 9, 10]);
    // another: n_C′E = 3, n_EF = 4, n_FD′ = 2 → j = ⌊i·5/3⌋ = 1, 3, 5; l = ⌊(k+1)·4/2⌋ + 5 = 7, 9, 11
    const j2 = [1, 2, 3].map((i) => retimeBefore(i, 3 * dt, 4 * dt, 3, dt));
    expect(j2).toEqual([1, 3, 5]);
    expect([0, 1, 2].map((k) => retimeAfter(k, 2 * dt, 4 * dt, 2, dt, j2[2]))).toEqual([7, 9, 11]);
  });

  it('§3.5 deletes the first N′ general cycles of the segment and retimes C′E and FD′', () => {
    const analysis = sampleAnalysis();
    const base = editBase(analysis);
    const k = 1;
    const d = paperDeletion(base, k, 1);
    expect(d.cycles).toBe(1);
    const first = analysis.cycles.find((c) => c.general && c.start > base.segStart[k]);
    expect(d.E).toBe(first?.start);
    expect(d.F).toBe(first?.end);
    const { pose, root } = paperFrames(base, [d]);
    expect(pose.length).toBe(base.frames - (d.F - d.E));
    for (let o = 1; o < pose.length; o++) {
      expect(root[o]).toBeGreaterThanOrEqual(root[o - 1]); // the new-path frames never go back
      expect(pose[o]).toBeGreaterThan(pose[o - 1]);
    }
    const C = base.controlFrames[k - 1];
    const D = base.controlFrames[k + 2];
    // C keeps its own frame; nothing is placed beyond D.
    expect(root[pose.indexOf(C)]).toBe(C);
    for (let o = 0; o < pose.length; o++) expect(root[o]).toBeLessThanOrEqual(Math.max(D, pose[o]));
    // The last kept frame before E takes the middle of the deleted stretch (eq. 5, i = n_C′E).
    const beforeE = pose.indexOf(d.E - 1);
    const nCE = d.E - 1 - C;
    expect(root[beforeE]).toBe(C + Math.floor(nCE + (d.F - d.E) / 2));
  });
});

describe('§3.4 detection: both tests, reported per segment', () => {
  // Heading 75° at frame 0 puts a slope-0 frame (dz/dx = 0) inside segment 1, like the
  // paper's frame 280.
  const analysis = analyzeMotion(generateSampleWalk({ headingDeg: 75 }).motion);
  const zero = analysis.path.slopeZeroFrames;
  const base = editBase(analysis);

  it('the sample has a slope-0 frame inside segment 1', () => {
    expect(zero.length).toBeGreaterThan(0);
    expect(zero.some((f) => base.segOf[f] === 1)).toBe(true);
  });

  it('fires the slope-sign test where the edited slopes around it flip and the segment shrank', () => {
    const res = applyEdit(analysis, editDoc(analysis, 'paper', [{ index: 2, dx: -60, dz: 10 }]));
    const seg = res.report.segments[1];
    expect(seg.lengthAfter).toBeLessThan(seg.lengthBefore);
    expect(seg.detected).toEqual(['length', 'slope']);
    expect(seg.cyclesDeleted).toBe(
      cyclesToDelete(seg.lengthBefore, seg.lengthAfter, analysis.lambda ?? 0),
    );
    // a lengthened segment never fires
    expect(res.report.segments[2].lengthAfter).toBeGreaterThan(res.report.segments[2].lengthBefore);
    expect(res.report.segments[2].detected).toEqual([]);
  });

  it('reports the length test alone when the slopes keep their signs', () => {
    const res = applyEdit(analysis, editDoc(analysis, 'paper', [{ index: 2, dx: -20, dz: -20 }]));
    const seg = res.report.segments[1];
    expect(seg.detected).toEqual(['length']);
  });
});
