import { describe, expect, it } from 'vitest';
import {
  MetricsError,
  boneLengthError,
  computeMetrics,
  cycleAveragedPath,
  cycleRuns,
  cycleSpeedRatios,
  distancesToPolyline,
  poseDeltaPerFrame,
} from '../../../../src/core/metrics/metrics';
import { angleBetween, fromAxisAngle } from '../../../../src/core/math/quat';
import { rng } from '../math/rng';
import type { Analysis } from '../../../../src/core/analysis/types';
import type { Contacts, Cycle, Interval } from '../../../../src/core/gait/types';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import type { Motion, Pose } from '../../../../src/core/motion/types';
import {
  LEFT_LEG,
  RIGHT_LEG,
  biped,
  fkOracle,
  pos,
  restPose,
  setPos,
  setRot,
} from '../ik/legFixture';

const skeleton = biped();
const CM = 5.64;

function motionOf(frames: number): Motion {
  return {
    skeleton,
    frameCount: frames,
    frameTime: 1 / 120,
    data: new Float64Array(frames * skeleton.channelCount),
  };
}

function footContacts(intervals: Interval[], toe: Interval[] = []): Contacts['left'] {
  return { intervals, heel: intervals, toe };
}

function cycle(start: number, end: number, lambda: number): Cycle {
  return {
    start,
    end,
    lambda,
    general: true,
    turnDeg: 0,
    halves: [
      { side: 'left', start, landing: start + 1, turnDeg: 0 },
      { side: 'right', start: start + 1, landing: end, turnDeg: 0 },
    ],
  };
}

/** A source analysis over `pose`, with hand-set contacts and cycles. */
function analysisOf(
  motion: Motion,
  pose: Pose,
  opts: {
    contacts?: Contacts | null;
    cycles?: Cycle[];
    footPositions?: Float64Array;
    legLength?: number;
  } = {},
): Analysis {
  const F = motion.frameCount;
  return {
    motion,
    params: DEFAULT_ANALYSIS_PARAMS,
    pose,
    motionRoot: 0,
    feet: { left: LEFT_LEG, right: RIGHT_LEG },
    legLength: opts.legLength ?? 16,
    cmPerUnit: CM,
    footPositions: opts.footPositions ?? new Float64Array(F * 12),
    contacts:
      opts.contacts === undefined
        ? { left: footContacts([]), right: footContacts([]), groundY: 0 }
        : opts.contacts,
    events: [],
    cycles: opts.cycles ?? [],
    lambda: null,
    path: {
      points: new Float64Array(F * 2),
      heading: new Float64Array(F),
      arcLength: new Float64Array(F),
      controlFrames: [0, F - 1],
      controlPoints: new Float64Array(4),
      segmentLengths: [0],
      slopeZeroFrames: [],
    },
    warnings: [],
  };
}

/** A pose whose root walks +z `speed` units per frame (x = sway(f)). */
function walkingPose(F: number, speed: number, sway: (f: number) => number = () => 0): Pose {
  const pose = restPose(skeleton, F);
  for (let f = 0; f < F; f++) setPos(pose, f, 0, [sway(f), 16, f * speed]);
  return pose;
}

/** F×4×3 foot positions: every point at (x, 0, z) given per frame and point. */
function feet(F: number, at: (f: number, k: number) => [number, number]): Float64Array {
  const out = new Float64Array(F * 12);
  for (let f = 0; f < F; f++) {
    for (let k = 0; k < 4; k++) {
      const [x, z] = at(f, k);
      out[(f * 4 + k) * 3] = x;
      out[(f * 4 + k) * 3 + 2] = z;
    }
  }
  return out;
}

