/**
 * Foot contact detection: paper eq. (7) `|d·n| ≤ H`, made to work on real clips (design §2.7).
 *
 * Eq. (7) alone (height of the foot above y = 0 under a fixed H) fails on real data: the floor
 * is rarely at y = 0, units differ per file, a swinging foot skims the floor, and markers
 * jitter around the threshold. So, per clip:
 *
 * 1. Ground: each foot point's rest level is a low percentile of its own height over the
 *    clip (the ankle joint rests higher than the toe joint), guarded so that a foot held up
 *    for the whole clip is judged against the other foot's level. `groundY` is the lowest
 *    rest level.
 * 2. Height AND speed, both scaled by leg length (H = contactHeight·leg, V = contactSpeed·leg
 *    per second): a point is planted when it is low and still. Still is judged one-sided, so
 *    the boundaries land on the right frame: a touch-down is the first frame from which the
 *    point stays put (forward difference), a lift-off the first frame it has moved to
 *    (backward difference). Speed is horizontal plus vertical: a toe 2 cm up and dropping
 *    fast is not planted yet.
 * 3. Hysteresis: a point enters contact under (H, V) and leaves it only above
 *    (EXIT_FACTOR·H, EXIT_FACTOR·V), so jitter around a threshold does not chatter.
 * 4. Gaps shorter than MIN_GAP_S are filled, then contacts shorter than MIN_CONTACT_S dropped.
 * 5. Heel (ankle) and toe are detected separately; the foot is in contact when either is
 *    (heel strike → flat → toe off is one contact).
 * 6. Treadmill clips (walking in place): the planted foot slides backwards at the walking
 *    speed, so "still" is measured against the floor's own velocity — the median horizontal
 *    velocity of the lowest foot point over the clip, which is ≈ 0 on a normal clip (set to
 *    exactly 0 below BELT_MIN_SPEED leg lengths per second).
 *
 * Frames before `firstFrame` (e.g. the T-pose that cgspeed's conversions put at frame 0) are
 * not motion: they are never in contact and do not enter the ground estimate.
 */
import { quantile } from '../math/quantile';
import type { AnalysisParams, Contacts, FootContacts, Interval } from './types';

/** Leave contact only above this multiple of the enter thresholds (hysteresis). */
export const EXIT_FACTOR = 1.5;
/**
 * Off-ground runs shorter than this (seconds) inside a contact are filled: a swing lasts
 * ≥ 0.25 s even when running, a quick slide or a threshold flicker far less.
 */
export const MIN_GAP_S = 0.1;
/** Contacts shorter than this (seconds) are dropped. */
export const MIN_CONTACT_S = 0.05;
/** Low percentile of a point's height taken as its rest level on the ground. */
export const GROUND_PERCENTILE = 0.05;
/** A floor velocity below this (leg lengths per second) is taken as a still floor. */
export const BELT_MIN_SPEED = 0.2;
/** Span of the one-sided speed estimate in seconds (at least 1 frame). */
export const SPEED_HALF_WINDOW_S = 1 / 120;

export interface ContactOptions {
  /** First frame that is motion; earlier frames are never contacts (default 0). */
  readonly firstFrame?: number;
}

/** Foot point k in footPositions: 0 left ankle, 1 left toe, 2 right ankle, 3 right toe. */
const POINTS = 4;

/**
 * Detects the foot contacts of a clip (paper eq. 7 with design §2.7's additions).
 *
 * @param footPositions F×4×3, i = (f*4 + k)*3, k = 0 left ankle, 1 left toe, 2 right ankle,
 *   3 right toe (world positions, clip units, Y up).
 * @param legLength hip-to-ground length in clip units (> 0): scales both thresholds.
 */
