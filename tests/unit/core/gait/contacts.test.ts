import { describe, expect, it } from 'vitest';
import {
  detectContacts,
  dropShort,
  fillGaps,
  inIntervals,
  unionIntervals,
} from '../../../../src/core/gait/contacts';
import { DEFAULT_ANALYSIS_PARAMS, type Interval } from '../../../../src/core/gait/types';
import { syntheticGait, type SyntheticGait } from './synthetic';

const params = DEFAULT_ANALYSIS_PARAMS;

function detect(g: SyntheticGait, firstFrame = 0) {
  return detectContacts(g.footPositions, g.frameCount, g.frameTime, g.legLength, params, {
    firstFrame,
  });
}

/** Largest boundary error (frames) between detected and true intervals, matched in order. */
function boundaryError(found: readonly Interval[], truth: readonly Interval[], F: number): number {
  expect(found.length).toBe(truth.length);
  let worst = 0;
  truth.forEach(([s, e], i) => {
    const [fs, fe] = found[i];
    worst = Math.max(worst, s === 0 ? 0 : Math.abs(fs - s), e === F ? 0 : Math.abs(fe - e));
  });
  return worst;
}

describe('detectContacts on a synthetic walk (known contacts)', () => {
  const walk = syntheticGait();

  it('finds every contact of both feet within ±1 frame', () => {
    const c = detect(walk);
    expect(boundaryError(c.left.intervals, walk.left, walk.frameCount)).toBeLessThanOrEqual(1);
    expect(boundaryError(c.right.intervals, walk.right, walk.frameCount)).toBeLessThanOrEqual(1);
  });

  it('estimates the floor from the clip, not y = 0', () => {
    const raised = syntheticGait({ groundY: 137 });
    const c = detect(raised);
    expect(c.groundY).toBeGreaterThan(137);
    expect(c.groundY).toBeLessThan(137 + 0.05 * raised.legLength);
    expect(c.left.intervals).toEqual(detect(walk).left.intervals);
  });

  it('scales its thresholds with the leg length (units do not matter)', () => {
    const metres = syntheticGait({ scale: 0.01 });
    const inches = syntheticGait({ scale: 1 / 2.54 });
    const ref = detect(walk);
    expect(detect(metres).left.intervals).toEqual(ref.left.intervals);
    expect(detect(inches).right.intervals).toEqual(ref.right.intervals);
  });

  it('does not chatter on marker jitter (hysteresis, gap filling)', () => {
    const noisy = syntheticGait({ noise: 0.004 * 90 });
    const c = detect(noisy);
    expect(boundaryError(c.left.intervals, noisy.left, noisy.frameCount)).toBeLessThanOrEqual(2);
    expect(boundaryError(c.right.intervals, noisy.right, noisy.frameCount)).toBeLessThanOrEqual(2);
  });

  it('keeps heel and toe separately and unites them per foot', () => {
    const c = detect(walk);
    expect(c.left.heel.length).toBeGreaterThan(0);
    expect(c.left.toe.length).toBeGreaterThan(0);
    for (const [s, e] of [...c.left.heel, ...c.left.toe]) {
      for (let f = s; f < e; f++) expect(inIntervals(c.left.intervals, f)).toBe(true);
    }
  });

  it('finds the flight phases of a run (no double support)', () => {
    const run = syntheticGait({ duty: 0.35, period: 0.7, stride: 2.4 * 90 });
    const c = detect(run);
    expect(boundaryError(c.left.intervals, run.left, run.frameCount)).toBeLessThanOrEqual(1);
    expect(boundaryError(c.right.intervals, run.right, run.frameCount)).toBeLessThanOrEqual(1);
    let flight = 0;
    for (let f = 0; f < run.frameCount; f++) {
      if (!inIntervals(c.left.intervals, f) && !inIntervals(c.right.intervals, f)) flight++;
    }
    expect(flight).toBeGreaterThan(0);
  });

  it('keeps a still foot held up off the ground out of contact', () => {
    const g = syntheticGait();
    const held = g.footPositions.slice();
    for (let f = 0; f < g.frameCount; f++) {
      held[(f * 4 + 2) * 3 + 1] += 0.3 * g.legLength; // right ankle
      held[(f * 4 + 3) * 3 + 1] += 0.3 * g.legLength; // right toe
    }
    const c = detectContacts(held, g.frameCount, g.frameTime, g.legLength, params);
    expect(c.right.intervals).toEqual([]);
    expect(c.left.intervals.length).toBe(g.left.length);
  });

  it('ignores frames before firstFrame (a T-pose frame 0)', () => {
    const g = syntheticGait();
    const tpose = g.footPositions.slice();
    for (let k = 0; k < 4; k++) tpose[k * 3 + 1] = -500; // a wild frame 0 below the floor
    const c = detectContacts(tpose, g.frameCount, g.frameTime, g.legLength, params, {
      firstFrame: 1,
    });
    expect(c.groundY).toBeGreaterThan(-1);
    expect(c.left.intervals[0][0]).toBe(1);
  });

  it('leaves its input unchanged and survives degenerate clips', () => {
    const before = walk.footPositions.slice();
    detect(walk);
    expect(walk.footPositions).toEqual(before);
    const one = detectContacts(walk.footPositions.slice(0, 12), 1, 1 / 60, 90, params);
    expect(one.left.intervals).toEqual([]);
    const noLeg = detectContacts(walk.footPositions, walk.frameCount, 1 / 60, 0, params);
    expect(noLeg.right.intervals).toEqual([]);
    expect(Number.isFinite(noLeg.groundY)).toBe(true);
  });
});

describe('interval helpers', () => {
  it('fills short gaps, drops short runs and unites lists', () => {
    expect(
      fillGaps(
        [
          [0, 5],
          [6, 9],
          [20, 30],
        ],
        2,
      ),
    ).toEqual([
      [0, 9],
      [20, 30],
    ]);
    expect(
      dropShort(
        [
          [0, 2],
          [5, 9],
        ],
        3,
      ),
    ).toEqual([[5, 9]]);
    expect(
      unionIntervals(
        [
          [0, 4],
          [10, 12],
        ],
        [
          [3, 6],
          [12, 15],
        ],
      ),
    ).toEqual([
      [0, 6],
      [10, 15],
    ]);
    expect(inIntervals([[2, 4]], 4)).toBe(false);
    expect(inIntervals([[2, 4]], 2)).toBe(true);
  });
});

describe('detectContacts on a treadmill (walking in place)', () => {
  it('measures stillness against the sliding floor, so planted feet are found', () => {
    const g = syntheticGait({ strides: 3 });
    const inPlace = g.footPositions.slice();
    for (let f = 0; f < g.frameCount; f++) {
      for (let k = 0; k < 4; k++) {
        inPlace[(f * 4 + k) * 3] -= g.rootXZ[f * 2];
        inPlace[(f * 4 + k) * 3 + 2] -= g.rootXZ[f * 2 + 1];
      }
    }
    const c = detectContacts(inPlace, g.frameCount, g.frameTime, g.legLength, params);
    expect(c.floorVelocity?.[1]).toBeLessThan(-g.legLength);
    expect(boundaryError(c.left.intervals, g.left, g.frameCount)).toBeLessThanOrEqual(1);
    expect(boundaryError(c.right.intervals, g.right, g.frameCount)).toBeLessThanOrEqual(1);
    expect(detect(g).floorVelocity).toEqual([0, 0]);
  });
});
