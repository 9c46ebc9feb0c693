import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { writeBvh } from '../../../../src/core/bvh/write';
import {
  applyEdit,
  setAlternativeCounts,
  setPathFitTrade,
  setSharedFallback,
  setStrideAims,
} from '../../../../src/core/edit/pipeline';
import { setLandingHeading, setTurnChords } from '../../../../src/core/edit/placeFrames';
import { setLimitedContactAim } from '../../../../src/core/edit/plants';
import { TRIM_BAND, setUntouchedEnds } from '../../../../src/core/edit/plan';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import {
  SHARED_STRIDE_BAND,
  setStrideEqualisation,
  type StrideLanding,
} from '../../../../src/core/edit/strides';
import { withRootTravel } from '../../../../src/core/edit/travel';
import { computeMetrics, inSpeedBand } from '../../../../src/core/metrics/metrics';
import {
  QUALITY_EDITS,
  endTravelRatios,
  largestVelocityStep,
} from '../../../../bench/qualityEdits';
import { bend, editDoc, endPull, fullAssemblyEdit, withHooksOff } from './fixtures';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');
const WALKS = ['cmu_16_11.bvh', 'bandai2_walk_normal_001.bvh', 'mixamo_Walk-In-Circle.bvh'];
const ALL = [
  ...WALKS,
  'cmu_01_01.bvh',
  'cmu_131_01.bvh',
  'cmu_141_16.bvh',
  'bandai2_run_normal_001.bvh',
];

/** Clips with a path to edit: cmu_141_16 waves on the spot (analysis.inPlace). */
const TRAVELLING = ALL.filter((name) => name !== 'cmu_141_16.bvh');

function load(name: string) {
  const motion = parseBvh(readFileSync(path.join(MOCAP, name), 'utf8')).motion;
  return analyzeMotion(motion);
}

