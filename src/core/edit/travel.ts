/**
 * Root travel for in-place motion (a treadmill or "in place" export): the root is moved so
 * that every planted foot stands still, which is how far the walk would have gone on a still
 * floor. Optionally the clip, when it is one seamless cycle, is repeated first. The result is
 * an ordinary travelling clip whose path applyEdit can reshape (it refuses in-place motion).
 */
import type { Analysis } from '../analysis/types';
import type { Interval } from '../gait/types';
import { angleBetween, conjugate, rotateVec3, yawOf } from '../math/quat';
import { restLevels } from '../gait/contacts';
import { jointChainPositions } from '../motion/fk';
import type { Motion } from '../motion/types';
import { EditError } from './errors';
import { angleDiff } from './placement';

export interface TravelOptions {
  /** How many times the cycle is walked (default 1: the clip as it is). */
  readonly loops?: number;
}

export interface TravelResult {
  readonly motion: Motion;
  /** Ground distance the root covers, clip units. */
  readonly travel: number;
  /** Frames where some foot was planted (the rest carry the travel on by interpolation). */
  readonly plantedFrames: number;
}

/** Most loops `withRootTravel` makes (the output grows by one clip length per loop). */
export const MAX_LOOPS = 64;
/** A loop may turn the body by at most this much (degrees): each loop is walked unturned. */
const MAX_LOOP_TURN_DEG = 10;
/** The seam of a loop may change the pose by this many typical (median) frame changes. */
const SEAM_STEPS = 2;
/** Under this many typical frame changes the last frame repeats the first: played once. */
const CLOSED_LOOP_STEPS = 0.25;

/**
 * Whether withRootTravel has something to work with: in-place motion whose planted feet
 * slide as on a treadmill (contacts.floorVelocity). Looping may still be refused.
 */
export function canWalk(analysis: Analysis): boolean {
  const belt = analysis.contacts?.floorVelocity ?? [0, 0];
  return analysis.inPlace === true && analysis.feet !== null && (belt[0] !== 0 || belt[1] !== 0);
}

/** 1 at the frames of the intervals. */
function mark(flags: Uint8Array, intervals: readonly Interval[]): void {
  for (const [a, b] of intervals) flags.fill(1, Math.max(0, a), Math.min(flags.length, b));
}

/**
 * The ground step (x, z) the root must take from frame a to frame b so that the stance foot
 * stays put, into out[o..]: minus the displacement of the foot planted longest at a (a foot
 * just landed still rocks onto its heel), at its point planted at both frames nearest its
 * rest height (the ankle while the foot is flat, the toe once the heel rises and the ankle
 * rolls forward). False when no foot is planted at both.
 */
type StanceStep = (a: number, b: number, out: Float64Array, o: number) => boolean;

function stanceStepper(analysis: Analysis): StanceStep {
  const F = analysis.motion.frameCount;
  const contacts = analysis.contacts!;
  const pos = analysis.footPositions; // F×4×3: left ankle, left toe, right ankle, right toe
  const pinned = [contacts.left.heel, contacts.left.toe, contacts.right.heel, contacts.right.toe];
  const flags = pinned.map((intervals) => {
    const f = new Uint8Array(F);
    mark(f, intervals);
    return f;
  });
  const first = analysis.firstFrame ?? 0;
  const levels = restLevels(pos, F, first, analysis.params.contactHeight * analysis.legLength);
  // Per side, the first frame of the contact holding each frame (−1 in swing).
  const since = [contacts.left.intervals, contacts.right.intervals].map((intervals) => {
    const out = new Int32Array(F).fill(-1);
    for (const [a, b] of intervals) out.fill(Math.max(0, a), Math.max(0, a), Math.min(F, b));
    return out;
  });
  const lift = (f: number, k: number): number => pos[(f * 4 + k) * 3 + 1] - levels[k];
  return (a, b, out, o) => {
    let best = -1;
    let bestSince = F;
    for (let side = 0; side < 2; side++) {
      const from = since[side][a];
      if (from < 0 || from >= bestSince) continue;
      let point = -1;
      for (const k of [side * 2, side * 2 + 1]) {
        if (flags[k][a] !== 1 || flags[k][b] !== 1) continue;
        if (point < 0 || lift(b, k) < lift(b, point)) point = k;
      }
      if (point < 0) continue;
      best = point;
      bestSince = from;
    }
    if (best < 0) return false;
    out[o] = -(pos[(b * 4 + best) * 3] - pos[(a * 4 + best) * 3]);
    out[o + 1] = -(pos[(b * 4 + best) * 3 + 2] - pos[(a * 4 + best) * 3 + 2]);
    return true;
  };
}

