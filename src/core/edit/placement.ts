/**
 * Path-relative root placement (Gleicher 2001; design §2.1–2.2) and the ground-plane rigid
 * transforms it produces.
 *
 * A rigid transform is packed as (angle, tx, tz): p′ = Rot(angle)·p + t in (x, z), where
 * Rot(a)(x, z) = (x cos a + z sin a, −x sin a + z cos a) is the yaw by a about +Y (it turns +Z
 * towards +X, like quat.fromYaw).
 */
import { angleDifference } from '../math/angle';
import type { NumArray } from '../math/quat';

/** Smallest signed difference a − b of two angles, in (−π, π] (math/angle). */
export const angleDiff = angleDifference;

/** out = a ∘ b (apply b, then a). Inputs are read before writing, so out may alias. */
export function composeRigid(
  out: NumArray,
  o: number,
  a: NumArray,
  ao: number,
  b: NumArray,
  bo: number,
): NumArray {
  const aa = a[ao],
    ax = a[ao + 1],
    az = a[ao + 2];
  const ba = b[bo],
    bx = b[bo + 1],
    bz = b[bo + 2];
  const c = Math.cos(aa),
    s = Math.sin(aa);
  out[o] = aa + ba;
  out[o + 1] = c * bx + s * bz + ax;
  out[o + 2] = -s * bx + c * bz + az;
  return out;
}

/** out = a⁻¹: angle −a, t′ = −Rot(−a)·t. */
export function invertRigid(out: NumArray, o: number, a: NumArray, ao: number): NumArray {
  const aa = a[ao],
    ax = a[ao + 1],
    az = a[ao + 2];
  const c = Math.cos(aa),
    s = Math.sin(aa);
  out[o] = -aa;
  out[o + 1] = -(c * ax - s * az);
  out[o + 2] = -(s * ax + c * az);
  return out;
}

/** Applies a rigid transform to the point (x, z): out[o] = x′, out[o+1] = z′. */
export function applyRigid(
  out: NumArray,
  o: number,
  t: NumArray,
  to: number,
  x: number,
  z: number,
): NumArray {
  const c = Math.cos(t[to]),
    s = Math.sin(t[to]);
  out[o] = c * x + s * z + t[to + 1];
  out[o + 1] = -s * x + c * z + t[to + 2];
  return out;
}

/**
 * The transform moving a source reference (cx, cz, heading h) onto an edited one
 * (cx′, cz′, h′): angle Δ = h′ − h, t = c′ − Rot(Δ)·c. Written to out[o..o+2].
 */
export function referenceTransform(
  out: NumArray,
  o: number,
  cx: number,
  cz: number,
  h: number,
  ncx: number,
  ncz: number,
  nh: number,
): NumArray {
  const d = angleDiff(nh, h);
  const c = Math.cos(d),
    s = Math.sin(d);
  out[o] = d;
  out[o + 1] = ncx - (c * cx + s * cz);
  out[o + 2] = ncz - (-s * cx + c * cz);
  return out;
}

/**
 * Design §2.1 in delta form: the root at p relative to the reference c (heading h) on the
 * original spline, moved to the reference c′ (heading h′) on the edited spline:
 *   p′ = p + (c′ − c) + (Rot(Δθ) − I)(p − c),  Δθ = h′ − h,
 * so untouched handles (c′ = c, h′ = h) return p exactly. Writes x′, z′ to out[o], out[o+1].
 */
export function placeDelta(
  out: NumArray,
  o: number,
  px: number,
  pz: number,
  cx: number,
  cz: number,
  h: number,
  ncx: number,
  ncz: number,
  nh: number,
): NumArray {
  const d = nh - h;
  const c = Math.cos(d),
    s = Math.sin(d);
  const rx = px - cx,
    rz = pz - cz;
  out[o] = px + (ncx - cx) + ((c - 1) * rx + s * rz);
  out[o + 1] = pz + (ncz - cz) + (-s * rx + (c - 1) * rz);
  return out;
}