describe('computeMetrics: foot skate', () => {
  it('is 0 for feet that stay put during contact', () => {
    const F = 40;
    const pose = walkingPose(F, 0.5);
    const motion = motionOf(F);
    // Left planted [0, 20) at z = 3; right planted [20, 40) at z = 15; swinging otherwise.
    const fp = feet(F, (f, k) => (k < 2 ? [1, f < 20 ? 3 : f] : [-1, f >= 20 ? 15 : f]));
    const contacts = {
      left: footContacts([[0, 20]]),
      right: footContacts([[20, 40]]),
      groundY: 0,
    };
    const m = computeMetrics({
      motion,
      pose,
      analysis: analysisOf(motion, pose, { contacts }),
      footPositions: fp,
    });
    expect(m.skate.left.frames).toBe(19);
    expect(m.skate.right.frames).toBe(19);
    expect(m.skate.meanCm).toBe(0);
    expect(m.skate.p95Cm).toBe(0);
    expect(m.skate.cmPerMetre).toBe(0);
  });

  it('is 1 unit × cmPerUnit per frame for a foot sliding 1 unit per frame', () => {
    const F = 30;
    const pose = walkingPose(F, 1);
    const motion = motionOf(F);
    // Left ankle slides 0.6 in x and 0.8 in z per frame (1 unit) during [5, 15); right static.
    const fp = feet(F, (f, k) => (k < 2 ? [0.6 * f, 0.8 * f] : [-1, 2]));
    const contacts = {
      left: footContacts([[5, 15]]),
      right: footContacts([[0, 30]]),
      groundY: 0,
    };
    const m = computeMetrics({
      motion,
      pose,
      analysis: analysisOf(motion, pose, { contacts }),
      footPositions: fp,
    });
    expect(m.skate.left.frames).toBe(9);
    expect(m.skate.left.meanCm).toBeCloseTo(CM, 12);
    expect(m.skate.left.p95Cm).toBeCloseTo(CM, 12);
    expect(m.skate.right.meanCm).toBe(0);
    // Travel: 29 units of root motion.
    expect(m.travelCm).toBeCloseTo(29 * CM, 9);
    expect(m.skate.left.cmPerMetre).toBeCloseTo((9 * CM) / ((29 * CM) / 100), 9);
    // Combined: 9 sliding pairs of 1 unit and 29 static pairs.
    expect(m.skate.meanCm).toBeCloseTo((9 * CM) / 38, 12);
    expect(m.skate.cmPerMetre).toBeCloseTo(m.skate.left.cmPerMetre, 9);
  });

  it('measures the toe while the toe is in contact, the ankle otherwise', () => {
    const F = 20;
    const pose = walkingPose(F, 1);
    const motion = motionOf(F);
    // Left contact [0, 20): toe contact [10, 20). The ankle slides all along (heel rolling
    // off), the toe stays put.
    const fp = feet(F, (f, k) => (k === 0 ? [0, 0.5 * f] : k === 1 ? [0, 7] : [-1, -1]));
    const contacts = {
      left: footContacts([[0, 20]], [[10, 20]]),
      right: footContacts([]),
      groundY: 0,
    };
    const m = computeMetrics({
      motion,
      pose,
      analysis: analysisOf(motion, pose, { contacts }),
      footPositions: fp,
    });
    // Pairs (f−1, f) for f = 1..19: ankle measured for f ≤ 10 (10 pairs of 0.5), toe after.
    expect(m.skate.left.frames).toBe(19);
    expect(m.skate.left.meanCm).toBeCloseTo((10 * 0.5 * CM) / 19, 12);
  });

  it('maps output frames to source contacts and skips pairs across a splice', () => {
    const Fs = 40;
    const src = motionOf(Fs);
    const srcPose = walkingPose(Fs, 1);
    const contacts = {
      left: footContacts([
        [0, 12],
        [25, 40],
      ]),
      right: footContacts([]),
      groundY: 0,
    };
    const analysis = analysisOf(src, srcPose, { contacts });
    // Output: source frames 0..9 then 30..39 (a deletion); the planted left foot sits at z = 0
    // for the first run and at z = 50 for the second, so the seam jumps 50 units.
    const frameMap = [...Array(10).keys(), ...Array.from({ length: 10 }, (_, i) => 30 + i)];
    const F = frameMap.length;
    const out = motionOf(F);
    const outPose = walkingPose(F, 1);
    const fp = feet(F, (f, k) => (k < 2 ? [0, f < 10 ? 0 : 50] : [9, 9]));
    const m = computeMetrics({ motion: out, pose: outPose, analysis, frameMap, footPositions: fp });
    expect(m.skate.left.frames).toBe(9 + 9);
    expect(m.skate.left.meanCm).toBe(0);
    expect(m.frames).toBe(20);
  });

  it('computes foot positions by FK when none are given, matching an FK oracle', () => {
    const F = 12;
    const pose = walkingPose(F, 0.7);
    for (let f = 0; f < F; f++) {
      setRot(pose, f, LEFT_LEG.hip, [1, 0, 0], 0.05 * f);
      setRot(pose, f, RIGHT_LEG.knee, [1, 0.2, 0], 0.03 * f);
      setRot(pose, f, 0, [0, 1, 0], 0.02 * f);
    }
    const motion = motionOf(F);
    const contacts = {
      left: footContacts([[0, F]], [[4, F]]),
      right: footContacts([[2, 9]]),
      groundY: 0,
    };
    const analysis = analysisOf(motion, pose, { contacts });
    const fp = new Float64Array(F * 12);
    for (let f = 0; f < F; f++) {
      const fk = fkOracle(skeleton, pose, f);
      const pts = [LEFT_LEG.ankle, LEFT_LEG.toe, RIGHT_LEG.ankle, RIGHT_LEG.toe];
      pts.forEach((j, k) => fp.set(pos(fk, j), (f * 4 + k) * 3));
    }
    const other = motionOf(F); // not the source motion: forces the FK path
    const viaFk = computeMetrics({ motion: other, pose, analysis });
    const given = computeMetrics({ motion: other, pose, analysis, footPositions: fp });
    expect(viaFk.skate.left.meanCm).toBeGreaterThan(0);
    expect(viaFk.skate.left.meanCm).toBeCloseTo(given.skate.left.meanCm, 10);
    expect(viaFk.skate.right.p95Cm).toBeCloseTo(given.skate.right.p95Cm, 10);
    expect(viaFk.travelCm).toBeCloseTo(0.7 * (F - 1) * CM, 9);
    expect(viaFk.boneLengthMaxError).toBeLessThan(1e-12);
  });

  it('uses the toe End Site when the foot has no toe joint', () => {
    const F = 6;
    const pose = walkingPose(F, 1);
    for (let f = 0; f < F; f++) setRot(pose, f, LEFT_LEG.ankle, [0, 1, 0], 0.2 * f); // toe swivels
    const motion = motionOf(F);
    const contacts = {
      left: footContacts([[0, F]], [[0, F]]),
      right: footContacts([]),
      groundY: 0,
    };
    const base = analysisOf(motion, pose, { contacts });
    // Pretend the ankle has only an End Site at the toe's place (offset of LeftToeBase).
    const noToe: Analysis = {
      ...base,
      feet: { left: { ...LEFT_LEG, toe: -1, toeEnd: 3 }, right: RIGHT_LEG },
    };
    const sk = {
      ...skeleton,
      endSites: [
        ...skeleton.endSites,
        {
          parent: LEFT_LEG.ankle,
          offset: skeleton.joints[LEFT_LEG.toe].offset,
          name: 'x',
          line: 0,
        },
      ],
    };
    const m1 = computeMetrics({ motion: { ...motion, skeleton: sk }, pose, analysis: noToe });
    const m2 = computeMetrics({ motion: motionOf(F), pose, analysis: base });
    expect(m1.skate.left.meanCm).toBeGreaterThan(0);
    expect(m1.skate.left.meanCm).toBeCloseTo(m2.skate.left.meanCm, 10);
  });
});