/**
 * Per source frame f > first, the stance step from f − 1 to f (stanceStepper); frames with
 * no planted foot take the step linearly between the planted frames either side (the
 * nearest one's before the first and after the last); NaN where no frame is planted.
 */
function plantedSteps(
  analysis: Analysis,
  stanceStep: StanceStep,
): { steps: Float64Array; planted: number } {
  const F = analysis.motion.frameCount;
  const first = analysis.firstFrame ?? 0;
  const steps = new Float64Array(F * 2).fill(Number.NaN); // F×2, i = f*2
  let planted = 0;
  for (let f = first + 1; f < F; f++) if (stanceStep(f - 1, f, steps, f * 2)) planted++;
  let prev = -1;
  for (let f = first + 1; f <= F; f++) {
    if (f < F && Number.isNaN(steps[f * 2])) continue;
    const a = prev >= 0 ? prev : f,
      b = f < F ? f : prev;
    if (a >= 0 && a < F && b >= 0) {
      for (let g = Math.max(first + 1, prev + 1); g < f; g++) {
        const t = b === a ? 0 : (g - a) / (b - a);
        for (let c = 0; c < 2; c++) {
          steps[g * 2 + c] = steps[a * 2 + c] + t * (steps[b * 2 + c] - steps[a * 2 + c]);
        }
      }
    }
    prev = f < F ? f : prev;
  }
  return { steps, planted };
}

/** The largest rotation of any joint between two frames of the analysis pose (radians). */
function poseDistance(analysis: Analysis, a: number, b: number): number {
  const { lrot, jointCount: J } = analysis.pose;
  let worst = 0;
  for (let j = 0; j < J; j++) {
    worst = Math.max(worst, angleBetween(lrot, (a * J + j) * 4, lrot, (b * J + j) * 4));
  }
  return worst;
}

/**
 * The in-place clip of `analysis` walked on a still floor: the motion root's translation
 * channels gain the travel that keeps its planted feet still, over `loops` repeats of the
 * clip (which must then be one seamless cycle: its last frame within two typical frame
 * changes of its first, turning less than 10°). Throws EditError when the clip travels already, has no
 * foot contacts or none that slide as on a treadmill (analysis contacts.floorVelocity), or
 * cannot loop.
 */
