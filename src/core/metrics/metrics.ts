/**
 * The metrics of design §5, one definition for the app, the CLI report, the quality table and
 * the tests (definitions spelled out in metrics/CONTEXT.md). Runs inside every recompute, so
 * it computes FK only for the motion root and the foot chains, and works in flat loops.
 */
import type { FootContacts, Interval } from '../gait/types';
import { quantile } from '../math/quantile';
import { angleBetween, transformPoint } from '../math/quat';
import { len2, len3 } from '../math/vec';
import { ancestorClosure, jointChainPositions } from '../motion/fk';
import { poseFromMotion } from '../motion/pose';
import type { Pose, Skeleton } from '../motion/types';
import type { CycleSpeed, FootSkate, LazyRotations, MetricsInput, MotionMetrics } from './types';

// Grow-only scratch buffers (never returned): computeMetrics runs on every recompute, and a
// fresh F×N×7 FK buffer per call was most of its garbage.
const _f64: Float64Array[] = [];
const _i32: Int32Array[] = [];
function scratchF64(slot: number, n: number): Float64Array {
  let b = _f64[slot];
  if (!b || b.length < n) b = _f64[slot] = new Float64Array(Math.max(n, 16) * 1.25);
  return b.subarray(0, n);
}
function scratchI32(slot: number, n: number): Int32Array {
  let b = _i32[slot];
  if (!b || b.length < n) b = _i32[slot] = new Int32Array(Math.max(n, 16) * 1.25);
  return b.subarray(0, n);
}
// f64 slots
const S_ROOT = 0,
  S_FEET = 1,
  S_GPOS = 2,
  S_GROT = 3,
  S_SMOOTH = 4,
  S_DIST = 5,
  S_DELTA = 6,
  S_SLIDE_L = 7,
  S_SLIDE_R = 8,
  S_BOTH = 9,
  S_PREFIX = 10,
  S_EAGER_DEG = 11;
// i32 slots
const I_MAP = 0,
  I_CONTACT = 1,
  I_TOE = 2,
  I_SLOT = 3,
  I_WORST = 4;

export type MetricsErrorKind = 'shapeMismatch' | 'badFrameMap';

/** Inputs that do not fit together (pose vs motion, frame map, foot positions). */
export class MetricsError extends Error {
  readonly kind: MetricsErrorKind;
  /** Offending index (output frame for a frame map entry), -1 when not about one entry. */
  readonly index: number;
  constructor(kind: MetricsErrorKind, index: number, reason: string) {
    super(`${kind}${index >= 0 ? ` at ${index}` : ''}: ${reason}`);
    this.name = 'MetricsError';
    this.kind = kind;
    this.index = index;
  }
}

/** Cycles with λ below this fraction of the leg length are in place: no speed ratio. */
export const MIN_LAMBDA_LEG_FRACTION = 0.05;

/** Issue 4's band for every cycle's speed ratio: [1 − this, 1 + this]. */
export const SPEED_RATIO_BAND = 0.1;

/** Whether a cycle's speed ratio lies within [1 − SPEED_RATIO_BAND, 1 + SPEED_RATIO_BAND]. */
export function inSpeedBand(ratio: number): boolean {
  return ratio >= 1 - SPEED_RATIO_BAND && ratio <= 1 + SPEED_RATIO_BAND;
}
/** Quantile reported as p95. */
const P95 = 0.95;
const RAD2DEG = 180 / Math.PI;

const NO_SKATE: FootSkate = { frames: 0, meanCm: 0, p95Cm: 0, cmPerMetre: 0 };

/**
 * Every metric of design §5 for one motion (the input clip, or an edit's output mapped to
 * its source through frameMap). Pure: no input is modified.
 */
