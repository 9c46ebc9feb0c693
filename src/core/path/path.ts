/**
 * The editable ground path (paper §3.1–3.2, §3.4 step 1–2).
 *
 * - Fine path: the motion root's (x, z) at every frame. The paper puts a Cardinal control
 *   point at every frame; at a control point the Cardinal tangent is ½(1−t)(p[k+1] − p[k−1])
 *   (eq. 3), so the slope of that spline at frame f is the central difference of the root
 *   positions — which is what `heading` is built from, without building a 2752-point spline.
 * - Heading smoothing: the pelvis sways sideways once per stride, which swings the raw
 *   per-frame slope by ±10° on a straight walk. The heading is the direction of the central
 *   difference over ±HEADING_HALF_WINDOW_S (≈ one stride in total), i.e. the slope of the
 *   fine path averaged over a cycle. Where the root moves slower than `minSpeed` over that
 *   window (standing, walking in place) the travel direction is undefined: the heading
 *   there is the body's facing when given, else the nearest defined heading.
 * - Arc length: cumulative polyline length through the per-frame points (at one point per
 *   frame it differs from the per-frame spline's length by far less than mocap noise).
 * - Editing control points at controlFrames(n, N), the editing spline through them
 *   (Cardinal, params.tension), and its segment lengths AB.
 */
import type { AnalysisParams } from '../gait/types';
import { headingOf } from '../math/angle';
import { CardinalSpline } from '../math/spline';
import { PathError } from './errors';
import type { PathModel } from './types';

/** Half-width of the heading window, seconds (≈ half a walking stride). */
export const HEADING_HALF_WINDOW_S = 0.5;

/**
 * Frames of the N editing control points (paper §3.2), 0-based.
 *
 * The paper numbers frames from 1: C = frame 1, D = frame n, and n_i = (i−1)·⌈n/(N−1)⌉ for
 * i = 2..N−1 are 1-based frame numbers — for n = 740, N = 4: ⌈740/3⌉ = 247, so frames 247
 * and 494, exactly the paper's A and B. In 0-based indices: 0, n_i − 1, n − 1, i.e.
 * 0, 246, 493, 739.
 *
 * When N is large for n the formula runs past the last frame ((N−2)·⌈n/(N−1)⌉ ≥ n, e.g.
 * n = 10, N = 8); then the interior frames are spaced evenly instead,
 * round((i−1)·(n−1)/(N−1)), which stays strictly increasing for n ≥ N.
 *
 * @throws PathError `tooFewControls` if N < 2, `tooFewFrames` if n < N.
 */
export function controlFrames(n: number, N: number): number[] {
  if (!Number.isInteger(N) || N < 2) {
    throw new PathError('tooFewControls', `need at least 2 control points, got ${N}`);
  }
  if (!Number.isInteger(n) || n < N) {
    throw new PathError('tooFewFrames', `${n} frames cannot hold ${N} control points`);
  }
  const step = Math.ceil(n / (N - 1));
  const out = [0];
  const paperFits = (N - 2) * step - 1 < n - 1 && step - 1 > 0;
  for (let i = 2; i <= N - 1; i++) {
    out.push(paperFits ? (i - 1) * step - 1 : Math.round(((i - 1) * (n - 1)) / (N - 1)));
  }
  out.push(n - 1);
  return out;
}

export interface PathOptions {
  /**
   * Body facing per frame (radians, same convention as heading), used where the root does not
   * travel. Omitted: the nearest travelling frame's heading is used.
   */
  readonly facing?: Float64Array;
  /** Below this root speed (clip units per second) the travel direction is undefined. */
  readonly minSpeed?: number;
  /** First frame that is motion (e.g. 1 after a T-pose frame 0); earlier frames copy it. */
  readonly firstFrame?: number;
  /** Heading window half-width, seconds; 0 gives the raw per-frame spline slope. */
  readonly headingHalfWindowS?: number;
}

/** What buildPath knows beyond PathModel: which frames had a travel direction. */
export interface PathDetail {
  readonly path: PathModel;
  /** 1 where the heading comes from the root's travel, 0 where it was filled. F values. */
  readonly travelling: Uint8Array;
}

/**
 * Builds the path model of a clip (paper §3.1–3.2) from the motion root's ground positions.
 * @param rootXZ F×2, i = f*2: the motion root's (x, z) per frame (not modified).
 */
