/**
 * Euler angles ↔ quaternions in the BVH convention: the channels apply in the order listed,
 * R = R(axis0)·R(axis1)·R(axis2), so `Zrotation Xrotation Yrotation` (order 'ZXY') is
 * Rz(a0)·Rx(a1)·Ry(a2). This is three.js's `Euler` order semantics too (its 'XYZ' is Rx·Ry·Rz).
 *
 * Angles are radians in memory; files hold degrees (`degToRad` / `radToDeg`).
 * Quaternions are [x, y, z, w].
 */
import { multiply, set, type NumArray } from './quat';

/** The six Tait–Bryan orders, as the axis letters of the channels in listed order. */
export type EulerOrder = 'XYZ' | 'XZY' | 'YXZ' | 'YZX' | 'ZXY' | 'ZYX';
export const EULER_ORDERS: readonly EulerOrder[] = ['XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX'];

export const DEG2RAD = Math.PI / 180;
export const RAD2DEG = 180 / Math.PI;
export function degToRad(degrees: number): number {
  return degrees * DEG2RAD;
}
export function radToDeg(radians: number): number {
  return radians * RAD2DEG;
}

/**
 * Axis indices (0 = X, 1 = Y, 2 = Z) [i, j, k] of each order and its parity e: +1 when
 * (i, j, k) is a cyclic permutation of (X, Y, Z) (so e_i × e_j = e_k), else −1.
 */
export const ORDER_AXES: Readonly<Record<EulerOrder, readonly [number, number, number, 1 | -1]>> = {
  XYZ: [0, 1, 2, 1],
  YZX: [1, 2, 0, 1],
  ZXY: [2, 0, 1, 1],
  XZY: [0, 2, 1, -1],
  YXZ: [1, 0, 2, -1],
  ZYX: [2, 1, 0, -1],
};

/** The order whose axes are (i, j, k), or null when they are not a permutation of X, Y, Z. */
export function orderFromAxes(i: number, j: number, k: number): EulerOrder | null {
  for (const order of EULER_ORDERS) {
    const ax = ORDER_AXES[order];
    if (ax[0] === i && ax[1] === j && ax[2] === k) return order;
  }
  return null;
}

/**
 * q = R(axis0, a0)·R(axis1, a1)·R(axis2, a2), written to out[o..o+3] (design §3). Closed form
 * of the product of the three half-angle quaternions.
 */
export function eulerToQuat<T extends NumArray>(
  out: T,
  outOffset: number,
  a0: number,
  a1: number,
  a2: number,
  order: EulerOrder,
): T {
  const ax = ORDER_AXES[order];
  const h0 = 0.5 * a0,
    h1 = 0.5 * a1,
    h2 = 0.5 * a2;
  const c0 = Math.cos(h0),
    s0 = Math.sin(h0);
  const c1 = Math.cos(h1),
    s1 = Math.sin(h1);
  const c2 = Math.cos(h2),
    s2 = Math.sin(h2);
  const e = ax[3];
  out[outOffset + ax[0]] = s0 * c1 * c2 + e * c0 * s1 * s2;
  out[outOffset + ax[1]] = c0 * s1 * c2 - e * s0 * c1 * s2;
  out[outOffset + ax[2]] = c0 * c1 * s2 + e * s0 * s1 * c2;
  out[outOffset + 3] = c0 * c1 * c2 - e * s0 * s1 * s2;
  return out;
}

const TWO_PI = 2 * Math.PI;
/** |q|² within this of 1 is taken as a unit quaternion (rounding of slerp / IK output). */
const UNIT_TOLERANCE = 1e-12;

/**
 * The factor that makes (x, y, z, w) unit: 1 when it is unit to rounding (slerp, IK: the
 * angles would move by ~1e-16 rad, so no sqrt), else 1/|q| (a zero quaternion stays zero).
 */
function unitScale(x: number, y: number, z: number, w: number): number {
  const n2 = x * x + y * y + z * z + w * w;
  return n2 > 0 && Math.abs(n2 - 1) > UNIT_TOLERANCE ? 1 / Math.sqrt(n2) : 1;
}
/** Below this cos(a1) the first and last axes align (gimbal lock) and a2 is taken from `near`. */
const GIMBAL_COS = 1e-7;

/** a + 2πk nearest to ref. */
function wrapNear(a: number, ref: number): number {
  return a + TWO_PI * Math.round((ref - a) / TWO_PI);
}

const _m = new Float64Array(9); // 3×3 row-major, i = r*3 + c
const _qa = new Float64Array(4);
const _qc = new Float64Array(4);