export function computeMetrics(input: MetricsInput): MotionMetrics {
  const { motion, analysis } = input;
  const skeleton = motion.skeleton;
  const isSource = motion === analysis.motion;
  const pose: Pose =
    input.pose ??
    (isSource && analysis.pose.frameCount === motion.frameCount
      ? analysis.pose
      : poseFromMotion(motion));
  const F = pose.frameCount;
  const J = skeleton.joints.length;
  if (pose.jointCount !== J || F !== motion.frameCount) {
    throw new MetricsError(
      'shapeMismatch',
      -1,
      `pose has ${pose.jointCount} joints × ${F} frames, motion ${J} × ${motion.frameCount}`,
    );
  }
  const Fs = analysis.motion.frameCount;
  const frameMap = checkedFrameMap(input.frameMap, F, Fs);
  const cmPerUnit = analysis.cmPerUnit;
  // Source frames before firstFrame (a synthetic T-pose frame 0) are not motion: leading
  // output frames showing them are left out of travel, path fidelity and pose continuity.
  const firstSource = analysis.firstFrame ?? 0;
  let o0 = 0;
  while (o0 < F && frameMap[o0] < firstSource) o0++;

  // Root (x, z) per output frame, F×2, i = f*2; foot points F×4×3 when there are feet.
  const rootXZ = scratchF64(S_ROOT, F * 2);
  const feet = analysis.feet;
  let footPositions: Float64Array | null = null;
  let boneError = 0;
  if (feet) {
    if (input.footPositions) {
      if (input.footPositions.length !== F * 12) {
        throw new MetricsError(
          'shapeMismatch',
          -1,
          `footPositions has ${input.footPositions.length} values, need ${F * 12}`,
        );
      }
      footPositions = input.footPositions;
      rootPositionsXZ(rootXZ, skeleton, pose, analysis.motionRoot);
    } else if (isSource && input.pose === undefined && analysis.footPositions.length === F * 12) {
      footPositions = analysis.footPositions;
      rootPositionsXZ(rootXZ, skeleton, pose, analysis.motionRoot);
    } else {
      footPositions = scratchF64(S_FEET, F * 12); // F×4×3, i = (f*4 + k)*3
      boneError = feetAndRoot(footPositions, rootXZ, skeleton, pose, analysis);
    }
  } else {
    rootPositionsXZ(rootXZ, skeleton, pose, analysis.motionRoot);
  }

  let travel = 0; // clip units
  for (let f = o0 + 1; f < F; f++) {
    travel += len2(rootXZ[f * 2] - rootXZ[f * 2 - 2], rootXZ[f * 2 + 1] - rootXZ[f * 2 - 1]);
  }
  const travelCm = travel * cmPerUnit;

  const skate = footSkateMetrics(
    footPositions,
    frameMap,
    analysis.contacts,
    F,
    Fs,
    cmPerUnit,
    travelCm,
  );
  const cycleSpeeds = cycleSpeedRatios(
    rootXZ,
    frameMap,
    analysis.cycles,
    MIN_LAMBDA_LEG_FRACTION * analysis.legLength,
  );
  let speedRatio: MotionMetrics['speedRatio'] = null;
  if (cycleSpeeds.length > 0) {
    let min = Infinity,
      max = -Infinity;
    for (const c of cycleSpeeds) {
      if (c.ratio < min) min = c.ratio;
      if (c.ratio > max) max = c.ratio;
    }
    speedRatio = { min, max };
  }

  let pathFidelity: MotionMetrics['pathFidelity'] = null;
  if (input.targetCurve && input.targetCurve.length >= 2) {
    const window = cycleWindow(analysis.cycles);
    const n = F - o0;
    const smooth = cycleAveragedPath(scratchF64(S_SMOOTH, n * 2), rootXZ.subarray(o0 * 2), window);
    const d = distancesToPolyline(scratchF64(S_DIST, n), smooth, input.targetCurve);
    let sum = 0,
      max = 0;
    for (let f = 0; f < n; f++) {
      sum += d[f];
      if (d[f] > max) max = d[f];
    }
    pathFidelity = { meanCm: n > 0 ? (sum / n) * cmPerUnit : 0, maxCm: max * cmPerUnit };
  }

  let poseMax = 0,
    poseMaxFrame = -1;
  if (input.lazyRotations) {
    poseMaxFrame = largestPoseDelta(pose, o0 + 1, input.lazyRotations);
    if (poseMaxFrame >= 0) poseMax = _largest;
  } else {
    const perFrame = poseDeltaPerFrame(scratchF64(S_DELTA, F), pose);
    for (let f = o0 + 1; f < F; f++) {
      if (perFrame[f] > poseMax) {
        poseMax = perFrame[f];
        poseMaxFrame = f;
      }
    }
  }

  boneError = Math.max(
    boneError,
    boneLengthError(
      skeleton,
      pose,
      analysis.motionRoot,
      analysis.legLength,
      input.fixedTranslations && { joints: input.fixedTranslations, lpos: analysis.pose.lpos },
    ),
  );

  const reach = input.reach;
  return {
    frames: F,
    travelCm,
    skate,
    speedRatio,
    pathFidelity,
    poseMaxDeltaDeg: poseMax,
    reach: {
      frames: reach ? reach.frames : 0,
      maxMissCm: reach ? finiteOr0(reach.maxMiss) * cmPerUnit : 0,
    },
    boneLengthMaxError: boneError,
    cmPerUnit,
    cycleSpeeds,
    poseMaxDeltaFrame: poseMaxFrame,
  };
}

function finiteOr0(v: number): number {
  return Number.isFinite(v) ? v : 0;
}

/** The frame map as an Int32Array (identity when absent), each entry checked against [0, Fs). */
function checkedFrameMap(map: ArrayLike<number> | undefined, F: number, Fs: number): Int32Array {
  const out = scratchI32(I_MAP, F);
  if (map === undefined) {
    if (F !== Fs) {
      throw new MetricsError(
        'badFrameMap',
        -1,
        `no frameMap, but ${F} frames measured and ${Fs} in the source`,
      );
    }
    for (let f = 0; f < F; f++) out[f] = f;
    return out;
  }
  if (map.length !== F) {
    throw new MetricsError('badFrameMap', -1, `frameMap has ${map.length} entries for ${F} frames`);
  }
  for (let f = 0; f < F; f++) {
    const g = map[f];
    if (!Number.isInteger(g) || g < 0 || g >= Fs) {
      throw new MetricsError('badFrameMap', f, `source frame ${g} is not in [0, ${Fs})`);
    }
    out[f] = g;
  }
  return out;
}

const _rootChain = new Int32Array(1); // the one joint rootPositionsXZ asks FK for

/** Motion root (x, z) at every pose frame, FK of the root's chain only. */
function rootPositionsXZ(out: Float64Array, skeleton: Skeleton, pose: Pose, root: number): void {
  const F = pose.frameCount;
  _rootChain[0] = root;
  // F×1×3 into the grow-only scratch: this runs on every recompute of an edit.
  const p = jointChainPositions(skeleton, pose, _rootChain, 0, F, scratchF64(S_GPOS, F * 3));
  for (let f = 0; f < F; f++) {
    out[f * 2] = p[f * 3];
    out[f * 2 + 1] = p[f * 3 + 2];
  }
}

