/**
 * Cardinal spline through 2D points (x, z), paper §3.1 eq. (3)/(4).
 *
 * Segment k (0 ≤ k < N−1) runs from p_k (u = 0) to p_{k+1} (u = 1) with tangents
 * p'(0) = s·(p_{k+1} − p_{k−1}) and p'(1) = s·(p_{k+2} − p_k), s = (1 − t)/2 (eq. 3); the
 * blending of eq. (4) gives a C¹ curve (tangents agree at every join). Tension t = 0 (the
 * paper's choice) is the Catmull–Rom spline.
 *
 * End conditions: phantom points by reflection, p_{−1} = 2p_0 − p_1 and p_N = 2p_{N−1} − p_{N−2}.
 * Then the end tangent is (1 − t)·(p_1 − p_0), along the first chord, so the path's heading at
 * the first and last frame points where the path goes; equally spaced collinear points give an
 * exactly straight, uniformly parametrised line; and segment k still depends only on the
 * control points k−1 … k+2 (clamped), so a segment whose neighbours did not move evaluates
 * bit-identically after an edit. (Repeating the end point instead would halve the end tangent
 * and bend the first segment; natural end conditions would couple every segment.)
 *
 * Parameters: a global U ∈ [0, N−1] = k + u. Arc length: each segment is tabulated once at
 * u = i/16, every piece by adaptive 8-point Gauss–Legendre quadrature (relative tolerance
 * 1e-13); between knots one 8-point rule over the rest of a piece. The inverse (arc length →
 * U) is Newton inside the right piece, safeguarded by bisection: ~2 µs per query.
 */

import { headingOf } from './angle';
import { len2 } from './vec';

export type SplineErrorKind = 'noPoints' | 'badPoints' | 'badTension';

export class SplineError extends Error {
  readonly kind: SplineErrorKind;
  constructor(kind: SplineErrorKind, reason: string) {
    super(reason);
    this.name = 'SplineError';
    this.kind = kind;
  }
}

// 8-point Gauss–Legendre nodes and weights on [−1, 1].
const GL_X = [
  -0.9602898564975363, -0.7966664774136267, -0.525532409916329, -0.1834346424956498,
  0.1834346424956498, 0.525532409916329, 0.7966664774136267, 0.9602898564975363,
];
const GL_W = [
  0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.362683783378362, 0.362683783378362,
  0.3137066458778873, 0.2223810344533745, 0.1012285362903763,
];
const QUAD_TOL = 1e-13;
const QUAD_MAX_DEPTH = 24;
/** Each segment's arc length is tabulated at u = i/PIECES. */
const PIECES = 16;

export class CardinalSpline {
  /** N×2, i = k*2: the control points (x, z), a private copy. */
  readonly points: Float64Array;
  /** Number of control points N. */
  readonly count: number;
  readonly tension: number;
  /** s = (1 − t)/2 of eq. (4). */
  readonly s: number;
  /**
   * (N−1)×(PIECES+1), i = k*(PIECES+1) + m: arc length of segment k from u = 0 to m/PIECES;
   * NaN until that segment is first needed (never returned as NaN).
   */
  private readonly table: Float64Array;
  /** N cumulative lengths at the control points, valid once `cumulativeReady`. */
  private readonly cumulative: Float64Array;
  private cumulativeReady = false;
  /**
   * Absolute quadrature tolerance: rounding level of the coordinates. Without it a segment
   * whose points coincide up to rounding noise (a clip that never travels) has a relative
   * tolerance of ~0 and the adaptive split runs to its full depth, 2^24 evaluations.
   */
  private readonly absTol: number;