function matrixFromQuat(x: number, y: number, z: number, w: number): void {
  _m[0] = 1 - 2 * (y * y + z * z);
  _m[1] = 2 * (x * y - w * z);
  _m[2] = 2 * (x * z + w * y);
  _m[3] = 2 * (x * y + w * z);
  _m[4] = 1 - 2 * (x * x + z * z);
  _m[5] = 2 * (y * z - w * x);
  _m[6] = 2 * (x * z - w * y);
  _m[7] = 2 * (y * z + w * x);
  _m[8] = 1 - 2 * (x * x + y * y);
}

/**
 * Euler angles (radians, in listed channel order) of the unit quaternion q[qOffset..+3] for
 * `order`, written to out[outOffset..+2]. Inverse of `eulerToQuat`.
 *
 * Each rotation has two Euler solutions, (a0, a1, a2) and (a0+π, π−a1, a2+π), each up to ±2π
 * per angle. Without `near` the principal one is returned (a1 ∈ [−π/2, π/2], a0, a2 ∈ (−π, π]).
 * With `near` (the previous frame's angles, or the source angles), the solution nearest to it
 * in summed squared difference is returned, so edited curves stay continuous and an unchanged
 * rotation reproduces its input angles. In gimbal lock (|cos a1| < 1e-7) a2 is kept at
 * near[2] (or 0) and a0 absorbs the rest.
 */
export function quatToEuler<T extends NumArray>(
  out: T,
  q: NumArray,
  qOffset: number,
  order: EulerOrder,
  near?: NumArray,
  outOffset = 0,
  nearOffset = 0,
): T {
  const ax = ORDER_AXES[order];
  const i = ax[0],
    j = ax[1],
    k = ax[2],
    e = ax[3];
  let x = q[qOffset],
    y = q[qOffset + 1],
    z = q[qOffset + 2],
    w = q[qOffset + 3];
  const scale = unitScale(x, y, z, w);
  if (scale !== 1) {
    x *= scale;
    y *= scale;
    z *= scale;
    w *= scale;
  }
  matrixFromQuat(x, y, z, w);
  const mii = _m[i * 3 + i],
    mij = _m[i * 3 + j],
    mik = _m[i * 3 + k];
  const cosB = Math.sqrt(mii * mii + mij * mij);
  let b = Math.atan2(e * mik, cosB);
  let a: number, c: number;
  if (cosB > GIMBAL_COS) {
    a = Math.atan2(-e * _m[j * 3 + k], _m[k * 3 + k]);
    c = Math.atan2(-e * mij, mii);
  } else {
    // Gimbal lock: fix c, remove R(axis2, c) from the right, read a off R(axis0, a)·R(axis1, b):
    // its column j is R(axis0, a)·e_j, whose k component is e·sin a and j component cos a.
    c = near !== undefined ? near[nearOffset + 2] : 0;
    const hc = 0.5 * c;
    set(_qa, 0, x, y, z, w);
    set(_qc, 0, 0, 0, 0, Math.cos(hc));
    _qc[k] = -Math.sin(hc); // conj(R(axis2, c))
    multiply(_qa, 0, _qa, 0, _qc, 0);
    matrixFromQuat(_qa[0], _qa[1], _qa[2], _qa[3]);
    a = Math.atan2(e * _m[k * 3 + j], _m[j * 3 + j]);
  }
  if (near !== undefined) {
    const n0 = near[nearOffset],
      n1 = near[nearOffset + 1],
      n2 = near[nearOffset + 2];
    const a1 = wrapNear(a, n0),
      b1 = wrapNear(b, n1),
      c1 = wrapNear(c, n2);
    const a2 = wrapNear(a + Math.PI, n0),
      b2 = wrapNear(Math.PI - b, n1),
      c2 = wrapNear(c + Math.PI, n2);
    const d1 = (a1 - n0) ** 2 + (b1 - n1) ** 2 + (c1 - n2) ** 2;
    const d2 = (a2 - n0) ** 2 + (b2 - n1) ** 2 + (c2 - n2) ** 2;
    if (d2 < d1) {
      a = a2;
      b = b2;
      c = c2;
    } else {
      a = a1;
      b = b1;
      c = c1;
    }
  }
  out[outOffset] = a;
  out[outOffset + 1] = b;
  out[outOffset + 2] = c;
  return out;
}

/** Index of each order in the per-order element table of quatToEulerNear. */
const ORDER_CODE: Readonly<Record<EulerOrder, number>> = {
  XYZ: 0,
  YZX: 1,
  ZXY: 2,
  XZY: 3,
  YXZ: 4,
  ZYX: 5,
};

/**
 * `quatToEuler(out, q, qOffset, order, near, outOffset, nearOffset)`, bit for bit, faster for
 * the hot case of a `near` within 1 rad per angle of one solution (the previous frame's
 * angles): that solution is then the nearest (the other lies ≥ π − 1 away in the first and
 * last angle), so the distance comparison — and, unwrapped, the wrapping — is skipped. The
 * matrix elements live in locals. Gimbal lock and a near far from both solutions run
 * quatToEuler itself.
 */