/**
 * Foot points (0 left ankle, 1 left toe, 2 right ankle, 3 right toe; toe = toe joint, else the
 * toe End Site, else the ankle) and root (x, z) from one FK pass over the root and foot
 * chains. Returns the largest relative bone-length error along those chains, measured on
 * the FK positions (|gpos[j] − gpos[parent]| against |OFFSET|).
 */
function feetAndRoot(
  footPositions: Float64Array,
  rootXZ: Float64Array,
  skeleton: Skeleton,
  pose: Pose,
  analysis: MetricsInput['analysis'],
): number {
  const feet = analysis.feet!;
  const F = pose.frameCount;
  const legs = [feet.left, feet.right];
  const wanted: number[] = [analysis.motionRoot];
  for (const leg of legs) {
    wanted.push(leg.ankle);
    if (leg.toe >= 0) wanted.push(leg.toe);
    else if (leg.toeEnd >= 0) wanted.push(skeleton.endSites[leg.toeEnd].parent);
  }
  const chain = ancestorClosure(skeleton, wanted); // ascending joint indices
  const N = chain.length;
  const slot = scratchI32(I_SLOT, skeleton.joints.length).fill(-1);
  for (let n = 0; n < N; n++) slot[chain[n]] = n;
  const gpos = scratchF64(S_GPOS, F * N * 3); // F×N×3, i = (f*N + n)*3
  const grot = scratchF64(S_GROT, F * N * 4); // F×N×4, xyzw
  jointChainPositions(skeleton, pose, chain, 0, F, gpos, grot);

  const rootSlot = slot[analysis.motionRoot];
  for (let f = 0; f < F; f++) {
    rootXZ[f * 2] = gpos[(f * N + rootSlot) * 3];
    rootXZ[f * 2 + 1] = gpos[(f * N + rootSlot) * 3 + 2];
  }
  for (let s = 0; s < 2; s++) {
    const leg = legs[s];
    const ankle = slot[leg.ankle];
    const toeJoint = leg.toe >= 0 ? slot[leg.toe] : -1;
    const site = leg.toe < 0 && leg.toeEnd >= 0 ? skeleton.endSites[leg.toeEnd] : null;
    const siteOwner = site ? slot[site.parent] : -1;
    for (let f = 0; f < F; f++) {
      const a = (f * N + ankle) * 3;
      const o = (f * 4 + s * 2) * 3;
      footPositions[o] = gpos[a];
      footPositions[o + 1] = gpos[a + 1];
      footPositions[o + 2] = gpos[a + 2];
      if (toeJoint >= 0) {
        const t = (f * N + toeJoint) * 3;
        footPositions[o + 3] = gpos[t];
        footPositions[o + 4] = gpos[t + 1];
        footPositions[o + 5] = gpos[t + 2];
      } else if (site) {
        const g = f * N + siteOwner;
        transformPoint(footPositions, o + 3, grot, g * 4, gpos, g * 3, site.offset, 0);
      } else {
        footPositions[o + 3] = gpos[a];
        footPositions[o + 4] = gpos[a + 1];
        footPositions[o + 5] = gpos[a + 2];
      }
    }
  }

  // Bone lengths along the chains, from FK positions.
  let worst = 0;
  const floor = boneFloor(analysis.legLength);
  for (let n = 0; n < N; n++) {
    const j = chain[n];
    const p = skeleton.joints[j].parent;
    if (p < 0 || isTranslationJoint(skeleton, j, analysis.motionRoot)) continue;
    const off = skeleton.joints[j].offset;
    const rest = len3(off[0], off[1], off[2]);
    const ps = slot[p];
    for (let f = 0; f < F; f++) {
      const a = (f * N + n) * 3,
        b = (f * N + ps) * 3;
      const l = len3(gpos[a] - gpos[b], gpos[a + 1] - gpos[b + 1], gpos[a + 2] - gpos[b + 2]);
      const e = Math.abs(l - rest) / Math.max(rest, floor);
      if (e > worst) worst = e;
    }
  }
  return worst;
}

/** Zero-length OFFSETs are compared in units of 1 % of the leg length instead of 0. */
function boneFloor(legLength: number): number {
  return legLength > 0 ? 0.01 * legLength : 1e-9;
}

/** The motion root and its ancestors carry the clip's translation: not bones. */
function isTranslationJoint(skeleton: Skeleton, j: number, motionRoot: number): boolean {
  for (let k = motionRoot; k >= 0; k = skeleton.joints[k].parent) if (k === j) return true;
  return false;
}

// boneLengthError's per-joint extremes of the squared local translation length (grow-only).
let _sMin = new Float64Array(0);
let _sMax = new Float64Array(0);

/**
 * Largest relative bone-length change against the OFFSET lengths, all joints, all frames:
 * FK places a joint at gpos[parent] + grot[parent]·lpos[j], so its bone length is |lpos[j]|
 * exactly (a rotation keeps lengths); that is what is measured here, without FK's rounding.
 * The motion root and its ancestors (the clip's translation) are skipped. `fixed` names
 * joints whose lpos is `fixed.lpos[j*3 ..]` at every frame (J flags): measured once.
 */