describe.skipIf(!existsSync(MOCAP))('applyEdit on real clips (../shared/mocap)', () => {
  it.each(ALL)('%s: no move gives the input back exactly, in memory and through BVH', (name) => {
    const analysis = load(name);
    for (const method of ['footpath', 'naive'] as const) {
      const res = applyEdit(analysis, editDoc(analysis, method, []));
      expect(res.motion.frameCount).toBe(analysis.motion.frameCount);
      let worst = 0;
      const a = res.motion.data,
        b = analysis.motion.data;
      for (let i = 0; i < b.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
      expect(worst).toBeLessThanOrEqual(1e-9);
      expect(parseBvh(writeBvh(res.motion)).motion.data).toEqual(
        parseBvh(writeBvh(analysis.motion)).motion.data,
      );
    }
  });

  it('flags the clips that move in place, and refuses to reshape their path', () => {
    const still = ['cmu_141_16.bvh', 'mixamo_walking_inplace.bvh', 'truebones_elephant_idle1.bvh'];
    for (const name of [...TRAVELLING, ...still]) {
      const analysis = load(name);
      expect(analysis.inPlace, name).toBe(still.includes(name));
    }
    for (const name of still.slice(0, 2)) {
      const analysis = load(name);
      const N = analysis.path.controlPoints.length >> 1;
      expect(() =>
        applyEdit(analysis, editDoc(analysis, 'footpath', [{ index: N >> 1, dx: 3, dz: 2 }])),
      ).toThrow(/no path to edit/);
    }
  });

  it('mixamo_walking_inplace walked 6 times on a still floor is a walk whose path edits', () => {
    const treadmill = load('mixamo_walking_inplace.bvh');
    const { motion, travel } = withRootTravel(treadmill, { loops: 6 });
    // Its last frame is the step before its first, not a copy: all 31 frames each loop.
    expect(motion.frameCount).toBe(6 * 31);
    // 1 s a cycle at the belt's 1.7 m/s, 6 times.
    expect((travel * treadmill.cmPerUnit) / 100).toBeGreaterThan(9);
    const walk = analyzeMotion(parseBvh(writeBvh(motion)).motion);
    expect(walk.inPlace).toBe(false);
    // The seams slip the stance foot no more than the frames of one loop do.
    const once = withRootTravel(treadmill).motion;
    const onceSkate = computeMetrics({ motion: once, analysis: analyzeMotion(once) }).skate;
    const loopedSkate = computeMetrics({ motion: walk.motion, analysis: walk }).skate;
    expect(loopedSkate.p95Cm).toBeLessThanOrEqual(onceSkate.p95Cm * 1.2 + 0.01);
    expect(loopedSkate.meanCm).toBeLessThanOrEqual(onceSkate.meanCm * 1.2 + 0.01);
    expect(walk.cycles.filter((c) => c.general).length).toBeGreaterThanOrEqual(4);
    const edit = applyEdit(walk, editDoc(walk, 'footpath', bend(walk, 0.15))).report.metrics;
    expect(edit.input.skate.meanCm).toBeLessThan(0.5);
    expect(edit.output.skate.meanCm).toBeLessThanOrEqual(edit.input.skate.meanCm);
    expect(edit.output.speedRatio!.min).toBeGreaterThanOrEqual(0.9);
    expect(edit.output.speedRatio!.max).toBeLessThanOrEqual(1.1);
    expect(edit.output.poseMaxDeltaDeg).toBeLessThanOrEqual(edit.input.poseMaxDeltaDeg + 1e-6);
  });

  it.each(WALKS)(
    '%s: a sideways bend keeps the skate near the input and far below naive',
    (name) => {
      const analysis = load(name);
      const moves = bend(analysis, 0.1);
      const fp = applyEdit(analysis, editDoc(analysis, 'footpath', moves)).report;
      const naive = applyEdit(analysis, editDoc(analysis, 'naive', moves)).report;
      expect(fp.metrics.output.skate.meanCm).toBeLessThanOrEqual(
        fp.metrics.input.skate.meanCm * 1.25 + 0.02,
      );
      expect(fp.metrics.output.skate.meanCm).toBeLessThan(naive.metrics.output.skate.meanCm);
      for (const v of fp.frameMap) expect(v).toBeLessThan(analysis.motion.frameCount);
    },
  );
});

describe.skipIf(!existsSync(MOCAP))(
  'stride harmony on a poorly fitted clip (../shared/mocap)',
  () => {
    // Walk-In-Circle: the 4-handle spline passes up to 104 cm from the circle walked, so the
    // carried path bends and curls where an edit swings that offset round, and inserted cycles
    // meet a slow offset that changed over the cycle. Every cycle still strides within 10 %.
    const circle = () => load('mixamo_Walk-In-Circle.bvh');
    it.each(QUALITY_EDITS.map((e) => [e.name, e] as const))(
      '%s: every cycle’s speed ratio is within [0.9, 1.1]',
      (_name, edit) => {
        const analysis = circle();
        const res = applyEdit(analysis, editDoc(analysis, 'footpath', edit.moves(analysis)));
        const sr = res.report.metrics.output.speedRatio!;
        expect(res.report.metrics.output.cycleSpeeds!.length).toBeGreaterThanOrEqual(8);
        expect(sr.min).toBeGreaterThanOrEqual(0.9);
        expect(sr.max).toBeLessThanOrEqual(1.1);
        expect(res.report.metrics.output.skate.meanCm).toBeLessThanOrEqual(
          res.report.metrics.input.skate.meanCm,
        );
        // No pop of the root: its ground velocity never steps much more than the input's.
        expect(largestVelocityStep(res.rootPath)).toBeLessThanOrEqual(
          1.5 * largestVelocityStep(analysis.path.points),
        );
      },
    );
    it.each(QUALITY_EDITS.map((e) => [e.name, e] as const))(
      '%s: each segment’s reported speed ratio agrees with its cycles’',
      (_name, edit) => {
        // The report's per-segment ratio is the root's travel over its source's. A ratio of
        // the curve's lengths instead read 0.39 for the shortened last segment (the spline
        // 104 cm off the circle walked) while its cycles strode at 0.95–0.96. (A cycle's ratio
        // is its chord over λ, the segment's a travel along a curving walk: they differ by a
        // few per cent where the edit straightens the circle.)
        const analysis = circle();
        const res = applyEdit(analysis, editDoc(analysis, 'footpath', edit.moves(analysis)));
        const cf = analysis.path.controlFrames;
        const { frameMap, segments } = res.report;
        for (const seg of segments) {
          const inside = res.report.metrics.output.cycleSpeeds!.filter(
            (c) => frameMap[c.outputStart] >= cf[seg.from] && frameMap[c.outputEnd] < cf[seg.to],
          );
          for (const c of inside)
            expect(Math.abs(Math.log(seg.speedRatio / c.ratio))).toBeLessThan(0.12);
          expect(seg.speedRatio).toBeGreaterThan(0.9);
          expect(seg.speedRatio).toBeLessThan(1.1);
        }
      },
    );
  },
);

describe.skipIf(!existsSync(MOCAP))(
  'stride harmony around a turn on the spot (../shared/mocap)',
  () => {
    // cmu_131_01: three measurable cycles, one with λ = 27 cm just before a 280-frame turn on
    // the spot, the root 46 cm off the 4-handle spline there. The frames between the cycles take
    // up what the cycles must not. (Shorten 20 % is left out, 0.88: it leaves the two cycles
    // after the turn ≈ 33.5 units of chord for 39.3 of λ; see the issue-4 note.)
    it.each(QUALITY_EDITS.filter((e) => e.name !== 'shorten 20%').map((e) => [e.name, e] as const))(
      '%s: every cycle’s speed ratio is within [0.9, 1.1]',
      (_name, edit) => {
        const analysis = load('cmu_131_01.bvh');
        const res = applyEdit(analysis, editDoc(analysis, 'footpath', edit.moves(analysis)));
        const sr = res.report.metrics.output.speedRatio!;
        expect(res.report.metrics.output.cycleSpeeds!.length).toBeGreaterThanOrEqual(3);
        expect(sr.min).toBeGreaterThanOrEqual(0.9);
        expect(sr.max).toBeLessThanOrEqual(1.1);
        expect(res.report.metrics.output.pathFidelity!.meanCm).toBeLessThanOrEqual(5);
      },
    );

    // The bend swings the pelvis 46 cm off the spline round the turn's pivot foot: lowering
    // alone left 41 leg-frames short by up to 6.4 cm; the root moves towards the foot too.
    it.each(['bend 15%', 'S-curve'])('%s: every leg reaches its target', (name) => {
      const analysis = load('cmu_131_01.bvh');
      const edit = QUALITY_EDITS.find((e) => e.name === name)!;
      const res = applyEdit(analysis, editDoc(analysis, 'footpath', edit.moves(analysis)));
      expect(res.report.metrics.output.reach.frames).toBe(0);
      expect(res.report.warnings.some((w) => w.includes('could not reach'))).toBe(false);
      // rootPath is the output root: the move for reach is in it.
      const C = res.motion.skeleton.channelCount; // Hips: Xposition Yposition Zposition first, OFFSET 0
      let worst = 0;
      for (let o = 0; o < res.motion.frameCount; o++) {
        worst = Math.max(
          worst,
          Math.abs(res.rootPath[o * 2] - res.motion.data[o * C]),
          Math.abs(res.rootPath[o * 2 + 1] - res.motion.data[o * C + 2]),
        );
      }
      expect(worst).toBeLessThan(1e-9);
    });
  },
);

describe.skipIf(!existsSync(MOCAP))('the direct stride layout (../shared/mocap)', () => {
  // The landings compared on the whole clip (the untouched ends off: they change where the
  // layout starts and ends, not how it lays the cycles).
  /** The cycles' speed ratios and the ends' travel ratios (endTravelRatios) of a landing. */
  const landed = (name: string, editName: string, mode: StrideLanding) => {
    const analysis = load(name);
    const edit = QUALITY_EDITS.find((e) => e.name === editName)!;
    setStrideEqualisation(mode);
    setUntouchedEnds(false);
    try {
      const r = applyEdit(analysis, editDoc(analysis, 'footpath', edit.moves(analysis)));
      const ends = endTravelRatios(analysis, r.rootPath, r.report.frameMap);
      return { ...r.report.metrics.output.speedRatio!, ends };
    } finally {
      setStrideEqualisation('best');
      setUntouchedEnds(true);
    }
  };
  const ratios = (name: string, editName: string, mode: StrideLanding) => {
    const { min, max } = landed(name, editName, mode);
    return { min, max };
  };
  /** The largest |ln| of an end's travel ratio (ends not measured count as 0). */
  const endsOff = (ends: (number | null)[]) =>
    Math.max(...ends.map((e) => (e === null ? 0 : Math.abs(Math.log(e)))));

  it('Walk-In-Circle shorten 20 %: every cycle within 5 % of its λ, where the passes leave 8 %', () => {
    const passes = ratios('mixamo_Walk-In-Circle.bvh', 'shorten 20%', 'passes');
    expect(passes.min).toBeLessThan(0.95);
    const laid = landed('mixamo_Walk-In-Circle.bvh', 'shorten 20%', 'layout');
    expect(laid.min).toBeGreaterThanOrEqual(0.95);
    expect(laid.max).toBeLessThanOrEqual(1.05);
    // On its own λ the cycles leave the first and last steps 0.82–0.83 of their source's
    // travel; shared, the walk takes the change alike (0.96–0.97), every cycle in the band.
    expect(endsOff(laid.ends)).toBeGreaterThan(Math.log(1 / 0.85));
    const best = landed('mixamo_Walk-In-Circle.bvh', 'shorten 20%', 'best');
    expect(best.min).toBeGreaterThanOrEqual(0.9);
    expect(best.max).toBeLessThanOrEqual(1.1);
    expect(endsOff(best.ends)).toBeLessThan(Math.log(1 / 0.95));
  });

  it('a run whose two cycles overlap: both land on their λ, or share one ratio', () => {
    const analysis = load('bandai2_run_normal_001.bvh');
    const [first, second] = analysis.cycles;
    expect(second.start).toBeLessThan(first.end); // they share frames
    const uniform = ratios('bandai2_run_normal_001.bvh', 'bend 15%', 'uniform');
    expect(uniform.min).toBeGreaterThan(1.04);
    const laid = ratios('bandai2_run_normal_001.bvh', 'bend 15%', 'layout');
    expect(laid.min).toBeGreaterThanOrEqual(0.99);
    expect(laid.max).toBeLessThanOrEqual(1.01);
    const shared = landed('bandai2_run_normal_001.bvh', 'bend 15%', 'shared');
    expect(shared.max - shared.min).toBeLessThan(0.01);
    expect(shared.max).toBeLessThanOrEqual(Math.exp(SHARED_STRIDE_BAND) + 0.01);
  });
});

describe.skipIf(!existsSync(MOCAP))('the shared stride layout as placed (../shared/mocap)', () => {
  it('cmu_131_01, 6 handles, shorten 20 %: placed off its band, it gives way to the own-λ landing', () => {
    // The root 46 cm off the spline at the turn on the spot: the shared layout lays every
    // cycle within 5 %, but placed and planted one strides 13 % long; the own-λ landing keeps
    // them within 2.5 %.
    const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_131_01.bvh'), 'utf8')).motion;
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
    const edit = QUALITY_EDITS.find((e) => e.name === 'shorten 20%')!;
    const doc = editDoc(analysis, 'footpath', edit.moves(analysis));
    const worst = (r: ReturnType<typeof applyEdit>) => {
      const sr = r.report.metrics.output!.speedRatio!;
      return Math.max(-Math.log(sr.min), Math.log(sr.max));
    };
    setSharedFallback(false);
    let unchecked: ReturnType<typeof applyEdit>;
    try {
      unchecked = applyEdit(analysis, doc);
    } finally {
      setSharedFallback(true);
    }
    expect(worst(unchecked)).toBeGreaterThan(TRIM_BAND);
    const kept = applyEdit(analysis, doc);
    expect(worst(kept)).toBeLessThan(Math.log(1.05));
    setStrideEqualisation('layout');
    try {
      expect(Array.from(kept.motion.data)).toEqual(
        Array.from(applyEdit(analysis, doc).motion.data),
      );
    } finally {
      setStrideEqualisation('best');
    }
  });
});

describe.skipIf(!existsSync(MOCAP))(
  'the shared landing kept while its cycles are in band (../shared/mocap)',
  () => {
    it.each(['shorten 20%', 'S-curve'])(
      'Walk-In-Circle, %s: the first and last steps within 10 %, every cycle in [0.9, 1.1]',
      (editName) => {
        // As placed, a cycle of the shared landing strides at 0.91: the fallback to the own-λ
        // landing fired beyond 8 % and left the last steps at 0.67–0.71 of their source's.
        const analysis = load('mixamo_Walk-In-Circle.bvh');
        const edit = QUALITY_EDITS.find((e) => e.name === editName)!;
        const r = applyEdit(analysis, editDoc(analysis, 'footpath', edit.moves(analysis)));
        expect(r.report.metrics.output.cycleSpeeds!.every((c) => inSpeedBand(c.ratio))).toBe(true);
        const ends = endTravelRatios(analysis, r.rootPath, r.report.frameMap);
        for (const e of ends)
          if (e !== null) expect(Math.abs(Math.log(e))).toBeLessThan(Math.log(1.1));
        expect(ends.some((e) => e !== null)).toBe(true);
      },
    );
  },
);

describe.skipIf(!existsSync(MOCAP))('a stand after the last cycle (../shared/mocap)', () => {
  it('cmu_131_01, 8 handles, end pushed into its closing stand: the stand stays put, every cycle strides in band, the walk reaches the end or says where it stops', () => {
    // With 8 handles the last segment holds only the 200-frame stand (its root travels 2.3
    // units): "lengthen 20 %" stretches it to 16 units, which the frames after the last
    // cycle used to cover by gliding ~68 cm while standing.
    const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_131_01.bvh'), 'utf8')).motion;
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 8 });
    const edit = QUALITY_EDITS.find((e) => e.name === 'lengthen 20%')!;
    const result = applyEdit(analysis, editDoc(analysis, 'footpath', edit.moves(analysis)));
    const lastEnd = Math.max(...analysis.cycles.map((c) => c.end));
    const F = motion.frameCount;
    const sourceTail = analysis.path.arcLength[F - 1] - analysis.path.arcLength[lastEnd];
    const { frameMap } = result.report;
    const root = result.rootPath;
    let o = frameMap.length - 1;
    while (o > 0 && frameMap[o - 1] >= lastEnd) o--;
    let outputTail = 0;
    for (let p = o + 1; p < frameMap.length; p++)
      outputTail += Math.hypot(root[p * 2] - root[p * 2 - 2], root[p * 2 + 1] - root[p * 2 - 1]);
    expect(outputTail).toBeLessThan(2.5 * sourceTail);
    // The walk reaches the path's end, or says how far short it stops.
    const curve = result.editedCurve;
    const last = frameMap.length - 1;
    const gap = Math.hypot(
      root[last * 2] - curve[curve.length - 2],
      root[last * 2 + 1] - curve[curve.length - 1],
    );
    const stop = result.report.warnings.some((w) => /the walk stops \d+ cm before/.test(w));
    expect(gap < 0.1 * analysis.legLength || stop).toBe(true);
    // The stand's own travel bounds how far it may stretch, not the whole path's stretch:
    // the walk keeps its strides and stops short (it used to insert a cycle there and
    // stride 0.73–0.81 to fill the path, the stand turning 171°).
    expect(result.report.metrics.output.cycleSpeeds!.every((c) => inSpeedBand(c.ratio))).toBe(true);
  });
});