export function quatToEulerNear<T extends NumArray>(
  out: T,
  q: NumArray,
  qOffset: number,
  order: EulerOrder,
  near: NumArray,
  outOffset = 0,
  nearOffset = 0,
): T {
  let x = q[qOffset],
    y = q[qOffset + 1],
    z = q[qOffset + 2],
    w = q[qOffset + 3];
  const scale = unitScale(x, y, z, w);
  if (scale !== 1) {
    x *= scale;
    y *= scale;
    z *= scale;
    w *= scale;
  }
  // The five elements of matrixFromQuat that quatToEuler reads: m_ii, m_ij, m_ik, m_jk, m_kk.
  let mii: number, mij: number, mik: number, mjk: number, mkk: number, e: number;
  switch (ORDER_CODE[order]) {
    case 0: // XYZ
      mii = 1 - 2 * (y * y + z * z);
      mij = 2 * (x * y - w * z);
      mik = 2 * (x * z + w * y);
      mjk = 2 * (y * z - w * x);
      mkk = 1 - 2 * (x * x + y * y);
      e = 1;
      break;
    case 1: // YZX
      mii = 1 - 2 * (x * x + z * z);
      mij = 2 * (y * z - w * x);
      mik = 2 * (x * y + w * z);
      mjk = 2 * (x * z - w * y);
      mkk = 1 - 2 * (y * y + z * z);
      e = 1;
      break;
    case 2: // ZXY
      mii = 1 - 2 * (x * x + y * y);
      mij = 2 * (x * z - w * y);
      mik = 2 * (y * z + w * x);
      mjk = 2 * (x * y - w * z);
      mkk = 1 - 2 * (x * x + z * z);
      e = 1;
      break;
    case 3: // XZY
      mii = 1 - 2 * (y * y + z * z);
      mij = 2 * (x * z + w * y);
      mik = 2 * (x * y - w * z);
      mjk = 2 * (y * z + w * x);
      mkk = 1 - 2 * (x * x + z * z);
      e = -1;
      break;
    case 4: // YXZ
      mii = 1 - 2 * (x * x + z * z);
      mij = 2 * (x * y + w * z);
      mik = 2 * (y * z - w * x);
      mjk = 2 * (x * z + w * y);
      mkk = 1 - 2 * (x * x + y * y);
      e = -1;
      break;
    default: // ZYX
      mii = 1 - 2 * (x * x + y * y);
      mij = 2 * (y * z + w * x);
      mik = 2 * (x * z - w * y);
      mjk = 2 * (x * y + w * z);
      mkk = 1 - 2 * (y * y + z * z);
      e = -1;
  }
  const cosB = Math.sqrt(mii * mii + mij * mij);
  if (cosB > GIMBAL_COS) {
    const b = Math.atan2(e * mik, cosB);
    const a = Math.atan2(-e * mjk, mkk);
    const c = Math.atan2(-e * mij, mii);
    const n0 = near[nearOffset],
      n1 = near[nearOffset + 1],
      n2 = near[nearOffset + 2];
    // |angle − near| ≤ 1 keeps round((near − angle)/2π) at ±0, so wrapNear returns the angle
    // itself (a zero angle could turn into −0 there: it takes the next tier).
    if (
      Math.abs(a - n0) <= 1 &&
      Math.abs(b - n1) <= 1 &&
      Math.abs(c - n2) <= 1 &&
      a !== 0 &&
      b !== 0 &&
      c !== 0
    ) {
      out[outOffset] = a;
      out[outOffset + 1] = b;
      out[outOffset + 2] = c;
      return out;
    }
    // One solution wrapped to within 1 of near in every angle: the other one is ≥ π − 1 away
    // in its first and last angle, so quatToEuler would pick this one.
    const a1 = wrapNear(a, n0),
      b1 = wrapNear(b, n1),
      c1 = wrapNear(c, n2);
    if (Math.abs(a1 - n0) <= 1 && Math.abs(b1 - n1) <= 1 && Math.abs(c1 - n2) <= 1) {
      out[outOffset] = a1;
      out[outOffset + 1] = b1;
      out[outOffset + 2] = c1;
      return out;
    }
    const a2 = wrapNear(a + Math.PI, n0),
      b2 = wrapNear(Math.PI - b, n1),
      c2 = wrapNear(c + Math.PI, n2);
    if (Math.abs(a2 - n0) <= 1 && Math.abs(b2 - n1) <= 1 && Math.abs(c2 - n2) <= 1) {
      out[outOffset] = a2;
      out[outOffset + 1] = b2;
      out[outOffset + 2] = c2;
      return out;
    }
  }
  return quatToEuler(out, q, qOffset, order, near, outOffset, nearOffset);
}