export function boneLengthError(
  skeleton: Skeleton,
  pose: Pose,
  motionRoot: number,
  legLength: number,
  fixed?: { readonly joints: Uint8Array; readonly lpos: Float64Array },
): number {
  const J = pose.jointCount;
  const F = pose.frameCount;
  const floor = boneFloor(legLength);
  // Per joint: its rest length and 1 / max(rest, floor); scale 0 marks a skipped joint.
  const rest = new Float64Array(J);
  const scale = new Float64Array(J);
  for (let j = 0; j < J; j++) {
    if (skeleton.joints[j].parent < 0 || isTranslationJoint(skeleton, j, motionRoot)) continue;
    const off = skeleton.joints[j].offset;
    rest[j] = len3(off[0], off[1], off[2]);
    scale[j] = 1 / Math.max(rest[j], floor);
  }
  // |√s − rest|·k is largest at the smallest or the largest squared length s (√, − and ·k are
  // monotonic, also in floating point), so one pass keeps each joint's extreme s and only
  // those two are rooted: the same value as rooting every frame's. Frame-major: one
  // sequential pass over lpos (F×J×3) instead of J strided ones.
  if (_sMin.length < J) {
    _sMin = new Float64Array(J);
    _sMax = new Float64Array(J);
  }
  const sMin = _sMin,
    sMax = _sMax;
  sMin.fill(Infinity, 0, J);
  sMax.fill(-Infinity, 0, J);
  const lpos = pose.lpos;
  // The per-frame pass visits only the joints not fixed (`scan`); a fixed one's single value
  // stands for all its frames.
  const scan: number[] = [];
  for (let j = 0; j < J; j++) {
    if (scale[j] === 0) continue;
    if (fixed && fixed.joints[j] === 1 && F > 0) {
      const x = fixed.lpos[j * 3],
        y = fixed.lpos[j * 3 + 1],
        z = fixed.lpos[j * 3 + 2];
      sMin[j] = sMax[j] = x * x + y * y + z * z;
    } else scan.push(j);
  }
  for (let f = 0; f < F; f++) {
    for (let k = 0; k < scan.length; k++) {
      const j = scan[k];
      const i = (f * J + j) * 3;
      const x = lpos[i],
        y = lpos[i + 1],
        z = lpos[i + 2];
      const sq = x * x + y * y + z * z;
      if (sq < sMin[j]) sMin[j] = sq;
      if (sq > sMax[j]) sMax[j] = sq;
    }
  }
  let worst = 0;
  for (let j = 0; j < J; j++) {
    const k = scale[j];
    if (k === 0 || !(sMax[j] >= sMin[j])) continue;
    const e0 = Math.abs(Math.sqrt(sMin[j]) - rest[j]) * k;
    const e1 = Math.abs(Math.sqrt(sMax[j]) - rest[j]) * k;
    if (e0 > worst) worst = e0;
    if (e1 > worst) worst = e1;
  }
  return worst;
}

/** Per source frame: index of the contact interval holding it (-1 none). Fs values. */
function intervalIndex(out: Int32Array, intervals: readonly Interval[]): Int32Array {
  out.fill(-1);
  for (let k = 0; k < intervals.length; k++) {
    const [a, b] = intervals[k];
    for (let f = Math.max(0, a); f < Math.min(b, out.length); f++) out[f] = k;
  }
  return out;
}

/**
 * Foot skate (design §5): per foot, over consecutive output frame pairs (f−1, f) whose source
 * frames lie in the same source contact interval, the horizontal (x, z) movement of the
 * planted point — the toe when the toe is in contact at both source frames, else the ankle.
 * Mean per pair, p95, and total per metre of root travel; cm.
 */
function footSkateMetrics(
  footPositions: Float64Array | null,
  frameMap: Int32Array,
  contacts: MetricsInput['analysis']['contacts'],
  F: number,
  Fs: number,
  cmPerUnit: number,
  travelCm: number,
): MotionMetrics['skate'] {
  if (!footPositions || !contacts || F < 2) {
    return { left: NO_SKATE, right: NO_SKATE, meanCm: 0, p95Cm: 0, cmPerMetre: 0 };
  }
  const travelM = travelCm / 100;
  const slides = [
    slidesOf(scratchF64(S_SLIDE_L, F), footPositions, frameMap, contacts.left, 0, F, Fs),
    slidesOf(scratchF64(S_SLIDE_R, F), footPositions, frameMap, contacts.right, 1, F, Fs),
  ];
  const result: FootSkate[] = [];
  let total = 0;
  for (const s of slides) {
    let sum = 0;
    for (let i = 0; i < s.length; i++) sum += s[i];
    sum *= cmPerUnit;
    total += sum;
    result.push({
      frames: s.length,
      meanCm: s.length > 0 ? sum / s.length : 0,
      p95Cm: quantile(s, P95) * cmPerUnit,
      cmPerMetre: travelM > 0 ? sum / travelM : 0,
    });
  }
  const both = scratchF64(S_BOTH, slides[0].length + slides[1].length);
  both.set(slides[0], 0);
  both.set(slides[1], slides[0].length);
  return {
    left: result[0],
    right: result[1],
    meanCm: both.length > 0 ? total / both.length : 0,
    p95Cm: quantile(both, P95) * cmPerUnit,
    cmPerMetre: travelM > 0 ? total / travelM : 0,
  };
}

