/**
 * The issue-4 quality targets of the footpath method on the generated sample: planted points
 * that do not slide, cycle speed ratios within 10 %, seams no worse than the input's own
 * largest per-frame rotation change, and the edited curve the path fidelity is measured
 * against.
 */
import { describe, expect, it } from 'vitest';
import { applyEdit } from '../../../../src/core/edit/pipeline';
import {
  SHARED_STRIDE_BAND,
  setStrideEqualisation,
  type StrideLanding,
} from '../../../../src/core/edit/strides';
import { poseFromMotion } from '../../../../src/core/motion/pose';
import { jointChainPositions } from '../../../../src/core/motion/fk';
import type { Analysis } from '../../../../src/core/analysis/types';
import type { HandleMove } from '../../../../src/core/doc/types';
import { editDoc, sample, travelDirection } from './fixtures';
import { QUALITY_EDITS, endTravelRatios } from '../../../../bench/qualityEdits';

const pathLength = (a: Analysis) => a.path.segmentLengths.reduce((s, x) => s + x, 0);

/** Every interior handle sideways by `fraction` of the path length. */
function bend(a: Analysis, fraction: number): HandleMove[] {
  const [ux, uz] = travelDirection(a);
  const d = fraction * pathLength(a);
  const N = a.path.controlPoints.length >> 1;
  return Array.from({ length: N - 2 }, (_, i) => ({ index: i + 1, dx: -uz * d, dz: ux * d }));
}

/** The end handle along the travel direction by `fraction` of the path length. */
function pull(a: Analysis, fraction: number): HandleMove[] {
  const [ux, uz] = travelDirection(a);
  const d = fraction * pathLength(a);
  const N = a.path.controlPoints.length >> 1;
  return [{ index: N - 1, dx: ux * d, dz: uz * d }];
}

/** Every interior handle sideways by `fraction` of the path length, alternately left and right. */
function sCurve(a: Analysis, fraction: number): HandleMove[] {
  const [ux, uz] = travelDirection(a);
  const d = fraction * pathLength(a);
  const N = a.path.controlPoints.length >> 1;
  return Array.from({ length: N - 2 }, (_, i) => {
    const sign = i % 2 ? -1 : 1;
    return { index: i + 1, dx: -sign * uz * d, dz: sign * ux * d };
  });
}

const EDITS: [string, (a: Analysis) => HandleMove[]][] = [
  ['bend 15%', (a) => bend(a, 0.15)],
  ['shorten 20%', (a) => pull(a, -0.2)],
  ['lengthen 20%', (a) => pull(a, 0.2)],
];

