/**
 * The fixed edits of `npm run quality` (issue 4), shared with the tests that hold the
 * footpath method to its targets on real clips: bend the middle handles sideways by 15 % of
 * the path length, pull the end handle back / push it out by 20 %, an S-curve.
 */
import type { Analysis } from '../src/core/analysis/types';
import type { HandleMove } from '../src/core/doc/types';
import { editBase } from '../src/core/edit/base';
import { RAD2DEG } from '../src/core/math/euler';
import { yawOf } from '../src/core/math/quat';
import { rootTrack, type RootTrack } from '../src/core/metrics/direction';
import type { Motion } from '../src/core/motion/types';

export interface NamedEdit {
  readonly name: string;
  readonly moves: (a: Analysis) => HandleMove[];
}

/** Unit normal (left of travel) of the control polygon at handle i. */
function normalAt(a: Analysis, i: number): [number, number] {
  const p = a.path.controlPoints;
  const N = a.path.controlFrames.length;
  const i0 = Math.max(0, i - 1);
  const i1 = Math.min(N - 1, i + 1);
  const dx = p[i1 * 2] - p[i0 * 2];
  const dz = p[i1 * 2 + 1] - p[i0 * 2 + 1];
  const n = Math.hypot(dx, dz) || 1;
  return [-dz / n, dx / n];
}

const pathLength = (a: Analysis) => a.path.segmentLengths.reduce((s, x) => s + x, 0);

/** Moves the last handle along the last segment's chord by `fraction` of the whole path. */
function endPull(a: Analysis, fraction: number): HandleMove[] {
  const p = a.path.controlPoints;
  const N = a.path.controlFrames.length;
  const dx = p[(N - 1) * 2] - p[(N - 2) * 2];
  const dz = p[(N - 1) * 2 + 1] - p[(N - 2) * 2 + 1];
  const n = Math.hypot(dx, dz) || 1;
  const d = fraction * pathLength(a);
  return [{ index: N - 1, dx: (dx / n) * d, dz: (dz / n) * d }];
}

export const QUALITY_EDITS: readonly NamedEdit[] = [
  {
    name: 'bend 15%',
    moves: (a) => {
      const N = a.path.controlFrames.length;
      const d = 0.15 * pathLength(a);
      const out: HandleMove[] = [];
      for (let i = 1; i < N - 1; i++) {
        const [nx, nz] = normalAt(a, i);
        out.push({ index: i, dx: nx * d, dz: nz * d });
      }
      return out;
    },
  },
  { name: 'shorten 20%', moves: (a) => endPull(a, -0.2) },
  { name: 'lengthen 20%', moves: (a) => endPull(a, 0.2) },
  {
    name: 'S-curve',
    moves: (a) => {
      const N = a.path.controlFrames.length;
      const d = 0.1 * pathLength(a);
      const out: HandleMove[] = [];
      for (let i = 1; i < N - 1; i++) {
        const [nx, nz] = normalAt(a, i);
        const sign = i % 2 ? 1 : -1;
        out.push({ index: i, dx: sign * nx * d, dz: sign * nz * d });
      }
      return out;
    },
  },
];

/**
 * Largest change of an F×2 path's velocity between consecutive frames (a pop of the root on
 * the ground): the quality table's informational "root Δv ×in" column and the tests of it.
 */
export function largestVelocityStep(xz: ArrayLike<number>): number {
  let worst = 0;
  for (let f = 1; f + 1 < xz.length >> 1; f++) {
    const ax = xz[f * 2 + 2] - 2 * xz[f * 2] + xz[f * 2 - 2],
      az = xz[f * 2 + 3] - 2 * xz[f * 2 + 1] + xz[f * 2 - 1];
    worst = Math.max(worst, Math.hypot(ax, az));
  }
  return worst;
}

/**
 * How far the root travels, over its source's travel, in the walk's ends: the output frames
 * playing source frames before the first motion cycle (head) and after the last (tail). The
 * speed ratio measures whole cycles only; these frames take what the cycles leave of a
 * length change. Null for an end with under a fifth of a leg of source travel.
 */
export function endTravelRatios(
  analysis: Analysis,
  rootPath: ArrayLike<number>,
  frameMap: readonly number[],
): [number | null, number | null] {
  const { cycles } = analysis;
  if (cycles.length === 0) return [null, null];
  const arc = analysis.path.arcLength;
  const first = cycles[0].start,
    last = cycles[cycles.length - 1].end;
  const out = [0, 0],
    src = [0, 0];
  for (let o = 1; o < frameMap.length; o++) {
    const a = frameMap[o - 1],
      b = frameMap[o];
    const end = a < first && b < first ? 0 : a >= last && b >= last ? 1 : -1;
    if (end < 0) continue;
    out[end] += Math.hypot(
      rootPath[o * 2] - rootPath[o * 2 - 2],
      rootPath[o * 2 + 1] - rootPath[o * 2 - 1],
    );
    src[end] += Math.abs(arc[b] - arc[a]);
  }
  const ratio = (k: number) => (src[k] >= 0.2 * analysis.legLength ? out[k] / src[k] : null);
  return [ratio(0), ratio(1)];
}

const trackCache = new WeakMap<Motion, RootTrack>();

/**
 * How far the edit turns the body within a stand (edit/base's `stands`: both feet planted,
 * the root swaying on the spot), degrees: over each run of output frames that plays a stand
 * without a seam, the spread (largest minus smallest) of the yaw the edit adds to the motion
 * root (output yaw minus its source frame's); the largest over the stands, or null for a
 * clip without one. A stand the edit leaves standing should hardly turn; one it stretches
 * into a walk turns with the path.
 */
export function standTurnSpread(
  analysis: Analysis,
  output: Motion,
  frameMap: readonly number[],
): number | null {
  const stands = editBase(analysis).stands;
  if (stands.length === 0) return null;
  const source = trackCache.get(analysis.motion) ?? rootTrack(analysis.motion, analysis.motionRoot);
  trackCache.set(analysis.motion, source);
  const out = rootTrack(output, analysis.motionRoot);
  const added = (o: number) => yawOf(out.rot, o * 4) - yawOf(source.rot, frameMap[o] * 4);
  let worst = 0;
  for (let r = 0; r < stands.length; r += 2) {
    const inStand = (f: number) => f >= stands[r] && f < stands[r + 1];
    let turned = 0,
      lo = 0,
      hi = 0;
    for (let o = 0; o < frameMap.length; o++) {
      if (!inStand(frameMap[o])) continue;
      const d = frameMap[o] - (o > 0 ? frameMap[o - 1] : -2);
      if (o > 0 && inStand(frameMap[o - 1]) && d >= 0 && d <= 1) {
        const step = added(o) - added(o - 1);
        turned += Math.atan2(Math.sin(step), Math.cos(step));
        lo = Math.min(lo, turned);
        hi = Math.max(hi, turned);
      } else turned = lo = hi = 0; // a new run: at a seam or where the stand begins
      worst = Math.max(worst, hi - lo);
    }
  }
  return worst * RAD2DEG;
}