  /** points: N×2 packed (x0, z0, x1, z1, …), N ≥ 1, finite; tension t finite (paper: 0). */
  constructor(points: ArrayLike<number>, tension = 0) {
    if (points.length < 2 || points.length % 2 !== 0) {
      throw new SplineError(
        'noPoints',
        `need N ≥ 1 points as (x, z) pairs, got ${points.length} values`,
      );
    }
    if (!Number.isFinite(tension))
      throw new SplineError('badTension', `tension ${tension} is not finite`);
    for (let i = 0; i < points.length; i++) {
      if (!Number.isFinite(points[i])) {
        throw new SplineError('badPoints', `point ${i >> 1} has a non-finite coordinate`);
      }
    }
    this.points = Float64Array.from(points);
    this.count = points.length >> 1;
    this.tension = tension;
    this.s = (1 - tension) / 2;
    this.table = new Float64Array(Math.max(0, this.count - 1) * (PIECES + 1)).fill(NaN);
    this.cumulative = new Float64Array(this.count);
    let magnitude = 0;
    for (let i = 0; i < points.length; i++) magnitude = Math.max(magnitude, Math.abs(points[i]));
    this.absTol = 1e-15 * Math.max(magnitude, 1e-300);
  }

  /** Number of segments, N − 1 (0 for a single point). */
  get segments(): number {
    return Math.max(0, this.count - 1);
  }

  /** Splits a global U into segment k and local u (clamped to [0, N−1]). */
  private split(U: number): number {
    const n = this.count - 1;
    if (!(U > 0)) return 0;
    if (U >= n) return n - 1;
    return Math.floor(U);
  }

  /**
   * Eq. (4): point of segment k at local u ∈ [0, 1], written to out[o], out[o+1] (x, z).
   * A single-point spline returns that point.
   */
  evaluateSegment(out: Float64Array, k: number, u: number, o = 0): Float64Array {
    const P = this.points;
    const N = this.count;
    if (N === 1) {
      out[o] = P[0];
      out[o + 1] = P[1];
      return out;
    }
    const s = this.s;
    const u2 = u * u,
      u3 = u2 * u;
    const b0 = -s * u3 + 2 * s * u2 - s * u;
    const b1 = (2 - s) * u3 + (s - 3) * u2 + 1;
    const b2 = (s - 2) * u3 + (3 - 2 * s) * u2 + s * u;
    const b3 = s * u3 - s * u2;
    _basis[0] = b0;
    _basis[1] = b1;
    _basis[2] = b2;
    _basis[3] = b3;
    this.blend(out, o, k);
    return out;
  }

  /** First derivative dp/du of segment k at local u (the tangent; slope = heading). */
  derivativeSegment(out: Float64Array, k: number, u: number, o = 0): Float64Array {
    if (this.count === 1) {
      out[o] = 0;
      out[o + 1] = 0;
      return out;
    }
    const s = this.s;
    const u2 = u * u;
    const b0 = -3 * s * u2 + 4 * s * u - s;
    const b1 = 3 * (2 - s) * u2 + 2 * (s - 3) * u;
    const b2 = 3 * (s - 2) * u2 + 2 * (3 - 2 * s) * u + s;
    const b3 = 3 * s * u2 - 2 * s * u;
    _basis[0] = b0;
    _basis[1] = b1;
    _basis[2] = b2;
    _basis[3] = b3;
    this.blend(out, o, k);
    return out;
  }

  /**
   * out = b0·p_{k−1} + b1·p_k + b2·p_{k+1} + b3·p_{k+2} with b = _basis, phantoms by reflection
   * at the ends. The weights come in a scratch array, not as arguments: a call the compiler
   * does not inline boxes every double argument (~0.75 MB of garbage per cmu_01_01 edit here).
   */
  private blend(out: Float64Array, o: number, k: number): void {
    const b0 = _basis[0],
      b1 = _basis[1],
      b2 = _basis[2],
      b3 = _basis[3];
    const P = this.points;
    const last = this.count - 1;
    const i1 = k * 2,
      i2 = i1 + 2;
    const x1 = P[i1],
      z1 = P[i1 + 1],
      x2 = P[i2],
      z2 = P[i2 + 1];
    let x0: number, z0: number, x3: number, z3: number;
    if (k > 0) {
      x0 = P[i1 - 2];
      z0 = P[i1 - 1];
    } else {
      x0 = 2 * x1 - x2;
      z0 = 2 * z1 - z2;
    }
    if (k + 2 <= last) {
      x3 = P[i2 + 2];
      z3 = P[i2 + 3];
    } else {
      x3 = 2 * x2 - x1;
      z3 = 2 * z2 - z1;
    }
    out[o] = b0 * x0 + b1 * x1 + b2 * x2 + b3 * x3;
    out[o + 1] = b0 * z0 + b1 * z1 + b2 * z2 + b3 * z3;
  }