describe('computeMetrics: speed ratio', () => {
  it('is 1 on the source and 2 for a cycle traversed at double speed', () => {
    const Fs = 60;
    const srcPose = walkingPose(Fs, 1);
    const src = motionOf(Fs);
    const cycles = [cycle(10, 30, 20), cycle(30, 50, 20)];
    const analysis = analysisOf(src, srcPose, { cycles });
    const m0 = computeMetrics({ motion: src, analysis });
    expect(m0.speedRatio!.min).toBeCloseTo(1, 12);
    expect(m0.speedRatio!.max).toBeCloseTo(1, 12);
    const fast = walkingPose(Fs, 2);
    const m1 = computeMetrics({ motion: motionOf(Fs), pose: fast, analysis });
    expect(m1.speedRatio!.min).toBeCloseTo(2, 12);
    expect(m1.cycleSpeeds).toHaveLength(2);
  });

  it('follows cycles through deletions and retiming, and drops cycles cut by a splice', () => {
    const Fs = 70;
    const srcPose = walkingPose(Fs, 1);
    const src = motionOf(Fs);
    const analysis = analysisOf(src, srcPose, {
      cycles: [cycle(5, 25, 20), cycle(25, 45, 20), cycle(45, 65, 20)],
    });
    // Output: 0..29 then 50..69 (cycle 25–45 cut), with frame 10 shown twice (retiming).
    const frameMap: number[] = [];
    for (let g = 0; g < 30; g++) {
      frameMap.push(g);
      if (g === 10) frameMap.push(10);
    }
    for (let g = 50; g < 70; g++) frameMap.push(g);
    const F = frameMap.length;
    // Root moves 1.5 per output frame.
    const pose = walkingPose(F, 1.5);
    const m = computeMetrics({ motion: motionOf(F), pose, analysis, frameMap });
    expect(m.cycleSpeeds!.map((c) => [c.sourceStart, c.outputStart, c.outputEnd])).toEqual([
      [5, 5, 26],
    ]);
    expect(m.speedRatio!.min).toBeCloseTo((21 * 1.5) / 20, 12);
  });

  it('finds each run that shows a cycle through its end frame, in output order', () => {
    // Output: source 0..29, then 10..59 again. The first pass over 10..29 never shows frame 30
    // (the output jumps back to 10), so only the second pass is a run of cycle 10–30.
    const frameMap: number[] = [];
    for (let g = 0; g < 30; g++) frameMap.push(g);
    for (let g = 10; g < 60; g++) frameMap.push(g);
    const F = frameMap.length;
    const rootXZ = new Float64Array(F * 2); // F×2: x = output frame, so a run's travel is p − o
    for (let o = 0; o < F; o++) rootXZ[o * 2] = o;
    const runs = cycleSpeedRatios(rootXZ, frameMap, [cycle(30, 50, 10), cycle(10, 30, 20)], 1);
    expect(runs.map((c) => [c.sourceStart, c.outputStart, c.outputEnd])).toEqual([
      [10, 30, 50],
      [30, 50, 70],
    ]);
    expect(runs.map((c) => c.ratio)).toEqual([1, 2]);
    expect(cycleSpeedRatios(rootXZ, frameMap, [cycle(10, 30, 0.5)], 1)).toEqual([]);
  });

  it('cycleRuns: the same runs without a root path, two cycles starting on one frame both measured', () => {
    const frameMap: number[] = [];
    for (let g = 0; g < 60; g++) frameMap.push(g);
    // Two cycles share start 10 (a long and a short one), one starts past the output's end.
    const cycles = [cycle(10, 40, 30), cycle(10, 30, 20), cycle(45, 80, 35)];
    const runs = cycleRuns(frameMap, cycles, 1);
    expect(runs.map((r) => [r.sourceStart, r.sourceEnd, r.outputStart, r.outputEnd])).toEqual([
      [10, 40, 10, 40],
      [10, 30, 10, 30],
    ]);
    expect(runs.map((r) => r.lambda)).toEqual([30, 20]);
    const rootXZ = new Float64Array(120);
    for (let o = 0; o < 60; o++) rootXZ[o * 2 + 1] = 2 * o; // z = 2 per frame
    const speeds = cycleSpeedRatios(rootXZ, frameMap, cycles, 1);
    expect(speeds.map((c) => [c.outputStart, c.outputEnd])).toEqual(
      runs.map((r) => [r.outputStart, r.outputEnd]),
    );
    expect(speeds.map((c) => c.ratio)).toEqual([2, 2]);
    // A frame map that never shows a cycle's start, or shows frames outside every cycle.
    expect(cycleRuns([100, 101, 102, -1], cycles, 1)).toEqual([]);
  });

  it('is null without cycles and skips in-place cycles', () => {
    const F = 30;
    const pose = walkingPose(F, 0);
    const analysis = analysisOf(motionOf(F), pose, { cycles: [cycle(2, 20, 0.01)] });
    expect(computeMetrics({ motion: analysis.motion, analysis }).speedRatio).toBeNull();
  });
});

