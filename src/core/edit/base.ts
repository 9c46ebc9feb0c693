/**
 * Everything the edit pipeline derives from an Analysis alone, computed once per Analysis
 * (cached in a WeakMap) and shared by every recompute of an edit: the original editing spline,
 * each source frame's path-relative coordinates (Gleicher 2001, design §2.1), world transforms
 * of the motion root and the ankles, contact ids and the splice candidates of design §2.3–4.
 */
import type { Analysis } from '../analysis/types';
import type { Cycle, FootJoints } from '../gait/types';
import { channelLayout, type ChannelLayout } from '../motion/pose';
import { jointChainPositions } from '../motion/fk';
import { angleBetween, fromYaw, multiply, yawOf } from '../math/quat';
import type { Skeleton } from '../motion/types';
import { buildCurve, pointAtFraction, type EditCurve } from './curve';
import { angleDiff } from './placement';

/** A general cycle usable for deletion or insertion: splice source frames [start, end). */
export interface SpliceCandidate {
  readonly segment: number;
  readonly cycle: number;
  /** Number of consecutive cycles the splice spans (from `cycle` on). */
  readonly cycles: number;
  readonly start: number;
  readonly end: number;
  /** Pose mismatch of the join (lower is better): Σ squared joint angles, rad². */
  readonly cost: number;
  /** Fine-path root travel over [start, end), clip units. */
  readonly travel: number;
  /** A control frame lies within `margin` of [start, end) (whole-clip candidates only). */
  readonly nearControl?: boolean;
}

export interface EditBase {
  readonly analysis: Analysis;
  readonly skeleton: Skeleton;
  readonly layout: ChannelLayout;
  readonly frames: number;
  readonly joints: number;
  readonly motionRoot: number;
  /** Parent of the motion root, −1 when it is a BVH ROOT. */
  readonly rootParent: number;
  readonly curve: EditCurve;
  readonly controlFrames: readonly number[];
  /** Per segment k: source frames [segStart[k], segEnd[k]) (the last segment ends at F). */
  readonly segStart: Int32Array;
  readonly segEnd: Int32Array;
  /** Per segment: fine-path arc length between its control frames, clip units. */
  readonly segTravel: Float64Array;
  /** F: segment of each frame; F: arc-length fraction within it (design §2.2). */
  readonly segOf: Int32Array;
  readonly phi: Float64Array;
  /**
   * F×3, i = f*3: the frame's reference on the original spline (x, z, heading). The heading
   * is the tangent's, turned by π past each cusp (`headingDirector`), so it never flips.
   */
  readonly ref: Float64Array;
  /** F: the original spline's own tangent heading at each frame (flipping at its cusps). */
  readonly tangent: Float64Array;
  /**
   * F: `ref`'s heading with the frames around each cusp bridged linearly (`bridgeCusps`): how
   * far a frame that slides along the original path turns with it.
   */
  readonly slideHeading: Float64Array;
  /** F: 1 where `slideHeading` is bridged (not the spline's own). */
  readonly slideBridged: Uint8Array;
  /** [start, end) pairs: the stands, where both feet stay planted for over STAND_HOLD_S. */
  readonly stands: Int32Array;
  /** F×3 / F×4: world position and rotation of the motion root. */
  readonly rootPos: Float64Array;
  readonly rootRot: Float64Array;
  /** F×3, i = f*3: root offset in the reference's tangent frame (lateral, y, along). */
  readonly rel: Float64Array;
  /** F×2, i = f*2: `rel` (lateral, along) averaged over a centred window of one mean cycle. */
  readonly relSlow: Float64Array;
  /**
   * Largest change per frame of the edit's heading offset (edited minus source tangent) that
   * placement lets through, radians: 3° or twice the source spline's fastest turn per frame
   * away from its cusps and from turns over BODY_TURN_FACTOR times the root's fastest yaw step.
   */
  readonly maxTurnStep: number;
  /** Largest |relSlow| (how far the cycle-averaged root strays from the spline), clip units. */
  readonly maxSlowOffset: number;
  /** F×4: root world rotation with the reference heading removed, Yaw(−θ)·q. */
  readonly relRot: Float64Array;
  /** F×3 / F×4: world transform of the motion root's parent (only when rootParent ≥ 0). */
  readonly parentPos: Float64Array;
  readonly parentRot: Float64Array;
  /** [left, right] leg chains, or null without feet. */
  readonly legs: readonly [FootJoints, FootJoints] | null;
  /** F×2×4, i = (f*2 + s)*4: source ankle world rotation. Empty without feet. */
  readonly ankleRot: Float64Array;
  /** F×2×3, i = (f*2 + s)*3: source ankle world position. Empty without feet. */
  readonly anklePos: Float64Array;
  /** F×2, i = f*2 + s: index of the source contact interval holding frame f, −1 in swing. */
  readonly contactId: Int32Array;
  /** F×2, i = f*2 + s: 1 where the toe of side s is in contact (the metric's planted point is the toe). */
  readonly toeContact: Uint8Array;
  /** Frames of the seam blend on each side of a splice (design §2.5: 10 in all at 60 fps). */
  readonly blendHalf: number;
  /** Frames kept clear of control frames by splices. */
  readonly margin: number;
  /** General, plausible cycles per segment with their best splice, cheapest first. */
  readonly candidates: readonly (readonly SpliceCandidate[])[];
  /** The same over the whole clip, ignoring segment boundaries (footpath), cheapest first. */
  readonly globalCandidates: readonly SpliceCandidate[];
  /** How far the clip's ends may be trimmed (footpath): the output keeps source frames within [headTo, tailFrom). */
  readonly trim: { readonly headTo: number; readonly tailFrom: number };
}