/** The per-pair slides of one foot (side 0 left, 1 right), clip units. */
function slidesOf(
  out: Float64Array,
  footPositions: Float64Array,
  frameMap: Int32Array,
  foot: FootContacts,
  side: number,
  F: number,
  Fs: number,
): Float64Array {
  const contactOf = intervalIndex(scratchI32(I_CONTACT, Fs), foot.intervals);
  const toeOf = intervalIndex(scratchI32(I_TOE, Fs), foot.toe);
  let n = 0;
  for (let f = 1; f < F; f++) {
    const g0 = frameMap[f - 1],
      g1 = frameMap[f];
    const c = contactOf[g1];
    if (c < 0 || contactOf[g0] !== c) continue;
    const k = side * 2 + (toeOf[g0] >= 0 && toeOf[g1] >= 0 ? 1 : 0);
    const i0 = ((f - 1) * 4 + k) * 3,
      i1 = (f * 4 + k) * 3;
    out[n++] = len2(
      footPositions[i1] - footPositions[i0],
      footPositions[i1 + 2] - footPositions[i0 + 2],
    );
  }
  return out.subarray(0, n);
}

/**
 * Speed ratio (design §5): every source cycle [a, d) (λ = |root(d) − root(a)| in (x, z),
 * gait/cycles.ts) whose source frames a … d appear in the output as one run — output frames
 * [o, p] with frameMap[o] = a, frameMap[p] = d, non-decreasing and inside [a, d] between
 * (retiming may repeat or skip frames; a splice inside the cycle breaks the run) — gives
 * |root_out(p) − root_out(o)| / λ. Cycles with λ < minLambda (in place) are skipped.
 */
export function cycleSpeedRatios(
  rootXZ: Float64Array,
  frameMap: ArrayLike<number>,
  cycles: MetricsInput['analysis']['cycles'],
  minLambda: number,
): CycleSpeed[] {
  return cycleRuns(frameMap, cycles, minLambda).map((run) => {
    const { outputStart: o, outputEnd: p } = run;
    const dist = len2(rootXZ[p * 2] - rootXZ[o * 2], rootXZ[p * 2 + 1] - rootXZ[o * 2 + 1]);
    return {
      sourceStart: run.sourceStart,
      sourceEnd: run.sourceEnd,
      outputStart: o,
      outputEnd: p,
      ratio: dist / run.lambda,
    };
  });
}

/** One run of cycleSpeedRatios before any root is looked at. */
export interface CycleRun {
  readonly sourceStart: number;
  readonly sourceEnd: number;
  readonly outputStart: number;
  readonly outputEnd: number;
  readonly lambda: number;
}

let _firstCycle = new Int32Array(0);

/**
 * The runs of cycleSpeedRatios (which output frames start and end each measured cycle),
 * sorted by output start: they depend on frameMap and the cycles alone, so an edit can
 * measure its cycles' strides on any root path (edit/strides.ts equaliseStrides).
 */
export function cycleRuns(
  frameMap: ArrayLike<number>,
  cycles: MetricsInput['analysis']['cycles'],
  minLambda: number,
): CycleRun[] {
  const F = frameMap.length;
  const out: CycleRun[] = [];
  // Cycles by start frame (index of the first in `byStart`), so one pass over the output finds
  // every run start (a scan of the whole output per cycle was O(cycles × frames)).
  const byStart = cycles
    .filter((c) => c.lambda > minLambda && c.lambda > 0)
    .sort((x, y) => x.start - y.start);
  if (byStart.length === 0) return out;
  const span = byStart[byStart.length - 1].start + 1;
  if (_firstCycle.length < span) _firstCycle = new Int32Array(span);
  const first = _firstCycle;
  first.fill(-1, 0, span);
  for (let k = byStart.length - 1; k >= 0; k--)
    if (byStart[k].start >= 0) first[byStart[k].start] = k;
  for (let o = 0; o < F; o++) {
    const a = frameMap[o];
    const k0 = a >= 0 && a < span ? first[a] : -1;
    if (k0 < 0) continue;
    // Skip repeats of a: the run starts at the last output frame showing a.
    if (o + 1 < F && frameMap[o + 1] === a) continue;
    for (let k = k0; k < byStart.length && byStart[k].start === a; k++) {
      const cycle = byStart[k];
      const d = cycle.end;
      let p = o + 1;
      while (p < F && frameMap[p] >= frameMap[p - 1] && frameMap[p] < d) p++;
      if (p < F && frameMap[p] === d && frameMap[p] >= frameMap[p - 1]) {
        out.push({
          sourceStart: a,
          sourceEnd: d,
          outputStart: o,
          outputEnd: p,
          lambda: cycle.lambda,
        });
      }
    }
  }
  out.sort((x, y) => x.outputStart - y.outputStart);
  return out;
}

/** Mean cycle length in frames of the source cycles (the sway period); 1 without cycles. */
function cycleWindow(cycles: MetricsInput['analysis']['cycles']): number {
  if (cycles.length === 0) return 1;
  let sum = 0;
  for (const c of cycles) sum += c.end - c.start;
  return Math.max(1, Math.round(sum / cycles.length));
}

/**
 * The root path averaged over a window of `window` frames centred on each frame (removes the
 * pelvis sway, whose period is one cycle). Near the ends the window shrinks symmetrically so
 * it stays centred. xz, out: F×2, i = f*2.
 */
