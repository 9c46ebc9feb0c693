/**
 * Flat, offset-based quaternion helpers (three.js `Quaternion.multiplyQuaternionsFlat` style).
 *
 * Quaternions are [x, y, z, w] at `array[o .. o+3]`; vectors [x, y, z] at `array[o .. o+2]`.
 * Every helper writes to `out` at `o` and returns `out`; it reads all inputs before writing,
 * so `out` may alias an input. Unit quaternions are assumed where a doc comment says so
 * (stated, not re-checked, in hot code).
 *
 * gl-matrix handles the single-quaternion conveniences (axis-angle, matrix); the hot
 * operations are inlined so they run on any offset of a packed Float64Array without copies.
 */
import { mat3, quat as glQuat } from 'gl-matrix';

/** A writable packed buffer (Float64Array in practice; number[] also works). */
export type NumArray = { [index: number]: number; readonly length: number };

/** Writes the identity quaternion. */
export function identity<T extends NumArray>(out: T, o: number): T {
  out[o] = 0;
  out[o + 1] = 0;
  out[o + 2] = 0;
  out[o + 3] = 1;
  return out;
}

/** Copies a quaternion. */
export function copy<T extends NumArray>(out: T, o: number, a: NumArray, ao: number): T {
  out[o] = a[ao];
  out[o + 1] = a[ao + 1];
  out[o + 2] = a[ao + 2];
  out[o + 3] = a[ao + 3];
  return out;
}

/** Writes x, y, z, w. */
export function set<T extends NumArray>(
  out: T,
  o: number,
  x: number,
  y: number,
  z: number,
  w: number,
): T {
  out[o] = x;
  out[o + 1] = y;
  out[o + 2] = z;
  out[o + 3] = w;
  return out;
}

/** out = a·b (apply b first, then a, to a vector). */
export function multiply<T extends NumArray>(
  out: T,
  o: number,
  a: NumArray,
  ao: number,
  b: NumArray,
  bo: number,
): T {
  const ax = a[ao],
    ay = a[ao + 1],
    az = a[ao + 2],
    aw = a[ao + 3];
  const bx = b[bo],
    by = b[bo + 1],
    bz = b[bo + 2],
    bw = b[bo + 3];
  out[o] = aw * bx + ax * bw + ay * bz - az * by;
  out[o + 1] = aw * by + ay * bw + az * bx - ax * bz;
  out[o + 2] = aw * bz + az * bw + ax * by - ay * bx;
  out[o + 3] = aw * bw - ax * bx - ay * by - az * bz;
  return out;
}

/** out = conj(a) — the inverse of a unit quaternion. */
export function conjugate<T extends NumArray>(out: T, o: number, a: NumArray, ao: number): T {
  out[o] = -a[ao];
  out[o + 1] = -a[ao + 1];
  out[o + 2] = -a[ao + 2];
  out[o + 3] = a[ao + 3];
  return out;
}

/** out = a⁻¹ for any non-zero quaternion (conjugate / |a|²). */
export function invert<T extends NumArray>(out: T, o: number, a: NumArray, ao: number): T {
  const x = a[ao],
    y = a[ao + 1],
    z = a[ao + 2],
    w = a[ao + 3];
  const n2 = x * x + y * y + z * z + w * w;
  const inv = n2 > 0 ? 1 / n2 : 0;
  out[o] = -x * inv;
  out[o + 1] = -y * inv;
  out[o + 2] = -z * inv;
  out[o + 3] = w * inv;
  return out;
}

/** Dot product of two quaternions. */
export function dot(a: NumArray, ao: number, b: NumArray, bo: number): number {
  return a[ao] * b[bo] + a[ao + 1] * b[bo + 1] + a[ao + 2] * b[bo + 2] + a[ao + 3] * b[bo + 3];
}