/**
 * Both feet planted for longer than this (seconds), the root ending within STAND_CHORD leg
 * lengths of where it began, is a stand: no path tangent to follow.
 */
export const STAND_HOLD_S = 0.3;
/** cmu_131_01's stands move the root 0.06–0.09 leg; cmu_01_01's crouches between jumps 0.16–0.55. */
export const STAND_CHORD = 0.1;

/** A spline turn faster than this many times the root's own fastest yaw step is no turn the body took. */
const BODY_TURN_FACTOR = 4;

const cache = new WeakMap<Analysis, EditBase>();

/** The EditBase of an analysis (cached per Analysis object). */
export function editBase(analysis: Analysis): EditBase {
  const hit = cache.get(analysis);
  if (hit) return hit;
  const base = buildBase(analysis);
  cache.set(analysis, base);
  return base;
}

const _yaw = new Float64Array(4);

function buildBase(analysis: Analysis): EditBase {
  const { motion, pose, path } = analysis;
  const skeleton = motion.skeleton;
  const layout = channelLayout(skeleton);
  const F = motion.frameCount;
  const J = skeleton.joints.length;
  const m = analysis.motionRoot;
  const rootParent = F > 0 ? skeleton.joints[m].parent : -1;
  const curve = buildCurve(path.controlPoints, analysis.params.tension);
  const cf = path.controlFrames;
  const S = Math.max(0, cf.length - 1);
  const segStart = new Int32Array(S);
  const segEnd = new Int32Array(S);
  const segTravel = new Float64Array(S);
  const fps = 1 / motion.frameTime;
  const stands = standRuns(analysis, F, fps);
  const arc = path.arcLength;
  for (let k = 0; k < S; k++) {
    segStart[k] = cf[k];
    segEnd[k] = k === S - 1 ? F : cf[k + 1];
    segTravel[k] = arc[cf[k + 1]] - arc[cf[k]];
  }
  const segOf = new Int32Array(F);
  const phi = new Float64Array(F);
  const ref = new Float64Array(F * 3); // F×3, i = f*3: x, z, heading
  for (let k = 0; k < S; k++) {
    const a = segStart[k];
    const last = k === S - 1;
    const n = segEnd[k] - a;
    for (let f = a; f < segEnd[k]; f++) {
      segOf[f] = k;
      phi[f] = frameFraction(arc[f] - arc[a], segTravel[k], f - a, last ? n - 1 : n);
      pointAtFraction(ref, f * 3, curve, k, phi[f]);
    }
  }
  if (S === 0) {
    for (let f = 0; f < F; f++) {
      ref[f * 3] = path.points[f * 2];
      ref[f * 3 + 1] = path.points[f * 2 + 1];
    }
  }
  const tangent = new Float64Array(F);
  for (let f = 0; f < F; f++) tangent[f] = ref[f * 3 + 2];
  if (S > 0) headingDirector(ref, 3, 2, F);
  const blendHalf = Math.max(3, Math.round((5 * fps) / 60));
  const slideHeading = new Float64Array(F);
  for (let f = 0; f < F; f++) slideHeading[f] = ref[f * 3 + 2];
  const slideBridged = new Uint8Array(F);
  bridgeCusps(slideHeading, tangent, null, blendHalf, slideBridged);

  const rootPos = new Float64Array(F * 3);
  const rootRot = new Float64Array(F * 4);
  if (F > 0) jointChainPositions(skeleton, pose, Int32Array.of(m), 0, F, rootPos, rootRot);
  const parentPos = new Float64Array(rootParent >= 0 ? F * 3 : 0);
  const parentRot = new Float64Array(rootParent >= 0 ? F * 4 : 0);
  if (rootParent >= 0) {
    jointChainPositions(skeleton, pose, Int32Array.of(rootParent), 0, F, parentPos, parentRot);
  }

  const rel = new Float64Array(F * 3); // F×3: lateral, y, along
  const relRot = new Float64Array(F * 4);
  for (let f = 0; f < F; f++) {
    const h = ref[f * 3 + 2];
    const c = Math.cos(h),
      s = Math.sin(h);
    const dx = rootPos[f * 3] - ref[f * 3],
      dz = rootPos[f * 3 + 2] - ref[f * 3 + 1];
    rel[f * 3] = dx * c - dz * s;
    rel[f * 3 + 1] = rootPos[f * 3 + 1];
    rel[f * 3 + 2] = dx * s + dz * c;
    fromYaw(_yaw, 0, -h);
    multiply(relRot, f * 4, _yaw, 0, rootRot, f * 4);
  }

  const relSlow = slowOffsets(rel, F, analysis.cycles);
  // Near a sharp turn of the spline that is no cusp (a stand, where the root barely moves)
  // the spline can turn 80° a frame while the body never turned 3°: turns the body never
  // came near (above BODY_TURN_FACTOR times its own fastest yaw step) are left out too, so
  // an edit moving such a turn by a few frames cannot spin the body round.
  let bodyTurn = 0;
  const firstMotion = analysis.firstFrame ?? 0;
  let prevYaw = F > firstMotion ? yawOf(rootRot, firstMotion * 4) : 0;
  for (let f = firstMotion + 1; f < F; f++) {
    const yaw = yawOf(rootRot, f * 4);
    const step = Math.abs(angleDiff(yaw, prevYaw));
    if (step > bodyTurn) bodyTurn = step;
    prevYaw = yaw;
  }
  let refTurn = 0;
  // The spline's own turning, its cusps left out (the frames bridged around them).
  for (let f = 1; f < F; f++) {
    if (slideBridged[f] === 1 || slideBridged[f - 1] === 1) continue;
    const step = Math.abs(angleDiff(ref[f * 3 + 2], ref[(f - 1) * 3 + 2]));
    if (step > refTurn && step <= BODY_TURN_FACTOR * bodyTurn) refTurn = step;
  }
  const maxTurnStep = Math.max((3 * Math.PI) / 180, 2 * refTurn);
  let maxSlowOffset = 0;
  for (let f = analysis.firstFrame ?? 0; f < F; f++)
    maxSlowOffset = Math.max(maxSlowOffset, Math.hypot(relSlow[f * 2], relSlow[f * 2 + 1]));

  const feet = analysis.feet;
  const legs: readonly [FootJoints, FootJoints] | null = feet ? [feet.left, feet.right] : null;
  const ankleRot = new Float64Array(legs && F > 0 ? F * 8 : 0);
  const anklePos = new Float64Array(legs && F > 0 ? F * 6 : 0);
  if (legs && F > 0) {
    const ankles = Int32Array.of(legs[0].ankle, legs[1].ankle);
    jointChainPositions(skeleton, pose, ankles, 0, F, anklePos, ankleRot);
  }
  const contactId = new Int32Array(F * 2).fill(-1);
  const toeContact = new Uint8Array(F * 2);
  if (analysis.contacts) {
    const sides = [analysis.contacts.left, analysis.contacts.right];
    for (let s = 0; s < 2; s++) {
      sides[s].intervals.forEach(([a, b], id) => {
        for (let f = Math.max(0, a); f < Math.min(F, b); f++) contactId[f * 2 + s] = id;
      });
      for (const [a, b] of sides[s].toe) {
        for (let f = Math.max(0, a); f < Math.min(F, b); f++) toeContact[f * 2 + s] = 1;
      }
    }
  }

  const margin = blendHalf + Math.max(1, Math.round(0.05 * fps));
  const base: EditBase = {
    analysis,
    skeleton,
    layout,
    frames: F,
    joints: J,
    motionRoot: m,
    rootParent,
    curve,
    controlFrames: cf,
    segStart,
    segEnd,
    segTravel,
    segOf,
    phi,
    ref,
    tangent,
    slideHeading,
    slideBridged,
    stands,
    rootPos,
    rootRot,
    rel,
    relSlow,
    maxTurnStep,
    maxSlowOffset,
    relRot,
    parentPos,
    parentRot,
    legs,
    ankleRot,
    anklePos,
    contactId,
    toeContact,
    blendHalf,
    margin,
    candidates: [],
    globalCandidates: [],
    trim: { headTo: 0, tailFrom: F },
  };
  const found = findCandidates(base);
  return {
    ...base,
    candidates: found.perSegment,
    globalCandidates: found.global,
    trim: trimLimits(analysis, F, margin),
  };
}