describe('computeMetrics: path fidelity', () => {
  it('is the offset distance for a root parallel to the target curve', () => {
    const F = 50;
    const pose = walkingPose(F, 1, () => 3);
    const motion = motionOf(F);
    const analysis = analysisOf(motion, pose, { cycles: [cycle(0, 21, 21)] });
    const targetCurve = Float64Array.of(0, -10, 0, 100);
    const m = computeMetrics({ motion, pose, analysis, targetCurve });
    expect(m.pathFidelity!.meanCm).toBeCloseTo(3 * CM, 9);
    expect(m.pathFidelity!.maxCm).toBeCloseTo(3 * CM, 9);
  });

  it('removes a sway whose period is the cycle length', () => {
    const F = 210;
    const sway = (f: number) => Math.sin((2 * Math.PI * f) / 21);
    const pose = walkingPose(F, 1, sway);
    const motion = motionOf(F);
    const analysis = analysisOf(motion, pose, { cycles: [cycle(0, 21, 21), cycle(21, 42, 21)] });
    const targetCurve = Float64Array.of(0, -10, 0, 300);
    const m = computeMetrics({ motion, pose, analysis, targetCurve });
    // Raw sway would average 2/π ≈ 0.64 units; only the shrinking end windows keep some.
    expect(m.pathFidelity!.meanCm).toBeLessThan(0.1 * CM);
    expect(m.pathFidelity!.maxCm).toBeLessThanOrEqual(1 * CM + 1e-9);
  });

  it('is null without a target curve', () => {
    const F = 5;
    const pose = walkingPose(F, 1);
    const analysis = analysisOf(motionOf(F), pose);
    expect(computeMetrics({ motion: analysis.motion, analysis }).pathFidelity).toBeNull();
  });
});

describe('cycleAveragedPath', () => {
  it('cancels a full-period sway exactly away from the ends and keeps a straight line', () => {
    const F = 100;
    const xz = new Float64Array(F * 2);
    for (let f = 0; f < F; f++) {
      xz[f * 2] = 2 + Math.sin((2 * Math.PI * f) / 11);
      xz[f * 2 + 1] = 0.5 * f;
    }
    const out = cycleAveragedPath(new Float64Array(F * 2), xz, 11);
    for (let f = 5; f < F - 5; f++) {
      expect(out[f * 2]).toBeCloseTo(2, 12);
      expect(out[f * 2 + 1]).toBeCloseTo(0.5 * f, 12);
    }
    expect(out[0]).toBe(xz[0]);
  });
});

