import { describe, expect, it } from 'vitest';
import {
  blendSeamJoints,
  limitRotationRate,
  seamWeight,
  smoothVelocitySteps,
} from '../../../../src/core/edit/seams';
import { angleBetween, fromAxisAngle } from '../../../../src/core/math/quat';

describe('seam blend (design §2.5)', () => {
  it('weights start near ½ at the seam and ease to 0', () => {
    const half = 5;
    expect(seamWeight(0, half)).toBeGreaterThan(0.45);
    expect(seamWeight(0, half)).toBeLessThan(0.5);
    for (let d = 1; d < half; d++)
      expect(seamWeight(d, half)).toBeLessThan(seamWeight(d - 1, half));
    expect(seamWeight(half, half)).toBe(0);
  });

  it('spreads a rotation jump so no frame steps more than the clip does elsewhere (slerp)', () => {
    // One joint turning 1° per frame about X; the output jumps from source frame 9 to 30
    // (a deleted run [10, 30)), so its rotation steps by 21° at the seam.
    const Fsrc = 60;
    const src = new Float64Array(Fsrc * 4);
    for (let f = 0; f < Fsrc; f++) fromAxisAngle(src, f * 4, 1, 0, 0, (f * Math.PI) / 180);
    const frames = [
      ...Array.from({ length: 10 }, (_, i) => i),
      ...Array.from({ length: 30 }, (_, i) => 30 + i),
    ];
    const out = new Float64Array(frames.length * 4);
    frames.forEach((f, o) => out.set(src.subarray(f * 4, f * 4 + 4), o * 4));
    const stepBefore = angleBetween(out, 9 * 4, out, 10 * 4);
    expect(stepBefore * (180 / Math.PI)).toBeCloseTo(21, 6);
    blendSeamJoints(out, frames.length, src, Fsrc, 1, Int32Array.of(0), 10, 9, 30, 8);
    let worst = 0;
    for (let o = 1; o < frames.length; o++)
      worst = Math.max(worst, angleBetween(out, (o - 1) * 4, out, o * 4));
    expect(worst * (180 / Math.PI)).toBeLessThan(5); // spread over 16 frames instead of 21° in one
    // untouched far from the seam
    expect(Array.from(out.subarray(0, 4))).toEqual(Array.from(src.subarray(0, 4)));
    expect(Array.from(out.subarray(39 * 4, 40 * 4))).toEqual(
      Array.from(src.subarray(59 * 4, 60 * 4)),
    );
  });
});

describe('rotation rate limit (issue 4 seams target)', () => {
  it('clamps only active frames whose step exceeds the cap, to exactly the cap', () => {
    // Two joints; joint 0 turns 1° per frame about X except a 10° jump at frame 5, joint 1
    // jumps 10° at frame 7 where the frame is not active.
    const F = 12,
      J = 2;
    const rot = new Float64Array(F * J * 4);
    for (let f = 0; f < F; f++) {
      const a0 = f + (f >= 5 ? 9 : 0);
      const a1 = f >= 7 ? 10 : 0;
      fromAxisAngle(rot, f * J * 4, 1, 0, 0, (a0 * Math.PI) / 180);
      fromAxisAngle(rot, (f * J + 1) * 4, 0, 1, 0, (a1 * Math.PI) / 180);
    }
    const active = new Uint8Array(F).fill(1);
    active[7] = 0;
    const touched = new Uint8Array(F);
    const cap = (3 * Math.PI) / 180;
    const n = limitRotationRate(rot, F, J, Int32Array.of(0, 1), cap, active, touched);
    const step = (f: number, j: number) =>
      (angleBetween(rot, ((f - 1) * J + j) * 4, rot, (f * J + j) * 4) * 180) / Math.PI;
    // joint 0: the 10° jump is spread 3° per frame until it catches up with the source
    expect(step(5, 0)).toBeCloseTo(3, 9);
    for (let f = 1; f < F; f++) if (f !== 7) expect(step(f, 0)).toBeLessThanOrEqual(3 + 1e-9);
    // the inactive frame 7 keeps its own pose, so it takes up the lag there
    expect(step(7, 0)).toBeGreaterThan(3);
    expect(touched[5]).toBe(1);
    expect(touched[1]).toBe(0);
    // joint 1 at the inactive frame 7 is left alone
    expect(step(7, 1)).toBeCloseTo(10, 9);
    expect(n).toBe(2); // frames 5 and 6 of joint 0
  });
});

