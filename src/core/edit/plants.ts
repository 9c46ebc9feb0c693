/**
 * Foot plants (design §2.6; paper §3.6).
 *
 * footpath: every source contact interval, as it appears in the output, is moved RIGIDLY by the
 * placement transform at its middle frame: the ankle's world trajectory (heel-strike → flat →
 * toe-off) and its world rotation become the IK targets of every frame of that contact, so the
 * foot neither slides nor loses its roll. The correction (target − where placement put the
 * ankle) is interpolated across each swing so nothing jumps; where a leg cannot reach, the root
 * is lowered a little, smoothly (Kovar 2002).
 *
 * paper: in each landing run, the foot position of its first frame is held for all its frames
 * by per-frame IK (§3.6), nothing else.
 */
import { smoothstep } from '../math/smoothstep';
import { len3 } from '../math/vec';
import { dot, fromYaw, multiply, transformPoint } from '../math/quat';
import type { FootJoints } from '../gait/types';
import { jointChainPositions } from '../motion/fk';
import type { Pose } from '../motion/types';
import {
  lastAnkle,
  legChainLengths,
  legIkJoints,
  solveLegIK,
  solveLegIKWorld,
  DEFAULT_MAX_STRETCH,
  LEG_IK_SLOTS,
} from '../ik/twoBone';
import { loweringLeftShort, rootLoweringForReach, rootShiftForReach } from '../ik/rootLowering';
import type { EditBase } from './base';
import type { Timeline } from './timeline';
import type { OutputFlags } from './output';
import { angleDiff, composeRigid, invertRigid } from './placement';

export interface PlantResult {
  /** Frames × legs where IK could not reach, and the largest miss (clip units). */
  readonly unreachable: number;
  readonly maxMiss: number;
  /** Largest root lowering applied, clip units. */
  readonly maxDrop: number;
  /**
   * footpath only: the root's horizontal move for reach (x, z), F'×2, when any frame needed
   * one (the lowering is in y alone). Module scratch, valid until the next call.
   */
  readonly rootShift?: Float64Array;
  /**
   * footpath only: the output foot points F'×4×3 (layout of Analysis.footPositions: left
   * ankle, left toe, right ankle, right toe) of the pose as the plants left it — the IK's
   * solved ankles, the FK of the rest — or absent when a toe does not hang off its ankle.
   * Module scratch, valid until the next call; frames whose leg or pelvis rotations change
   * afterwards (rate limiting) must be recomputed by the caller.
   */
  readonly feet?: Float64Array;
}

const _target = new Float64Array(3);
const _rot = new Float64Array(4);
const _yaw = new Float64Array(4);
const _H = new Float64Array(3);
const _T = new Float64Array(3);
const _D = new Float64Array(3);
const _a = new Float64Array(3);
const _b = new Float64Array(3);
const _lengths = new Float64Array(2);

/** Source ankle of side s at output frame o (interpolated between fa and fb when adjacent). */
function sourceAnkle(base: EditBase, tl: Timeline, o: number, s: number, out: Float64Array): void {
  const a = tl.fa[o],
    b = tl.fb[o],
    w = tl.w[o];
  const P = base.anklePos;
  if (w > 0 && b === a + 1) {
    for (let c = 0; c < 3; c++)
      out[c] = P[(a * 2 + s) * 3 + c] * (1 - w) + P[(b * 2 + s) * 3 + c] * w;
  } else {
    const n = tl.nearest[o];
    for (let c = 0; c < 3; c++) out[c] = P[(n * 2 + s) * 3 + c];
  }
}

/** Source ankle of side s at source frame f. */
function sourceAnkleAt(base: EditBase, f: number, s: number, out: Float64Array): void {
  const P = base.anklePos;
  out[0] = P[(f * 2 + s) * 3];
  out[1] = P[(f * 2 + s) * 3 + 1];
  out[2] = P[(f * 2 + s) * 3 + 2];
}

// cos / sin of the last angle applyTarget saw: H changes only where a contact crosses a splice.
let _hAngle = NaN;
let _hCos = 1;
let _hSin = 0;

