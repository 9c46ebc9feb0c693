import { describe, expect, it } from 'vitest';
import {
  loweringLeftShort,
  requiredDrop,
  rootLoweringForReach,
  rootShiftForReach,
} from '../../../../src/core/ik/rootLowering';

/** F frames, both hips at (±1, 10, 0), both targets under them at y = 1 (distance 9). */
function scene(F: number): { hips: Float64Array; targets: Float64Array } {
  const hips = new Float64Array(F * 6); // F×2×3, i = (f*2 + s)*3
  const targets = new Float64Array(F * 6);
  for (let f = 0; f < F; f++) {
    for (let s = 0; s < 2; s++) {
      const i = (f * 2 + s) * 3;
      hips[i] = s === 0 ? 1 : -1;
      hips[i + 1] = 10;
      targets[i] = hips[i];
      targets[i + 1] = 1;
      targets[i + 2] = f * 0.1;
      hips[i + 2] = f * 0.1;
    }
  }
  return { hips, targets };
}

function reachableAfter(
  out: Float64Array,
  hips: Float64Array,
  targets: Float64Array,
  reach: number[],
  f: number,
  s: number,
): number {
  const i = (f * 2 + s) * 3;
  return (
    Math.hypot(
      targets[i] - hips[i],
      targets[i + 1] - (hips[i + 1] - out[f]),
      targets[i + 2] - hips[i + 2],
    ) - reach[s]
  );
}

describe('requiredDrop', () => {
  it('is the 3-4-5 triangle drop for a target 3 away horizontally, reach 5', () => {
    expect(requiredDrop(0, 10, 0, 3, 0, 0, 5)).toBeCloseTo(6, 12);
  });
  it('is 0 when the target is already reachable, and never raises', () => {
    expect(requiredDrop(0, 10, 0, 0, 6, 0, 5)).toBe(0);
    expect(requiredDrop(0, 10, 0, 0, 20, 0, 5)).toBe(0);
  });
  it('brings the hip to the target height when the horizontal distance alone is too far', () => {
    expect(requiredDrop(0, 10, 0, 7, 2, 0, 5)).toBe(8);
  });
});

describe('rootLoweringForReach', () => {
  it('is zero everywhere when every target is reachable', () => {
    const { hips, targets } = scene(30);
    const out = rootLoweringForReach(new Float64Array(30), hips, targets, [9.5, 9.5]);
    expect(out.every((v) => v === 0)).toBe(true);
  });

  it('lowers just enough at the frame that needs it, and ramps smoothly around it', () => {
    const F = 60;
    const { hips, targets } = scene(F);
    // Frame 30, left target drops 0.5 lower: needs 0.5 of lowering with reach 9.
    targets[30 * 2 * 3 + 1] = 0.5;
    const reach = [9, 9];
    const out = rootLoweringForReach(new Float64Array(F), hips, targets, reach, {
      smoothFrames: 4,
    });
    expect(out[30]).toBeCloseTo(0.5, 12);
    for (let f = 0; f < F; f++) {
      for (let s = 0; s < 2; s++)
        expect(reachableAfter(out, hips, targets, reach, f, s)).toBeLessThan(1e-12);
      expect(out[f]).toBeGreaterThanOrEqual(0);
      expect(out[f]).toBeLessThanOrEqual(0.5 + 1e-15);
    }
    // No pop: the largest per-frame step is a fraction of the drop (ramps over 2w frames).
    let step = 0;
    for (let f = 1; f < F; f++) step = Math.max(step, Math.abs(out[f] - out[f - 1]));
    expect(step).toBeLessThan(0.5 / 4);
    expect(step).toBeGreaterThan(0);
    // Local: frames far from 30 are untouched.
    expect(out[10]).toBe(0);
    expect(out[50]).toBe(0);
  });

  it('keeps both legs reachable over a run of frames with varying needs', () => {
    const F = 80;
    const { hips, targets } = scene(F);
    for (let f = 20; f < 50; f++) {
      targets[(f * 2 + 1) * 3] = -1 + 3 * Math.sin((f - 20) / 9); // right target wanders sideways
      targets[f * 2 * 3 + 2] += 0.2 * (f - 20); // left target runs ahead
    }
    const reach = [9.2, 9.1];
    const out = rootLoweringForReach(new Float64Array(F), hips, targets, reach, { maxDrop: 100 });
    let maxOut = 0;
    for (let f = 0; f < F; f++) {
      for (let s = 0; s < 2; s++)
        expect(reachableAfter(out, hips, targets, reach, f, s)).toBeLessThan(1e-9);
      maxOut = Math.max(maxOut, out[f]);
    }
    expect(maxOut).toBeGreaterThan(0.1);
  });

  it('ignores inactive legs and caps the drop at maxDrop', () => {
    const F = 20;
    const { hips, targets } = scene(F);
    targets[(10 * 2 + 1) * 3 + 1] = -3; // right leg needs 4
    const active = new Float64Array(F * 2).fill(1);
    active[10 * 2 + 1] = 0;
    const off = rootLoweringForReach(new Float64Array(F), hips, targets, [9, 9], { active });
    expect(off.every((v) => v === 0)).toBe(true);
    const capped = rootLoweringForReach(new Float64Array(F), hips, targets, [9, 9], { maxDrop: 1 });
    expect(capped[10]).toBeCloseTo(1, 12);
    expect(Math.max(...capped)).toBeLessThanOrEqual(1);
    const dflt = rootLoweringForReach(new Float64Array(F), hips, targets, [9, 9]);
    expect(dflt[10]).toBeCloseTo(0.15 * 9, 12);
  });

  it('never returns NaN and does not touch its inputs', () => {
    const F = 12;
    const { hips, targets } = scene(F);
    targets[5 * 6 + 1] = Number.NaN;
    const h0 = hips.slice(),
      t0 = targets.slice();
    const out = rootLoweringForReach(new Float64Array(F), hips, targets, [9, 9], {
      smoothFrames: 0,
    });
    expect(out.every(Number.isFinite)).toBe(true);
    expect(hips).toEqual(h0);
    expect(Array.from(targets).map(String)).toEqual(Array.from(t0).map(String));
  });
});

