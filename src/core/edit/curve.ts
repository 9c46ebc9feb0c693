/**
 * The editing spline with per-segment arc-length tables (paper §3.1 eq. 3/4 via
 * math/spline.ts; design §2.2 arc-length placement).
 *
 * Every lookup is segment-local — (segment k, fraction φ of that segment's arc length) —
 * so a segment whose four Cardinal control points did not move gives bit-identical points and
 * tangents on the original and the edited spline (identity edits stay exact).
 */
import { CardinalSpline } from '../math/spline';
import { len2 } from '../math/vec';

/** Chord samples per segment for the arc-length table. */
export const TABLE_STEPS = 64;

export interface EditCurve {
  /** Number of control points N. */
  readonly count: number;
  readonly tension: number;
  /** N×2, i = k*2: the control points (x, z). */
  readonly points: Float64Array;
  readonly spline: CardinalSpline;
  /** N−1 segment lengths (the spline's own, as in PathModel.segmentLengths). */
  readonly lengths: Float64Array;
  /**
   * (N−1)×(TABLE_STEPS+1), i = k*(TABLE_STEPS+1) + s: cumulative chord length of segment k at
   * u = s/TABLE_STEPS, normalised to end at 1 (all zero for a zero-length segment).
   */
  readonly tables: Float64Array;
}

const _p = new Float64Array(2);
const _d = new Float64Array(2);

/** Is segment k's Cardinal support (control points k−1 … k+2, clamped) the same in a and b? */
export function sameSegment(a: Float64Array, b: Float64Array, n: number, k: number): boolean {
  const lo = Math.max(0, k - 1);
  const hi = Math.min(n - 1, k + 2);
  for (let i = lo * 2; i < hi * 2 + 2; i++) if (a[i] !== b[i]) return false;
  return true;
}

/**
 * Builds the curve through `points` (N×2). With `reuse` (a curve over the same N and
 * tension), segments whose support did not move share its table and length exactly.
 */
export function buildCurve(points: Float64Array, tension: number, reuse?: EditCurve): EditCurve {
  const n = points.length >> 1;
  const segments = Math.max(0, n - 1);
  // An empty path (a clip with no frames) gets a placeholder point: it has no segment to read.
  const spline = new CardinalSpline(n > 0 ? points : [0, 0], tension);
  const lengths = new Float64Array(segments);
  const W = TABLE_STEPS + 1;
  const tables = new Float64Array(segments * W);
  const canReuse = reuse !== undefined && reuse.count === n && reuse.tension === tension;
  for (let k = 0; k < segments; k++) {
    if (canReuse && sameSegment(reuse.points, points, n, k)) {
      lengths[k] = reuse.lengths[k];
      tables.set(reuse.tables.subarray(k * W, k * W + W), k * W);
      continue;
    }
    lengths[k] = spline.segmentLength(k);
    let total = 0;
    spline.evaluateSegment(_p, k, 0);
    let px = _p[0],
      pz = _p[1];
    tables[k * W] = 0;
    for (let s = 1; s <= TABLE_STEPS; s++) {
      spline.evaluateSegment(_p, k, s / TABLE_STEPS);
      total += len2(_p[0] - px, _p[1] - pz);
      px = _p[0];
      pz = _p[1];
      tables[k * W + s] = total;
    }
    if (total > 0) for (let s = 1; s <= TABLE_STEPS; s++) tables[k * W + s] /= total;
  }
  return { count: n, tension, points: points.slice(), spline, lengths, tables };
}

/** Segment-local parameter u ∈ [0, 1] at arc-length fraction phi of segment k. */
export function segmentParameter(curve: EditCurve, k: number, phi: number): number {
  const W = TABLE_STEPS + 1;
  const t = curve.tables;
  const base = k * W;
  if (t[base + TABLE_STEPS] === 0) return phi <= 0 ? 0 : phi >= 1 ? 1 : phi; // zero length
  if (phi <= 0) return 0;
  if (phi >= 1) return 1;
  let lo = 0,
    hi = TABLE_STEPS;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[base + mid] <= phi) lo = mid;
    else hi = mid;
  }
  const a = t[base + lo],
    b = t[base + hi];
  const f = b > a ? (phi - a) / (b - a) : 0;
  return (lo + f) / TABLE_STEPS;
}

/**
 * Point and heading at arc-length fraction phi of segment k: out[o] = x, out[o+1] = z,
 * out[o+2] = heading (yaw of the tangent, direction (sin h, cos h)). Where the tangent
 * vanishes (coincident control points) the heading is the chord's, else 0. With `cs`, also
 * cs[co] = cos h and cs[co+1] = sin h, from the unit tangent (no cos / sin of h).
 */
export function pointAtFraction(
  out: Float64Array,
  o: number,
  curve: EditCurve,
  k: number,
  phi: number,
  cs: Float64Array | null = null,
  co = 0,
): Float64Array {
  const u = segmentParameter(curve, k, phi);
  curve.spline.evaluateSegment(_p, k, u);
  curve.spline.derivativeSegment(_d, k, u);
  out[o] = _p[0];
  out[o + 1] = _p[1];
  let dx = _d[0],
    dz = _d[1];
  if (dx === 0 && dz === 0) {
    const P = curve.points;
    const a = Math.max(0, k - 1),
      b = Math.min(curve.count - 1, k + 2);
    dx = P[b * 2] - P[a * 2];
    dz = P[b * 2 + 1] - P[a * 2 + 1];
  }
  out[o + 2] = dx === 0 && dz === 0 ? 0 : Math.atan2(dx, dz);
  if (cs !== null) {
    const len = Math.sqrt(dx * dx + dz * dz);
    cs[co] = len > 0 ? dz / len : 1;
    cs[co + 1] = len > 0 ? dx / len : 0;
  }
  return out;
}

/** The curve sampled densely for rendering: ((N−1)·perSegment + 1)×2, i = m*2. */
export function sampleCurve(curve: EditCurve, perSegment = 32): Float64Array {
  const segments = curve.count - 1;
  if (segments < 1) return curve.points.slice();
  const M = segments * perSegment + 1;
  const out = new Float64Array(M * 2); // M×2, i = m*2
  for (let m = 0; m < M; m++) {
    curve.spline.evaluate(_p, Math.min(segments, m / perSegment));
    out[m * 2] = _p[0];
    out[m * 2 + 1] = _p[1];
  }
  return out;
}