/** out = H(src) + D: a source point moved by the contact's rigid transform and offset. */
function applyTarget(out: Float64Array, H: Float64Array, src: Float64Array, D: Float64Array): void {
  if (!Object.is(H[0], _hAngle)) {
    _hAngle = H[0];
    _hCos = Math.cos(_hAngle);
    _hSin = Math.sin(_hAngle);
  }
  const c = _hCos,
    sn = _hSin;
  out[0] = c * src[0] + sn * src[2] + H[1] + D[0];
  out[1] = src[1] + D[1];
  out[2] = -sn * src[0] + c * src[2] + H[2] + D[2];
}

/** Output contact runs of side s: [start, end) pairs; runs continue across a splice when both sides are in contact. */
function contactRuns(base: EditBase, tl: Timeline, s: number, acrossSplices: boolean): number[] {
  const runs: number[] = [];
  let start = -1;
  let prev = -1;
  for (let o = 0; o < tl.count; o++) {
    const id = base.contactId[tl.nearest[o] * 2 + s];
    const continues = id >= 0 && prev >= 0 && (tl.jump[o] === 1 ? acrossSplices : id === prev);
    if (!continues && start >= 0) {
      runs.push(start, o);
      start = -1;
    }
    if (id >= 0 && start < 0) start = o;
    prev = id;
  }
  if (start >= 0) runs.push(start, tl.count);
  return runs;
}

// Grow-only per-edit scratch.
let _corr = new Float64Array(0); // F'×4 per side: dx, dy, dz, dyaw
let _has = new Uint8Array(0); // F': 1 in a contact run
let _need = new Float64Array(0); // F'×2 active flags
// The legs' IK slots (legIkJoints: hip parent, hip, knee parent, knee, ankle parent, ankle)
// of the placed pose: F'×2×6×3, i = ((o*2 + s)*6 + n)*3 (rotations ×4).
let _fkPos = new Float64Array(0);
let _fkRot = new Float64Array(0);
let _targets = new Float64Array(0); // F'×2×3
let _hips = new Float64Array(0); // F'×2×3
let _drop = new Float64Array(0); // F'
let _shift = new Float64Array(0); // F'×2: the root's horizontal move for reach
let _toeFk = new Float64Array(0); // F'×2×3: placed toe point (joint or End Site) per side
let _toeOwnerRot = new Float64Array(0); // F'×2×4
let _feetOut = new Float64Array(0); // F'×4×3: ankleL, toeL, ankleR, toeR

/**
 * The plant of leg s at output frame o from footpathPlants' scratch: its ankle target into
 * _target and its wanted ankle world rotation (the placed one turned by the correction's
 * yaw) into _rot.
 */
function loadPlant(o: number, s: number): void {
  const t = (o * 2 + s) * 3;
  _target[0] = _targets[t];
  _target[1] = _targets[t + 1];
  _target[2] = _targets[t + 2];
  fromYaw(_yaw, 0, _corr[(o * 2 + s) * 4 + 3]);
  multiply(_rot, 0, _yaw, 0, _fkRot, slotOf(o, s, SLOT_ANKLE) * 4);
}

/** FK slots per output frame: both legs' IK slots. */
const CHAIN = 2 * LEG_IK_SLOTS;
/** Slot of the hip and of the ankle within a leg's IK slots (legIkJoints order). */
const SLOT_HIP = 1;
const SLOT_ANKLE = 5;
/** Index of slot n of leg s at output frame o in the F'×CHAIN FK buffers. */
function slotOf(o: number, s: number, n: number): number {
  return o * CHAIN + s * LEG_IK_SLOTS + n;
}

/** FK of both legs' IK slots at every output frame of the placed pose, into _fkPos / _fkRot. */
function legChainFk(
  base: EditBase,
  pose: Pose,
  legs: readonly [FootJoints, FootJoints],
  Fo: number,
): void {
  const joints = new Int32Array(CHAIN);
  joints.set(legIkJoints(base.skeleton, legs[0]), 0);
  joints.set(legIkJoints(base.skeleton, legs[1]), LEG_IK_SLOTS);
  jointChainPositions(
    base.skeleton,
    pose,
    joints,
    0,
    Fo,
    _fkPos.subarray(0, Fo * CHAIN * 3),
    _fkRot.subarray(0, Fo * CHAIN * 4),
  );
}