export function withRootTravel(analysis: Analysis, options: TravelOptions = {}): TravelResult {
  const loops = options.loops ?? 1;
  const { motion } = analysis;
  const F = motion.frameCount;
  const first = analysis.firstFrame ?? 0;
  if (!Number.isInteger(loops) || loops < 1 || loops > MAX_LOOPS) {
    throw new EditError('badLoops', `loops must be an integer in [1, ${MAX_LOOPS}], got ${loops}`);
  }
  if (analysis.inPlace !== true) {
    throw new EditError(
      'notInPlace',
      'the clip travels already: only in-place motion gets root travel',
    );
  }
  if (analysis.contacts === null || analysis.feet === null) {
    throw new EditError('badMotion', 'no foot contacts: nothing to say how far the walk would go');
  }
  const belt = analysis.contacts.floorVelocity ?? [0, 0];
  if (belt[0] === 0 && belt[1] === 0) {
    // Planted feet that stay where they are (a stand, a wave) have no travel to give.
    throw new EditError(
      'badMotion',
      'the planted feet do not slide back (no treadmill walk): there is no travel to restore',
    );
  }
  const stanceStep = stanceStepper(analysis);
  const { steps, planted } = plantedSteps(analysis, stanceStep);
  if (planted === 0) {
    throw new EditError('badMotion', 'no foot stays planted for two frames: no travel to measure');
  }
  const skeleton = motion.skeleton;
  const root = skeleton.joints[analysis.motionRoot];
  const positionColumn = [0, 1, 2].map((axis) => {
    const n = root.channels.indexOf(axis as 0 | 1 | 2);
    return n < 0 ? -1 : root.channelStart + n;
  });
  const parent = root.parent;
  if (positionColumn[0] < 0 || positionColumn[2] < 0 || (parent >= 0 && positionColumn[1] < 0)) {
    throw new EditError(
      'badMotion',
      `the motion root ${root.name} has no ${parent >= 0 ? 'X, Y and Z' : 'X and Z'} position channels to carry the travel`,
    );
  }

  // Each extra loop replays first.. F − 1, or first + 1.. F − 1 when the last frame repeats
  // the first (a loop exported closed); the seam's step is the stance foot's from F − 1 to
  // first, or first → first + 1's when they repeat.
  let loopStart = first;
  const seamStep = new Float64Array(2);
  if (loops > 1) {
    if (F - first < 3) throw new EditError('badLoops', 'too few frames to loop');
    const own: number[] = [];
    for (let f = first + 1; f < F; f++) own.push(poseDistance(analysis, f - 1, f));
    own.sort((x, y) => x - y);
    const typical = own[own.length >> 1];
    const seam = poseDistance(analysis, F - 1, first);
    const deg = (r: number) => ((r * 180) / Math.PI).toFixed(1);
    if (seam > SEAM_STEPS * typical + 1e-9) {
      throw new EditError(
        'badLoops',
        `the last frame is ${deg(seam)}° from the first (a frame's typical change is ${deg(typical)}°): not one seamless cycle to loop`,
      );
    }
    if (seam <= CLOSED_LOOP_STEPS * typical) loopStart = first + 1;
    else if (!stanceStep(F - 1, first, seamStep, 0)) {
      seamStep[0] = 0.5 * (steps[(F - 1) * 2] + steps[(first + 1) * 2]);
      seamStep[1] = 0.5 * (steps[(F - 1) * 2 + 1] + steps[(first + 1) * 2 + 1]);
    }
    const rootRot = new Float64Array(F * 4);
    jointChainPositions(
      skeleton,
      analysis.pose,
      Int32Array.of(analysis.motionRoot),
      0,
      F,
      undefined,
      rootRot,
    );
    const turn =
      (angleDiff(yawOf(rootRot, (F - 1) * 4), yawOf(rootRot, first * 4)) * 180) / Math.PI;
    if (Math.abs(turn) > MAX_LOOP_TURN_DEG) {
      throw new EditError(
        'badLoops',
        `the cycle turns ${turn.toFixed(0)}°: only a cycle that walks straight (within ${MAX_LOOP_TURN_DEG}°) loops`,
      );
    }
  }
  const loopFrames = F - loopStart;
  const Fo = F + (loops - 1) * loopFrames;
  const source = new Int32Array(Fo);
  for (let o = 0; o < F; o++) source[o] = o;
  for (let o = F; o < Fo; o++) source[o] = loopStart + ((o - F) % loopFrames);

  // The parent's world rotation turns the ground travel into the root's local translation.
  const parentRot = new Float64Array(parent >= 0 ? F * 4 : 0);
  if (parent >= 0) {
    jointChainPositions(skeleton, analysis.pose, Int32Array.of(parent), 0, F, undefined, parentRot);
  }
  const C = skeleton.channelCount;
  const data = new Float64Array(Fo * C);
  const inv = new Float64Array(4);
  const local = new Float64Array(3); // the travel in the parent's frame
  let tx = 0,
    tz = 0,
    travel = 0;
  for (let o = 0; o < Fo; o++) {
    const s = source[o];
    data.set(motion.data.subarray(s * C, (s + 1) * C), o * C);
    if (o > first) {
      const atSeam = o >= F && s === first;
      const sx = atSeam ? seamStep[0] : steps[s * 2],
        sz = atSeam ? seamStep[1] : steps[s * 2 + 1];
      if (Number.isFinite(sx) && Number.isFinite(sz)) {
        tx += sx;
        tz += sz;
        travel += Math.hypot(sx, sz);
      }
    }
    if (parent < 0) {
      data[o * C + positionColumn[0]] += tx;
      data[o * C + positionColumn[2]] += tz;
    } else {
      conjugate(inv, 0, parentRot, s * 4);
      local[0] = tx;
      local[1] = 0;
      local[2] = tz;
      rotateVec3(local, 0, inv, 0, local, 0);
      for (let c = 0; c < 3; c++) data[o * C + positionColumn[c]] += local[c];
    }
  }
  return {
    motion: { skeleton, frameCount: Fo, frameTime: motion.frameTime, data },
    travel,
    plantedFrames: planted,
  };
}