/**
 * Past a cusp of a spline (a handle where the path doubles back) its tangent flips by π from
 * one frame to the next. The heading a[i·stride + at] of each frame is turned by ±π where
 * that keeps it within π/2 of the previous frame's, in place: the reference frame then runs
 * on through the cusp instead of spinning a frame's root and offsets round with it. Only the
 * headings after a flip change (by exactly ±π), so a spline without cusps keeps its own.
 */
export function headingDirector(a: Float64Array, stride: number, at: number, n: number): void {
  for (let f = 1; f < n; f++) {
    const i = f * stride + at;
    const prev = a[i - stride];
    const raw = a[i];
    const step = angleDiff(raw, prev);
    if (step > Math.PI / 2) a[i] = raw - Math.PI;
    else if (step < -Math.PI / 2) a[i] = raw + Math.PI;
  }
}

/**
 * A tangent turning by more than this in one frame flips there: the spline passes a cusp
 * (its heading is ambiguous by π). A sharp turn below it is a turn the body follows.
 */
export const CUSP_STEP = Math.PI / 2;

/**
 * Bridges `values` (angles, F) over the frames within `pad` of any frame where tangent `a`
 * (or `b`, when given) turns by more than CUSP_STEP: linear in frames between the values
 * either side, the shorter way round (held where the bridge reaches an end of the clip); the
 * frames bridged get 1 in `bridged`. Zero stays zero exactly.
 */
