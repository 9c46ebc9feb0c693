import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import type { Analysis } from '../../../../src/core/analysis/types';
import { parseBvh } from '../../../../src/core/bvh/parse';
import type { Interval } from '../../../../src/core/gait/types';
import { generateSampleWalk } from '../../../../src/core/sample/walk';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');

function load(name: string) {
  return parseBvh(readFileSync(path.join(MOCAP, `${name}.bvh`), 'utf8')).motion;
}

function overlap(a: readonly Interval[], b: readonly Interval[]): number {
  let frames = 0;
  for (const [s, e] of a)
    for (const [t, u] of b) frames += Math.max(0, Math.min(e, u) - Math.max(s, t));
  return frames;
}

function allFinite(a: Analysis): boolean {
  const arrays = [
    a.path.points,
    a.path.heading,
    a.path.arcLength,
    a.path.controlPoints,
    a.footPositions,
  ];
  return (
    arrays.every((x) => x.every((v) => Number.isFinite(v))) &&
    a.path.segmentLengths.every((v) => Number.isFinite(v)) &&
    a.cycles.every((c) => Number.isFinite(c.lambda) && Number.isFinite(c.turnDeg)) &&
    (a.lambda === null || Number.isFinite(a.lambda))
  );
}

describe('analyzeMotion on the generated sample (ground truth by construction)', () => {
  const sample = generateSampleWalk();
  const before = sample.motion.data.slice();
  const a = analyzeMotion(sample.motion);
  const truth = sample.truth;

  it('finds the sample skeleton, its feet and its units', () => {
    expect(a.feet).toEqual(sample.feet);
    expect(a.cmPerUnit).toBeCloseTo(truth.cmPerUnit, 1);
    expect(a.motion.data).toEqual(before);
    expect(allFinite(a)).toBe(true);
  });

  it('puts every lift-off and touch-down within ±1 frame of the truth', () => {
    expect(a.events.length).toBe(truth.events.length);
    let worst = 0;
    truth.events.forEach((t, i) => {
      const found = a.events[i];
      expect(found.side).toBe(t.side);
      expect(found.kind).toBe(t.kind);
      worst = Math.max(worst, Math.abs(found.frame - t.frame));
    });
    expect(worst).toBeLessThanOrEqual(1);
  });

  it('finds every cycle with λ within 1 %, and not the hop', () => {
    expect(a.cycles.length).toBe(truth.cycles.length);
    truth.cycles.forEach((t, i) => {
      const c = a.cycles[i];
      expect(Math.abs(c.start - t.start)).toBeLessThanOrEqual(1);
      expect(Math.abs(c.end - t.end)).toBeLessThanOrEqual(1);
      expect(Math.abs(c.lambda - t.lambda) / t.lambda).toBeLessThan(0.01);
      expect(c.general).toBe(t.general);
    });
    expect(a.lambda).not.toBeNull();
    expect(Math.abs((a.lambda ?? 0) - truth.lambdaMean) / truth.lambdaMean).toBeLessThan(0.01);
    const hop = truth.hop;
    expect(hop).not.toBeNull();
    if (hop) {
      for (const c of a.cycles) expect(c.end <= hop[0] || c.start >= hop[1]).toBe(true);
    }
  });

  it('follows the designed path heading within 1° while walking (pelvis sway smoothed out)', () => {
    let worst = 0;
    for (let f = 30; f < 620; f++) {
      const d = a.path.heading[f] - truth.heading[f];
      worst = Math.max(worst, Math.abs(Math.atan2(Math.sin(d), Math.cos(d))));
    }
    expect((worst * 180) / Math.PI).toBeLessThan(1);
  });

  it("places the paper's control points and segment lengths", () => {
    expect(a.path.controlFrames.map((f) => f + 1)).toEqual([1, 247, 494, 740]);
    expect(a.path.segmentLengths.length).toBe(3);
    const total = a.path.segmentLengths.reduce((s, x) => s + x, 0);
    expect(total).toBeGreaterThan(0.8 * a.path.arcLength[739]);
    expect(total).toBeLessThan(1.05 * a.path.arcLength[739]);
  });

  it('honours a fixed λ and other parameters', () => {
    const fixed = analyzeMotion(sample.motion, { lambda: 100, controls: 6 });
    expect(fixed.lambda).toBe(100);
    expect(fixed.path.controlFrames.length).toBe(6);
    expect(fixed.cycles.length).toBe(a.cycles.length);
  });
});

describe('analyzeMotion on sample variants (other frame rates, no hop, a right turn)', () => {
  const variants = [
    { fps: 30 },
    { fps: 120, frames: 1480 },
    { hop: false },
    { turnDeg: -90, fps: 50, frames: 600 },
  ];
  for (const options of variants) {
    it(`matches the truth for ${JSON.stringify(options)}`, () => {
      const s = generateSampleWalk(options);
      const a = analyzeMotion(s.motion);
      expect(a.events.map((e) => `${e.side} ${e.kind}`)).toEqual(
        s.truth.events.map((e) => `${e.side} ${e.kind}`),
      );
      s.truth.events.forEach((t, i) =>
        expect(Math.abs(a.events[i].frame - t.frame)).toBeLessThanOrEqual(1),
      );
      expect(a.cycles.length).toBe(s.truth.cycles.length);
      expect(Math.abs((a.lambda ?? 0) - s.truth.lambdaMean) / s.truth.lambdaMean).toBeLessThan(
        0.01,
      );
    });
  }
});