export function detectContacts(
  footPositions: Float64Array,
  frameCount: number,
  frameTime: number,
  legLength: number,
  params: Pick<AnalysisParams, 'contactHeight' | 'contactSpeed'>,
  options: ContactOptions = {},
): Contacts {
  const first = Math.min(Math.max(0, options.firstFrame ?? 0), frameCount);
  const empty: FootContacts = { intervals: [], heel: [], toe: [] };
  if (frameCount - first < 2 || !(legLength > 0) || !(frameTime > 0)) {
    return {
      left: empty,
      right: empty,
      groundY: lowestFootY(footPositions, first),
      floorVelocity: [0, 0],
    };
  }

  const heightOn = params.contactHeight * legLength;
  const speedOn = params.contactSpeed * legLength;
  const levels = restLevels(footPositions, frameCount, first, heightOn);
  const halfWindow = Math.max(1, Math.round(SPEED_HALF_WINDOW_S / frameTime));
  const minGap = Math.max(1, Math.round(MIN_GAP_S / frameTime));
  const minContact = Math.max(1, Math.round(MIN_CONTACT_S / frameTime));

  const belt = floorVelocity(
    footPositions,
    frameCount,
    first,
    levels,
    heightOn,
    frameTime,
    halfWindow,
  );
  const beltSpeed = Math.hypot(belt[0], belt[1]);
  if (
    beltSpeed < BELT_MIN_SPEED * legLength ||
    feetTravelSpeed(footPositions, frameCount, first, frameTime) > 0.5 * beltSpeed
  ) {
    belt.fill(0); // a still floor, or feet that travel with the body: not a treadmill
  }

  const perPoint: Interval[][] = [];
  for (let k = 0; k < POINTS; k++) {
    const raw = pointContacts(
      footPositions,
      frameCount,
      first,
      k,
      levels[k],
      heightOn,
      speedOn,
      frameTime,
      halfWindow,
      belt,
    );
    perPoint.push(dropShort(fillGaps(raw, minGap), minContact));
  }

  const foot = (heel: Interval[], toe: Interval[]): FootContacts => {
    const united = fillGaps(unionIntervals(heel, toe), minGap);
    return { heel, toe, intervals: dropShort(united, minContact) };
  };
  let groundY = Infinity;
  for (let k = 0; k < POINTS; k++) groundY = Math.min(groundY, levels[k]);
  return {
    left: foot(perPoint[0], perPoint[1]),
    right: foot(perPoint[2], perPoint[3]),
    groundY,
    floorVelocity: [belt[0], belt[1]],
  };
}

function lowestFootY(footPositions: Float64Array, frame: number): number {
  const base = frame * POINTS * 3;
  if (footPositions.length < base + POINTS * 3) return 0;
  let low = Infinity;
  for (let k = 0; k < POINTS; k++) low = Math.min(low, footPositions[base + k * 3 + 1]);
  return low;
}

/** Net horizontal speed of the feet over the motion frames (mean of the four points). */
function feetTravelSpeed(
  footPositions: Float64Array,
  frameCount: number,
  first: number,
  frameTime: number,
): number {
  let dx = 0;
  let dz = 0;
  for (let k = 0; k < POINTS; k++) {
    const a = (first * POINTS + k) * 3;
    const b = ((frameCount - 1) * POINTS + k) * 3;
    dx += (footPositions[b] - footPositions[a]) / POINTS;
    dz += (footPositions[b + 2] - footPositions[a + 2]) / POINTS;
  }
  return Math.hypot(dx, dz) / ((frameCount - 1 - first) * frameTime);
}

/**
 * The floor's horizontal velocity (clip units per second): per frame, the velocity of the
 * foot point lowest above its rest level, over the frames where that point is within `height`
 * of the floor (so flight phases do not count); the per-axis median.
 */
export function floorVelocity(
  footPositions: Float64Array,
  frameCount: number,
  first: number,
  levels: Float64Array,
  height: number,
  frameTime: number,
  halfWindow: number,
): Float64Array {
  const vx: number[] = [];
  const vz: number[] = [];
  for (let f = first; f < frameCount; f++) {
    let lowest = 0;
    let low = Infinity;
    for (let k = 0; k < POINTS; k++) {
      const h = footPositions[(f * POINTS + k) * 3 + 1] - levels[k];
      if (h < low) {
        low = h;
        lowest = k;
      }
    }
    const a = Math.max(first, f - halfWindow);
    const b = Math.min(frameCount - 1, f + halfWindow);
    if (b <= a || low > height) continue;
    const ia = (a * POINTS + lowest) * 3;
    const ib = (b * POINTS + lowest) * 3;
    vx.push((footPositions[ib] - footPositions[ia]) / ((b - a) * frameTime));
    vz.push((footPositions[ib + 2] - footPositions[ia + 2]) / ((b - a) * frameTime));
  }
  return Float64Array.of(quantile(vx, 0.5), quantile(vz, 0.5));
}

/**
 * Rest level of each foot point: the GROUND_PERCENTILE height of that point over the motion
 * frames. A point whose level sits more than `tolerance` above the same point of the other
 * foot (a foot held up all clip long) takes the other foot's level instead.
 */