export function cycleAveragedPath(
  out: Float64Array,
  xz: Float64Array,
  window: number,
): Float64Array {
  const F = xz.length >> 1;
  const half = Math.max(0, Math.floor(window / 2));
  // Prefix sums, (F+1)×2.
  const pre = scratchF64(S_PREFIX, (F + 1) * 2);
  pre[0] = pre[1] = 0;
  for (let f = 0; f < F; f++) {
    pre[(f + 1) * 2] = pre[f * 2] + xz[f * 2];
    pre[(f + 1) * 2 + 1] = pre[f * 2 + 1] + xz[f * 2 + 1];
  }
  for (let f = 0; f < F; f++) {
    const h = Math.min(half, f, F - 1 - f);
    const lo = f - h,
      hi = f + h + 1;
    const n = hi - lo;
    out[f * 2] = (pre[hi * 2] - pre[lo * 2]) / n;
    out[f * 2 + 1] = (pre[hi * 2 + 1] - pre[lo * 2 + 1]) / n;
  }
  return out;
}

/** Squared distance from (px, pz) to segment m of the polyline (points m and m+1). */
function segmentDistance2(curve: Float64Array, m: number, px: number, pz: number): number {
  const ax = curve[m * 2],
    az = curve[m * 2 + 1];
  const bx = curve[m * 2 + 2],
    bz = curve[m * 2 + 3];
  const ex = bx - ax,
    ez = bz - az;
  const l2 = ex * ex + ez * ez;
  let t = l2 > 0 ? ((px - ax) * ex + (pz - az) * ez) / l2 : 0;
  t = t < 0 ? 0 : t > 1 ? 1 : t;
  const dx = px - ax - t * ex,
    dz = pz - az - t * ez;
  return dx * dx + dz * dz;
}

/** Squared distance from (px, pz) to the box (minX, minZ, maxX, maxZ) at box[o..o+3]. */
function boxDistance2(box: Float64Array, o: number, px: number, pz: number): number {
  const dx = px < box[o] ? box[o] - px : px > box[o + 2] ? px - box[o + 2] : 0;
  const dz = pz < box[o + 1] ? box[o + 1] - pz : pz > box[o + 3] ? pz - box[o + 3] : 0;
  return dx * dx + dz * dz;
}

/**
 * out[g*4 … g*4+3] = (minX, minZ, maxX, maxZ) of the points g·per … min(S, (g+1)·per) of the
 * polyline (S segments): the box of segments g·per … (g+1)·per − 1, for every group g.
 */
function groupBoxes(out: Float64Array, curve: Float64Array, S: number, per: number): void {
  const n = Math.ceil(S / per);
  for (let g = 0; g < n; g++) {
    let x0 = Infinity,
      z0 = Infinity,
      x1 = -Infinity,
      z1 = -Infinity;
    const last = Math.min(S, (g + 1) * per);
    for (let m = g * per; m <= last; m++) {
      const x = curve[m * 2],
        z = curve[m * 2 + 1];
      if (x < x0) x0 = x;
      if (x > x1) x1 = x;
      if (z < z0) z0 = z;
      if (z > z1) z1 = z;
    }
    out[g * 4] = x0;
    out[g * 4 + 1] = z0;
    out[g * 4 + 2] = x1;
    out[g * 4 + 3] = z1;
  }
}

/** Segments per bounding box (a leaf of the grid search) in distancesToPolyline. */
const BLOCK = 16;
/** Segments per sub-block (BLOCK is a multiple of it). */
const SUB = 4;

// Grow-only scratch of distancesToPolyline: leaf boxes, the grid's cell → leaves lists (CSR)
// and the per-leaf visit stamps.
let _leafBox = new Float64Array(0);
let _subBox = new Float64Array(0);
let _cellStart = new Int32Array(0);
let _cellLeaves = new Int32Array(0);
let _stamp = new Int32Array(0);
let _cursor = new Int32Array(0);

/**
 * Distance of every point of `xz` (F×2) to the polyline `curve` (M×2): the exact global
 * minimum over its segments. Points follow the curve, so a walk from the previous point's
 * nearest segment gives a tight upper bound r first; then only the blocks of BLOCK segments
 * listed in the uniform-grid cells within r of the point (a block is listed in every cell its
 * bounding box overlaps) are looked at, and in those whose box is nearer than the bound the
 * sub-blocks of SUB segments whose box is nearer still are scanned —
 * so a curve that loops back or overlaps itself is handled and the cost per point stays
 * about the number of blocks near it (linear in F; a few hundred per point on the tiled,
 * self-overlapping 100k-frame bench path).
 * @throws MetricsError `shapeMismatch` for a curve without points (M = 0).
 */