/** out = a / |a|; a zero quaternion becomes the identity (never NaN). */
export function normalize<T extends NumArray>(out: T, o: number, a: NumArray, ao: number): T {
  const x = a[ao],
    y = a[ao + 1],
    z = a[ao + 2],
    w = a[ao + 3];
  const n = Math.sqrt(x * x + y * y + z * z + w * w);
  if (n === 0) return identity(out, o);
  const inv = 1 / n;
  out[o] = x * inv;
  out[o + 1] = y * inv;
  out[o + 2] = z * inv;
  out[o + 3] = w * inv;
  return out;
}

/** Vector out = q·v·q⁻¹ (q unit). out is a vec3 buffer at offset o; may alias v. */
export function rotateVec3<T extends NumArray>(
  out: T,
  o: number,
  q: NumArray,
  qo: number,
  v: NumArray,
  vo: number,
): T {
  const qx = q[qo],
    qy = q[qo + 1],
    qz = q[qo + 2],
    qw = q[qo + 3];
  const vx = v[vo],
    vy = v[vo + 1],
    vz = v[vo + 2];
  // t = 2·(q.xyz × v); v' = v + w·t + q.xyz × t
  const tx = 2 * (qy * vz - qz * vy);
  const ty = 2 * (qz * vx - qx * vz);
  const tz = 2 * (qx * vy - qy * vx);
  out[o] = vx + qw * tx + (qy * tz - qz * ty);
  out[o + 1] = vy + qw * ty + (qz * tx - qx * tz);
  out[o + 2] = vz + qw * tz + (qx * ty - qy * tx);
  return out;
}

/**
 * Point out = p + q·v·q⁻¹ (q unit): v given in the frame with rotation q and origin p — a
 * child's world position from its parent's world transform and its local offset (eq. 1).
 * Reads all inputs before writing, so out may alias p or v.
 */
export function transformPoint<T extends NumArray>(
  out: T,
  o: number,
  q: NumArray,
  qo: number,
  p: NumArray,
  po: number,
  v: NumArray,
  vo: number,
): T {
  const qx = q[qo],
    qy = q[qo + 1],
    qz = q[qo + 2],
    qw = q[qo + 3];
  const vx = v[vo],
    vy = v[vo + 1],
    vz = v[vo + 2];
  const px = p[po],
    py = p[po + 1],
    pz = p[po + 2];
  // t = 2·(q.xyz × v); q·v·q⁻¹ = v + w·t + q.xyz × t
  const tx = 2 * (qy * vz - qz * vy);
  const ty = 2 * (qz * vx - qx * vz);
  const tz = 2 * (qx * vy - qy * vx);
  out[o] = px + vx + qw * tx + (qy * tz - qz * ty);
  out[o + 1] = py + vy + qw * ty + (qz * tx - qx * tz);
  out[o + 2] = pz + vz + qw * tz + (qx * ty - qy * tx);
  return out;
}

/**
 * Spherical interpolation from a (t = 0) to b (t = 1) along the shortest arc (b is negated
 * when a·b < 0). Inputs unit. Own code rather than gl-matrix `quat.slerp`, whose linear
 * fallback below 1 − cos Ω = 1e-6 is not renormalised (errors ~1e-7); here the fallback is
 * a normalised lerp below Ω ≈ 1e-4 rad, where it agrees with slerp to ~1e-13.
 */