function ensure(F: number): void {
  if (_has.length >= F) return;
  _corr = new Float64Array(F * 8);
  _has = new Uint8Array(F);
  _need = new Float64Array(F * 2);
  _fkPos = new Float64Array(F * CHAIN * 3);
  _fkRot = new Float64Array(F * CHAIN * 4);
  _targets = new Float64Array(F * 6);
  _hips = new Float64Array(F * 6);
  _drop = new Float64Array(F);
  _shift = new Float64Array(F * 2);
  _toeFk = new Float64Array(F * 6);
  _toeOwnerRot = new Float64Array(F * 8);
  _feetOut = new Float64Array(F * 12);
}

/**
 * The metric's toe point (toe joint, else the toe End Site, else the ankle) of both legs at
 * every output frame of the placed pose, into `_toeFk` (F'×2×3).
 */
function placedToes(
  base: EditBase,
  pose: Pose,
  legs: readonly [FootJoints, FootJoints],
  Fo: number,
  fkPos: Float64Array,
  fkRot: Float64Array,
): Float64Array {
  const { skeleton } = base;
  const J = pose.jointCount;
  const pos = _toeFk.subarray(0, Fo * 6);
  for (let s = 0; s < 2; s++) {
    const leg = legs[s];
    const site = leg.toe < 0 && leg.toeEnd >= 0 ? skeleton.endSites[leg.toeEnd] : null;
    const owner = leg.toe >= 0 ? leg.toe : site ? site.parent : leg.ankle;
    const ownerParent = leg.toe >= 0 ? skeleton.joints[leg.toe].parent : owner;
    if (leg.toe < 0 && !site) {
      // No toe point: the ankle stands for it (as in the metric).
      for (let o = 0; o < Fo; o++) {
        const fi = slotOf(o, s, SLOT_ANKLE) * 3;
        pos[(o * 2 + s) * 3] = fkPos[fi];
        pos[(o * 2 + s) * 3 + 1] = fkPos[fi + 1];
        pos[(o * 2 + s) * 3 + 2] = fkPos[fi + 2];
      }
      continue;
    }
    if (ownerParent === leg.ankle) {
      // The toe hangs straight off the ankle: ankle + ankleRot·offset, no extra FK.
      for (let o = 0; o < Fo; o++) {
        const fi = slotOf(o, s, SLOT_ANKLE) * 3;
        const ri = slotOf(o, s, SLOT_ANKLE) * 4;
        const off = site ? site.offset : null;
        const src = off ?? pose.lpos;
        const so = off ? 0 : (o * J + leg.toe) * 3;
        transformPoint(pos, (o * 2 + s) * 3, fkRot, ri, fkPos, fi, src, so);
      }
      continue;
    }
    // A joint between the ankle and the toe: FK of the toe's owner.
    const one = jointChainPositions(
      skeleton,
      pose,
      Int32Array.of(owner),
      0,
      Fo,
      undefined,
      _toeOwnerRot.subarray(0, Fo * 4),
    );
    for (let o = 0; o < Fo; o++) {
      if (site)
        transformPoint(pos, (o * 2 + s) * 3, _toeOwnerRot, o * 4, one, o * 3, site.offset, 0);
      else {
        pos[(o * 2 + s) * 3] = one[o * 3];
        pos[(o * 2 + s) * 3 + 1] = one[o * 3 + 1];
        pos[(o * 2 + s) * 3 + 2] = one[o * 3 + 2];
      }
    }
  }
  return pos;
}

/**
 * Pins the metric's planted point of one output contact run horizontally (design §5 foot
 * skate): in the heel phase the ankle's (x, z) stays at its anchor; in the toe phase the
 * foot pivots about a fixed toe (ankle = toe anchor + the moved foot's ankle − toe). Each
 * anchor is taken where the previous phase left the foot, so the correction is continuous.
 * Height and the ankle's rotation (the roll) stay those of the rigid move in `corr`.
 */