export function distancesToPolyline(
  out: Float64Array,
  xz: Float64Array,
  curve: Float64Array,
): Float64Array {
  const F = xz.length >> 1;
  const M = curve.length >> 1;
  if (M === 0) {
    // No curve has no nearest point: a typed error rather than F distances of Infinity.
    throw new MetricsError('shapeMismatch', -1, 'the curve has no points');
  }
  if (M === 1) {
    for (let f = 0; f < F; f++) out[f] = len2(xz[f * 2] - curve[0], xz[f * 2 + 1] - curve[1]);
    return out;
  }
  const S = M - 1; // segments
  const nb = Math.ceil(S / BLOCK);
  if (_leafBox.length < nb * 4) _leafBox = new Float64Array(nb * 4 + 64);
  const box = _leafBox; // nb×4: minX, minZ, maxX, maxZ of each block's points
  let X0 = Infinity,
    Z0 = Infinity,
    X1 = -Infinity,
    Z1 = -Infinity,
    extent = 0;
  // Sub-blocks of SUB segments: a block near the point scans only its sub-blocks nearer than
  // the bound (on a path that laps itself every lap's block passes the block test). A block's
  // box is the union of its sub-blocks' (they cover the same points).
  const ns = Math.ceil(S / SUB);
  if (_subBox.length < ns * 4) _subBox = new Float64Array(ns * 4 + 64);
  const sub = _subBox;
  groupBoxes(sub, curve, S, SUB);
  for (let b = 0; b < nb; b++) {
    let x0 = Infinity,
      z0 = Infinity,
      x1 = -Infinity,
      z1 = -Infinity;
    for (let q = b * (BLOCK / SUB), qEnd = Math.min(ns, q + BLOCK / SUB); q < qEnd; q++) {
      if (sub[q * 4] < x0) x0 = sub[q * 4];
      if (sub[q * 4 + 1] < z0) z0 = sub[q * 4 + 1];
      if (sub[q * 4 + 2] > x1) x1 = sub[q * 4 + 2];
      if (sub[q * 4 + 3] > z1) z1 = sub[q * 4 + 3];
    }
    box[b * 4] = x0;
    box[b * 4 + 1] = z0;
    box[b * 4 + 2] = x1;
    box[b * 4 + 3] = z1;
    if (x0 < X0) X0 = x0;
    if (z0 < Z0) Z0 = z0;
    if (x1 > X1) X1 = x1;
    if (z1 > Z1) Z1 = z1;
    extent += Math.max(x1 - x0, z1 - z0);
  }
  // Cell size: the mean block extent, grown until the grid has at most 4 cells per block.
  const W = X1 - X0,
    H = Z1 - Z0;
  let h = extent / nb;
  if (!(h > 0)) h = Math.max(W, H, 1e-12);
  let gx = Math.floor(W / h) + 1,
    gz = Math.floor(H / h) + 1;
  while (gx * gz > 4 * nb + 16) {
    h *= 1.5;
    gx = Math.floor(W / h) + 1;
    gz = Math.floor(H / h) + 1;
  }
  const inv = 1 / h;
  const cellX = (x: number): number => Math.min(gx - 1, Math.max(0, Math.floor((x - X0) * inv)));
  const cellZ = (z: number): number => Math.min(gz - 1, Math.max(0, Math.floor((z - Z0) * inv)));
  // CSR lists: count, prefix, fill.
  const cells = gx * gz;
  if (_cellStart.length < cells + 1) _cellStart = new Int32Array(cells + 1 + 64);
  const start = _cellStart;
  start.fill(0, 0, cells + 1);
  let entries = 0;
  for (let b = 0; b < nb; b++) {
    const cx0 = cellX(box[b * 4]),
      cz0 = cellZ(box[b * 4 + 1]),
      cx1 = cellX(box[b * 4 + 2]),
      cz1 = cellZ(box[b * 4 + 3]);
    for (let cz = cz0; cz <= cz1; cz++)
      for (let cx = cx0; cx <= cx1; cx++) start[cz * gx + cx + 1]++;
    entries += (cx1 - cx0 + 1) * (cz1 - cz0 + 1);
  }
  for (let c = 0; c < cells; c++) start[c + 1] += start[c];
  if (_cellLeaves.length < entries) _cellLeaves = new Int32Array(entries + (entries >> 2) + 64);
  const leaves = _cellLeaves;
  if (_stamp.length < nb) _stamp = new Int32Array(nb + 64);
  const stamp = _stamp;
  stamp.fill(-1, 0, nb);
  // Fill with a moving cursor per cell.
  if (_cursor.length < cells) _cursor = new Int32Array(cells + (cells >> 2) + 64);
  const cursor = _cursor;
  cursor.set(start.subarray(0, cells));
  for (let b = 0; b < nb; b++) {
    const cx0 = cellX(box[b * 4]),
      cz0 = cellZ(box[b * 4 + 1]),
      cx1 = cellX(box[b * 4 + 2]),
      cz1 = cellZ(box[b * 4 + 3]);
    for (let cz = cz0; cz <= cz1; cz++)
      for (let cx = cx0; cx <= cx1; cx++) leaves[cursor[cz * gx + cx]++] = b;
  }
  const MARGIN = 4;
  let best = 0;
  for (let f = 0; f < F; f++) {
    const px = xz[f * 2],
      pz = xz[f * 2 + 1];
    // bd: squared distance. Upper bound from the neighbourhood of the previous nearest segment.
    let bd = Infinity;
    let bi = best;
    const lo = Math.max(0, best - MARGIN);
    const hi = Math.min(S - 1, best + MARGIN);
    for (let m = lo; m <= hi; m++) {
      const d = segmentDistance2(curve, m, px, pz);
      if (d < bd) {
        bd = d;
        bi = m;
      }
    }
    const r = Math.sqrt(bd);
    const qx0 = cellX(px - r),
      qx1 = cellX(px + r),
      qz0 = cellZ(pz - r),
      qz1 = cellZ(pz + r);
    for (let cz = qz0; cz <= qz1; cz++) {
      for (let cx = qx0; cx <= qx1; cx++) {
        const c = cz * gx + cx;
        for (let e = start[c], eEnd = start[c + 1]; e < eEnd; e++) {
          const b = leaves[e];
          if (stamp[b] === f) continue;
          stamp[b] = f;
          if (boxDistance2(box, b * 4, px, pz) >= bd) continue;
          const qEnd = Math.min(ns, (b + 1) * (BLOCK / SUB));
          for (let q = b * (BLOCK / SUB); q < qEnd; q++) {
            if (boxDistance2(sub, q * 4, px, pz) >= bd) continue;
            const end = Math.min(S, (q + 1) * SUB);
            for (let m = q * SUB; m < end; m++) {
              // [lo, hi] was measured above: its minimum is already in bd.
              if (m >= lo && m <= hi) continue;
              const d = segmentDistance2(curve, m, px, pz);
              if (d < bd) {
                bd = d;
                bi = m;
              }
            }
          }
        }
      }
    }
    best = bi;
    out[f] = Math.sqrt(bd);
  }
  return out;
}