describe.skipIf(!existsSync(MOCAP))('drag previews on real clips (../shared/mocap)', () => {
  // A preview skips only the output metrics (and the foot positions they use): its motion
  // must be the full edit's, bit for bit, through seams, trims and insertions.
  it.each(TRAVELLING)('%s: a preview writes the same motion as the full edit', (name) => {
    const analysis = load(name);
    const total = analysis.path.segmentLengths.reduce((s, x) => s + x, 0);
    const pull = (f: number) => endPull(analysis, f * total);
    for (const moves of [bend(analysis, 0.15), pull(-0.2), pull(0.2)]) {
      for (const method of ['footpath', 'naive', 'paper'] as const) {
        const doc = editDoc(analysis, method, moves);
        // Another edit first, so the preview cannot find this one's pose left in the scratch.
        applyEdit(analysis, editDoc(analysis, 'footpath', pull(0.1)));
        const preview = applyEdit(analysis, doc, { outputMetrics: false });
        const full = applyEdit(analysis, doc);
        expect(preview.report.framesOut).toBe(full.report.framesOut);
        const a = preview.motion.data,
          b = full.motion.data;
        let differing = 0;
        for (let i = 0; i < b.length; i++) if (!Object.is(a[i], b[i])) differing++;
        expect(differing, `${method}: channel values that differ`).toBe(0);
      }
    }
  });
});