function pinRun(
  base: EditBase,
  tl: Timeline,
  s: number,
  r0: number,
  r1: number,
  corr: Float64Array,
  fkPos: Float64Array,
  toes: Float64Array,
): void {
  let ax = 0,
    az = 0,
    tx = 0,
    tz = 0;
  let prevToe = false;
  for (let o = r0; o < r1; o++) {
    const i = (o * 2 + s) * 4;
    const fi = slotOf(o, s, SLOT_ANKLE) * 3;
    const ti = (o * 2 + s) * 3;
    // Toe − ankle of the moved foot: the placed offset turned by the extra yaw.
    const c = Math.cos(corr[i + 3]),
      sn = Math.sin(corr[i + 3]);
    const ox = toes[ti] - fkPos[fi],
      oz = toes[ti + 2] - fkPos[fi + 2];
    const vx = c * ox + sn * oz,
      vz = -sn * ox + c * oz;
    const toe = base.toeContact[tl.nearest[o] * 2 + s] === 1;
    if (o === r0) {
      ax = fkPos[fi] + corr[i];
      az = fkPos[fi + 2] + corr[i + 2];
    } else if (toe && prevToe) {
      ax = tx - vx;
      az = tz - vz;
    }
    if (toe && !(prevToe && o > r0)) {
      tx = ax + vx;
      tz = az + vz;
    }
    corr[i] = ax - fkPos[fi];
    corr[i + 2] = az - fkPos[fi + 2];
    prevToe = toe;
  }
}

/**
 * footpath plants (design §2.6). `xf` is the placement transform of every output frame,
 * F'×3 (angle, tx, tz): output = Rot(angle)·source + t in the ground plane. `pin` false (no
 * handle moved) keeps the rigid move alone, so the output is the input exactly.
 */