export function bridgeCusps(
  values: Float64Array,
  a: Float64Array,
  b: Float64Array | null,
  pad: number,
  bridged: Uint8Array | null = null,
): void {
  const F = values.length;
  bridged?.fill(0, 0, F);
  const fast = (g: number): boolean =>
    Math.abs(angleDiff(a[g], a[g - 1])) > CUSP_STEP ||
    (b !== null && Math.abs(angleDiff(b[g], b[g - 1])) > CUSP_STEP);
  let f = 1;
  while (f < F) {
    if (!fast(f)) {
      f++;
      continue;
    }
    // The bridge: frames [z0, z1], grown while another fast step lies within the padding.
    const z0 = Math.max(0, f - 1 - pad);
    let z1 = Math.min(F - 1, f + pad);
    for (let g = f + 1; g <= Math.min(F - 1, z1 + 1); g++) {
      if (fast(g)) z1 = Math.min(F - 1, g + pad);
    }
    bridgeLinear(values, z0, z1, bridged);
    f = z1 + 2;
  }
}

/**
 * The stands of a clip, as [start, end) pairs: runs of frames where both feet are in contact
 * for longer than STAND_HOLD_S and the root ends within STAND_CHORD leg lengths of where it
 * began. There the root only sways, so the spline's tangent is no direction the body walks:
 * cmu_131_01's closing stand sways 2 cm along a 26 cm segment whose spline turns 142° in 4
 * frames, and an 18 cm move of its end handle put that turn 40 frames earlier, spinning the
 * standing body 135° away and back while its feet stayed planted.
 */