  /** Point at global U ∈ [0, N−1] (clamped): segment ⌊U⌋ at u = U − ⌊U⌋. */
  evaluate(out: Float64Array, U: number, o = 0): Float64Array {
    if (this.count === 1) return this.evaluateSegment(out, 0, 0, o);
    const k = this.split(U);
    return this.evaluateSegment(out, k, clamp01(U - k), o);
  }

  /** Tangent dp/du at global U (at an integer U, the segment starting there; C¹ anyway). */
  derivative(out: Float64Array, U: number, o = 0): Float64Array {
    if (this.count === 1) return this.derivativeSegment(out, 0, 0, o);
    const k = this.split(U);
    return this.derivativeSegment(out, k, clamp01(U - k), o);
  }

  /**
   * Heading at global U: yaw of the tangent, direction (sin h, cos h) in (x, z), i.e.
   * atan2(dx, dz). Where the tangent vanishes, the chord p_{k+1} − p_k; 0 if that vanishes too.
   */
  heading(U: number): number {
    this.derivative(_d, U);
    let dx = _d[0],
      dz = _d[1];
    if (dx === 0 && dz === 0 && this.count > 1) {
      const k = this.split(U);
      dx = this.points[k * 2 + 2] - this.points[k * 2];
      dz = this.points[k * 2 + 3] - this.points[k * 2 + 1];
    }
    return headingOf(dx, dz);
  }

  /** |p'(u)| of segment k. */
  private speed(k: number, u: number): number {
    this.derivativeSegment(_d, k, u);
    return len2(_d[0], _d[1]);
  }

  /** 8-point Gauss–Legendre ∫ |p'| over [a, b] of segment k. */
  private gauss(k: number, a: number, b: number): number {
    const h = 0.5 * (b - a),
      m = 0.5 * (a + b);
    let sum = 0;
    for (let i = 0; i < 8; i++) sum += GL_W[i] * this.speed(k, m + h * GL_X[i]);
    return sum * h;
  }

  /** Adaptive: split [a, b] until the two halves agree with the whole to tol. */
  private adaptive(
    k: number,
    a: number,
    b: number,
    whole: number,
    tol: number,
    depth: number,
  ): number {
    const m = 0.5 * (a + b);
    const left = this.gauss(k, a, m),
      right = this.gauss(k, m, b);
    const both = left + right;
    if (depth >= QUAD_MAX_DEPTH || Math.abs(both - whole) <= tol) return both;
    return (
      this.adaptive(k, a, m, left, 0.5 * tol, depth + 1) +
      this.adaptive(k, m, b, right, 0.5 * tol, depth + 1)
    );
  }

  /** Adaptive Gauss–Legendre ∫ |p'| over [a, b] of segment k, relative tolerance 1e-13. */
  private integrate(k: number, a: number, b: number): number {
    if (b <= a) return 0;
    const whole = this.gauss(k, a, b);
    return this.adaptive(k, a, b, whole, Math.max(QUAD_TOL * whole, this.absTol), 0);
  }

  /** The cumulative-length knots of segment k (computed once): PIECES+1 values. */
  private knots(k: number): number {
    const W = PIECES + 1;
    const base = k * W;
    const T = this.table;
    if (Number.isNaN(T[base])) {
      let sum = 0;
      T[base] = 0;
      for (let i = 0; i < PIECES; i++) {
        sum += this.integrate(k, i / PIECES, (i + 1) / PIECES);
        T[base + i + 1] = sum;
      }
    }
    return base;
  }

