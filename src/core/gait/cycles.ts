/**
 * Motion cycles and the cycle step length λ (paper §3.2, Fig. 3).
 *
 * A cycle starts at a frame where the left foot begins to lift (a), passes the left landing (b)
 * and the right lift-off (c), and ends at the frame where the right foot begins to land (d):
 * [a, d) half-open, λ = |root(d) − root(a)| in (x, z). Its half-cycles are [a, b) (left) and
 * [c, d) (right).
 *
 * The exact rule (the paper gives only the event order; this makes it precise):
 * - a is a left lift-off; b the first left touch-down after a; c the first right lift-off
 *   after a; d the first right touch-down after c.
 * - Support must alternate:
 *   - the right foot is on the ground at the middle frame of the left swing [a, b), and the
 *     left foot at the middle of the right swing [c, d) (walking: the other foot stands all
 *     swing long; running: its stance is centred on the swing) — a two-foot jump, where both
 *     feet are up together, is not a cycle;
 *   - the right swing may not lie inside the left swing (d > b), and the left foot may not
 *     complete another swing inside the right one (its next touch-down after b is after d) —
 *     a hop on one foot (it lifts and lands again while the other foot is up) is not a cycle.
 * - c may come before b (running: the right foot leaves the ground before the left lands, a
 *   flight phase) or after it (walking: double support).
 * - The cycle lasts at most MAX_CYCLE_S (a step, a long stand, then a step is not a cycle).
 * - Each left stride opens at most one cycle: the next candidate lift-off comes after the left
 *   landing b. In a walk that is after d, so cycles are disjoint; in a run the next left
 *   lift-off precedes the right landing d (flight), so consecutive run cycles overlap by the
 *   flight phase — whoever deletes cycles must pick disjoint ones.
 *
 * General vs special: at each landing (b, d) the heading is compared with the heading at the
 * lift that opened that half-cycle (a, c); the cycle is general when both changes are
 * ≤ turnLimitDeg (paper: 60°), otherwise special.
 */
import type { AnalysisParams, Cycle, GaitEvent, HalfCycle } from './types';
import { angleDifference } from '../math/angle';
import { eventFrames } from './events';

/** Longest span accepted as one motion cycle, seconds. */
export const MAX_CYCLE_S = 4;

const RAD2DEG = 180 / Math.PI;

/** Index of the first of the ascending `frames` that is > after (frames.length if none). */
function upperBound(frames: ArrayLike<number>, after: number): number {
  let lo = 0,
    hi = frames.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (frames[mid] > after) hi = mid;
    else lo = mid + 1;
  }
  return lo;
}

/** First of the ascending `frames` after `after`, -1 if none (binary search: a long clip has thousands). */
function firstAfter(frames: readonly number[], after: number): number {
  const i = upperBound(frames, after);
  return i < frames.length ? frames[i] : -1;
}

/** One side's events in list order (ascending frames): frames and 1 for touch-down, 0 lift-off. */
interface SideEvents {
  readonly frames: number[];
  readonly landing: number[];
}

function sideEvents(events: readonly GaitEvent[], side: GaitEvent['side']): SideEvents {
  const frames: number[] = [];
  const landing: number[] = [];
  for (const e of events) {
    if (e.side !== side) continue;
    frames.push(e.frame);
    landing.push(e.kind === 'touchDown' ? 1 : 0);
  }
  return { frames, landing };
}

/** onGround over a prepared side: the last event at or before frame, else the first event. */
function onGroundAt(side: SideEvents, frame: number): boolean {
  const i = upperBound(side.frames, frame);
  if (i > 0) return side.landing[i - 1] === 1;
  return i < side.frames.length && side.landing[0] === 0;
}

/**
 * Finds the motion cycles (paper §3.2) from the gait events.
 *
 * @param rootXZ motion root (x, z) per frame, F×2, i = f*2.
 * @param heading travel heading per frame, radians (path/types.ts PathModel.heading).
 */