function standRuns(analysis: Analysis, F: number, fps: number): Int32Array {
  const contacts = analysis.contacts;
  if (!contacts) return new Int32Array(0);
  const planted = new Uint8Array(F);
  const sides = [contacts.left.intervals, contacts.right.intervals];
  for (let s = 0; s < 2; s++) {
    for (const [a, b] of sides[s]) {
      for (let f = Math.max(0, a); f < Math.min(F, b); f++) planted[f] |= 1 << s;
    }
  }
  const runs: number[] = [];
  const minFrames = STAND_HOLD_S * fps;
  const points = analysis.path.points;
  for (let f = 0; f < F;) {
    if (planted[f] !== 3) {
      f++;
      continue;
    }
    let e = f;
    while (e < F && planted[e] === 3) e++;
    const chord = Math.hypot(
      points[(e - 1) * 2] - points[f * 2],
      points[(e - 1) * 2 + 1] - points[f * 2 + 1],
    );
    if (e - f > minFrames && chord < STAND_CHORD * analysis.legLength) runs.push(f, e);
    f = e;
  }
  return Int32Array.from(runs);
}

/**
 * Over each stand [a, b) of `runs`, `values` (angles, F) runs linearly between the values
 * either side, the shorter way round (held where the stand reaches an end of the clip); the
 * frames get 1 in `bridged`. Zero stays zero exactly.
 */
export function holdOverStands(values: Float64Array, runs: Int32Array, bridged: Uint8Array): void {
  for (let r = 0; r < runs.length; r += 2) bridgeLinear(values, runs[r], runs[r + 1] - 1, bridged);
}

/**
 * values[z0..z1] (angles) linear in frames between values[z0 − 1] and values[z1 + 1], the
 * shorter way round, held at the one there is where the span reaches an end (left alone
 * where it reaches both); each frame set gets 1 in `bridged`.
 */
function bridgeLinear(
  values: Float64Array,
  z0: number,
  z1: number,
  bridged: Uint8Array | null,
): void {
  const F = values.length;
  const lo = z0 - 1,
    hi = z1 + 1;
  if (lo < 0 && hi >= F) return;
  const va = lo >= 0 ? values[lo] : values[hi],
    vb = hi < F ? values[hi] : values[lo];
  const span = angleDiff(vb, va);
  for (let g = z0; g <= z1; g++) {
    const t = lo >= 0 && hi < F ? (g - lo) / (hi - lo) : 0;
    values[g] = va + t * span;
    if (bridged !== null) bridged[g] = 1;
  }
}

/** rel's lateral and along parts averaged over a centred window of one mean cycle (F×2). */
function slowOffsets(rel: Float64Array, F: number, cycles: readonly Cycle[]): Float64Array {
  const out = new Float64Array(F * 2);
  let sum = 0;
  for (const c of cycles) sum += c.end - c.start;
  const half = cycles.length > 0 ? Math.floor(Math.round(sum / cycles.length) / 2) : 0;
  const pre = new Float64Array((F + 1) * 2); // (F+1)×2 prefix sums
  for (let f = 0; f < F; f++) {
    pre[(f + 1) * 2] = pre[f * 2] + rel[f * 3];
    pre[(f + 1) * 2 + 1] = pre[f * 2 + 1] + rel[f * 3 + 2];
  }
  for (let f = 0; f < F; f++) {
    const h = Math.min(half, f, F - 1 - f);
    const n = 2 * h + 1;
    out[f * 2] = (pre[(f + h + 1) * 2] - pre[(f - h) * 2]) / n;
    out[f * 2 + 1] = (pre[(f + h + 1) * 2 + 1] - pre[(f - h) * 2 + 1]) / n;
  }
  return out;
}

/**
 * Arc-length fraction of a frame within its segment (design §2.2); a segment whose root does
 * not travel falls back to the frame-count fraction so its frames still spread along it.
 */
export function frameFraction(
  travelled: number,
  total: number,
  index: number,
  count: number,
): number {
  if (total > 0) return travelled / total;
  return count > 0 ? index / count : 0;
}

/**
 * Pose mismatch of joining source frame x to source frame y (x's successor replaced by y):
 * Σ over joints below the motion root of the squared angle between frames x+1 and y, and
 * between x and y−1 (pose and velocity), plus the root's path-relative rotation and height.
 */