describe('distancesToPolyline', () => {
  it('matches a brute-force scan on a looping curve', () => {
    const M = 400;
    const curve = new Float64Array(M * 2);
    for (let m = 0; m < M; m++) {
      const t = (m / (M - 1)) * 2.2 * Math.PI; // more than a full circle: the curve overlaps itself
      curve[m * 2] = 10 * Math.cos(t);
      curve[m * 2 + 1] = 10 * Math.sin(t);
    }
    const F = 300;
    const xz = new Float64Array(F * 2);
    for (let f = 0; f < F; f++) {
      const t = (f / (F - 1)) * 2.2 * Math.PI;
      const r = 10 + 0.7 * Math.sin(f * 0.37);
      xz[f * 2] = r * Math.cos(t);
      xz[f * 2 + 1] = r * Math.sin(t);
    }
    const fast = distancesToPolyline(new Float64Array(F), xz, curve);
    for (let f = 0; f < F; f++) {
      let best = Infinity;
      for (let m = 0; m + 1 < M; m++) {
        const ax = curve[m * 2],
          az = curve[m * 2 + 1];
        const ex = curve[m * 2 + 2] - ax,
          ez = curve[m * 2 + 3] - az;
        const t = Math.min(
          1,
          Math.max(0, ((xz[f * 2] - ax) * ex + (xz[f * 2 + 1] - az) * ez) / (ex * ex + ez * ez)),
        );
        best = Math.min(best, Math.hypot(xz[f * 2] - ax - t * ex, xz[f * 2 + 1] - az - t * ez));
      }
      expect(fast[f]).toBeCloseTo(best, 12);
    }
  });

  it('matches a brute-force scan on a long, self-overlapping curve (many boxes of both levels)', () => {
    // 12 copies of a wavy 500-point walk, each shifted a little sideways: 6000 points (375
    // blocks, 24 boxes above them), the copies overlap and jump back to the start.
    const copies = 12,
      n = 500,
      M = copies * n;
    const curve = new Float64Array(M * 2);
    for (let c = 0; c < copies; c++) {
      for (let k = 0; k < n; k++) {
        const m = c * n + k;
        curve[m * 2] = 0.1 * k;
        curve[m * 2 + 1] = Math.sin(k * 0.05) + 0.3 * c;
      }
    }
    const F = 700;
    const xz = new Float64Array(F * 2);
    for (let f = 0; f < F; f++) {
      xz[f * 2] = 0.07 * f - 1;
      xz[f * 2 + 1] = Math.sin(f * 0.035) + 1.7 + 0.4 * Math.sin(f * 0.21);
    }
    const fast = distancesToPolyline(new Float64Array(F), xz, curve);
    for (let f = 0; f < F; f++) {
      let best = Infinity;
      for (let m = 0; m + 1 < M; m++) {
        const ax = curve[m * 2],
          az = curve[m * 2 + 1];
        const ex = curve[m * 2 + 2] - ax,
          ez = curve[m * 2 + 3] - az;
        const l2 = ex * ex + ez * ez;
        const t =
          l2 > 0
            ? Math.min(1, Math.max(0, ((xz[f * 2] - ax) * ex + (xz[f * 2 + 1] - az) * ez) / l2))
            : 0;
        best = Math.min(best, Math.hypot(xz[f * 2] - ax - t * ex, xz[f * 2 + 1] - az - t * ez));
      }
      expect(fast[f]).toBeCloseTo(best, 12);
    }
  });

  it('handles degenerate grids: a curve of one repeated point and a vertical line', () => {
    const same = Float64Array.of(2, 3, 2, 3, 2, 3);
    const d = distancesToPolyline(new Float64Array(2), Float64Array.of(5, 7, 2, 3), same);
    expect(d[0]).toBeCloseTo(5, 12);
    expect(d[1]).toBe(0);
    const M = 100;
    const line = new Float64Array(M * 2);
    for (let m = 0; m < M; m++) line[m * 2 + 1] = m * 0.5;
    const pts = Float64Array.of(3, 10, -1, -4, 0.5, 60, 0, 25);
    const got = distancesToPolyline(new Float64Array(4), pts, line);
    expect(got[0]).toBeCloseTo(3, 12);
    expect(got[1]).toBeCloseTo(Math.hypot(1, 4), 12);
    expect(got[2]).toBeCloseTo(Math.hypot(0.5, 60 - 49.5), 12);
    expect(got[3]).toBe(0);
  });

  it('handles a one-point curve and a jump back to the start', () => {
    expect(
      distancesToPolyline(new Float64Array(1), Float64Array.of(3, 4), Float64Array.of(0, 0))[0],
    ).toBe(5);
    const curve = Float64Array.of(0, 0, 10, 0, 20, 0, 30, 0);
    const d = distancesToPolyline(new Float64Array(2), Float64Array.of(29, 1, 1, 2), curve);
    expect(d[0]).toBeCloseTo(1, 12);
    expect(d[1]).toBeCloseTo(2, 12);
  });

  it('refuses an empty curve with a typed error (no Infinity distances)', () => {
    expect(() =>
      distancesToPolyline(new Float64Array(1), Float64Array.of(3, 4), new Float64Array(0)),
    ).toThrow(MetricsError);
  });
});