export function restLevels(
  footPositions: Float64Array,
  frameCount: number,
  first: number,
  tolerance: number,
): Float64Array {
  const n = frameCount - first;
  const heights = new Float64Array(n);
  const levels = new Float64Array(POINTS);
  for (let k = 0; k < POINTS; k++) {
    for (let f = first; f < frameCount; f++)
      heights[f - first] = footPositions[(f * POINTS + k) * 3 + 1];
    levels[k] = quantile(heights, GROUND_PERCENTILE);
  }
  for (let k = 0; k < 2; k++) {
    const lowest = Math.min(levels[k], levels[k + 2]);
    if (levels[k] - lowest > tolerance) levels[k] = lowest;
    if (levels[k + 2] - lowest > tolerance) levels[k + 2] = lowest;
  }
  return levels;
}

/** Raw contacts of one foot point under the two thresholds with hysteresis. */
function pointContacts(
  footPositions: Float64Array,
  frameCount: number,
  first: number,
  k: number,
  level: number,
  heightOn: number,
  speedOn: number,
  frameTime: number,
  halfWindow: number,
  belt: Float64Array,
): Interval[] {
  const heightOff = heightOn * EXIT_FACTOR;
  const speedOff = speedOn * EXIT_FACTOR;
  const out: Interval[] = [];
  let start = -1;
  for (let f = first; f < frameCount; f++) {
    const i = (f * POINTS + k) * 3;
    const height = footPositions[i + 1] - level;
    if (start < 0) {
      // touch-down: the first frame from which the point stays low and still
      const ahead = Math.min(frameCount - 1, f + halfWindow);
      const speed = pointSpeed(footPositions, k, f, ahead, frameTime, belt);
      if (height <= heightOn && speed <= speedOn) start = f;
    } else {
      // lift-off: the first frame the point has risen or moved away to
      const behind = Math.max(first, f - halfWindow);
      const speed = pointSpeed(footPositions, k, behind, f, frameTime, belt);
      if (height > heightOff || speed > speedOff) {
        out.push([start, f]);
        start = -1;
      }
    }
  }
  if (start >= 0) out.push([start, frameCount]);
  return out;
}

/**
 * Speed of foot point k between frames a < b relative to the floor (which moves by `belt`
 * horizontally): horizontal and vertical, since a point dropping onto the floor or rising
 * off it is not planted. 0 when a = b.
 */
export function pointSpeed(
  footPositions: Float64Array,
  k: number,
  a: number,
  b: number,
  frameTime: number,
  belt: ArrayLike<number> = [0, 0],
): number {
  if (b <= a) return 0;
  const ia = (a * POINTS + k) * 3;
  const ib = (b * POINTS + k) * 3;
  const dt = (b - a) * frameTime;
  const vx = (footPositions[ib] - footPositions[ia]) / dt - belt[0];
  const vy = (footPositions[ib + 1] - footPositions[ia + 1]) / dt;
  const vz = (footPositions[ib + 2] - footPositions[ia + 2]) / dt - belt[1];
  return Math.hypot(vx, vy, vz);
}

/** Merges intervals separated by fewer than `minGap` frames. Input sorted, disjoint. */
export function fillGaps(intervals: readonly Interval[], minGap: number): Interval[] {
  const out: Interval[] = [];
  for (const [s, e] of intervals) {
    const last = out[out.length - 1];
    if (last && s - last[1] < minGap) last[1] = Math.max(last[1], e);
    else out.push([s, e]);
  }
  return out;
}

/** Drops intervals shorter than `minLength` frames. */
export function dropShort(intervals: readonly Interval[], minLength: number): Interval[] {
  return intervals.filter(([s, e]) => e - s >= minLength).map(([s, e]): Interval => [s, e]);
}

/** Union of two sorted lists of disjoint half-open intervals (touching ones merge). */
export function unionIntervals(a: readonly Interval[], b: readonly Interval[]): Interval[] {
  const all = [...a, ...b].sort((p, q) => p[0] - q[0]);
  const out: Interval[] = [];
  for (const [s, e] of all) {
    const last = out[out.length - 1];
    if (last && s <= last[1]) last[1] = Math.max(last[1], e);
    else out.push([s, e]);
  }
  return out;
}

/** True when frame f lies in one of the (sorted) intervals. */
export function inIntervals(intervals: readonly Interval[], f: number): boolean {
  for (const [s, e] of intervals) {
    if (f < s) return false;
    if (f < e) return true;
  }
  return false;
}