export function footpathPlants(
  base: EditBase,
  tl: Timeline,
  pose: Pose,
  xf: Float64Array,
  flags: OutputFlags,
  pin = true,
): PlantResult {
  const legs = base.legs;
  const Fo = tl.count;
  if (!legs || Fo === 0) return { unreachable: 0, maxMiss: 0, maxDrop: 0 };
  ensure(Fo);
  const { skeleton } = base;
  legChainFk(base, pose, legs, Fo);
  const fkPos = _fkPos.subarray(0, Fo * CHAIN * 3);
  const fkRot = _fkRot.subarray(0, Fo * CHAIN * 4);
  const toes = pin ? placedToes(base, pose, legs, Fo, fkPos, fkRot) : _toeFk;
  const eps = 1e-9 * Math.max(1e-9, base.analysis.legLength);
  const need = _need.subarray(0, Fo * 2);
  need.fill(0);
  const src = new Float64Array(3);
  for (let s = 0; s < 2; s++) {
    const corr = _corr; // side s at (o*2 + s)*4
    _has.fill(0, 0, Fo);
    const runs = contactRuns(base, tl, s, true);
    for (let r = 0; r < runs.length; r += 2) {
      const r0 = runs[r],
        r1 = runs[r + 1];
      const mid = (r0 + r1 - 1) >> 1;
      // H: the rigid transform of the contact; walking away from mid it is re-expressed in
      // each splice's far-side source coordinates (H ∘ G_{o−1}⁻¹ ∘ G_o), plus an offset D
      // that keeps the planted foot where the near side left it (the poses either side of a
      // splice match only approximately).
      for (let dir = 1; dir >= -1; dir -= 2) {
        _H[0] = xf[mid * 3];
        _H[1] = xf[mid * 3 + 1];
        _H[2] = xf[mid * 3 + 2];
        _D[0] = _D[1] = _D[2] = 0;
        for (let o = dir === 1 ? mid : mid - 1; dir === 1 ? o < r1 : o >= r0; o += dir) {
          const crossed = dir === 1 ? o > mid && tl.jump[o] === 1 : tl.jump[o + 1] === 1;
          if (crossed) {
            const from = o - dir; // the frame on the near side
            const cont = Math.min(base.frames - 1, Math.max(0, tl.nearest[from] + dir));
            sourceAnkleAt(base, cont, s, src);
            applyTarget(_a, _H, src, _D);
            invertRigid(_T, 0, xf, from * 3);
            composeRigid(_T, 0, _T, 0, xf, o * 3);
            composeRigid(_H, 0, _H, 0, _T, 0);
            sourceAnkleAt(base, tl.nearest[o], s, src);
            applyTarget(_b, _H, src, _D);
            for (let c = 0; c < 3; c++) _D[c] += _a[c] - _b[c];
          }
          sourceAnkle(base, tl, o, s, src);
          applyTarget(_a, _H, src, _D);
          const fi = slotOf(o, s, SLOT_ANKLE) * 3; // ankle of side s
          const i = (o * 2 + s) * 4;
          corr[i] = _a[0] - fkPos[fi];
          corr[i + 1] = _a[1] - fkPos[fi + 1];
          corr[i + 2] = _a[2] - fkPos[fi + 2];
          corr[i + 3] = angleDiff(_H[0], xf[o * 3]);
          _has[o] = 1;
        }
      }
      if (pin) pinRun(base, tl, s, r0, r1, corr, fkPos, toes);
    }
    // Swing: interpolate the correction from the end of one contact to the start of the next.
    let lastEnd = -1;
    for (let r = 0; r <= runs.length; r += 2) {
      const nextStart = r < runs.length ? runs[r] : -1;
      const g0 = lastEnd >= 0 ? lastEnd : 0;
      const g1 = nextStart >= 0 ? nextStart : Fo;
      for (let o = g0; o < g1; o++) {
        if (_has[o]) continue;
        const i = (o * 2 + s) * 4;
        let t: number;
        let ia: number, ib: number;
        if (lastEnd >= 1 && nextStart >= 0) {
          ia = ((lastEnd - 1) * 2 + s) * 4;
          ib = (nextStart * 2 + s) * 4;
          t = smoothstep((o - (lastEnd - 1)) / (nextStart - (lastEnd - 1)));
        } else if (lastEnd >= 1) {
          ia = ib = ((lastEnd - 1) * 2 + s) * 4;
          t = 0;
        } else if (nextStart >= 0) {
          ia = ib = (nextStart * 2 + s) * 4;
          t = 0;
        } else {
          corr[i] = corr[i + 1] = corr[i + 2] = corr[i + 3] = 0;
          continue;
        }
        for (let c = 0; c < 4; c++) corr[i + c] = corr[ia + c] * (1 - t) + corr[ib + c] * t;
      }
      if (r < runs.length) lastEnd = runs[r + 1];
    }
    for (let o = 0; o < Fo; o++) {
      const i = (o * 2 + s) * 4;
      if (
        Math.abs(corr[i]) > eps ||
        Math.abs(corr[i + 1]) > eps ||
        Math.abs(corr[i + 2]) > eps ||
        corr[i + 3] !== 0
      ) {
        need[o * 2 + s] = 1;
      }
      const fi = slotOf(o, s, SLOT_ANKLE) * 3;
      const hi = slotOf(o, s, SLOT_HIP) * 3;
      const t = (o * 2 + s) * 3;
      _targets[t] = fkPos[fi] + corr[i];
      _targets[t + 1] = fkPos[fi + 1] + corr[i + 1];
      _targets[t + 2] = fkPos[fi + 2] + corr[i + 2];
      _hips[t] = fkPos[hi];
      _hips[t + 1] = fkPos[hi + 1];
      _hips[t + 2] = fkPos[hi + 2];
    }
  }
  const { maxDrop, shifted } = moveRootForReach(base, tl, pose, flags, legs, Fo, need, fkPos);
  const recompute = _has; // F': 1 where moveRootForReach left the FK slots stale
  const shift = _shift.subarray(0, Fo * 2);
  let unreachable = 0;
  let maxMiss = 0;
  // The output feet from what is known here: a solved leg's ankle from the IK, its rotation
  // the wanted one; an unsolved leg's from the FK slots; the toe point off the ankle.
  const toeMode = [toeModeOf(base, legs[0]), toeModeOf(base, legs[1])];
  const feet = toeMode[0] >= 0 && toeMode[1] >= 0 ? _feetOut.subarray(0, Fo * 12) : undefined;
  const J0 = pose.jointCount;
  for (let o = 0; o < Fo; o++) {
    for (let s = 0; s < 2; s++) {
      if (need[o * 2 + s] === 0) {
        if (feet) {
          const a = slotOf(o, s, SLOT_ANKLE);
          footPoints(feet, o, s, toeMode[s], fkRot, a * 4, fkPos, a * 3, legs[s], pose, J0, base);
        }
        continue;
      }
      loadPlant(o, s);
      const res =
        recompute[o] === 1
          ? solveLegIK(skeleton, pose, o, legs[s], _target, _rot)
          : solveLegIKWorld(
              skeleton,
              pose,
              o,
              legs[s],
              fkPos,
              fkRot,
              slotOf(o, s, 0),
              _target,
              _rot,
            );
      flags.legChanged[o * 2 + s] = 1;
      if (feet) {
        lastAnkle(_ankle, 0);
        footPoints(feet, o, s, toeMode[s], _rot, 0, _ankle, 0, legs[s], pose, J0, base);
      }
      if (!res.reached) {
        unreachable++;
        if (res.miss > maxMiss) maxMiss = res.miss;
      }
    }
  }
  return { unreachable, maxMiss, maxDrop, feet, rootShift: shifted ? shift : undefined };
}