describe('poseDeltaPerFrame and poseMaxDeltaDeg', () => {
  it('finds 1° per frame and the 5° seam', () => {
    const F = 20;
    const pose = restPose(skeleton, F);
    const deg = Math.PI / 180;
    for (let f = 0; f < F; f++) {
      setRot(pose, f, 3, [1, 0, 0], (f < 10 ? f : f + 4) * deg); // jump of 5° at frame 10
      setRot(pose, f, 12, [0, 0, 1], -0.5 * f * deg);
    }
    const per = poseDeltaPerFrame(new Float64Array(F), pose);
    expect(per[0]).toBe(0);
    expect(per[5]).toBeCloseTo(1, 9);
    expect(per[10]).toBeCloseTo(5, 9);
    const motion = motionOf(F);
    const m = computeMetrics({ motion, pose, analysis: analysisOf(motion, pose) });
    expect(m.poseMaxDeltaDeg).toBeCloseTo(5, 9);
    expect(m.poseMaxDeltaFrame).toBe(10);
  });

  it('treats q and −q as the same rotation', () => {
    const pose = restPose(skeleton, 2);
    fromAxisAngle(pose.lrot, 3 * 4, 0, 1, 0, 0.3);
    fromAxisAngle(pose.lrot, (pose.jointCount + 3) * 4, 0, 1, 0, 0.3);
    for (let c = 0; c < 4; c++) pose.lrot[(pose.jointCount + 3) * 4 + c] *= -1;
    expect(poseDeltaPerFrame(new Float64Array(2), pose)[1]).toBeLessThan(1e-9);
  });
});

describe('poseMaxDeltaDeg with lazy rotations', () => {
  // A pose whose every joint turns a random, smooth amount per frame, with a few jumps.
  function jitteryPose(F: number, seed: number): Pose {
    const random = rng(seed);
    const pose = restPose(skeleton, F);
    const J = pose.jointCount;
    for (let j = 0; j < J; j++) {
      const rate = random() * 0.05;
      const axis: [number, number, number] = [random() - 0.5, random() - 0.5, random() + 0.1];
      let angle = random();
      for (let f = 0; f < F; f++) {
        angle += rate * (1 + Math.sin(f * 0.3 + j)) + (random() < 0.02 ? random() * 0.4 : 0);
        setRot(pose, f, j, axis, angle);
      }
    }
    return pose;
  }

  it.each([1, 2, 3, 4, 5, 6])(
    'seed %i: the value and frame of the full scan, lazy joints read only once ensured',
    (seed) => {
      const F = 120;
      const pose = jitteryPose(F, seed);
      const J = pose.jointCount;
      const motion = motionOf(F);
      const analysis = analysisOf(motion, pose);
      const full = computeMetrics({ motion, pose, analysis });
      const random = rng(seed + 100);
      const eager: number[] = [],
        lazy: number[] = [];
      for (let j = 0; j < J; j++) (j === 0 || random() < 0.4 ? eager : lazy).push(j);
      // The true largest lazy change per frame, loosened or unknown at random.
      const bound = new Float64Array(F).fill(Infinity);
      for (let f = 1; f < F; f++) {
        let m = 0;
        for (const j of lazy)
          m = Math.max(
            m,
            angleBetween(pose.lrot, ((f - 1) * J + j) * 4, pose.lrot, (f * J + j) * 4),
          );
        const r = random();
        bound[f] = r < 0.1 ? Infinity : r < 0.3 ? m * 1.5 : m;
      }
      // Lazy joints hold NaN until ensured: reading one early would show.
      const lazyPose = { ...pose, lrot: pose.lrot.slice() };
      for (let f = 0; f < F; f++)
        for (const j of lazy) lazyPose.lrot.fill(NaN, (f * J + j) * 4, (f * J + j) * 4 + 4);
      const ensured = new Set<number>();
      const ensure = (f: number): void => {
        ensured.add(f);
        for (const j of lazy) {
          const i = (f * J + j) * 4;
          lazyPose.lrot.set(pose.lrot.subarray(i, i + 4), i);
        }
      };
      const m = computeMetrics({
        motion,
        pose: lazyPose,
        analysis,
        lazyRotations: {
          eager: Int32Array.from(eager),
          lazy: Int32Array.from(lazy),
          bound,
          ensure,
        },
      });
      expect(Object.is(m.poseMaxDeltaDeg, full.poseMaxDeltaDeg)).toBe(true);
      expect(m.poseMaxDeltaFrame).toBe(full.poseMaxDeltaFrame);
      expect(m.poseMaxDeltaDeg).toBeGreaterThan(0);
      // The bounds rule out most frames.
      expect(ensured.size).toBeLessThan(F);
    },
  );

  it('a tie between an eager and a lazy joint goes to the lower index, as in the full scan', () => {
    const F = 3;
    const pose = restPose(skeleton, F);
    const J = pose.jointCount;
    // Joints 2 (lazy) and 5 (eager) turn by 0.2 rad at frame 1 about other axes: the same
    // |dot| with frame 0, angles a rounding apart (an axis found by search); 2 wins the full scan.
    const deg = (j: number) =>
      angleBetween(pose.lrot, j * 4, pose.lrot, (J + j) * 4) * (180 / Math.PI);
    setRot(pose, 1, 5, [0, 1, 0], 0.2);
    for (let i = 1; i < 1000; i++) {
      setRot(pose, 1, 2, [1, i * 0.37, 0.5], 0.2);
      const same = pose.lrot[(J + 2) * 4 + 3] === pose.lrot[(J + 5) * 4 + 3];
      if (same && deg(2) > deg(5)) break;
    }
    expect(pose.lrot[(J + 2) * 4 + 3]).toBe(pose.lrot[(J + 5) * 4 + 3]);
    expect(deg(2)).toBeGreaterThan(deg(5));
    const motion = motionOf(F);
    const analysis = analysisOf(motion, pose);
    const full = computeMetrics({ motion, pose, analysis });
    const lazy = [2];
    const eager = [...Array(J).keys()].filter((j) => j !== 2);
    const m = computeMetrics({
      motion,
      pose,
      analysis,
      lazyRotations: {
        eager: Int32Array.from(eager),
        lazy: Int32Array.from(lazy),
        bound: new Float64Array(F).fill(Infinity),
        ensure: () => {},
      },
    });
    expect(Object.is(m.poseMaxDeltaDeg, full.poseMaxDeltaDeg)).toBe(true);
    expect(m.poseMaxDeltaFrame).toBe(full.poseMaxDeltaFrame);
  });
});