describe.skipIf(!existsSync(MOCAP))('lazy pose assembly on real clips (../shared/mocap)', () => {
  // The output pose assembles the joints away from the legs only where something reads them,
  // and the pose continuity scans them only where a bound cannot rule them out: the motion
  // and every report value must be those of assembling and scanning every joint.
  it.each(TRAVELLING)('%s: the same motion and report as the full assembly', (name) => {
    const analysis = load(name);
    const total = analysis.path.segmentLengths.reduce((s, x) => s + x, 0);
    const pull = (f: number) => endPull(analysis, f * total);
    const warp = endPull(analysis, 0.3 * (analysis.lambda ?? 0));
    for (const moves of [bend(analysis, 0.15), pull(-0.2), pull(0.2), warp]) {
      for (const method of ['footpath', 'naive', 'paper'] as const) {
        const doc = editDoc(analysis, method, moves);
        const lazy = applyEdit(analysis, doc);
        const full = fullAssemblyEdit(analysis, doc);
        expect(lazy.motion.data).toEqual(full.motion.data);
        expect({ ...lazy.report, ms: 0 }).toEqual({ ...full.report, ms: 0 });
      }
    }
  });
});

describe.skipIf(!existsSync(MOCAP))('spline fit warning (../shared/mocap)', () => {
  it('warns where the root strays far from the 4-handle spline, not where it follows it', () => {
    const circle = load('mixamo_Walk-In-Circle.bvh');
    const near = load('cmu_16_11.bvh');
    const fit = /handle spline passes up to (\d+) cm/;
    const far = applyEdit(circle, editDoc(circle, 'footpath', [])).report.warnings.find((w) =>
      fit.test(w),
    );
    expect(far).toBeDefined();
    // The circle's root is about a leg length (≈ 90 cm) from a 4-point spline.
    expect(Number(fit.exec(far!)![1])).toBeGreaterThan(0.3 * circle.legLength * circle.cmPerUnit);
    expect(
      applyEdit(near, editDoc(near, 'footpath', [])).report.warnings.some((w) => fit.test(w)),
    ).toBe(false);
  });
});

