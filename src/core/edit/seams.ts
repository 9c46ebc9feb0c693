/**
 * Seam blending (design §2.5): across every deleted or inserted splice the joint rotations are
 * blended over `half` frames on each side with quaternion slerp (never Euler lerp).
 *
 * At a seam the output shows source x, then source y. The frames after the seam are turned by
 * a decaying share of δ_post = q(x+1)·q(y)⁻¹ (what the pre-seam clip would have shown next),
 * the frames before by a share of δ_pre = q(y−1)·q(x)⁻¹, each share starting at ½ next to the
 * seam and easing to 0: the two sides meet half-way and the jump is spread over 2·half frames.
 */
import { identity, multiply, conjugate, dot, slerp } from '../math/quat';
import { smoothstep } from '../math/smoothstep';

const _delta = new Float64Array(4);
const _part = new Float64Array(4);
const _id = identity(new Float64Array(4), 0);

/** Share of the seam offset at distance d (0 = next to the seam) of a half-width `half`. */
export function seamWeight(d: number, half: number): number {
  return 0.5 * (1 - smoothstep((d + 0.5) / half));
}

/**
 * out[o] = slerp(I, a·b⁻¹, weight) · out[o] for one quaternion slot (rot arrays packed ×4).
 * a, b are read from `src` at offsets ao, bo.
 */
export function applyOffset(
  out: Float64Array,
  o: number,
  src: Float64Array,
  ao: number,
  bo: number,
  weight: number,
): void {
  conjugate(_delta, 0, src, bo);
  multiply(_delta, 0, src, ao, _delta, 0);
  slerp(_part, 0, _id, 0, _delta, 0, weight);
  multiply(out, o, _part, 0, out, o);
}

/**
 * Blends the local rotations of `joints` around one seam in the output rotations `lrot`
 * (F'×J×4) from the source rotations `srcRot` (F×J×4). seamOut: first output frame after the
 * seam; x, y: the source frames either side; Fsrc: source frame count.
 */
export function blendSeamJoints(
  lrot: Float64Array,
  outFrames: number,
  srcRot: Float64Array,
  Fsrc: number,
  J: number,
  joints: Int32Array,
  seamOut: number,
  x: number,
  y: number,
  half: number,
): void {
  const x1 = Math.min(Fsrc - 1, x + 1),
    y0 = Math.max(0, y - 1);
  for (let d = 0; d < half; d++) {
    const wgt = seamWeight(d, half);
    const after = seamOut + d;
    const before = seamOut - 1 - d;
    for (let n = 0; n < joints.length; n++) {
      const j = joints[n];
      if (after < outFrames)
        applyOffset(lrot, (after * J + j) * 4, srcRot, (x1 * J + j) * 4, (y * J + j) * 4, wgt);
      if (before >= 0)
        applyOffset(lrot, (before * J + j) * 4, srcRot, (y0 * J + j) * 4, (x * J + j) * 4, wgt);
    }
  }
}

/**
 * Rate limit (issue 4 seams target): walking forward through the output, wherever a listed
 * joint turns by more than `cap` radians between frames o−1 and o, its rotation at o is slerped
 * back towards o−1 so the step is exactly `cap`. Only frames with `active[o]` (frames already
 * rewritten: IK, seam blend) are touched; returns the number of (frame, joint) steps clamped
 * and sets `touched[o]` for each clamped frame.
 */
export function limitRotationRate(
  lrot: Float64Array,
  outFrames: number,
  J: number,
  joints: Int32Array,
  cap: number,
  active: Uint8Array,
  touched: Uint8Array,
): number {
  if (!(cap > 0)) return 0;
  const cosHalf = Math.cos(cap / 2);
  let clamped = 0;
  for (let o = 1; o < outFrames; o++) {
    if (active[o] !== 1) continue;
    for (let n = 0; n < joints.length; n++) {
      const i0 = ((o - 1) * J + joints[n]) * 4,
        i1 = (o * J + joints[n]) * 4;
      const d = Math.abs(dot(lrot, i0, lrot, i1));
      if (d >= cosHalf) continue;
      const angle = 2 * Math.acos(Math.min(1, d));
      slerp(lrot, i1, lrot, i0, lrot, i1, cap / angle);
      touched[o] = 1;
      clamped++;
    }
  }
  return clamped;
}

/**
 * Root pops: where the ground velocity of `xyz` (F×3, i = f*3; x and z are read and written,
 * y is left alone) steps by more than `limit` between two frames — a seam joining two sways,
 * a kink of the carried path at a handle, the edge of a stretch the strides were evened out
 * on — all but half the limit of the step is spread over the 2·halfWidth frames around it as
 * a smoothstep change of velocity. The correction is antisymmetric about the step, so the
 * path is back on its own positions after the window (no drift), and unlike a smooth curve
 * laid over the window it keeps most of the sway there (only the curvature of the frames
 * smoothed goes). Where the window runs past the clip's first or last frame it is cut there
 * and the correction is anchored on its other side instead, so the clip's end frames move
 * rather than anything after the window (a window that fits on neither side shrinks). A
 * spread step leaves smaller ones at the next frames, which the scan meets in turn;
 * `sweeps` passes over the path. Frames moved get changed[f] = 1. Returns the number of
 * steps smoothed.
 */
export function smoothVelocitySteps(
  xyz: Float64Array,
  F: number,
  limit: number,
  halfWidth: number,
  sweeps: number,
  changed: Uint8Array | null,
): number {
  if (!(limit > 0) || F < 5) return 0;
  const limit2 = limit * limit;
  let steps = 0;
  for (let sweep = 0; sweep < sweeps; sweep++) {
    let found = 0;
    for (let o = 1; o + 1 < F; o++) {
      const ax = xyz[o * 3 + 3] - 2 * xyz[o * 3] + xyz[o * 3 - 3],
        az = xyz[o * 3 + 5] - 2 * xyz[o * 3 + 2] + xyz[o * 3 - 1];
      const m2 = ax * ax + az * az;
      if (m2 <= limit2) continue;
      // Velocities j (frame j → j+1) in [o − H, o + H) change; cut at the clip's ends.
      const fitsBefore = o >= halfWidth,
        fitsAfter = o + halfWidth <= F - 1;
      const H = fitsBefore || fitsAfter ? halfWidth : Math.min(o, F - 1 - o);
      if (H < 1) continue;
      const from = Math.max(0, o - H),
        to = Math.min(F - 1, o + H);
      const share = 1 - (0.5 * limit) / Math.sqrt(m2);
      const ex = ax * share,
        ez = az * share;
      // Velocity j gets e·(smoothstep − [j ≥ o]); positions integrate it from the side that
      // fits (the window's sum is 0 when both do: no drift).
      const dv = (j: number) => smoothstep((j - (o - H) + 0.5) / (2 * H)) - (j >= o ? 1 : 0);
      let dx = 0,
        dz = 0;
      if (fitsBefore || !fitsAfter) {
        for (let j = from; j < to; j++) {
          const v = dv(j);
          dx += ex * v;
          dz += ez * v;
          xyz[(j + 1) * 3] += dx;
          xyz[(j + 1) * 3 + 2] += dz;
          if (changed !== null) changed[j + 1] = 1;
        }
      } else {
        for (let j = to - 1; j >= from; j--) {
          const v = dv(j);
          dx += ex * v;
          dz += ez * v;
          xyz[j * 3] -= dx;
          xyz[j * 3 + 2] -= dz;
          if (changed !== null) changed[j] = 1;
        }
      }
      found++;
    }
    steps += found;
    if (found === 0) break;
  }
  return steps;
}