const _saved = new Float64Array(12); // hip, knee, ankle rotations of one leg-frame

let _aimLimited = true;
/** Test hook: false leaves the legs as the rate limit turned them (aimLimitedContacts off). */
export function setLimitedContactAim(on: boolean): void {
  _aimLimited = on;
}

/**
 * After the rate limit (pipeline.limitRates) turned leg s's joints back at the frames
 * `touched`, aims each such contact frame's leg at its plant again: the hip swings the ankle
 * onto the line to the target the plants solved for, the knee keeping the bend the limit
 * left (solveLegIK keepKnee), and the ankle takes its wanted rotation again. Kept only where
 * no joint of the leg then steps by more than `cap` (radians) from the frame before or to
 * the frame after. A running leg near straight at push-off bends its knee 44° in a frame
 * for a target 1 cm further; limited to 34°, the unaimed shin swung the toe 7.6 cm
 * (bandai2_run, 6 handles, handle 1 moved 2.2 m). Valid right after footpathPlants (its
 * scratch holds the targets); returns the frames re-aimed.
 */
export function aimLimitedContacts(
  base: EditBase,
  tl: Timeline,
  pose: Pose,
  s: number,
  touched: Uint8Array,
  cap: number,
): number {
  const legs = base.legs;
  const Fo = tl.count;
  if (!_aimLimited || !legs || _need.length < Fo * 2) return 0;
  const leg = legs[s];
  const J = pose.jointCount;
  const lrot = pose.lrot;
  const joints = [leg.hip, leg.knee, leg.ankle]; // _saved's order
  // The limit leaves steps at the cap to rounding: those count as within it.
  const cosHalf = Math.cos((cap + 1e-12) / 2);
  const stepWithin = (p: number, o: number, j: number): boolean => {
    if (p < 0 || p >= Fo) return true;
    // As limitRotationRate tests a step: |q_p · q_o| against cos(cap / 2).
    return Math.abs(dot(lrot, (p * J + j) * 4, lrot, (o * J + j) * 4)) >= cosHalf;
  };
  const within = (o: number, j: number): boolean =>
    stepWithin(o - 1, o, j) && stepWithin(o + 1, o, j);
  let aimed = 0;
  for (let o = 0; o < Fo; o++) {
    if (touched[o] !== 1 || _need[o * 2 + s] !== 1) continue;
    if (base.contactId[tl.nearest[o] * 2 + s] < 0) continue;
    for (let n = 0; n < 3; n++) {
      const i = (o * J + joints[n]) * 4;
      for (let c = 0; c < 4; c++) _saved[n * 4 + c] = lrot[i + c];
    }
    loadPlant(o, s);
    solveLegIK(base.skeleton, pose, o, leg, _target, _rot, { keepKnee: true });
    if (within(o, leg.hip) && within(o, leg.ankle)) {
      aimed++;
      continue;
    }
    // The ankle's wanted rotation steps too far: the ankle keeps the limit's local rotation.
    const a = (o * J + leg.ankle) * 4;
    for (let c = 0; c < 4; c++) lrot[a + c] = _saved[8 + c];
    if (within(o, leg.hip) && within(o, leg.ankle)) {
      aimed++;
      continue;
    }
    for (let n = 0; n < 3; n++) {
      const k = (o * J + joints[n]) * 4;
      for (let c = 0; c < 4; c++) lrot[k + c] = _saved[n * 4 + c];
    }
  }
  return aimed;
}

const _ankle = new Float64Array(3);

/**
 * How the metric's toe point of a leg follows from its ankle: 0 none (the ankle stands for
 * it), 1 a toe joint whose parent is the ankle, 2 a toe End Site on the ankle, −1 anything
 * else (a joint between them: the feet need FK).
 */