export function buildPath(
  rootXZ: Float64Array,
  frameCount: number,
  frameTime: number,
  params: Pick<AnalysisParams, 'controls' | 'tension'>,
  options: PathOptions = {},
): PathModel {
  return buildPathDetail(rootXZ, frameCount, frameTime, params, options).path;
}

/** buildPath, also returning which frames travel. */
export function buildPathDetail(
  rootXZ: Float64Array,
  frameCount: number,
  frameTime: number,
  params: Pick<AnalysisParams, 'controls' | 'tension'>,
  options: PathOptions = {},
): PathDetail {
  const F = frameCount;
  const points = rootXZ.slice(0, F * 2); // F×2, i = f*2
  const first = Math.min(Math.max(0, options.firstFrame ?? 0), Math.max(0, F - 1));
  for (let f = 0; f < first; f++) {
    points[f * 2] = points[first * 2];
    points[f * 2 + 1] = points[first * 2 + 1];
  }
  const halfWindowS = options.headingHalfWindowS ?? HEADING_HALF_WINDOW_S;
  const halfWindow = Math.max(1, Math.round(halfWindowS / frameTime));
  const { heading, travelling } = pathHeading(
    points,
    F,
    frameTime,
    halfWindow,
    options.minSpeed ?? 0,
    options.facing,
  );

  const arcLength = new Float64Array(F);
  for (let f = 1; f < F; f++) {
    arcLength[f] =
      arcLength[f - 1] +
      Math.hypot(points[f * 2] - points[f * 2 - 2], points[f * 2 + 1] - points[f * 2 - 1]);
  }

  const N = Math.min(params.controls, F);
  const frames = F >= 2 ? controlFrames(F, Math.max(2, N)) : F === 1 ? [0] : [];
  const controlPoints = new Float64Array(frames.length * 2); // N×2, i = k*2
  frames.forEach((f, k) => {
    controlPoints[k * 2] = points[f * 2];
    controlPoints[k * 2 + 1] = points[f * 2 + 1];
  });
  const segmentLengths: number[] = [];
  if (frames.length >= 2) {
    const spline = new CardinalSpline(controlPoints, params.tension);
    for (let k = 0; k + 1 < frames.length; k++) {
      // A segment whose four defining points coincide (a static root) has length 0; asking
      // the adaptive quadrature for it would chase rounding noise to its depth limit.
      segmentLengths.push(degenerateSegment(controlPoints, k) ? 0 : spline.segmentLength(k));
    }
  }

  const slope = new Float64Array(F);
  for (let f = 0; f < F; f++) slope[f] = slopeFromHeading(heading[f]);

  return {
    path: {
      points,
      heading,
      arcLength,
      controlFrames: frames,
      controlPoints,
      segmentLengths,
      slopeZeroFrames: slopeZeroFrames(heading, travelling, first),
      slope,
    },
    travelling,
  };
}

/** True when control points k−1 … k+2 (clamped) are all within rounding of each other. */
function degenerateSegment(points: Float64Array, k: number): boolean {
  const N = points.length >> 1;
  let spread = 0;
  let scale = 1;
  for (let i = Math.max(0, k - 1); i <= Math.min(N - 1, k + 2); i++) {
    spread = Math.max(
      spread,
      Math.abs(points[i * 2] - points[k * 2]),
      Math.abs(points[i * 2 + 1] - points[k * 2 + 1]),
    );
    scale = Math.max(scale, Math.abs(points[i * 2]), Math.abs(points[i * 2 + 1]));
  }
  return spread <= 1e-12 * scale;
}

/**
 * Heading per frame (paper §3.1 step 1: the slope of the path is the motion direction),
 * from the central difference over ±halfWindow frames (one-sided at the ends).
 */
export function pathHeading(
  points: Float64Array,
  frameCount: number,
  frameTime: number,
  halfWindow: number,
  minSpeed: number,
  facing?: Float64Array,
): { heading: Float64Array; travelling: Uint8Array } {
  const F = frameCount;
  const heading = new Float64Array(F);
  const travelling = new Uint8Array(F);
  for (let f = 0; f < F; f++) {
    const a = Math.max(0, f - halfWindow);
    const b = Math.min(F - 1, f + halfWindow);
    const dx = points[b * 2] - points[a * 2];
    const dz = points[b * 2 + 1] - points[a * 2 + 1];
    const distance = Math.hypot(dx, dz);
    if (b > a && distance > 0 && distance >= minSpeed * (b - a) * frameTime) {
      heading[f] = headingOf(dx, dz);
      travelling[f] = 1;
    }
  }
  fillHeading(heading, travelling, facing);
  return { heading, travelling };
}