export function slerp<T extends NumArray>(
  out: T,
  o: number,
  a: NumArray,
  ao: number,
  b: NumArray,
  bo: number,
  t: number,
): T {
  const ax = a[ao],
    ay = a[ao + 1],
    az = a[ao + 2],
    aw = a[ao + 3];
  let bx = b[bo],
    by = b[bo + 1],
    bz = b[bo + 2],
    bw = b[bo + 3];
  let cosom = ax * bx + ay * by + az * bz + aw * bw;
  if (cosom < 0) {
    cosom = -cosom;
    bx = -bx;
    by = -by;
    bz = -bz;
    bw = -bw;
  }
  let s0: number, s1: number;
  if (cosom < 1 - 5e-9) {
    const omega = Math.acos(cosom);
    const sinom = Math.sin(omega);
    s0 = Math.sin((1 - t) * omega) / sinom;
    s1 = Math.sin(t * omega) / sinom;
    out[o] = s0 * ax + s1 * bx;
    out[o + 1] = s0 * ay + s1 * by;
    out[o + 2] = s0 * az + s1 * bz;
    out[o + 3] = s0 * aw + s1 * bw;
    return out;
  }
  s0 = 1 - t;
  s1 = t;
  out[o] = s0 * ax + s1 * bx;
  out[o + 1] = s0 * ay + s1 * by;
  out[o + 2] = s0 * az + s1 * bz;
  out[o + 3] = s0 * aw + s1 * bw;
  return normalize(out, o, out, o);
}

const _axis = new Float64Array(3);
const _q = new Float64Array(4);

/** Rotation by `angle` radians about the axis (ax, ay, az), assumed normalised. */
export function fromAxisAngle<T extends NumArray>(
  out: T,
  o: number,
  ax: number,
  ay: number,
  az: number,
  angle: number,
): T {
  _axis[0] = ax;
  _axis[1] = ay;
  _axis[2] = az;
  glQuat.setAxisAngle(_q, _axis, angle);
  return copy(out, o, _q, 0);
}

/** Rotation by `angle` radians about +Y (a yaw; heading h turns +Z towards +X). */
export function fromYaw<T extends NumArray>(out: T, o: number, angle: number): T {
  const h = 0.5 * angle;
  out[o] = 0;
  out[o + 1] = Math.sin(h);
  out[o + 2] = 0;
  out[o + 3] = Math.cos(h);
  return out;
}

/**
 * Yaw (about +Y) of the twist part of q: the heading that q gives to +Z, measured as
 * atan2(x, z) of q·(0,0,1) projected on the ground. Returns 0 when that projection vanishes.
 */
export function yawOf(q: NumArray, qo: number): number {
  const qx = q[qo],
    qy = q[qo + 1],
    qz = q[qo + 2],
    qw = q[qo + 3];
  // q·(0,0,1): x = 2(xz + wy), z = 1 − 2(x² + y²)
  const fx = 2 * (qx * qz + qw * qy);
  const fz = 1 - 2 * (qx * qx + qy * qy);
  if (fx === 0 && fz === 0) return 0;
  return Math.atan2(fx, fz);
}

/**
 * Angle in radians (0 … π) of the rotation taking a to b (both unit): 2·atan2(|v|, |w|) of
 * a⁻¹·b, accurate for tiny angles (unlike acos of the dot product).
 */
export function angleBetween(a: NumArray, ao: number, b: NumArray, bo: number): number {
  const ax = -a[ao],
    ay = -a[ao + 1],
    az = -a[ao + 2],
    aw = a[ao + 3];
  const bx = b[bo],
    by = b[bo + 1],
    bz = b[bo + 2],
    bw = b[bo + 3];
  const x = aw * bx + ax * bw + ay * bz - az * by;
  const y = aw * by + ay * bw + az * bx - ax * bz;
  const z = aw * bz + az * bw + ax * by - ay * bx;
  const w = aw * bw - ax * bx - ay * by - az * bz;
  return 2 * Math.atan2(Math.sqrt(x * x + y * y + z * z), Math.abs(w));
}

const _m3 = new Float64Array(9);

/** Column-major 3×3 rotation matrix of a unit quaternion (gl-matrix `mat3.fromQuat`). */
export function toMat3<T extends NumArray>(out: T, o: number, q: NumArray, qo: number): T {
  copy(_q, 0, q, qo);
  mat3.fromQuat(_m3, _q);
  for (let i = 0; i < 9; i++) out[o + i] = _m3[i];
  return out;
}