describe('footpath quality targets on the sample', () => {
  const { analysis } = sample();

  it('the planted point (toe in toe contact, else ankle) stays put during contact after a bend', () => {
    const res = applyEdit(analysis, editDoc(analysis, 'footpath', bend(analysis, 0.15)));
    const feet = analysis.feet;
    const contacts = analysis.contacts;
    expect(feet).not.toBeNull();
    expect(contacts).not.toBeNull();
    if (!feet || !contacts) return;
    const pose = poseFromMotion(res.motion);
    const F = pose.frameCount;
    const joints = Int32Array.of(feet.left.ankle, feet.left.toe, feet.right.ankle, feet.right.toe);
    expect(Math.min(...joints)).toBeGreaterThanOrEqual(0);
    const pos = jointChainPositions(res.motion.skeleton, pose, joints, 0, F); // F×4×3
    const map = res.report.frameMap;
    const inside = (list: readonly (readonly [number, number])[], f: number) =>
      list.findIndex(([a, b]) => f >= a && f < b);
    let pairs = 0,
      worst = 0;
    [contacts.left, contacts.right].forEach((foot, s) => {
      for (let o = 1; o < F; o++) {
        const c = inside(foot.intervals, map[o]);
        if (c < 0 || inside(foot.intervals, map[o - 1]) !== c) continue;
        const toe = inside(foot.toe, map[o]) >= 0 && inside(foot.toe, map[o - 1]) >= 0;
        const k = s * 2 + (toe ? 1 : 0);
        const i0 = ((o - 1) * 4 + k) * 3,
          i1 = (o * 4 + k) * 3;
        const moved = Math.hypot(pos[i1] - pos[i0], pos[i1 + 2] - pos[i0 + 2]);
        worst = Math.max(worst, moved * analysis.cmPerUnit);
        pairs++;
      }
    });
    expect(pairs).toBeGreaterThan(100);
    expect(worst).toBeLessThan(0.01);
    // the metric agrees
    expect(res.report.metrics.output.skate.meanCm).toBeLessThan(0.01);
    expect(res.report.metrics.output.skate.meanCm).toBeLessThan(
      res.report.metrics.input.skate.meanCm,
    );
  });

  it.each(EDITS)('%s: every cycle’s speed ratio is within [0.9, 1.1]', (_name, moves) => {
    const res = applyEdit(analysis, editDoc(analysis, 'footpath', moves(analysis)));
    const sr = res.report.metrics.output.speedRatio;
    expect(sr).not.toBeNull();
    if (!sr) return;
    expect(sr.min).toBeGreaterThanOrEqual(0.9);
    expect(sr.max).toBeLessThanOrEqual(1.1);
    // the naive method (no cycle added or removed) does not manage it for the length changes
    const naive = applyEdit(analysis, editDoc(analysis, 'naive', moves(analysis)));
    const nr = naive.report.metrics.output.speedRatio;
    expect(nr).not.toBeNull();
    if (nr) expect(Math.max(sr.max, 1 / sr.min)).toBeLessThan(Math.max(nr.max, 1 / nr.min));
  });

  it.each(EDITS)('%s: no frame changes a joint rotation more than the input does', (_n, moves) => {
    const res = applyEdit(analysis, editDoc(analysis, 'footpath', moves(analysis)));
    const m = res.report.metrics;
    expect(m.output.poseMaxDeltaDeg).toBeGreaterThan(0);
    expect(m.output.poseMaxDeltaDeg).toBeLessThanOrEqual(m.input.poseMaxDeltaDeg + 1e-6);
  });

  it('the edited curve is the fine path carried through the edit', () => {
    const none = applyEdit(analysis, editDoc(analysis, 'footpath', []));
    const fine = analysis.path.points;
    expect(none.editedCurve.length).toBe(fine.length);
    let worst = 0;
    for (let i = 0; i < fine.length; i++)
      worst = Math.max(worst, Math.abs(none.editedCurve[i] - fine[i]));
    expect(worst).toBeLessThan(1e-9);
    expect(none.report.metrics.output.pathFidelity?.meanCm ?? Infinity).toBeLessThan(1e-6);
    // naive places every source frame exactly on it; footpath stays within 5 cm of it
    const moves = bend(analysis, 0.15);
    const naive = applyEdit(analysis, editDoc(analysis, 'naive', moves));
    expect(naive.report.metrics.output.pathFidelity?.meanCm ?? Infinity).toBeLessThan(1e-6);
    const fp = applyEdit(analysis, editDoc(analysis, 'footpath', moves));
    let moved = 0;
    for (let i = 0; i < fine.length; i++)
      moved = Math.max(moved, Math.abs(fp.editedCurve[i] - fine[i]));
    expect(moved).toBeGreaterThan(0.1 * pathLength(analysis));
    expect(fp.report.metrics.output.pathFidelity?.meanCm ?? Infinity).toBeLessThan(5);
  });

  it('equalised strides: a sharp S-curve lands every cycle at the same stride, nothing else changes', () => {
    // The carried path bends sharply, and the same arc is a shorter chord on a bend.
    const doc = editDoc(analysis, 'footpath', sCurve(analysis, 0.35));
    setStrideEqualisation('uniform');
    let uniform;
    try {
      uniform = applyEdit(analysis, doc).report;
    } finally {
      setStrideEqualisation('best');
    }
    const even = applyEdit(analysis, doc).report;
    const spread = (r: typeof even) => {
      const sr = r.metrics.output.speedRatio!;
      return sr.max / sr.min;
    };
    // The uniform stretch leaves the bent cycles ≈ 6 % short of the straight ones.
    expect(spread(uniform)).toBeGreaterThan(1.04);
    expect(spread(even)).toBeLessThan(1.02);
    expect(spread(even)).toBeLessThan(spread(uniform));
    // Same plan (frames, splices), same plants, the same curve followed as closely.
    expect(even.framesOut).toBe(uniform.framesOut);
    expect(even.splices).toEqual(uniform.splices);
    expect(even.metrics.output.skate.meanCm).toBeLessThan(0.01);
    expect(even.metrics.output.pathFidelity!.meanCm).toBeLessThanOrEqual(
      uniform.metrics.output.pathFidelity!.meanCm + 0.05,
    );
    // No move: identity still (the correction only runs on a moved path).
    const none = applyEdit(analysis, editDoc(analysis, 'footpath', [])).motion.data;
    expect(none).toEqual(analysis.motion.data);
  });

  it('the ends of the walk take the length change as the cycles do (the shared layout)', () => {
    // What whole cycles leave of a length change: on their own λ the frames before the first
    // cycle and after the last take it all; shared, the walk takes it alike.
    const ends = (edit: (typeof QUALITY_EDITS)[number], mode: StrideLanding) => {
      setStrideEqualisation(mode);
      try {
        const r = applyEdit(analysis, editDoc(analysis, 'footpath', edit.moves(analysis)));
        const sr = r.report.metrics.output.speedRatio!;
        const off = endTravelRatios(analysis, r.rootPath, r.report.frameMap).map((e) =>
          e === null ? 0 : Math.abs(Math.log(e)),
        );
        return { ends: Math.max(...off), cycles: Math.max(-Math.log(sr.min), Math.log(sr.max)) };
      } finally {
        setStrideEqualisation('best');
      }
    };
    let ownWorst = 0;
    for (const edit of QUALITY_EDITS) {
      const own = ends(edit, 'layout'),
        best = ends(edit, 'best');
      ownWorst = Math.max(ownWorst, own.ends);
      expect(best.ends).toBeLessThan(Math.log(1.07));
      expect(best.ends).toBeLessThanOrEqual(own.ends + 1e-3);
      expect(best.cycles).toBeLessThan(SHARED_STRIDE_BAND + 0.01);
    }
    expect(ownWorst).toBeGreaterThan(Math.log(1.1)); // 0.86–1.12 on their own λ
  });

  it('equalised strides: the direct layout and the reweighting passes each even them out', () => {
    const doc = editDoc(analysis, 'footpath', sCurve(analysis, 0.35));
    const worst = (mode: StrideLanding) => {
      setStrideEqualisation(mode);
      try {
        const sr = applyEdit(analysis, doc).report.metrics.output.speedRatio!;
        return Math.max(Math.abs(Math.log(sr.min)), Math.abs(Math.log(sr.max)));
      } finally {
        setStrideEqualisation('best');
      }
    };
    const uniform = worst('uniform');
    expect(uniform).toBeGreaterThan(0.05); // the bent cycles ≈ 7 % short
    // Each landing alone brings the worst cycle within 2 %; the default keeps the better one,
    // or spreads what whole cycles leave over the walk, within the shared band.
    expect(worst('layout')).toBeLessThan(0.02);
    expect(worst('passes')).toBeLessThan(0.02);
    expect(worst('best')).toBeLessThanOrEqual(
      Math.max(Math.min(worst('layout'), worst('passes')) + 1e-3, SHARED_STRIDE_BAND),
    );
  });
});