  /**
   * Arc length of segment k from u = 0 to u: the knot below u plus one 8-point rule over the
   * remaining piece (width ≤ 1/16, where the rule's error ∝ width^16 is at rounding level
   * for smooth |p'|; near a cusp of a stop it is still far below 1e-6 relative).
   */
  private lengthTo(k: number, u: number): number {
    const base = this.knots(k);
    if (u <= 0) return 0;
    if (u >= 1) return this.table[base + PIECES];
    const i = Math.floor(u * PIECES);
    const u0 = i / PIECES;
    return this.table[base + i] + (u > u0 ? this.gauss(k, u0, u) : 0);
  }

  /** Arc length of segment k from local u = a to u = b (a ≤ b in [0, 1]). */
  segmentArcLength(k: number, a: number, b: number): number {
    if (this.count === 1 || b <= a || k < 0 || k >= this.segments) return 0;
    return this.lengthTo(k, b) - this.lengthTo(k, a);
  }

  /** Arc length of segment k (cached). */
  segmentLength(k: number): number {
    if (k < 0 || k >= this.segments) return 0;
    return this.table[this.knots(k) + PIECES];
  }

  private ensureCumulative(): void {
    if (this.cumulativeReady) return;
    this.cumulative[0] = 0;
    for (let k = 0; k < this.segments; k++) {
      this.cumulative[k + 1] = this.cumulative[k] + this.segmentLength(k);
    }
    this.cumulativeReady = true;
  }

  /** Total arc length. */
  length(): number {
    this.ensureCumulative();
    return this.cumulative[this.count - 1];
  }

  /** Arc length from U = 0 to global U (clamped). */
  arcLengthAt(U: number): number {
    if (this.count === 1) return 0;
    this.ensureCumulative();
    const k = this.split(U);
    return this.cumulative[k] + this.lengthTo(k, clamp01(U - k));
  }

  /**
   * Inverse arc length: the global U whose arc length from the start is `len` (clamped to
   * [0, length()]). Finds the segment and the 1/16 piece from the cumulative tables, then
   * Newton on L(u) − target inside the piece, bisecting when a step leaves the bracket;
   * converges to |ΔL| ≤ 1e-12 × segment length.
   */
  paramAtLength(len: number): number {
    if (this.count === 1) return 0;
    this.ensureCumulative();
    const C = this.cumulative;
    const total = C[this.count - 1];
    if (!(len > 0)) return 0;
    if (len >= total) return this.count - 1;
    let lo = 0,
      hi = this.count - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (C[mid] <= len) lo = mid;
      else hi = mid;
    }
    const k = lo;
    const segLen = C[k + 1] - C[k];
    if (!(segLen > 0)) return k;
    const target = len - C[k];
    const base = this.knots(k);
    const T = this.table;
    let i = 0;
    while (i < PIECES - 1 && T[base + i + 1] <= target) i++;
    const u0 = i / PIECES;
    const L0 = T[base + i],
      L1 = T[base + i + 1];
    let a = u0,
      b = (i + 1) / PIECES;
    if (!(L1 > L0)) return k + a;
    const tol = 1e-12 * segLen;
    let u = a + ((target - L0) / (L1 - L0)) * (b - a);
    for (let iter = 0; iter < 60; iter++) {
      const err = L0 + (u > u0 ? this.gauss(k, u0, u) : 0) - target;
      if (Math.abs(err) <= tol) break;
      if (err > 0) b = u;
      else a = u;
      if (b - a < 1e-15) break;
      const v = this.speed(k, u);
      let next = v > 0 ? u - err / v : NaN;
      if (!(next > a && next < b)) next = 0.5 * (a + b);
      u = next;
    }
    return k + u;
  }

  /** Point at arc length `len` from the start, written to out[o], out[o+1]. */
  pointAtLength(out: Float64Array, len: number, o = 0): Float64Array {
    return this.evaluate(out, this.paramAtLength(len), o);
  }
}

const _d = new Float64Array(2);
const _basis = new Float64Array(4); // the blend weights b0..b3 of evaluateSegment / derivativeSegment

function clamp01(u: number): number {
  return u < 0 ? 0 : u > 1 ? 1 : u;
}