describe('root pops (smoothVelocitySteps)', () => {
  /** A walk along +x at 1 unit a frame with a 0.05-unit sideways sway (period 40), turning by
   *  a velocity step of (−0.4, 0.6) at frame `at` — a pop. F×3, y = 90 + frame. */
  function poppedWalk(F: number, at: number, sway = 0.05): Float64Array {
    const xyz = new Float64Array(F * 3);
    for (let f = 0; f < F; f++) {
      const k = Math.max(0, f - at);
      xyz[f * 3] = f - 0.4 * k;
      xyz[f * 3 + 1] = 90 + f;
      xyz[f * 3 + 2] = sway * Math.sin((2 * Math.PI * f) / 40) + 0.6 * k;
    }
    return xyz;
  }
  const step = (p: Float64Array, f: number) =>
    Math.hypot(
      p[f * 3 + 3] - 2 * p[f * 3] + p[f * 3 - 3],
      p[f * 3 + 5] - 2 * p[f * 3 + 2] + p[f * 3 - 1],
    );

  it('spreads a velocity step over the window: no drift after it, the sway kept, y untouched', () => {
    const F = 120,
      at = 60,
      half = 9;
    const before = poppedWalk(F, at);
    const swayStep = (0.05 * (2 * Math.PI) ** 2) / 1600; // the sway's largest velocity change
    const limit = 4 * swayStep;
    expect(step(before, at)).toBeGreaterThan(100 * limit);
    const after = before.slice();
    const changed = new Uint8Array(F);
    expect(smoothVelocitySteps(after, F, limit, half, 3, changed)).toBeGreaterThan(0);
    // A smoothstep over 2·half frames turns the step e into changes of at most 1.5·e/(2·half)
    // a frame; the later sweeps shave what is left above the limit further.
    let worst = 0;
    for (let f = 1; f + 1 < F; f++) worst = Math.max(worst, step(after, f));
    expect(worst).toBeLessThan((1.5 * step(before, at)) / (2 * half));
    expect(worst).toBeLessThan(step(before, at) / 15);
    let first = -1,
      last = -1;
    for (let f = 0; f < F; f++) {
      expect(after[f * 3 + 1]).toBe(before[f * 3 + 1]);
      if (!changed[f]) {
        expect(after[f * 3]).toBe(before[f * 3]);
        expect(after[f * 3 + 2]).toBe(before[f * 3 + 2]);
      } else {
        if (first < 0) first = f;
        last = f;
      }
    }
    // The corrections begin near the step and sum to 0 across each window: no drift after.
    expect(first).toBeGreaterThan(at - 3 * half);
    expect(first).toBeLessThanOrEqual(at);
    expect(Math.abs(after[last * 3] - before[last * 3])).toBeLessThan(1e-9);
    expect(Math.abs(after[last * 3 + 2] - before[last * 3 + 2])).toBeLessThan(1e-9);
    // Most of the sway rides through: the same walk without it, smoothed alike, differs from
    // it by the sway but for less than half of what replacing the changed frames by a smooth
    // curve would lose (each step smoothed takes the sway's own curvature there with it).
    const plain = poppedWalk(F, at, 0);
    smoothVelocitySteps(plain, F, limit, half, 3, null);
    let miss = 0,
      inside = 0;
    for (let f = 0; f < F; f++) {
      const sway = 0.05 * Math.sin((2 * Math.PI * f) / 40);
      miss += (after[f * 3 + 2] - plain[f * 3 + 2] - sway) ** 2;
      if (changed[f]) inside += sway * sway;
    }
    expect(inside).toBeGreaterThan(0);
    expect(Math.sqrt(miss / inside)).toBeLessThan(0.5);
  });

  it('leaves a path without pops alone', () => {
    const F = 80;
    const smooth = poppedWalk(F, F + 10); // no step inside
    const copy = smooth.slice();
    expect(smoothVelocitySteps(smooth, F, 0.01, 6, 3, null)).toBe(0);
    expect(smooth).toEqual(copy);
  });

  it('a step at the clip’s last or first frames: the window is cut there, the end frames move', () => {
    const F = 80,
      half = 6,
      limit = 0.01;
    const worstStep = (p: Float64Array) => {
      let w = 0;
      for (let f = 1; f + 1 < F; f++) w = Math.max(w, step(p, f));
      return w;
    };
    // On the second-to-last frame: anchored before the window, so only the last frames move
    // (later sweeps may widen it, by one window each).
    const late = poppedWalk(F, F - 2);
    const lateCopy = late.slice();
    const lateChanged = new Uint8Array(F);
    expect(smoothVelocitySteps(late, F, limit, half, 3, lateChanged)).toBeGreaterThan(0);
    expect(worstStep(late)).toBeLessThan(worstStep(lateCopy) / 4);
    for (let f = 0; f < F - 2 - 3 * half; f++) {
      expect(lateChanged[f]).toBe(0);
      expect(late[f * 3]).toBe(lateCopy[f * 3]);
    }
    expect(late[(F - 1) * 3]).not.toBe(lateCopy[(F - 1) * 3]);
    // On the second frame: anchored after the window, so the first frames move; no drift.
    const early = poppedWalk(F, 1);
    const earlyCopy = early.slice();
    const earlyChanged = new Uint8Array(F);
    expect(smoothVelocitySteps(early, F, limit, half, 3, earlyChanged)).toBeGreaterThan(0);
    expect(worstStep(early)).toBeLessThan(worstStep(earlyCopy) / 4);
    for (let f = 1 + 4 * half; f < F; f++) {
      expect(earlyChanged[f]).toBe(0);
      expect(early[f * 3]).toBe(earlyCopy[f * 3]);
      expect(early[f * 3 + 2]).toBe(earlyCopy[f * 3 + 2]);
    }
    expect(early[0]).not.toBe(earlyCopy[0]);
  });
});