function toeModeOf(base: EditBase, leg: FootJoints): number {
  if (leg.toe >= 0) return base.skeleton.joints[leg.toe].parent === leg.ankle ? 1 : -1;
  if (leg.toeEnd >= 0) return base.skeleton.endSites[leg.toeEnd].parent === leg.ankle ? 2 : -1;
  return 0;
}

/** feet[(o*4 + s*2)*3 ..]: ankle and toe of side s at frame o from the ankle's world transform. */
function footPoints(
  feet: Float64Array,
  o: number,
  s: number,
  mode: number,
  rot: Float64Array,
  ro: number,
  pos: Float64Array,
  po: number,
  leg: FootJoints,
  pose: Pose,
  J: number,
  base: EditBase,
): void {
  const i = (o * 4 + s * 2) * 3;
  feet[i] = pos[po];
  feet[i + 1] = pos[po + 1];
  feet[i + 2] = pos[po + 2];
  if (mode === 1) transformPoint(feet, i + 3, rot, ro, pos, po, pose.lpos, (o * J + leg.toe) * 3);
  else if (mode === 2)
    transformPoint(feet, i + 3, rot, ro, pos, po, base.skeleton.endSites[leg.toeEnd].offset, 0);
  else {
    feet[i + 3] = pos[po];
    feet[i + 4] = pos[po + 1];
    feet[i + 5] = pos[po + 2];
  }
}

/** True when both legs' hips are below joint m (so moving m moves every leg slot). */
function legsBelow(base: EditBase, m: number, legs: readonly [FootJoints, FootJoints]): boolean {
  const joints = base.skeleton.joints;
  for (const leg of legs) {
    let j = leg.hip;
    while (j >= 0 && j !== m) j = joints[j].parent;
    if (j !== m) return false;
  }
  return true;
}

/**
 * Root lowering where a leg cannot reach its target (Kovar 2002), smoothed over ≈ 0.1 s, and
 * where lowering alone cannot bring a target within reach (a planted foot the edit swung the
 * pelvis away from) a horizontal move of the root towards it. Moves the root in the pose,
 * marks both legs of every moved frame for IK and shifts their FK slots (or flags the frame
 * in `_has` for the IK to recompute its chain); the horizontal move is left in `_shift`.
 */
function moveRootForReach(
  base: EditBase,
  tl: Timeline,
  pose: Pose,
  flags: OutputFlags,
  legs: readonly [FootJoints, FootJoints],
  Fo: number,
  need: Float64Array,
  fkPos: Float64Array,
): { maxDrop: number; shifted: boolean } {
  const { skeleton } = base;
  const reach = new Float64Array(2);
  for (let s = 0; s < 2; s++) {
    legChainLengths(_lengths, skeleton, base.analysis.pose, 0, legs[s]);
    reach[s] = DEFAULT_MAX_STRETCH * (_lengths[0] + _lengths[1]);
  }
  const drop = _drop.subarray(0, Fo);
  const smoothFrames = Math.max(1, Math.round(0.1 / base.analysis.motion.frameTime));
  const hips = _hips.subarray(0, Fo * 6),
    targets = _targets.subarray(0, Fo * 6);
  rootLoweringForReach(drop, hips, targets, reach, { active: need, smoothFrames });
  const shift = _shift.subarray(0, Fo * 2);
  // A lowered frame IK's both legs, so one whose leg was not in the lowering's need may
  // still be short of it: the shift looks at both legs wherever the root moves.
  let lowered = false;
  for (let o = 0; o < Fo && !lowered; o++) lowered = drop[o] > 0;
  const shifted =
    (loweringLeftShort() || lowered) &&
    rootShiftForReach(shift, hips, targets, reach, drop, { active: need, smoothFrames });
  let maxDrop = 0;
  const J = pose.jointCount;
  const m = base.motionRoot;
  // A moved BVH ROOT moves every leg joint by (sx, −d, sz) in the world: the FK slots are
  // shifted instead of recomputed. Otherwise (a motion root below another joint) the IK
  // recomputes that frame's chain itself.
  const shiftSlots = base.rootParent < 0 && legsBelow(base, m, legs);
  const recompute = _has; // F': 1 where the FK slots are stale (reused scratch)
  recompute.fill(0, 0, Fo);
  for (let o = 0; o < Fo; o++) {
    const d = drop[o] > 0 ? drop[o] : 0;
    const sx = shifted ? shift[o * 2] : 0,
      sz = shifted ? shift[o * 2 + 1] : 0;
    if (d === 0 && sx === 0 && sz === 0) continue;
    maxDrop = Math.max(maxDrop, d);
    moveRoot(base, pose, o, tl.nearest[o], sx, -d, sz, J, m);
    flags.rootChanged[o] = 1;
    need[o * 2] = 1;
    need[o * 2 + 1] = 1;
    if (!shiftSlots) {
      recompute[o] = 1;
      continue;
    }
    for (let n = 0; n < CHAIN; n++) {
      const i = (o * CHAIN + n) * 3;
      fkPos[i] += sx;
      fkPos[i + 1] -= d;
      fkPos[i + 2] += sz;
    }
  }
  return { maxDrop, shifted };
}