export function joinCost(base: EditBase, x: number, y: number): number {
  const { joints: J, motionRoot: m, rel, relRot } = base;
  const lrot = base.analysis.pose.lrot;
  const F = base.frames;
  const a1 = Math.min(F - 1, x + 1),
    b0 = Math.max(0, y - 1);
  let cost = 0;
  for (let j = m + 1; j < J; j++) {
    const d1 = angleBetween(lrot, (a1 * J + j) * 4, lrot, (y * J + j) * 4);
    const d2 = angleBetween(lrot, (x * J + j) * 4, lrot, (b0 * J + j) * 4);
    cost += d1 * d1 + d2 * d2;
  }
  const r = angleBetween(relRot, a1 * 4, relRot, y * 4);
  const scale = base.analysis.legLength > 0 ? base.analysis.legLength : 1;
  const dy = (rel[a1 * 3 + 1] - rel[y * 3 + 1]) / scale;
  const dl = (rel[a1 * 3] - rel[y * 3]) / scale;
  return cost + r * r + dy * dy + dl * dl;
}

/** Longest run of consecutive cycles one splice may delete. */
export const MAX_SPAN_CYCLES = 4;

/** The clip's λ, its general cycles and their median duration (frames); null without them. */
function cycleNorms(
  analysis: Analysis,
): { lambda: number; typical: number; general: Cycle[] } | null {
  const lambda = analysis.lambda;
  if (lambda === null || !(lambda > 0)) return null;
  const general = analysis.cycles.filter((c) => c.general);
  if (general.length === 0) return null;
  const durations = general.map((c) => c.end - c.start).sort((a, b) => a - b);
  return { lambda, typical: durations[durations.length >> 1], general };
}

/** A general cycle whose λ is within the clip's usual range (never a hop or a stumble). */
function steadyCycle(c: Cycle, lambda: number): boolean {
  return c.general && c.lambda >= 0.5 * lambda && c.lambda <= 1.6 * lambda;
}

/**
 * Splice candidates (design §2.3–4): runs of 1 … MAX_SPAN_CYCLES consecutive general cycles
 * whose λ and duration are within a factor of the clip's typical ones (so a hop or a stumble
 * is never cut). Each gets the splice [E, F): E = the first cycle's left lift-off, F searched
 * near the last cycle's end (the next left lift-off comes just after the right landing) for
 * the best pose match of the join E−1 → F. Per segment (`candidates`, the paper's per-segment
 * timeline): inside one segment and at least `margin` frames away from its control frames.
 * Whole clip (`globalCandidates`, the footpath method's one timeline): anywhere `margin` frames
 * inside the clip, `segment` = the segment holding the splice's middle frame.
 */
function findCandidates(base: EditBase): {
  perSegment: SpliceCandidate[][];
  global: SpliceCandidate[];
} {
  const { analysis, segStart, segEnd, margin, blendHalf } = base;
  const S = segStart.length;
  const perSegment: SpliceCandidate[][] = [];
  for (let k = 0; k < S; k++) perSegment.push([]);
  const global: SpliceCandidate[] = [];
  const norms = cycleNorms(analysis);
  if (norms === null) return { perSegment, global };
  const { lambda, typical } = norms;
  const fps = 1 / analysis.motion.frameTime;
  const before = Math.max(1, Math.round(0.05 * fps));
  const after = Math.max(2, Math.round(0.25 * fps));
  const arc = analysis.path.arcLength;
  const cycles = analysis.cycles;
  const usable = (c: Cycle): boolean =>
    steadyCycle(c, lambda) && c.end - c.start >= 0.5 * typical && c.end - c.start <= 1.6 * typical;
  // Splices starting at cycle i inside frames [lo, hi] (hi = last frame a splice may touch).
  const collect = (i: number, lo: number, hi: number, into: SpliceCandidate[], seg: number) => {
    const E = cycles[i].start;
    if (E - 1 < lo) return;
    for (let n = 1; n <= MAX_SPAN_CYCLES && i + n - 1 < cycles.length; n++) {
      const lastCycle = cycles[i + n - 1];
      if (!usable(lastCycle)) break;
      if (n > 1 && lastCycle.start - cycles[i + n - 2].end > after) break; // not consecutive
      if (lastCycle.end > hi) break;
      let bestF = -1;
      let bestCost = Infinity;
      for (let f = lastCycle.end - before; f <= lastCycle.end + after; f++) {
        if (f > hi || f - E < 2 * blendHalf + 2) continue;
        const cost = joinCost(base, E - 1, f);
        if (cost < bestCost) {
          bestCost = cost;
          bestF = f;
        }
      }
      if (bestF < 0) continue;
      const nearControl =
        seg < 0 && base.controlFrames.some((c) => c > E - 1 - margin && c < bestF + margin);
      into.push({
        nearControl,
        segment: seg >= 0 ? seg : base.segOf[(E + bestF) >> 1],
        cycle: i,
        cycles: n,
        start: E,
        end: bestF,
        cost: bestCost,
        travel: arc[bestF] - arc[E],
      });
    }
  };
  const F = base.frames;
  for (let i = 0; i < cycles.length; i++) {
    if (!usable(cycles[i])) continue;
    const k = base.segOf[cycles[i].start];
    collect(i, segStart[k] + margin, segEnd[k] - 1 - margin, perSegment[k], k);
    collect(i, margin, F - 1 - margin, global, -1);
  }
  for (const list of perSegment) list.sort((a, b) => a.cost - b.cost);
  global.sort((a, b) => a.cost - b.cost);
  return { perSegment, global };
}