describe.skipIf(!existsSync(MOCAP))('the plan between the untouched ends (../shared/mocap)', () => {
  it('Walk-In-Circle, 6 handles, the end drawn in: the tail is trimmed and the walk before the change stays put', () => {
    // The last two segments shrink by 10 %, the whole path by 4 % — inside the trim band, so
    // the whole-clip plan neither splices nor trims, and its landing could keep only part of
    // the untouched start. Planned on the changed part alone, the end is trimmed instead.
    const motion = parseBvh(
      readFileSync(path.join(MOCAP, 'mixamo_Walk-In-Circle.bvh'), 'utf8'),
    ).motion;
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
    const moves = [{ index: 5, dx: 21.735, dz: -36.252 }];
    const source = applyEdit(analysis, editDoc(analysis, 'footpath', [])).rootPath;
    // Segment 3 is the first that moved; a cycle running into it is laid with the change.
    const before = analysis.path.controlFrames[2];
    const drift = (on: boolean) => {
      setUntouchedEnds(on);
      try {
        const r = applyEdit(analysis, editDoc(analysis, 'footpath', moves));
        let move = 0;
        for (let o = 0; o < r.report.frameMap.length; o++) {
          const s = r.report.frameMap[o];
          if (s >= before) break;
          expect(s).toBe(o);
          move = Math.max(
            move,
            Math.hypot(
              r.rootPath[o * 2] - source[s * 2],
              r.rootPath[o * 2 + 1] - source[s * 2 + 1],
            ),
          );
        }
        return { move, report: r.report };
      } finally {
        setUntouchedEnds(true);
      }
    };
    const local = drift(true);
    expect(local.move).toBeLessThan(1e-9 * analysis.path.arcLength[motion.frameCount - 1]);
    expect(local.report.splices.some((s) => s.trim === 'tail')).toBe(true);
    expect(local.report.framesOut).toBeLessThan(analysis.motion.frameCount);
    const ratio = local.report.metrics.output.speedRatio!;
    expect(ratio.min).toBeGreaterThanOrEqual(0.99);
    expect(ratio.max).toBeLessThanOrEqual(1.01);
    // Shared over the whole clip, the same frames move by centimetres.
    expect(drift(false).move * analysis.cmPerUnit).toBeGreaterThan(1);
  });
});

describe.skipIf(!existsSync(MOCAP))('a path that doubles back (../shared/mocap)', () => {
  it('cmu_01_01 (jumps forward, turns round, jumps back): no edit spins the body round', () => {
    // The 4-handle spline doubles back just past handles 1 and 2, where its tangent flips.
    const analysis = load('cmu_01_01.bvh');
    const p = analysis.path.controlPoints;
    const length = analysis.path.segmentLengths.reduce((a, b) => a + b, 0);
    const sideways = (i: number, f: number) => {
      const dx = p[(i + 1) * 2] - p[(i - 1) * 2],
        dz = p[(i + 1) * 2 + 1] - p[(i - 1) * 2 + 1];
      const n = Math.hypot(dx, dz) || 1;
      return { index: i, dx: (-dz / n) * f * length, dz: (dx / n) * f * length };
    };
    const edits = [
      [sideways(1, 0.15), sideways(2, 0.15)], // the bench edit
      [{ index: 1, dx: 0, dz: 0.5 }], // a nudge: frames slide by a fraction of a frame
      [{ index: 3, dx: 0.26, dz: 28.57 }],
    ];
    for (const moves of edits) {
      const m = applyEdit(analysis, editDoc(analysis, 'footpath', moves)).report.metrics;
      expect(m.output.poseMaxDeltaDeg).toBeLessThanOrEqual(m.input.poseMaxDeltaDeg + 1e-6);
    }
  });

  it('cmu_01_01, 6 handles: frames sweeping through a cusp turn no faster than the clip', () => {
    // Handle 1 moved 31 units: the edited spline no longer doubles back at handle 2, and the
    // frames after it land across the original's cusp ten source frames apart; the turn
    // limit used to count the cusp's own fast turning and let the hips turn 46° a frame.
    const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_01_01.bvh'), 'utf8')).motion;
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
    const moves = [{ index: 1, dx: 20.986, dz: 22.806 }];
    const m = applyEdit(analysis, editDoc(analysis, 'footpath', moves)).report.metrics;
    expect(m.output.poseMaxDeltaDeg).toBeLessThanOrEqual(m.input.poseMaxDeltaDeg + 1e-6);
  });

  it('cmu_01_01, 12 handles: a sharp turn at a stand, moved a few frames, spins nothing', () => {
    // The 12-handle spline turns up to 79° a frame where the root stands (no cusp: under
    // 90°) while the hips never turn 2.4° a frame. Once that counted as the clip's own
    // turning, so the limit let these edits turn the hips 74°, 81° and 119° in one frame.
    const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_01_01.bvh'), 'utf8')).motion;
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 12 });
    const edits = [
      [{ index: 6, dx: 2.792, dz: 21.248 }],
      [{ index: 8, dx: 4.328, dz: 13.79 }],
      [
        { index: 5, dx: 19.941, dz: -3.584 },
        { index: 3, dx: 8, dz: -11.323 },
      ],
    ];
    for (const moves of edits) {
      const m = applyEdit(analysis, editDoc(analysis, 'footpath', moves)).report.metrics;
      expect(m.output.poseMaxDeltaDeg).toBeLessThanOrEqual(m.input.poseMaxDeltaDeg + 1e-6);
      expect(m.output.skate.meanCm).toBeLessThanOrEqual(m.input.skate.meanCm);
    }
  });
});