export function findCycles(
  events: readonly GaitEvent[],
  rootXZ: Float64Array,
  heading: Float64Array,
  frameTime: number,
  params: Pick<AnalysisParams, 'turnLimitDeg'>,
): Cycle[] {
  const leftLift = eventFrames(events, 'left', 'liftOff');
  const leftLand = eventFrames(events, 'left', 'touchDown');
  const rightLift = eventFrames(events, 'right', 'liftOff');
  const rightLand = eventFrames(events, 'right', 'touchDown');
  const leftSide = sideEvents(events, 'left');
  const rightSide = sideEvents(events, 'right');
  const maxFrames = MAX_CYCLE_S / frameTime;
  const cycles: Cycle[] = [];
  let earliest = -1;
  for (const a of leftLift) {
    if (a <= earliest) continue;
    const b = firstAfter(leftLand, a);
    const c = firstAfter(rightLift, a);
    if (b < 0 || c < 0) break;
    const d = firstAfter(rightLand, c);
    if (d < 0) break;
    if (d <= b) continue; // the right foot lifted and landed during the left swing: a hop
    const leftNext = firstAfter(leftLand, b);
    if (leftNext >= 0 && leftNext <= d) continue; // the left foot hopped during the right swing
    if (d - a > maxFrames) continue;
    const midLeft = Math.floor((a + b) / 2);
    const midRight = Math.floor((c + d) / 2);
    if (!onGroundAt(rightSide, midLeft) || !onGroundAt(leftSide, midRight)) continue; // a jump
    const left = halfCycle('left', a, b, heading, rootXZ);
    const right = halfCycle('right', c, d, heading, rootXZ);
    const turnDeg =
      Math.abs(left.turnDeg) >= Math.abs(right.turnDeg) ? left.turnDeg : right.turnDeg;
    cycles.push({
      start: a,
      end: d,
      lambda: rootDistance(rootXZ, a, d),
      general: Math.abs(turnDeg) <= params.turnLimitDeg,
      turnDeg,
      halves: [left, right],
    });
    earliest = b;
  }
  return cycles;
}

/**
 * True when the foot on `side` is on the ground at `frame`: its last event at or before the
 * frame is a touch-down, or (no event yet) its first event is a lift-off.
 */
export function onGround(
  events: readonly GaitEvent[],
  side: GaitEvent['side'],
  frame: number,
): boolean {
  return onGroundAt(sideEvents(events, side), frame);
}

function halfCycle(
  side: HalfCycle['side'],
  start: number,
  landing: number,
  heading: Float64Array,
  rootXZ: Float64Array,
): HalfCycle {
  return {
    side,
    start,
    landing,
    turnDeg: angleDifference(heading[landing], heading[start]) * RAD2DEG,
    lambda: rootDistance(rootXZ, start, landing),
  };
}

/** (x, z) distance of the root between frames a and b. */
function rootDistance(rootXZ: Float64Array, a: number, b: number): number {
  return Math.hypot(rootXZ[b * 2] - rootXZ[a * 2], rootXZ[b * 2 + 1] - rootXZ[a * 2 + 1]);
}

export interface StepLength {
  /** Mean λ of the general cycles, the fixed λ, or null (no general cycle, or no travel). */
  readonly lambda: number | null;
  readonly warnings: string[];
  /** True when the general cycles travel less than minLambda: in-place motion. */
  readonly inPlace?: boolean;
}

/**
 * The general motion cycle step length λ used by eq. (2): the fixed value when params.lambda
 * is set, else the mean λ of the general cycles. A clip that walks in place has λ ≈ 0, which
 * would make eq. (2) divide by zero: below `minLambda` (clip units) λ is null with a warning.
 */
export function cycleStepLength(
  cycles: readonly Cycle[],
  params: Pick<AnalysisParams, 'lambda'>,
  minLambda: number,
): StepLength {
  const warnings: string[] = [];
  let sum = 0;
  let count = 0;
  for (const c of cycles) {
    if (!c.general) continue;
    sum += c.lambda;
    count++;
  }
  const mean = count > 0 ? sum / count : 0;
  // Measured whatever λ is used: a fixed λ does not make in-place motion travel.
  const inPlace = count > 0 && mean < minLambda;
  const noTravel = () =>
    warnings.push(
      `no travel: the root moves ${mean.toPrecision(3)} units per cycle (in-place motion), ` +
        'so the path cannot be edited',
    );
  const done = (lambda: number | null): StepLength => {
    if (!inPlace) return { lambda, warnings };
    noTravel();
    return { lambda, warnings, inPlace };
  };
  if (params.lambda !== null) {
    if (params.lambda > 0 && Number.isFinite(params.lambda)) return done(params.lambda);
    warnings.push(`fixed λ ${params.lambda} is not a positive length; measuring it instead`);
  }
  if (count === 0 && cycles.length > 0)
    warnings.push('no general motion cycle (every cycle turns): λ unknown');
  return done(count === 0 || inPlace ? null : mean);
}