describe('computeMetrics: reach, bones, purity, errors', () => {
  it('passes reach through in cm', () => {
    const F = 4;
    const pose = walkingPose(F, 1);
    const analysis = analysisOf(motionOf(F), pose);
    const m = computeMetrics({
      motion: analysis.motion,
      analysis,
      reach: { frames: 3, maxMiss: 0.5 },
    });
    expect(m.reach).toEqual({ frames: 3, maxMissCm: 0.5 * CM });
    expect(computeMetrics({ motion: analysis.motion, analysis }).reach).toEqual({
      frames: 0,
      maxMissCm: 0,
    });
  });

  it('reports a stretched bone as its relative length change', () => {
    const F = 5;
    const pose = walkingPose(F, 1);
    const o = skeleton.joints[LEFT_LEG.knee].offset;
    setPos(pose, 3, LEFT_LEG.knee, [o[0] * 1.1, o[1] * 1.1, o[2] * 1.1]);
    const other = motionOf(F);
    const analysis = analysisOf(other, pose);
    const m = computeMetrics({ motion: motionOf(F), pose, analysis });
    expect(m.boneLengthMaxError).toBeCloseTo(0.1, 12);
    // The root's own translation is not a bone.
    const still = walkingPose(F, 3);
    expect(
      computeMetrics({ motion: motionOf(F), pose: still, analysis }).boneLengthMaxError,
    ).toBeLessThan(1e-12);
  });

  it('boneLengthError equals the per-frame maximum, shrunk or stretched, any frame', () => {
    const F = 7;
    const pose = walkingPose(F, 1);
    const J = skeleton.joints.length;
    const ok = skeleton.joints[LEFT_LEG.knee].offset;
    const oa = skeleton.joints[RIGHT_LEG.ankle].offset;
    setPos(pose, 2, LEFT_LEG.knee, [ok[0] * 1.03, ok[1] * 1.03, ok[2] * 1.03]);
    setPos(pose, 5, RIGHT_LEG.ankle, [oa[0] * 0.94, oa[1] * 0.94, oa[2] * 0.94]);
    setPos(pose, 6, LEFT_LEG.knee, [ok[0] * 0.99, ok[1] * 0.99, ok[2] * 0.99]);
    const legLength = 20;
    const floor = 0.01 * legLength;
    let brute = 0;
    for (let f = 0; f < F; f++) {
      for (let j = 1; j < J; j++) {
        const o = skeleton.joints[j].offset;
        const rest = Math.sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
        const i = (f * J + j) * 3;
        const l = pose.lpos;
        const len = Math.sqrt(l[i] * l[i] + l[i + 1] * l[i + 1] + l[i + 2] * l[i + 2]);
        brute = Math.max(brute, Math.abs(len - rest) * (1 / Math.max(rest, floor)));
      }
    }
    expect(Object.is(boneLengthError(skeleton, pose, 0, legLength), brute)).toBe(true);
    expect(brute).toBeGreaterThan(0.05);
  });

  it('boneLengthError with fixed joints: measured once, from the values given for them', () => {
    const F = 7;
    const pose = walkingPose(F, 1);
    const J = skeleton.joints.length;
    const legLength = 20;
    const ok = skeleton.joints[LEFT_LEG.knee].offset;
    // Only the right ankle moves (stretched at frame 5): every other joint is fixed.
    const oa = skeleton.joints[RIGHT_LEG.ankle].offset;
    setPos(pose, 5, RIGHT_LEG.ankle, [oa[0] * 0.94, oa[1] * 0.94, oa[2] * 0.94]);
    const joints = new Uint8Array(J).fill(1);
    joints[RIGHT_LEG.ankle] = 0;
    const full = boneLengthError(skeleton, pose, 0, legLength);
    const lpos = pose.lpos.slice(0, J * 3);
    expect(Object.is(boneLengthError(skeleton, pose, 0, legLength, { joints, lpos }), full)).toBe(
      true,
    );
    expect(full).toBeGreaterThan(0.05);
    // A fixed joint's error comes from its given value, not from its frames.
    const stretched = lpos.slice();
    const k = LEFT_LEG.knee * 3;
    stretched[k] = ok[0] * 1.2;
    stretched[k + 1] = ok[1] * 1.2;
    stretched[k + 2] = ok[2] * 1.2;
    expect(boneLengthError(skeleton, pose, 0, legLength, { joints, lpos: stretched })).toBeCloseTo(
      0.2,
      12,
    );
  });

  it('converts the motion when no pose is given and leaves every input unchanged', () => {
    const F = 8;
    const motion = motionOf(F);
    for (let f = 0; f < F; f++) {
      motion.data[f * skeleton.channelCount + 2] = f; // root z position channel
      motion.data[f * skeleton.channelCount + 1] = 16;
    }
    const srcPose = walkingPose(F, 1);
    const analysis = analysisOf(motionOf(F), srcPose, {
      cycles: [cycle(1, 7, 6)],
      contacts: { left: footContacts([[0, 8]]), right: footContacts([[0, 8]]), groundY: 0 },
    });
    const data0 = motion.data.slice();
    const lrot0 = srcPose.lrot.slice();
    const m = computeMetrics({ motion, analysis, targetCurve: Float64Array.of(0, 0, 0, 10) });
    expect(m.travelCm).toBeCloseTo(7 * CM, 9);
    expect(m.speedRatio!.min).toBeCloseTo(1, 12);
    expect(motion.data).toEqual(data0);
    expect(srcPose.lrot).toEqual(lrot0);
    expect(Object.values(m.skate).every((v) => typeof v === 'object' || Number.isFinite(v))).toBe(
      true,
    );
  });

  it('throws MetricsError for a bad frame map or mismatched shapes', () => {
    const F = 6;
    const pose = walkingPose(F, 1);
    const analysis = analysisOf(motionOf(F), pose);
    const run = (input: Partial<Parameters<typeof computeMetrics>[0]>) => () =>
      computeMetrics({ motion: analysis.motion, analysis, ...input });
    expect(run({ frameMap: [0, 1, 2] })).toThrow(MetricsError);
    try {
      run({ frameMap: [0, 1, 2, 9, 4, 5] })();
      expect.unreachable();
    } catch (e) {
      expect((e as MetricsError).kind).toBe('badFrameMap');
      expect((e as MetricsError).index).toBe(3);
    }
    expect(run({ pose: walkingPose(F + 1, 1) })).toThrow(MetricsError);
    expect(run({ footPositions: new Float64Array(3) })).toThrow(MetricsError);
    expect(() =>
      computeMetrics({ motion: motionOf(F + 2), pose: walkingPose(F + 2, 1), analysis }),
    ).toThrow(MetricsError);
  });

  it('leaves a leading T-pose frame (analysis.firstFrame) out of travel, fidelity and pose', () => {
    const F = 30;
    const pose = walkingPose(F, 1);
    setPos(pose, 0, 0, [40, 16, -50]); // the T-pose frame stands elsewhere ...
    setRot(pose, 0, 3, [1, 0, 0], 1.5); // ... in another pose
    for (let f = 1; f < F; f++) setRot(pose, f, 3, [1, 0, 0], 0.01 * f);
    const motion = motionOf(F);
    const analysis = { ...analysisOf(motion, pose, { cycles: [cycle(1, 22, 21)] }), firstFrame: 1 };
    const targetCurve = Float64Array.of(0, 0, 0, 40);
    const m = computeMetrics({ motion, analysis, targetCurve });
    expect(m.travelCm).toBeCloseTo((F - 2) * CM, 9);
    expect(m.poseMaxDeltaDeg).toBeCloseTo(0.01 * (180 / Math.PI), 9);
    expect(m.pathFidelity!.maxCm).toBeLessThan(1e-9);
    const raw = computeMetrics({ motion, analysis: { ...analysis, firstFrame: 0 }, targetCurve });
    expect(raw.poseMaxDeltaDeg).toBeGreaterThan(80);
    expect(raw.travelCm).toBeGreaterThan(m.travelCm + 60 * CM);
  });

  it('handles a clip without feet or contacts', () => {
    const F = 5;
    const pose = walkingPose(F, 1);
    const analysis: Analysis = {
      ...analysisOf(motionOf(F), pose, { contacts: null }),
      feet: null,
      footPositions: new Float64Array(0),
    };
    const m = computeMetrics({ motion: analysis.motion, analysis });
    expect(m.skate.left.frames).toBe(0);
    expect(m.skate.meanCm).toBe(0);
    expect(m.travelCm).toBeCloseTo(4 * CM, 9);
  });
});