describe.skipIf(!existsSync(MOCAP))('handles closer than a step (../shared/mocap)', () => {
  it('bandai2 walk-turn-left, 16 handles: the hips turn no faster than the input’s largest joint step', () => {
    // A handle every 6 frames: the spline follows the sway, and a moved handle swings the
    // edited tangent by up to 34° a frame. The turn limit allowed twice the source spline's
    // fastest turn: the hips turned 20.3° a frame between frames, 32.6° across an inserted
    // cycle's seam and 20° just before one, against the input's 17.2° (the lower leg's).
    const motion = parseBvh(
      readFileSync(path.join(MOCAP, 'bandai2_walk-turn-left_normal_001.bvh'), 'utf8'),
    ).motion;
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 16 });
    const edits = [
      [{ index: 11, dx: -29.25, dz: 7.33 }],
      [
        { index: 10, dx: -30.91, dz: 7.07 },
        { index: 7, dx: -21.65, dz: -25.92 },
      ],
      // The hips' sway blended over the 3 frames before a seam, on top of their own turning.
      [
        { index: 0, dx: -32.12, dz: -9.84 },
        { index: 11, dx: 21.75, dz: -26.24 },
        { index: 9, dx: 7.42, dz: 3.4 },
        { index: 2, dx: -0.38, dz: -8.96 },
      ],
      // 3 frames after an inserted cycle's seam, past its window: the heading within its
      // turn room, the root's own rotation slerped against a reference swinging fast between
      // source frames — 17.36° until the root's own rate limit (2026-12-21).
      [
        { index: 1, dx: -4.43, dz: -28.59 },
        { index: 8, dx: 32.75, dz: 14.3 },
        { index: 14, dx: 12.43, dz: -13.62 },
      ],
      [
        { index: 8, dx: -25.51, dz: -29.08 },
        { index: 10, dx: 29.28, dz: 31.29 },
      ],
    ];
    for (const moves of edits) {
      const r = applyEdit(analysis, editDoc(analysis, 'footpath', moves));
      const m = r.report.metrics;
      expect(m.output.poseMaxDeltaDeg).toBeLessThanOrEqual(m.input.poseMaxDeltaDeg + 1e-6);
      expect(m.output.skate.meanCm).toBeLessThanOrEqual(m.input.skate.meanCm);
    }
  });
});

describe.skipIf(!existsSync(MOCAP))('a turn on the spot (../shared/mocap)', () => {
  it('cmu_01_01: its 163° turn keeps its chord where the edit turns the path round it', () => {
    // Its one cycle is special (λ unknown: nothing to splice) and 24 cm long, with the root up
    // to 1 m off the spline: path-relative placement swings that offset with the edit's turn
    // across the cycle. Two random edits that shrank its chord to ×0.71 and ×0.67.
    const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_01_01.bvh'), 'utf8')).motion;
    const cases: [number, { index: number; dx: number; dz: number }[]][] = [
      [4, [{ index: 1, dx: -14.5, dz: -11.8 }]],
      [
        6,
        [
          { index: 2, dx: -7.1, dz: -0.8 },
          { index: 5, dx: 9.6, dz: 11.6 },
          { index: 4, dx: -9.1, dz: 4.3 },
          { index: 3, dx: -1.4, dz: 1.9 },
        ],
      ],
    ];
    for (const [controls, moves] of cases) {
      const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls });
      expect(analysis.cycles.filter((c) => !c.general)).toHaveLength(1);
      const doc = editDoc(analysis, 'footpath', moves);
      setTurnChords(false);
      let swung: ReturnType<typeof applyEdit>;
      try {
        swung = applyEdit(analysis, doc);
      } finally {
        setTurnChords(true);
      }
      const kept = applyEdit(analysis, doc);
      const ratio = (r: ReturnType<typeof applyEdit>) =>
        r.report.metrics.output!.cycleSpeeds![0].ratio;
      expect(ratio(swung)).toBeLessThan(0.75);
      expect(inSpeedBand(ratio(kept))).toBe(true);
      expect(kept.report.warnings.some((w) => w.includes('beyond ±10 %'))).toBe(false);
      // The least translation that restores it: a few centimetres, the rest as it was.
      let moved = 0;
      for (let i = 0; i < kept.rootPath.length; i++)
        moved = Math.max(moved, Math.abs(kept.rootPath[i] - swung.rootPath[i]));
      expect(moved * analysis.cmPerUnit).toBeLessThan(5);
      const m = kept.report.metrics;
      expect(m.output!.skate.meanCm).toBeLessThanOrEqual(m.input.skate.meanCm);
      expect(m.output!.poseMaxDeltaDeg).toBeLessThanOrEqual(m.input.poseMaxDeltaDeg + 1e-6);
      expect(m.output!.reach.frames).toBe(0);
    }
  });
});