/**
 * Pose continuity (design §5): out[f] = the largest rotation change of any joint's local
 * rotation from frame f−1 to f, degrees (quaternion angle, sign-independent); out[0] = 0.
 * The per-frame curve lets seams be checked against the input's largest change.
 */
export function poseDeltaPerFrame(out: Float64Array, pose: Pose): Float64Array {
  const F = pose.frameCount;
  const J = pose.jointCount;
  const lrot = pose.lrot;
  if (F > 0) out[0] = 0;
  for (let f = 1; f < F; f++) {
    // The angle grows as |q0·q1| falls: find the joint with the smallest |dot|, then take
    // its exact angle.
    let minDot = Infinity,
      worst = 0;
    const b0 = (f - 1) * J * 4,
      b1 = f * J * 4;
    for (let j = 0; j < J; j++) {
      const i0 = b0 + j * 4,
        i1 = b1 + j * 4;
      const d = Math.abs(
        lrot[i0] * lrot[i1] +
          lrot[i0 + 1] * lrot[i1 + 1] +
          lrot[i0 + 2] * lrot[i1 + 2] +
          lrot[i0 + 3] * lrot[i1 + 3],
      );
      if (d < minDot) {
        minDot = d;
        worst = j;
      }
    }
    out[f] = J > 0 ? angleBetween(lrot, b0 + worst * 4, lrot, b1 + worst * 4) * RAD2DEG : 0;
  }
  return out;
}

/** The value largestPoseDelta found (degrees). */
let _largest = 0;

/**
 * The first frame f ≥ start of the largest poseDeltaPerFrame value (> 0; −1 when none), that
 * value in _largest — as from poseDeltaPerFrame, scanning the lazy joints only where
 * `lazy.bound` cannot rule them out. A lazy joint changes by at most B = bound[f] (with a
 * margin for rounding), so its |dot| is at least cos(B/2): above the eager joints' smallest
 * |dot| it cannot be the frame's worst joint; and a frame whose eager value and B both stay
 * below the eager maximum cannot hold the largest value.
 */
function largestPoseDelta(pose: Pose, start: number, lazy: LazyRotations): number {
  const F = pose.frameCount;
  const J = pose.jointCount;
  if (J === 0 || F < 2) return -1;
  const lrot = pose.lrot;
  const eagerMin = scratchF64(S_DELTA, F);
  const eagerWorst = scratchI32(I_WORST, F);
  const eagerDeg = scratchF64(S_EAGER_DEG, F);
  const { eager, lazy: others, bound } = lazy;
  let eagerMax = 0;
  for (let f = Math.max(1, start); f < F; f++) {
    const b0 = (f - 1) * J * 4,
      b1 = f * J * 4;
    let minDot = Infinity,
      worst = -1;
    for (let k = 0; k < eager.length; k++) {
      const d = Math.abs(dot4(lrot, b0 + eager[k] * 4, b1 + eager[k] * 4));
      if (d < minDot) {
        minDot = d;
        worst = eager[k];
      }
    }
    eagerMin[f] = minDot;
    eagerWorst[f] = worst;
    const w = worst < 0 ? 0 : worst;
    eagerDeg[f] = angleBetween(lrot, b0 + w * 4, lrot, b1 + w * 4) * RAD2DEG;
    if (eagerDeg[f] > eagerMax) eagerMax = eagerDeg[f];
  }
  let best = 0,
    bestFrame = -1;
  for (let f = Math.max(1, start); f < F; f++) {
    const b = bound[f] * (1 + 1e-6) + 1e-9;
    let value = eagerDeg[f];
    const ruledOut =
      (b < Math.PI && Math.cos(b / 2) - 1e-14 > eagerMin[f]) ||
      (b * RAD2DEG < eagerMax && eagerDeg[f] < eagerMax);
    if (!ruledOut && others.length > 0) {
      lazy.ensure(f - 1);
      lazy.ensure(f);
      const b0 = (f - 1) * J * 4,
        b1 = f * J * 4;
      let minDot = eagerMin[f],
        worst = eagerWorst[f];
      // Ties go to the lower joint index, as in the ascending scan of every joint.
      for (let k = 0; k < others.length; k++) {
        const j = others[k];
        const d = Math.abs(dot4(lrot, b0 + j * 4, b1 + j * 4));
        if (d < minDot || (d === minDot && j < worst)) {
          minDot = d;
          worst = j;
        }
      }
      if (worst !== eagerWorst[f]) {
        const w = worst < 0 ? 0 : worst;
        value = angleBetween(lrot, b0 + w * 4, lrot, b1 + w * 4) * RAD2DEG;
      }
    }
    if (value > best) {
      best = value;
      bestFrame = f;
    }
  }
  _largest = best;
  return bestFrame;
}

/** q[i0..]·q[i1..] of two xyzw quaternions in one array (the expression order of the scans). */
function dot4(q: Float64Array, i0: number, i1: number): number {
  return q[i0] * q[i1] + q[i0 + 1] * q[i1 + 1] + q[i0 + 2] * q[i1 + 2] + q[i0 + 3] * q[i1 + 3];
}