/** Fills frames without travel: facing when given, else the nearest travelling frame, else 0. */
function fillHeading(heading: Float64Array, travelling: Uint8Array, facing?: Float64Array): void {
  const F = heading.length;
  if (facing && facing.length >= F) {
    for (let f = 0; f < F; f++) if (!travelling[f]) heading[f] = facing[f];
    return;
  }
  let last = -1;
  for (let f = 0; f < F; f++) {
    if (travelling[f]) {
      // back-fill the run before the first travelling frame, or split a gap between two
      for (let g = last + 1; g < f; g++) {
        heading[g] = last < 0 || g - last > f - g ? heading[f] : heading[last];
      }
      last = f;
    }
  }
  for (let g = last + 1; g < F; g++) heading[g] = last < 0 ? 0 : heading[last];
}

/**
 * The paper's slope k = dz/dx of the path at heading h, where the direction is
 * (dx, dz) = (sin h, cos h). ±Infinity when moving exactly along z (never NaN).
 */
export function slopeFromHeading(h: number): number {
  return Math.cos(h) / Math.sin(h);
}

/**
 * Frames where the slope dz/dx of the path is 0 (paper §3.4 step 1): where dz changes sign
 * between consecutive travelling frames (dz/dx also changes sign through ∞ where dx does, but
 * that is not a zero). Of the two frames around the crossing, the one nearer to 0 is listed.
 */
export function slopeZeroFrames(
  heading: Float64Array,
  travelling: Uint8Array,
  firstFrame = 0,
): number[] {
  const out: number[] = [];
  for (let f = Math.max(1, firstFrame + 1); f < heading.length; f++) {
    if (!travelling[f] || !travelling[f - 1]) continue;
    const dzPrev = Math.cos(heading[f - 1]);
    const dz = Math.cos(heading[f]);
    if (dz === 0 && dzPrev !== 0) out.push(f);
    else if (dzPrev * dz < 0) {
      const pick = Math.abs(dzPrev) < Math.abs(dz) ? f - 1 : f;
      if (out[out.length - 1] !== pick) out.push(pick);
    }
  }
  return out;
}

export interface SlopeSignTest {
  /** True when the edited path's slopes at frame ± m have opposite signs and both changed. */
  readonly fires: boolean;
  /** The two frames tested, frame − m and frame + m (clamped to the clip by the callers' slopes). */
  readonly frames: readonly [number, number];
  /** k_i1, k_i2 on the original path. */
  readonly original: readonly [number, number];
  /** k'_i1, k'_i2 on the edited path. */
  readonly edited: readonly [number, number];
}

/**
 * Paper §3.4 step 2: around a slope-zero frame p_i of the original path, take the frames
 * ±m away (5 ≤ m ≤ 10 in the paper); the test fires when the edited slopes k'_i1, k'_i2 are
 * one positive and one negative and both differ from the original k_i1, k_i2. The edit step
 * then goes on to §3.4 steps 3–4 (the nearest control points and the length test).
 */
export function slopeSignTest(
  originalSlopeAt: (frame: number) => number,
  editedSlopeAt: (frame: number) => number,
  frame: number,
  m: number,
): SlopeSignTest {
  const f1 = frame - m;
  const f2 = frame + m;
  const k1 = originalSlopeAt(f1);
  const k2 = originalSlopeAt(f2);
  const e1 = editedSlopeAt(f1);
  const e2 = editedSlopeAt(f2);
  const oppositeSigns = (e1 > 0 && e2 < 0) || (e1 < 0 && e2 > 0);
  return {
    fires: oppositeSigns && differs(k1, e1) && differs(k2, e2),
    frames: [f1, f2],
    original: [k1, k2],
    edited: [e1, e2],
  };
}

function differs(a: number, b: number): boolean {
  if (a === b) return false;
  if (!Number.isFinite(a) || !Number.isFinite(b)) return true;
  const scale = Math.max(1, Math.abs(a), Math.abs(b));
  return Math.abs(a - b) > 1e-9 * scale;
}
