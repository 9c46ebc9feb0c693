/**
 * Seam blending (design §2.5): across every deleted or inserted splice the joint rotations are
 * blended over `half` frames on each side with quaternion slerp (never Euler lerp).
 *
 * At a seam the output shows source x, then source y. The frames after the seam are turned by
 * a decaying share of δ_post = q(x+1)·q(y)⁻¹ (what the pre-seam clip would have shown next),
 * the frames before by a share of δ_pre = q(y−1)·q(x)⁻¹, each share starting at ½ next to the
 * seam and easing to 0: the two sides meet half-way and the jump is spread over 2·half frames.
 */
import { identity, multiply, conjugate, slerp } from '../math/quat';

const _delta = new Float64Array(4);
const _part = new Float64Array(4);
const _id = identity(new Float64Array(4), 0);

function smoothstep(t: number): number {
  return t <= 0 ? 0 : t >= 1 ? 1 : t * t * (3 - 2 * t);
}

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
      const d = Math.abs(
        lrot[i0] * lrot[i1] +
          lrot[i0 + 1] * lrot[i1 + 1] +
          lrot[i0 + 2] * lrot[i1 + 2] +
          lrot[i0 + 3] * lrot[i1 + 3],
      );
      if (d >= cosHalf) continue;
      const angle = 2 * Math.acos(Math.min(1, d));
      slerp(lrot, i1, lrot, i0, lrot, i1, cap / angle);
      touched[o] = 1;
      clamped++;
    }
  }
  return clamped;
}