describe.skipIf(!existsSync(MOCAP))(
  'the cycle counts beside the residual’s (../shared/mocap)',
  () => {
    const motion = () => parseBvh(readFileSync(path.join(MOCAP, 'cmu_131_01.bvh'), 'utf8')).motion;

    it('cmu_131_01, 6 handles: an inserted cycle that squeezes every cycle gives way to the count that lands them', () => {
      // The carried path grows 13 units, mostly in the twist's out-and-back excursion, and the
      // residual asks for one more cycle (26 units of fine-path travel). Squeezing the gaps to
      // fit it moves the cycles into the excursion, where no chord reaches λ.
      const analysis = analyzeMotion(motion(), { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
      const doc = editDoc(analysis, 'footpath', [
        { index: 0, dx: -6.8, dz: -5 },
        { index: 1, dx: -4.9, dz: -2.3 },
        { index: 5, dx: -6.6, dz: -0.3 },
      ]);
      setAlternativeCounts(false);
      let residualOnly: ReturnType<typeof applyEdit>;
      try {
        residualOnly = applyEdit(analysis, doc);
      } finally {
        setAlternativeCounts(true);
      }
      const ratios = (r: ReturnType<typeof applyEdit>) =>
        r.report.metrics.output!.cycleSpeeds!.map((c) => c.ratio);
      expect(residualOnly.report.splices.filter((s) => s.kind === 'inserted')).toHaveLength(1);
      // Every cycle below the band (0.60–0.77; before setUnreachedCycles, all under 0.7).
      expect(Math.max(...ratios(residualOnly))).toBeLessThan(0.8);
      expect(residualOnly.report.warnings.some((w) => w.includes("before the path's end"))).toBe(
        true,
      );
      const kept = applyEdit(analysis, doc);
      expect(kept.report.splices).toHaveLength(0);
      // A drag preview chooses the same count (by the full edit's metrics) and reports none.
      const preview = applyEdit(analysis, doc, { outputMetrics: false });
      expect(preview.report.metrics.output).toBeNull();
      expect(Array.from(preview.motion.data)).toEqual(Array.from(kept.motion.data));
      expect(ratios(kept).every(inSpeedBand)).toBe(true);
      expect(kept.report.warnings.some((w) => w.includes('beyond ±10 %'))).toBe(false);
      // The stride stretch it leaves is said to be chosen, not forced by a lack of cycles.
      expect(kept.report.warnings.join(' ')).toMatch(
        /stride stretched ×1\.\d+: the cycle count nearest the path length squeezed/,
      );
      // The walk reaches the end of the edited path again.
      const Fo = kept.report.framesOut;
      const F = analysis.motion.frameCount;
      const gap = Math.hypot(
        kept.rootPath[(Fo - 1) * 2] - kept.editedCurve[(F - 1) * 2],
        kept.rootPath[(Fo - 1) * 2 + 1] - kept.editedCurve[(F - 1) * 2 + 1],
      );
      expect(gap).toBeLessThan(0.1 * analysis.legLength);
    });

    it('cmu_131_01, 4 handles: another count that strides worse is not kept for a path fit it gains', () => {
      // One handle moved 35 cm: the residual's count (one inserted cycle) strides 0.78–0.88
      // with the path fit at 5.19 cm, just past its 5 cm target. Two inserted cycles fit the
      // path (4.28 cm) but stride 0.57–0.84; that count used to be kept, as missing fewer targets.
      const analysis = analyzeMotion(motion(), { ...DEFAULT_ANALYSIS_PARAMS, controls: 4 });
      const doc = editDoc(analysis, 'footpath', [{ index: 1, dx: -4.71, dz: -3.81 }]);
      const worst = (r: ReturnType<typeof applyEdit>) => {
        const { min, max } = r.report.metrics.output!.speedRatio!;
        return Math.max(-Math.log(min), Math.log(max));
      };
      setAlternativeCounts(false);
      let residual: ReturnType<typeof applyEdit>;
      try {
        residual = applyEdit(analysis, doc);
      } finally {
        setAlternativeCounts(true);
      }
      const kept = applyEdit(analysis, doc);
      expect(worst(kept)).toBeLessThanOrEqual(worst(residual) + 1e-12);
      expect(kept.report.metrics.output.speedRatio!.min).toBeGreaterThan(0.75);
    });

    it('cmu_16_11, 6 handles: a count that lands every cycle is kept for a little more path fit', () => {
      // Three handles moved 10–21 units: the path grows 60 %. The residual's count (two
      // inserted cycles) strides 0.80–0.93 with the path fit at 4.75 cm; one inserted cycle
      // strides 1.07 everywhere for 5.86 cm. Measured against its target each (|ln ratio| over
      // ln 1.1, fit over 5 cm), the first misses by 2.3×, the other by 1.17×.
      const clip = parseBvh(readFileSync(path.join(MOCAP, 'cmu_16_11.bvh'), 'utf8')).motion;
      const analysis = analyzeMotion(clip, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
      const doc = editDoc(analysis, 'footpath', [
        { index: 4, dx: 16.28, dz: -18.06 },
        { index: 1, dx: -2.41, dz: -9.08 },
        { index: 2, dx: 20.55, dz: -4.79 },
      ]);
      const strict = withHooksOff([setPathFitTrade], () => applyEdit(analysis, doc));
      const before = strict.report.metrics.output!;
      expect(before.cycleSpeeds!.some((c) => !inSpeedBand(c.ratio))).toBe(true);
      expect(before.pathFidelity!.meanCm).toBeLessThanOrEqual(5);
      const kept = applyEdit(analysis, doc);
      const after = kept.report.metrics.output!;
      expect(after.cycleSpeeds!.every((c) => inSpeedBand(c.ratio))).toBe(true);
      expect(after.pathFidelity!.meanCm).toBeGreaterThan(5);
      expect(after.pathFidelity!.meanCm).toBeLessThan(6);
      // The other targets still hold.
      const input = kept.report.metrics.input;
      expect(after.skate.meanCm).toBeLessThanOrEqual(input.skate.meanCm);
      expect(after.poseMaxDeltaDeg).toBeLessThanOrEqual(input.poseMaxDeltaDeg + 1e-6);
      expect(after.reach.frames).toBe(0);
    });

    it('an edit whose cycles land within the band keeps the residual’s count, bit for bit', () => {
      const analysis = analyzeMotion(motion(), { ...DEFAULT_ANALYSIS_PARAMS, controls: 4 });
      for (const edit of QUALITY_EDITS) {
        const doc = editDoc(analysis, 'footpath', edit.moves(analysis));
        const kept = applyEdit(analysis, doc);
        expect(kept.report.metrics.output.cycleSpeeds!.every((c) => inSpeedBand(c.ratio))).toBe(
          true,
        );
        setAlternativeCounts(false);
        try {
          expect(Array.from(applyEdit(analysis, doc).motion.data)).toEqual(
            Array.from(kept.motion.data),
          );
        } finally {
          setAlternativeCounts(true);
        }
      }
    });
  },
);

describe.skipIf(!existsSync(MOCAP))('the root moved for reach (../shared/mocap)', () => {
  it('cmu_131_01, 6 handles: every planted foot is reached, where the shift fell short', () => {
    // Until 2026-12-21 the first edit missed 27 leg-frames by up to 11.7 cm (the smoothed
    // shift turned inside its window, and took the other leg out of reach); the second
    // missed one by 0.3 mm (the smoothed move fell short where the lowering hit its cap).
    const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_131_01.bvh'), 'utf8')).motion;
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
    for (const moves of [[{ index: 2, dx: 3.41, dz: -6.47 }], [{ index: 3, dx: 0.58, dz: 5.04 }]]) {
      const r = applyEdit(analysis, editDoc(analysis, 'footpath', moves));
      const out = r.report.metrics.output;
      expect(out.reach).toEqual({ frames: 0, maxMissCm: 0 });
      expect(r.report.warnings.some((w) => w.includes('could not reach'))).toBe(false);
      expect(out.skate.meanCm).toBeLessThanOrEqual(r.report.metrics.input.skate.meanCm);
      expect(out.cycleSpeeds!.every((c) => inSpeedBand(c.ratio))).toBe(true);
    }
  });
});

describe.skipIf(!existsSync(MOCAP))(
  'a planted leg the rate limit turns back (../shared/mocap)',
  () => {
    it('bandai2_run, 6 handles, handle 1 moved 2.2 m: the leg is aimed at its plant again, within the joint-step limit', () => {
      const motion = parseBvh(
        readFileSync(path.join(MOCAP, 'bandai2_run_normal_001.bvh'), 'utf8'),
      ).motion;
      const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
      const doc = editDoc(analysis, 'footpath', [{ index: 1, dx: -8.43, dz: -222.51 }]);
      let unaimed;
      try {
        setLimitedContactAim(false);
        unaimed = applyEdit(analysis, doc).report.metrics;
      } finally {
        setLimitedContactAim(true);
      }
      const { input, output } = applyEdit(analysis, doc).report.metrics;
      // The knee of the running leg, near straight at push-off, was held to the input's largest
      // step and the shin swung the toe off its plant.
      expect(unaimed.output.skate.meanCm).toBeGreaterThan(input.skate.meanCm);
      expect(output.skate.meanCm).toBeLessThanOrEqual(input.skate.meanCm);
      expect(output.skate.meanCm).toBeLessThan(unaimed.output.skate.meanCm / 3);
      expect(output.poseMaxDeltaDeg).toBeLessThanOrEqual(input.poseMaxDeltaDeg + 1e-6);
      expect(output.reach.frames).toBe(0);
    });
  },
);

describe.skipIf(!existsSync(MOCAP))(
  'a frame sliding across a bridge faces as the carried path does where it lands (../shared/mocap)',
  () => {
    it('cmu_131_01, 4 handles, handle 1 moved 12 cm: the shuffle strides as laid, within the band', () => {
      // The 4-handle spline passes up to 48 cm from this walk. Frames of the opening shuffle
      // land up to 48 source frames ahead, where the slide heading is bridged: turned by its
      // change they faced 4° off the carried path there, and the root's 38 cm offset swung
      // round with them. The stride layout laid the shuffle at 0.98 of its λ; it strode 0.79.
      const motion = parseBvh(readFileSync(path.join(MOCAP, 'cmu_131_01.bvh'), 'utf8')).motion;
      const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 4 });
      const doc = editDoc(analysis, 'footpath', [{ index: 1, dx: 1.73, dz: 1.33 }]);
      // The second landing (setStrideAims) corrects the shuffle's stride too, and without the
      // landing heading another cycle count strides in band for a path fit past 5 cm
      // (setPathFitTrade): both left out here.
      const before = withHooksOff(
        [setStrideAims, setLandingHeading, setPathFitTrade],
        () => applyEdit(analysis, doc).report.metrics.output,
      );
      const after = withHooksOff(
        [setStrideAims, setPathFitTrade],
        () => applyEdit(analysis, doc).report.metrics,
      );
      expect(before.speedRatio!.min).toBeLessThan(0.85);
      const { input, output } = after;
      expect(output.cycleSpeeds!.every((c) => inSpeedBand(c.ratio))).toBe(true);
      expect(output.skate.meanCm).toBeLessThanOrEqual(input.skate.meanCm);
      expect(output.poseMaxDeltaDeg).toBeLessThanOrEqual(input.poseMaxDeltaDeg + 1e-6);
      expect(output.pathFidelity!.meanCm).toBeLessThan(5);
      expect(output.reach.frames).toBe(0);
    });
  },
);