/**
 * How far the footpath method may trim the clip's ends (frames removed with no seam) when
 * whole cycles cannot absorb a length change: only through steady locomotion — usable
 * general cycles, plus an uncovered end shorter than one typical cycle whose root keeps at
 * least 60 % of the cycles' speed (a stop, a hop or a final step is never trimmed).
 * `headTo`: first frame the output may start at (0 = no head trim); `tailFrom`: the output
 * may end at frame tailFrom − 1 (F = no tail trim). At most a third of the clip each.
 */
function trimLimits(
  analysis: Analysis,
  F: number,
  margin: number,
): {
  headTo: number;
  tailFrom: number;
} {
  const none = { headTo: 0, tailFrom: F };
  const cycles = analysis.cycles;
  const norms = cycleNorms(analysis);
  if (norms === null || cycles.length < 2 || F < 4) return none;
  const { lambda, typical, general } = norms;
  const speeds = general.map((c) => c.lambda / Math.max(1, c.end - c.start)).sort((a, b) => a - b);
  const speed = speeds[speeds.length >> 1];
  const arc = analysis.path.arcLength;
  const steady = (c: Cycle): boolean => steadyCycle(c, lambda);
  const maxTrim = Math.floor(F / 3);
  let tailFrom = F;
  const lastEnd = Math.max(...cycles.map((c) => c.end));
  const tailGap = F - 1 - lastEnd;
  if (tailGap < typical && (tailGap <= 0 || (arc[F - 1] - arc[lastEnd]) / tailGap >= 0.6 * speed)) {
    // Walk back through the cycles from the end while they are steady.
    let from = Math.min(F - 1, lastEnd + 1);
    for (let i = cycles.length - 1; i >= 0; i--) {
      const c = cycles[i];
      if (!steady(c)) {
        from = Math.max(from, c.end + 1);
        break;
      }
      // Never across a stretch no cycle covers (a hop, a stumble).
      if (i < cycles.length - 1 && cycles[i + 1].start - c.end > typical / 4) break;
      from = Math.min(from, c.start + 1);
    }
    tailFrom = Math.max(from, F - maxTrim, margin + 2);
  }
  let headTo = 0;
  const firstStart = Math.min(...cycles.map((c) => c.start));
  if (firstStart < typical && (firstStart <= 0 || arc[firstStart] / firstStart >= 0.6 * speed)) {
    let to = Math.max(0, firstStart - 1);
    for (let i = 0; i < cycles.length; i++) {
      const c = cycles[i];
      if (!steady(c)) {
        to = Math.min(to, c.start - 1);
        break;
      }
      if (i > 0 && c.start - cycles[i - 1].end > typical / 4) break;
      to = Math.max(to, c.end - 1);
    }
    headTo = Math.max(0, Math.min(to, maxTrim, F - 1 - margin - 2));
  }
  if (headTo >= tailFrom - 2) return none;
  return { headTo, tailFrom };
}