/**
 * Moves the motion root's world position by (vx, vy, vz) at output frame o (its local
 * translation if it is a ROOT, else that offset in its parent's frame at the source frame).
 */
function moveRoot(
  base: EditBase,
  pose: Pose,
  o: number,
  source: number,
  vx: number,
  vy: number,
  vz: number,
  J: number,
  m: number,
): void {
  const p = (o * J + m) * 3;
  if (base.rootParent < 0) {
    pose.lpos[p] += vx;
    pose.lpos[p + 1] += vy;
    pose.lpos[p + 2] += vz;
    return;
  }
  // conj(parentRot)·v
  const q = base.parentRot;
  const f = source;
  const x = -q[f * 4],
    y = -q[f * 4 + 1],
    z = -q[f * 4 + 2],
    w = q[f * 4 + 3];
  const tx = 2 * (y * vz - z * vy),
    ty = 2 * (z * vx - x * vz),
    tz = 2 * (x * vy - y * vx);
  pose.lpos[p] += vx + w * tx + (y * tz - z * ty);
  pose.lpos[p + 1] += vy + w * ty + (z * tx - x * tz);
  pose.lpos[p + 2] += vz + w * tz + (x * ty - y * tx);
}

/**
 * Paper §3.6: in each landing run (the frames of one source contact, in the output), the ankle
 * position of the run's first frame is held at every frame of the run by per-frame IK; the
 * ankle keeps its world rotation.
 */
export function paperPlants(
  base: EditBase,
  tl: Timeline,
  pose: Pose,
  flags: OutputFlags,
): PlantResult {
  const legs = base.legs;
  const Fo = tl.count;
  if (!legs || Fo === 0) return { unreachable: 0, maxMiss: 0, maxDrop: 0 };
  ensure(Fo);
  const { skeleton } = base;
  legChainFk(base, pose, legs, Fo);
  const fkPos = _fkPos.subarray(0, Fo * CHAIN * 3);
  const fkRot = _fkRot.subarray(0, Fo * CHAIN * 4);
  let unreachable = 0;
  let maxMiss = 0;
  const eps = 1e-9 * Math.max(1e-9, base.analysis.legLength);
  for (let s = 0; s < 2; s++) {
    const runs = contactRuns(base, tl, s, false);
    for (let r = 0; r < runs.length; r += 2) {
      const r0 = runs[r];
      const a = slotOf(r0, s, SLOT_ANKLE) * 3;
      _target[0] = fkPos[a];
      _target[1] = fkPos[a + 1];
      _target[2] = fkPos[a + 2];
      for (let o = r0 + 1; o < runs[r + 1]; o++) {
        const fi = slotOf(o, s, SLOT_ANKLE) * 3;
        const moved = len3(
          fkPos[fi] - _target[0],
          fkPos[fi + 1] - _target[1],
          fkPos[fi + 2] - _target[2],
        );
        if (moved <= eps) continue;
        const res = solveLegIKWorld(
          skeleton,
          pose,
          o,
          legs[s],
          fkPos,
          fkRot,
          slotOf(o, s, 0),
          _target,
          null,
        );
        flags.legChanged[o * 2 + s] = 1;
        if (!res.reached) {
          unreachable++;
          if (res.miss > maxMiss) maxMiss = res.miss;
        }
      }
    }
  }
  return { unreachable, maxMiss, maxDrop: 0 };
}