describe('rootShiftForReach', () => {
  it('is needed only where the lowering left a target short (loweringLeftShort)', () => {
    const { hips, targets } = scene(10); // 9 below the hips
    const drop = new Float64Array(10);
    rootLoweringForReach(drop, hips, targets, [8.5, 8.5]); // a drop of 0.5 reaches
    expect(loweringLeftShort()).toBe(false);
    rootLoweringForReach(drop, hips, targets, [8.5, 8.5], { maxDrop: 0.2 }); // capped
    expect(loweringLeftShort()).toBe(true);
    targets[(3 * 2 + 1) * 3] += 20; // horizontally beyond the reach: lowering cannot help
    rootLoweringForReach(drop, hips, targets, [9.5, 9.5]);
    expect(loweringLeftShort()).toBe(true);
  });

  /** Distance from frame f's leg-s hip, lowered by drop and moved by shift, to its target. */
  const distance = (
    hips: Float64Array,
    targets: Float64Array,
    drop: Float64Array,
    shift: Float64Array,
    f: number,
    s: number,
  ) => {
    const i = (f * 2 + s) * 3;
    return Math.hypot(
      targets[i] - hips[i] - shift[f * 2],
      targets[i + 1] - hips[i + 1] + drop[f],
      targets[i + 2] - hips[i + 2] - shift[f * 2 + 1],
    );
  };

  it('moves the hip towards a target the lowering cannot bring within reach, just enough', () => {
    // Hip at (0, 10, 0), target at (12, 0, 0), reach 11: with the hip 10 above the target,
    // the horizontal reach is √(121 − 100); the hip moves 12 − √21 along +x.
    const hips = Float64Array.of(0, 10, 0, 0, 10, 0);
    const targets = Float64Array.of(12, 0, 0, 0, 1, 0); // the right leg reaches already
    const drop = new Float64Array(1);
    const shift = new Float64Array(2);
    expect(rootShiftForReach(shift, hips, targets, [11, 11], drop, { smoothFrames: 0 })).toBe(true);
    expect(shift[0]).toBeCloseTo(12 - Math.sqrt(21), 12);
    expect(shift[1]).toBe(0);
    expect(distance(hips, targets, drop, shift, 0, 0)).toBeCloseTo(11, 12);
    // A lowering counts: lowered by 2, the hip is 8 above and needs only 12 − √57.
    drop[0] = 2;
    rootShiftForReach(shift, hips, targets, [11, 11], drop, { smoothFrames: 0 });
    expect(shift[0]).toBeCloseTo(12 - Math.sqrt(57), 12);
  });

  it('is false and all zeros when every target is within reach, or its leg inactive', () => {
    const { hips, targets } = scene(20); // targets 9 below their hips
    const drop = new Float64Array(20);
    const shift = new Float64Array(40).fill(7);
    expect(rootShiftForReach(shift, hips, targets, [9.5, 9.5], drop)).toBe(false);
    expect(shift.every((v) => v === 0)).toBe(true);
    targets[(5 * 2 + 0) * 3] += 30; // far out, but the leg is inactive there
    const active = new Uint8Array(40).fill(1);
    active[5 * 2] = 0;
    expect(rootShiftForReach(shift, hips, targets, [9.5, 9.5], drop, { active })).toBe(false);
  });

  it('closes what the smoothing leaves short where the move turns inside its window', () => {
    // The left target 1 beyond the horizontal reach, its direction turning 25° a frame over
    // frames 15–25: the box averages of a turning move fall short (1e-2 of the reach, once).
    const F = 40,
      w = 3,
      reach = 9.5;
    const { hips, targets } = scene(F);
    for (let f = 15; f <= 25; f++) {
      const a = ((f - 15) * 25 * Math.PI) / 180;
      const i = f * 2 * 3;
      targets[i] = hips[i] + (Math.sqrt(reach ** 2 - 81) + 1) * Math.cos(a);
      targets[i + 2] = hips[i + 2] + (Math.sqrt(reach ** 2 - 81) + 1) * Math.sin(a);
    }
    const drop = new Float64Array(F);
    const shift = new Float64Array(F * 2);
    expect(rootShiftForReach(shift, hips, targets, [reach, reach], drop, { smoothFrames: w })).toBe(
      true,
    );
    for (let f = 0; f < F; f++) {
      for (let s = 0; s < 2; s++) {
        expect(distance(hips, targets, drop, shift, f, s)).toBeLessThanOrEqual(reach * (1 + 1e-9));
      }
    }
  });

  it('counts a leg outside the need where the root is lowered (the IK moves both legs there)', () => {
    // The left leg is not in the need, but the root is lowered at the frame, so both legs
    // are solved with it: its target 12 away horizontally must come within reach too.
    const hips = Float64Array.of(0, 10, 0, 0, 10, 0);
    const targets = Float64Array.of(12, 0, 0, 0, 1, 0);
    const drop = Float64Array.of(2);
    const shift = new Float64Array(2);
    const active = Uint8Array.of(0, 1);
    const options = { smoothFrames: 0, active };
    expect(rootShiftForReach(shift, hips, targets, [11, 11], drop, options)).toBe(true);
    expect(shift[0]).toBeCloseTo(12 - Math.sqrt(57), 12);
    drop[0] = 0; // not lowered: the leg outside the need is left as it is
    expect(rootShiftForReach(shift, hips, targets, [11, 11], drop, options)).toBe(false);
  });

  it('moves for a miss just past the reach, as small as the IK counts (1e-7 of the reach)', () => {
    const reach = 11;
    const hips = Float64Array.of(0, 10, 0, 0, 10, 0);
    const h = Math.sqrt(21) * (1 + 1e-7); // just beyond the horizontal reach √(11² − 10²)
    const targets = Float64Array.of(h, 0, 0, 0, 1, 0);
    const drop = new Float64Array(1);
    const shift = new Float64Array(2);
    const options = { smoothFrames: 0 };
    expect(rootShiftForReach(shift, hips, targets, [reach, reach], drop, options)).toBe(true);
    expect(distance(hips, targets, drop, shift, 0, 0)).toBeLessThanOrEqual(reach * (1 + 1e-9));
  });

  it('moves at most 0.75 of the reach: a target far beyond it is missed, not chased', () => {
    // Hip 10 above a target 50 away, reach 11: reaching would take a 45.4 move.
    const hips = Float64Array.of(0, 10, 0, 0, 10, 0);
    const targets = Float64Array.of(50, 0, 0, 0, 1, 0);
    const drop = new Float64Array(1);
    const shift = new Float64Array(2);
    expect(rootShiftForReach(shift, hips, targets, [11, 11], drop, { smoothFrames: 0 })).toBe(true);
    expect(shift[0]).toBeCloseTo(0.75 * 11, 12);
    expect(shift[1]).toBe(0);
  });

  it('does not run away where the two legs pull apart (a root that teleports)', () => {
    // From frame 20 on the hips are 40 away from both planted targets, the left target ahead
    // and the right behind: no move reaches both, and every pass chases one away from the other.
    const F = 40,
      reach = 9.5;
    const { hips, targets } = scene(F);
    for (let f = 20; f < F; f++) {
      for (let s = 0; s < 2; s++) {
        const i = (f * 2 + s) * 3;
        hips[i + 2] += 40;
        targets[i + 2] = s === 0 ? hips[i + 2] + 20 : hips[i + 2] - 60;
      }
    }
    const drop = new Float64Array(F);
    const shift = new Float64Array(F * 2);
    rootShiftForReach(shift, hips, targets, [reach, reach], drop, { smoothFrames: 3 });
    for (let f = 0; f < F; f++) {
      expect(Math.hypot(shift[f * 2], shift[f * 2 + 1])).toBeLessThanOrEqual(0.75 * reach + 1e-9);
    }
  });

  it('smooths the shift over time and still reaches at the frame that needs it', () => {
    const F = 60,
      at = 30,
      w = 4;
    const { hips, targets } = scene(F);
    targets[(at * 2 + 0) * 3 + 2] += 6; // the left target 6 ahead at one frame: out of reach
    const drop = new Float64Array(F);
    const shift = new Float64Array(F * 2);
    expect(rootShiftForReach(shift, hips, targets, [9.5, 9.5], drop, { smoothFrames: w })).toBe(
      true,
    );
    expect(distance(hips, targets, drop, shift, at, 0)).toBeLessThanOrEqual(9.5 + 1e-9);
    // 9 above the target, reach 9.5: the hip must come within √(9.5² − 81) of it horizontally.
    const need = 6 - Math.sqrt(9.5 ** 2 - 81);
    expect(shift[at * 2 + 1]).toBeCloseTo(need, 9);
    // Zero outside ±4w, no frame-to-frame step larger than the need / (w + 1), nothing in x.
    for (let f = 0; f < F; f++) {
      expect(shift[f * 2]).toBe(0);
      if (Math.abs(f - at) > 4 * w) expect(shift[f * 2 + 1]).toBe(0);
      if (f > 0) expect(Math.abs(shift[f * 2 + 1] - shift[f * 2 - 1])).toBeLessThan(need / (w + 1));
    }
  });
});