describe('analyzeMotion overrides and degenerate clips', () => {
  const sample = generateSampleWalk();

  it('takes the feet and the motion root from the caller', () => {
    const byName = analyzeMotion(
      sample.motion,
      {},
      {
        feet: { left: { ankle: 'LeftFoot' }, right: { ankle: 'RightFoot' } },
      },
    );
    expect(byName.feet?.left.ankle).toBe(sample.feet.left.ankle);
    const swapped = analyzeMotion(
      sample.motion,
      {},
      {
        feet: { left: sample.feet.right, right: sample.feet.left },
      },
    );
    expect(swapped.contacts?.left.intervals).toEqual(
      analyzeMotion(sample.motion).contacts?.right.intervals,
    );
    const bad = analyzeMotion(sample.motion, {}, { motionRoot: 999 });
    expect(bad.motionRoot).toBe(analyzeMotion(sample.motion).motionRoot);
    expect(bad.warnings.join(' ')).toMatch(/motion root 999/);
  });

  it('never throws on one- or two-frame clips', () => {
    const C = sample.motion.skeleton.channelCount;
    for (const frames of [1, 2, 3]) {
      const short = {
        ...sample.motion,
        frameCount: frames,
        data: sample.motion.data.slice(0, frames * C),
      };
      const a = analyzeMotion(short);
      expect(a.cycles).toEqual([]);
      expect(a.path.controlFrames.length).toBe(Math.min(frames, 4));
      expect(allFinite(a)).toBe(true);
    }
  });
});

describe.skipIf(!existsSync(MOCAP))(
  'analyzeMotion on the shared real clips (../shared/mocap)',
  () => {
    // Counts checked frame by frame on height/speed timelines of heel and toe (see the report).
    const cases: [name: string, left: number, right: number, cycles: number][] = [
      ['cmu_16_11', 4, 4, 3],
      ['cmu_131_01', 5, 6, 3],
      ['bandai2_walk_normal_001', 8, 9, 7],
      ['bandai2_walk-turn-left_normal_001', 4, 3, 2],
      ['bandai2_run_normal_001', 4, 3, 2],
      ['mixamo_Walk-In-Circle', 10, 11, 9],
    ];
    for (const [name, left, right, cycles] of cases) {
      it(`${name}: ${left} left and ${right} right contacts, ${cycles} cycles`, () => {
        const a = analyzeMotion(load(name));
        expect(a.contacts?.left.intervals.length).toBe(left);
        expect(a.contacts?.right.intervals.length).toBe(right);
        expect(a.cycles.length).toBe(cycles);
        expect(a.cycles.every((c) => c.general)).toBe(true);
        expect(a.lambda).not.toBeNull();
        expect(allFinite(a)).toBe(true);
        expect(a.warnings).toEqual([]);
      });
    }

    it('bandai2_run: flight phases, no double support', () => {
      const a = analyzeMotion(load('bandai2_run_normal_001'));
      const L = a.contacts?.left.intervals ?? [];
      const R = a.contacts?.right.intervals ?? [];
      expect(overlap(L, R)).toBe(0);
      let flight = 0;
      for (let f = 0; f < a.motion.frameCount; f++) {
        const on = (iv: readonly Interval[]) => iv.some(([s, e]) => f >= s && f < e);
        if (!on(L) && !on(R)) flight++;
      }
      expect(flight).toBeGreaterThan(10);
      expect((a.lambda ?? 0) * a.cmPerUnit).toBeGreaterThan(250); // a running stride
    });

    it('mixamo_Walk-In-Circle: the heading turns a full circle', () => {
      const a = analyzeMotion(load('mixamo_Walk-In-Circle'));
      const h = a.path.heading;
      let turn = 0;
      for (let f = 1; f < h.length; f++) {
        let d = h[f] - h[f - 1];
        if (d > Math.PI) d -= 2 * Math.PI;
        if (d < -Math.PI) d += 2 * Math.PI;
        turn += d;
      }
      expect(Math.abs((turn * 180) / Math.PI)).toBeGreaterThan(300);
    });

    it('mixamo_walking_inplace: λ ≈ 0 is a clear "no travel" message, not a division by zero', () => {
      const a = analyzeMotion(load('mixamo_walking_inplace'));
      expect(a.lambda).toBeNull();
      expect(a.warnings.join('\n')).toMatch(/no travel: .*path cannot be edited/);
      expect(a.contacts?.left.intervals.length).toBeGreaterThan(0); // planted on the treadmill
      expect(allFinite(a)).toBe(true);
    });

    it('cmu_141_16 (waving) and the elephant: no cycles, no error', () => {
      const wave = analyzeMotion(load('cmu_141_16'));
      expect(wave.cycles).toEqual([]);
      expect(wave.events).toEqual([]);
      expect(allFinite(wave)).toBe(true);
      const elephant = analyzeMotion(load('truebones_elephant_idle1'));
      expect(elephant.feet).toBeNull();
      expect(elephant.contacts).toBeNull();
      expect(elephant.cycles).toEqual([]);
      expect(elephant.warnings.some((w) => /no feet/.test(w))).toBe(true);
      expect(allFinite(elephant)).toBe(true);
    });

    it('cmu_01_01: the frame-0 T-pose is not motion', () => {
      const a = analyzeMotion(load('cmu_01_01'));
      expect(a.firstFrame).toBe(1);
      expect(a.contacts?.left.intervals[0][0]).toBe(1);
      expect(a.events.every((e) => e.frame > 1)).toBe(true);
      expect(a.path.points[0]).toBe(a.path.points[2]);
    });
  },
);
