/**
 * Analytic two-bone leg IK, hip–knee–ankle (design §2.6; the per-frame IK of paper §3.6).
 *
 * The knee angle comes from the law of cosines, then the whole chain swings about the hip so
 * the ankle lands on the target, keeping the knee in its original bend plane; last, the ankle's
 * local rotation is set so its world rotation is the requested one. Only `lrot` of hip, knee
 * and ankle at one frame is written; `lpos` never changes, so bone lengths cannot.
 *
 * `solveLegIK` computes the FK of the chain's ancestors (root → ankle) at that one frame into
 * module scratch; `solveLegIKWorld` takes those world transforms from the caller instead (a
 * batch FK over every frame, `legIkJoints`). No allocation per call.
 */
import { fromAxisAngle, identity, multiply, normalize, rotateVec3 } from '../math/quat';
import { len3 } from '../math/vec';
import type { FootJoints } from '../gait/types';
import type { Pose, Skeleton } from '../motion/types';

export type IkErrorKind = 'invalidChain' | 'frameOutOfRange';

/** A leg chain that is not hip → … → knee → … → ankle, or a frame outside the pose. */
export class IkError extends Error {
  readonly kind: IkErrorKind;
  /** Joint where the chain breaks (the knee or the ankle), -1 for a frame error. */
  readonly joint: number;
  readonly frame: number;
  constructor(kind: IkErrorKind, joint: number, frame: number, reason: string) {
    super(`${kind} (joint ${joint}, frame ${frame}): ${reason}`);
    this.name = 'IkError';
    this.kind = kind;
    this.joint = joint;
    this.frame = frame;
  }
}

export interface LegIkOptions {
  /** Fraction of the full leg length (a + b) the hip→ankle distance may reach. Default 0.999. */
  readonly maxStretch?: number;
  /**
   * True: leave the knee's bend as it is and only swing the hip (and set the ankle's
   * rotation), so the ankle lands on the hip→target line at its current distance — aiming a
   * leg whose knee something else has set (the rate limit) back at its target.
   */
  readonly keepKnee?: boolean;
}

export interface LegIkResult {
  /** False when the target was out of reach (too far, or too close to the hip). */
  readonly reached: boolean;
  /** Distance from the target to where the ankle ended, clip units; 0 when reached. */
  readonly miss: number;
}

export const DEFAULT_MAX_STRETCH = 0.999;

/** Bend angles with sin below this count as a straight (or fully folded) leg. */
const STRAIGHT_SIN = 1e-6;
/**
 * Below this sin of the bend (≈ 2°) the bend plane leans towards the foot-forward plane
 * (see solveLegIK); above it the leg's own plane is used unchanged.
 */
const NEAR_STRAIGHT_SIN = Math.sin((2 * Math.PI) / 180);
/** A miss below this fraction of the leg length (rounding of a target at the reach limit) counts as reached. */
const REACH_TOLERANCE = 1e-9;

// Chain scratch, grown on demand: path of joints root → ankle, and their world transforms.
let _path = new Int32Array(32); // n joints, path[k+1]'s parent is path[k]
let _gpos = new Float64Array(32 * 3); // n×3, i = k*3
let _grot = new Float64Array(32 * 4); // n×4, i = k*4, xyzw
/**
 * Where the solver reads the chain's world transforms: slot k at _gp[_o3 + k*3] and
 * _gr[_o4 + k*4] — the scratch above (offsets 0) after chainForwardKinematics, or the
 * caller's batch FK arrays in solveLegIKWorld (no copy per solve).
 */
let _gp: Float64Array<ArrayBufferLike> = _gpos;
let _gr: Float64Array<ArrayBufferLike> = _grot;
let _o3 = 0;
let _o4 = 0;
let _kHip = 0;
let _kKnee = 0;
let _n = 0;
/** False when the hip is a ROOT (its parent's world rotation is the identity). */
let _hipHasParent = false;

const _v = new Float64Array(3 * 4); // vec3 scratch slots, slot s at s*3
const _q = new Float64Array(4 * 2); // quat scratch slots, slot s at s*4
// vec slots (the straight-leg fallback's helpers)
const V_N = 0; // bend-plane normal
const V_U = 3; // unit knee→hip
const V_TMP = 6;
const V_FWD = 9;
// quat slots
const Q_KNEE = 0; // world delta at the knee
const Q_HIP = 4; // world delta at the hip

/**
 * World transforms of every ancestor of `leg.ankle` at `frame` (eq. 1 restricted to the chain),
 * into module scratch; sets _n, _kHip, _kKnee. Throws IkError for a malformed chain.
 */
function chainForwardKinematics(
  skeleton: Skeleton,
  pose: Pose,
  frame: number,
  leg: FootJoints,
): void {
  if (!(frame >= 0 && frame < pose.frameCount) || !Number.isInteger(frame)) {
    throw new IkError('frameOutOfRange', -1, frame, `frame outside [0, ${pose.frameCount})`);
  }
  const joints = skeleton.joints;
  const J = pose.jointCount;
  const ankle = leg.ankle;
  if (!(ankle >= 0 && ankle < J)) {
    throw new IkError('invalidChain', ankle, frame, 'ankle is not a joint');
  }
  let depth = 0;
  for (let j = ankle; j >= 0; j = joints[j].parent) depth++;
  if (_path.length < depth) {
    _path = new Int32Array(depth * 2);
    _gpos = new Float64Array(depth * 6);
    _grot = new Float64Array(depth * 8);
  }
  let k = depth;
  let kHip = -1;
  let kKnee = -1;
  for (let j = ankle; j >= 0; j = joints[j].parent) {
    k--;
    _path[k] = j;
    if (j === leg.knee) kKnee = k;
    if (j === leg.hip) kHip = k;
  }
  if (kKnee < 0 || kKnee === depth - 1) {
    throw new IkError('invalidChain', leg.ankle, frame, 'ankle is not below the knee');
  }
  if (kHip < 0 || kHip >= kKnee) {
    throw new IkError('invalidChain', leg.knee, frame, 'knee is not below the hip');
  }
  const base = frame * J;
  for (k = 0; k < depth; k++) {
    const j = _path[k];
    const lp = (base + j) * 3;
    const lr = (base + j) * 4;
    if (k === 0) {
      _gpos[0] = pose.lpos[lp];
      _gpos[1] = pose.lpos[lp + 1];
      _gpos[2] = pose.lpos[lp + 2];
      normalize(_grot, 0, pose.lrot, lr);
      continue;
    }
    rotateVec3(_gpos, k * 3, _grot, (k - 1) * 4, pose.lpos, lp);
    _gpos[k * 3] += _gpos[(k - 1) * 3];
    _gpos[k * 3 + 1] += _gpos[(k - 1) * 3 + 1];
    _gpos[k * 3 + 2] += _gpos[(k - 1) * 3 + 2];
    multiply(_grot, k * 4, _grot, (k - 1) * 4, pose.lrot, lr);
  }
  _n = depth;
  _kHip = kHip;
  _kKnee = kKnee;
  _hipHasParent = kHip > 0;
}

/** Number of world-transform slots per leg that solveLegIKWorld reads (see legIkJoints). */
export const LEG_IK_SLOTS = 6;

/**
 * The joints whose world transforms `solveLegIKWorld` reads, in slot order: [hip's parent,
 * hip, knee's parent, knee, ankle's parent, ankle] (slot 0 is the hip itself when the hip is a
 * ROOT). Pass them to a batch FK (`jointChainPositions`) to get the slots for every frame.
 * Throws IkError (`invalidChain`) when knee is not below hip or ankle not below knee.
 */
export function legIkJoints(skeleton: Skeleton, leg: FootJoints): Int32Array {
  const joints = skeleton.joints;
  const J = joints.length;
  for (const j of [leg.hip, leg.knee, leg.ankle]) {
    if (!(Number.isInteger(j) && j >= 0 && j < J)) {
      throw new IkError('invalidChain', j, -1, 'not a joint');
    }
  }
  const below = (j: number, ancestor: number): boolean => {
    for (let k = joints[j].parent; k >= 0; k = joints[k].parent) if (k === ancestor) return true;
    return false;
  };
  if (!below(leg.ankle, leg.knee)) {
    throw new IkError('invalidChain', leg.ankle, -1, 'ankle is not below the knee');
  }
  if (!below(leg.knee, leg.hip)) {
    throw new IkError('invalidChain', leg.knee, -1, 'knee is not below the hip');
  }
  const hipParent = joints[leg.hip].parent;
  return Int32Array.of(
    hipParent >= 0 ? hipParent : leg.hip,
    leg.hip,
    joints[leg.knee].parent,
    leg.knee,
    joints[leg.ankle].parent,
    leg.ankle,
  );
}

/**
 * Hip→knee and knee→ankle distances (world, at `frame`): the two bone lengths solveLegIK uses.
 * out = [upper, lower]; the full reach of the leg is maxStretch·(upper + lower).
 */
export function legChainLengths(
  out: Float64Array,
  skeleton: Skeleton,
  pose: Pose,
  frame: number,
  leg: FootJoints,
): Float64Array {
  chainForwardKinematics(skeleton, pose, frame, leg);
  const h = _kHip * 3,
    kn = _kKnee * 3,
    an = (_n - 1) * 3;
  out[0] = len3(_gpos[kn] - _gpos[h], _gpos[kn + 1] - _gpos[h + 1], _gpos[kn + 2] - _gpos[h + 2]);
  out[1] = len3(
    _gpos[an] - _gpos[kn],
    _gpos[an + 1] - _gpos[kn + 1],
    _gpos[an + 2] - _gpos[kn + 2],
  );
  return out;
}

/** _v[so..] = a unit vector perpendicular to the unit vector (x, y, z). */
function perpendicularTo(so: number, x: number, y: number, z: number): void {
  // Cross with the axis least aligned with the vector.
  const ax = Math.abs(x),
    ay = Math.abs(y),
    az = Math.abs(z);
  let px: number, py: number, pz: number;
  if (ax <= ay && ax <= az) {
    px = 0;
    py = -z;
    pz = y;
  } else if (ay <= az) {
    px = z;
    py = 0;
    pz = -x;
  } else {
    px = -y;
    py = x;
    pz = 0;
  }
  const inv = 1 / len3(px, py, pz);
  _v[so] = px * inv;
  _v[so + 1] = py * inv;
  _v[so + 2] = pz * inv;
}

/** cos of the interior knee angle (0 … π) of a triangle with sides a, b and d opposite it (law of cosines). */
function kneeCos(a: number, b: number, d: number): number {
  const c = (a * a + b * b - d * d) / (2 * a * b);
  return c > 1 ? 1 : c < -1 ? -1 : c;
}

/**
 * Foot forward direction into _v[V_FWD] (world, not normalised): ankle → toe joint, or
 * ankle → toe End Site, or the hip parent's +Z; used only to orient a straight leg's bend.
 */
function footForward(skeleton: Skeleton, pose: Pose, frame: number, leg: FootJoints): void {
  const J = pose.jointCount;
  const ka = (_n - 1) * 4;
  if (leg.toe >= 0 && skeleton.joints[leg.toe].parent === leg.ankle) {
    rotateVec3(_v, V_FWD, _gr, _o4 + ka, pose.lpos, (frame * J + leg.toe) * 3);
    return;
  }
  if (leg.toeEnd >= 0 && skeleton.endSites[leg.toeEnd]?.parent === leg.ankle) {
    const off = skeleton.endSites[leg.toeEnd].offset;
    _v[V_TMP] = off[0];
    _v[V_TMP + 1] = off[1];
    _v[V_TMP + 2] = off[2];
    rotateVec3(_v, V_FWD, _gr, _o4 + ka, _v, V_TMP);
    return;
  }
  _v[V_TMP] = 0;
  _v[V_TMP + 1] = 0;
  _v[V_TMP + 2] = 1;
  if (_hipHasParent) rotateVec3(_v, V_FWD, _gr, _o4 + (_kHip - 1) * 4, _v, V_TMP);
  else rotateVec3(_v, V_FWD, _gr, _o4 + _kHip * 4, _v, V_TMP);
}

/**
 * Bend-plane normal into _v[V_N] for a straight or folded leg: the foot forward axis p
 * projected off `axis` u = unit(hip − knee) (in _v at ao) is the side the knee bends to;
 * normal = p × u, so u turned about it by the knee angle ends on the far side from p.
 */
function straightLegNormal(
  skeleton: Skeleton,
  pose: Pose,
  frame: number,
  leg: FootJoints,
  ao: number,
): void {
  footForward(skeleton, pose, frame, leg);
  const lx = _v[ao],
    ly = _v[ao + 1],
    lz = _v[ao + 2];
  let fx = _v[V_FWD],
    fy = _v[V_FWD + 1],
    fz = _v[V_FWD + 2];
  const along = fx * lx + fy * ly + fz * lz;
  fx -= along * lx;
  fy -= along * ly;
  fz -= along * lz;
  const fl = len3(fx, fy, fz);
  if (!(fl > 1e-9 * (len3(_v[V_FWD], _v[V_FWD + 1], _v[V_FWD + 2]) + 1e-300))) {
    perpendicularTo(V_FWD, lx, ly, lz);
  } else {
    _v[V_FWD] = fx / fl;
    _v[V_FWD + 1] = fy / fl;
    _v[V_FWD + 2] = fz / fl;
  }
  const px = _v[V_FWD],
    py = _v[V_FWD + 1],
    pz = _v[V_FWD + 2];
  const nx = py * lz - pz * ly,
    ny = pz * lx - px * lz,
    nz = px * ly - py * lx;
  const nl = len3(nx, ny, nz);
  _v[V_N] = nx / nl;
  _v[V_N + 1] = ny / nl;
  _v[V_N + 2] = nz / nl;
}

/**
 * Analytic two-bone IK for one leg at one frame (design §2.6, paper §3.6): bends the knee
 * (law of cosines) and swings the hip so the ankle reaches `ankleTarget`, keeping the knee in
 * the bend plane it had before, then sets the ankle's world rotation to `ankleWorldRot` (null:
 * keep the current one). Modifies `pose.lrot` of leg.hip, leg.knee, leg.ankle at `frame` in
 * place. Reach is clamped (see CONTEXT.md); out of reach, the ankle ends on the hip→target
 * line and the miss is reported. Never produces NaN for finite inputs.
 */
export function solveLegIK(
  skeleton: Skeleton,
  pose: Pose,
  frame: number,
  leg: FootJoints,
  ankleTarget: ArrayLike<number>,
  ankleWorldRot: ArrayLike<number> | null,
  options?: LegIkOptions,
): LegIkResult {
  chainForwardKinematics(skeleton, pose, frame, leg);
  _gp = _gpos;
  _gr = _grot;
  _o3 = 0;
  _o4 = 0;
  return solveLoadedChain(skeleton, pose, frame, leg, ankleTarget, ankleWorldRot, options);
}

/**
 * `solveLegIK` with the chain's world transforms at `frame` given by the caller instead of
 * computed here: slot n (n < LEG_IK_SLOTS) of this leg is gpos[(slot + n)*3 ..] and
 * grot[(slot + n)*4 ..] (xyzw, unit), the FK of the CURRENT pose at `frame` of
 * `legIkJoints(skeleton, leg)[n]` (slot 0 is ignored when the hip is a ROOT). Same solution as
 * `solveLegIK` up to the rounding of the caller's FK. Preconditions (not re-checked): the chain
 * passed legIkJoints, and the world transforms belong to this pose and frame — e.g. after
 * solving one leg, the other leg's slots stay valid (the legs share no solved joint).
 */
export function solveLegIKWorld(
  skeleton: Skeleton,
  pose: Pose,
  frame: number,
  leg: FootJoints,
  gpos: ArrayLike<number>,
  grot: ArrayLike<number>,
  slot: number,
  ankleTarget: ArrayLike<number>,
  ankleWorldRot: ArrayLike<number> | null,
  options?: LegIkOptions,
): LegIkResult {
  if (!(frame >= 0 && frame < pose.frameCount) || !Number.isInteger(frame)) {
    throw new IkError('frameOutOfRange', -1, frame, `frame outside [0, ${pose.frameCount})`);
  }
  if (_path.length < LEG_IK_SLOTS) {
    _path = new Int32Array(LEG_IK_SLOTS * 2);
    _gpos = new Float64Array(LEG_IK_SLOTS * 6);
    _grot = new Float64Array(LEG_IK_SLOTS * 8);
  }
  _hipHasParent = skeleton.joints[leg.hip].parent >= 0;
  if (gpos instanceof Float64Array && grot instanceof Float64Array) {
    // Read in place (slot 0 is read only when the hip has a parent).
    _gp = gpos;
    _gr = grot;
    _o3 = slot * 3;
    _o4 = slot * 4;
  } else {
    for (let n = 0; n < LEG_IK_SLOTS; n++) {
      const p = (slot + n) * 3,
        r = (slot + n) * 4;
      _gpos[n * 3] = gpos[p];
      _gpos[n * 3 + 1] = gpos[p + 1];
      _gpos[n * 3 + 2] = gpos[p + 2];
      _grot[n * 4] = grot[r];
      _grot[n * 4 + 1] = grot[r + 1];
      _grot[n * 4 + 2] = grot[r + 2];
      _grot[n * 4 + 3] = grot[r + 3];
    }
    _gp = _gpos;
    _gr = _grot;
    _o3 = 0;
    _o4 = 0;
  }
  _path[1] = leg.hip;
  _path[3] = leg.knee;
  _path[5] = leg.ankle;
  _kHip = 1;
  _kKnee = 3;
  _n = LEG_IK_SLOTS;
  return solveLoadedChain(skeleton, pose, frame, leg, ankleTarget, ankleWorldRot, options);
}

/**
 * out[o..o+3] = the minimal rotation taking unit vector u to unit vector v (scalars in, the
 * same arithmetic as rotationBetweenUnit).
 */
function rotationBetween(
  out: Float64Array,
  o: number,
  ux: number,
  uy: number,
  uz: number,
  vx: number,
  vy: number,
  vz: number,
): void {
  const d = ux * vx + uy * vy + uz * vz;
  if (d < -1 + 1e-12) {
    perpendicularTo(V_TMP, ux, uy, uz);
    fromAxisAngle(out, o, _v[V_TMP], _v[V_TMP + 1], _v[V_TMP + 2], Math.PI);
    return;
  }
  const x = uy * vz - uz * vy,
    y = uz * vx - ux * vz,
    z = ux * vy - uy * vx,
    w = 1 + d;
  const n = Math.sqrt(x * x + y * y + z * z + w * w);
  if (n === 0) {
    out[o] = 0;
    out[o + 1] = 0;
    out[o + 2] = 0;
    out[o + 3] = 1;
    return;
  }
  const inv = 1 / n;
  out[o] = x * inv;
  out[o + 1] = y * inv;
  out[o + 2] = z * inv;
  out[o + 3] = w * inv;
}

/**
 * Writes lrot of joint path[k] so its world rotation becomes D·G (D the world delta at _q[dOff],
 * G its current world rotation in _grot): L' = P⁻¹·D·G, P the parent's world rotation (identity
 * for a ROOT hip). Keeps the quaternion in the old one's hemisphere so later slerps and Euler
 * conversion stay smooth.
 */
function applyWorldDelta(pose: Pose, frame: number, k: number, dOff: number): void {
  const lr = (frame * pose.jointCount + _path[k]) * 4;
  const g = k * 4;
  const ax = _q[dOff],
    ay = _q[dOff + 1],
    az = _q[dOff + 2],
    aw = _q[dOff + 3];
  const bx = _gr[_o4 + g],
    by = _gr[_o4 + g + 1],
    bz = _gr[_o4 + g + 2],
    bw = _gr[_o4 + g + 3];
  // D·G
  let x = aw * bx + ax * bw + ay * bz - az * by,
    y = aw * by + ay * bw + az * bx - ax * bz,
    z = aw * bz + az * bw + ax * by - ay * bx,
    w = aw * bw - ax * bx - ay * by - az * bz;
  if (k > 0 && (k !== _kHip || _hipHasParent)) {
    // P⁻¹·(D·G), P⁻¹ = conj(P) for a unit P
    const p = (k - 1) * 4;
    const px = -_gr[_o4 + p],
      py = -_gr[_o4 + p + 1],
      pz = -_gr[_o4 + p + 2],
      pw = _gr[_o4 + p + 3];
    const nx = pw * x + px * w + py * z - pz * y,
      ny = pw * y + py * w + pz * x - px * z,
      nz = pw * z + pz * w + px * y - py * x,
      nw = pw * w - px * x - py * y - pz * z;
    x = nx;
    y = ny;
    z = nz;
    w = nw;
  }
  writeLocalScalar(pose.lrot, lr, x, y, z, w);
}

/** lrot[lr..] = the normalised (x, y, z, w), in the hemisphere of the value it replaces. */
function writeLocalScalar(
  lrot: Float64Array,
  lr: number,
  x: number,
  y: number,
  z: number,
  w: number,
): void {
  const n = Math.sqrt(x * x + y * y + z * z + w * w);
  if (n === 0) {
    x = 0;
    y = 0;
    z = 0;
    w = 1;
  } else {
    const inv = 1 / n;
    x *= inv;
    y *= inv;
    z *= inv;
    w *= inv;
  }
  const s = x * lrot[lr] + y * lrot[lr + 1] + z * lrot[lr + 2] + w * lrot[lr + 3] < 0 ? -1 : 1;
  lrot[lr] = s * x;
  lrot[lr + 1] = s * y;
  lrot[lr + 2] = s * z;
  lrot[lr + 3] = s * w;
}

/** World position of the ankle after the last solve (see lastAnkle). */
const _ankleEnd = new Float64Array(3);

function setAnkleEnd(
  hx: number,
  hy: number,
  hz: number,
  len: number,
  t0: number,
  t1: number,
  t2: number,
): void {
  _ankleEnd[0] = hx + len * t0;
  _ankleEnd[1] = hy + len * t1;
  _ankleEnd[2] = hz + len * t2;
}

/**
 * out[o..o+2] = the world position of the ankle after the last solveLegIK / solveLegIKWorld
 * call: the hip plus the solved hip→ankle length along the unit hip→target line (the ankle
 * unmoved when no swing was needed) — what FK of the solved pose gives, to rounding (≈ 1e-15
 * relative), without running it. Valid until the next solve.
 */
export function lastAnkle(out: Float64Array, o: number): Float64Array {
  out[o] = _ankleEnd[0];
  out[o + 1] = _ankleEnd[1];
  out[o + 2] = _ankleEnd[2];
  return out;
}

/**
 * The solver on the chain in module scratch: world transforms _gp/_gr at slots k < _n, the
 * hip at _kHip, the knee at _kKnee, the ankle at _n − 1, each one's parent at the slot before.
 * Scalar code (hot: one call per IK'd leg-frame); the vector/quaternion slots of _v/_q are used
 * only where a helper needs them.
 */
function solveLoadedChain(
  skeleton: Skeleton,
  pose: Pose,
  frame: number,
  leg: FootJoints,
  ankleTarget: ArrayLike<number>,
  ankleWorldRot: ArrayLike<number> | null,
  options?: LegIkOptions,
): LegIkResult {
  const maxStretch = options?.maxStretch ?? DEFAULT_MAX_STRETCH;
  const kA = _n - 1;
  const h = _kHip * 3,
    kn = _kKnee * 3,
    an = kA * 3;
  const hx = _gp[_o3 + h],
    hy = _gp[_o3 + h + 1],
    hz = _gp[_o3 + h + 2];
  const kx = _gp[_o3 + kn],
    ky = _gp[_o3 + kn + 1],
    kz = _gp[_o3 + kn + 2];
  const ax = _gp[_o3 + an],
    ay = _gp[_o3 + an + 1],
    az = _gp[_o3 + an + 2];
  // The wanted ankle world rotation, read before anything changes.
  let qwx: number, qwy: number, qwz: number, qww: number;
  if (ankleWorldRot) {
    const x = ankleWorldRot[0],
      y = ankleWorldRot[1],
      z = ankleWorldRot[2],
      w = ankleWorldRot[3];
    const n = Math.sqrt(x * x + y * y + z * z + w * w);
    if (n === 0) {
      qwx = 0;
      qwy = 0;
      qwz = 0;
      qww = 1;
    } else {
      const inv = 1 / n;
      qwx = x * inv;
      qwy = y * inv;
      qwz = z * inv;
      qww = w * inv;
    }
  } else {
    qwx = _gr[_o4 + kA * 4];
    qwy = _gr[_o4 + kA * 4 + 1];
    qwz = _gr[_o4 + kA * 4 + 2];
    qww = _gr[_o4 + kA * 4 + 3];
  }

  const khx = kx - hx,
    khy = ky - hy,
    khz = kz - hz;
  const akx = ax - kx,
    aky = ay - ky,
    akz = az - kz;
  const ahx = ax - hx,
    ahy = ay - hy,
    ahz = az - hz;
  const a = Math.sqrt(khx * khx + khy * khy + khz * khz);
  const b = Math.sqrt(akx * akx + aky * aky + akz * akz);
  const full = a + b;
  const d0 = Math.sqrt(ahx * ahx + ahy * ahy + ahz * ahz);
  const tx = ankleTarget[0] - hx,
    ty = ankleTarget[1] - hy,
    tz = ankleTarget[2] - hz;
  const dT = Math.sqrt(tx * tx + ty * ty + tz * tz);
  const tiny = 1e-12 * (full + 1e-300);

  // Unit hip→target (fallback: current hip→ankle, then straight down).
  let t0: number, t1: number, t2: number;
  if (dT > tiny) {
    t0 = tx / dT;
    t1 = ty / dT;
    t2 = tz / dT;
  } else if (d0 > tiny) {
    t0 = ahx / d0;
    t1 = ahy / d0;
    t2 = ahz / d0;
  } else {
    t0 = 0;
    t1 = -1;
    t2 = 0;
  }

  identity(_q, Q_KNEE);
  identity(_q, Q_HIP);
  let reach: number; // hip→ankle distance after solving
  // Where the ankle ends (world): unmoved unless the hip swings it onto the hip→target line.
  _ankleEnd[0] = ax;
  _ankleEnd[1] = ay;
  _ankleEnd[2] = az;

  if (!(full > 0) || a <= 1e-9 * full || b <= 1e-9 * full) {
    // One bone (or none): the length is fixed, only the swing at the hip can help.
    reach = d0;
    if (d0 > tiny && dT > tiny) {
      setAnkleEnd(hx, hy, hz, d0, t0, t1, t2);
      rotationBetween(_q, Q_HIP, ahx / d0, ahy / d0, ahz / d0, t0, t1, t2);
    }
  } else {
    const minReach = Math.min(Math.abs(a - b) + (1 - maxStretch) * full, d0);
    const maxReach = Math.min(full, Math.max(maxStretch * full, d0));
    reach =
      options?.keepKnee === true ? d0 : dT < minReach ? minReach : dT > maxReach ? maxReach : dT;

    // Bend-plane normal n ⊥ u = unit(hip − knee), oriented so that rotating u about n by the
    // interior knee angle gives the knee→ankle direction.
    const ux = (hx - kx) / a,
      uy = (hy - ky) / a,
      uz = (hz - kz) / a;
    const wx = akx / b,
      wy = aky / b,
      wz = akz / b;
    const nx = uy * wz - uz * wy,
      ny = uz * wx - ux * wz,
      nz = ux * wy - uy * wx;
    const nl = Math.sqrt(nx * nx + ny * ny + nz * nz); // sin of the knee's bend
    let n0: number, n1: number, n2: number;
    if (nl >= NEAR_STRAIGHT_SIN) {
      n0 = nx / nl;
      n1 = ny / nl;
      n2 = nz / nl;
    } else {
      // Nearly straight: the leg's own plane is ill-defined (noise), so lean it towards the
      // fallback plane (bend towards the foot's forward axis), fully at a straight leg and
      // not at all at NEAR_STRAIGHT_SIN, so the plane moves continuously as the leg straightens.
      _v[V_U] = ux;
      _v[V_U + 1] = uy;
      _v[V_U + 2] = uz;
      straightLegNormal(skeleton, pose, frame, leg, V_U);
      n0 = _v[V_N];
      n1 = _v[V_N + 1];
      n2 = _v[V_N + 2];
      const g = 1 - nl / NEAR_STRAIGHT_SIN;
      const wgt = g * g * NEAR_STRAIGHT_SIN;
      const bx = nx + wgt * n0,
        by = ny + wgt * n1,
        bz = nz + wgt * n2;
      const bl = Math.sqrt(bx * bx + by * by + bz * bz);
      if (bl > STRAIGHT_SIN * NEAR_STRAIGHT_SIN) {
        n0 = bx / bl;
        n1 = by / bl;
        n2 = bz / bl;
      } // else: a slight backward bend cancelled the lean exactly; keep the forward plane.
    }

    // Knee. The new knee→ankle direction is u turned about n by the wanted interior angle:
    // exact even when n came from the fallback (it is ⊥ u by construction). An unchanged
    // distance (to rounding) leaves the knee alone, so identity targets stay exact.
    let a1x: number, a1y: number, a1z: number; // hip → ankle after the knee step
    if (Math.abs(reach - d0) > 1e-11 * full) {
      // cos and sin of the interior knee angle θ (law of cosines; sin θ ≥ 0 on [0, π]).
      const c = kneeCos(a, b, reach),
        s = Math.sqrt(1 - c * c);
      // R(n, θ)·u = u cos θ + (n × u) sin θ   (n ⊥ u)
      const ex = ux * c + (n1 * uz - n2 * uy) * s,
        ey = uy * c + (n2 * ux - n0 * uz) * s,
        ez = uz * c + (n0 * uy - n1 * ux) * s;
      rotationBetween(_q, Q_KNEE, wx, wy, wz, ex, ey, ez);
      a1x = khx + b * ex;
      a1y = khy + b * ey;
      a1z = khz + b * ez;
    } else {
      a1x = ahx;
      a1y = ahy;
      a1z = ahz;
    }
    const d1 = Math.sqrt(a1x * a1x + a1y * a1y + a1z * a1z);
    _ankleEnd[0] = hx + a1x;
    _ankleEnd[1] = hy + a1y;
    _ankleEnd[2] = hz + a1z;

    if (d1 > tiny) {
      setAnkleEnd(hx, hy, hz, d1, t0, t1, t2);
      // Swing: hip→ankle onto hip→target ...
      rotationBetween(_q, Q_HIP, a1x / d1, a1y / d1, a1z / d1, t0, t1, t2);
      // ... then twist about hip→target so the plane normal is the old one projected off
      // that line (the bend plane turns as little as possible).
      const qx = _q[Q_HIP],
        qy = _q[Q_HIP + 1],
        qz = _q[Q_HIP + 2],
        qw = _q[Q_HIP + 3];
      // n1 = Q_HIP·n (rotateVec3)
      const rx = 2 * (qy * n2 - qz * n1),
        ry = 2 * (qz * n0 - qx * n2),
        rz = 2 * (qx * n1 - qy * n0);
      const n1x = n0 + qw * rx + (qy * rz - qz * ry),
        n1y = n1 + qw * ry + (qz * rx - qx * rz),
        n1z = n2 + qw * rz + (qx * ry - qy * rx);
      const along = n0 * t0 + n1 * t1 + n2 * t2;
      const px = n0 - along * t0,
        py = n1 - along * t1,
        pz = n2 - along * t2;
      if (Math.sqrt(px * px + py * py + pz * pz) > 1e-9) {
        const cx = n1y * pz - n1z * py,
          cy = n1z * px - n1x * pz,
          cz = n1x * py - n1y * px;
        // twist = atan2(S, C) about t; its half-angle quaternion without trigonometry:
        // (R + C, S·t) normalised, R = |(C, S)| (R + C = 0 is the half turn).
        const S = cx * t0 + cy * t1 + cz * t2,
          C = n1x * px + n1y * py + n1z * pz;
        if (S !== 0 || C < 0) {
          const R = Math.sqrt(C * C + S * S);
          let hw = R + C,
            hs = S;
          const hn = Math.sqrt(hw * hw + hs * hs);
          if (hn > 1e-12 * R) {
            hw /= hn;
            hs /= hn;
          } else {
            hw = 0;
            hs = 1;
          }
          // Q_HIP = R(t, twist)·Q_HIP
          const bx = hs * t0,
            by = hs * t1,
            bz = hs * t2,
            bw = hw;
          _q[Q_HIP] = bw * qx + bx * qw + by * qz - bz * qy;
          _q[Q_HIP + 1] = bw * qy + by * qw + bz * qx - bx * qz;
          _q[Q_HIP + 2] = bw * qz + bz * qw + bx * qy - by * qx;
          _q[Q_HIP + 3] = bw * qw - bx * qx - by * qy - bz * qz;
        }
      }
    }
  }

  // Local rotations: knee first (its parent is unchanged by it), then hip, then the ankle
  // against its new parent rotation D_hip·D_knee·P_ankle.
  if (_q[Q_KNEE] !== 0 || _q[Q_KNEE + 1] !== 0 || _q[Q_KNEE + 2] !== 0) {
    applyWorldDelta(pose, frame, _kKnee, Q_KNEE);
  }
  if (_q[Q_HIP] !== 0 || _q[Q_HIP + 1] !== 0 || _q[Q_HIP + 2] !== 0) {
    applyWorldDelta(pose, frame, _kHip, Q_HIP);
  }
  {
    const hx2 = _q[Q_HIP],
      hy2 = _q[Q_HIP + 1],
      hz2 = _q[Q_HIP + 2],
      hw2 = _q[Q_HIP + 3];
    const kx2 = _q[Q_KNEE],
      ky2 = _q[Q_KNEE + 1],
      kz2 = _q[Q_KNEE + 2],
      kw2 = _q[Q_KNEE + 3];
    // D_hip·D_knee
    const mx = hw2 * kx2 + hx2 * kw2 + hy2 * kz2 - hz2 * ky2,
      my = hw2 * ky2 + hy2 * kw2 + hz2 * kx2 - hx2 * kz2,
      mz = hw2 * kz2 + hz2 * kw2 + hx2 * ky2 - hy2 * kx2,
      mw = hw2 * kw2 - hx2 * kx2 - hy2 * ky2 - hz2 * kz2;
    // ·P_ankle
    const p = (kA - 1) * 4;
    const bx = _gr[_o4 + p],
      by = _gr[_o4 + p + 1],
      bz = _gr[_o4 + p + 2],
      bw = _gr[_o4 + p + 3];
    const px = mw * bx + mx * bw + my * bz - mz * by,
      py = mw * by + my * bw + mz * bx - mx * bz,
      pz = mw * bz + mz * bw + mx * by - my * bx,
      pw = mw * bw - mx * bx - my * by - mz * bz;
    // conj(·)·want
    const cx = -px,
      cy = -py,
      cz = -pz,
      cw = pw;
    writeLocalScalar(
      pose.lrot,
      (frame * pose.jointCount + _path[kA]) * 4,
      cw * qwx + cx * qww + cy * qwz - cz * qwy,
      cw * qwy + cy * qww + cz * qwx - cx * qwz,
      cw * qwz + cz * qww + cx * qwy - cy * qwx,
      cw * qww - cx * qwx - cy * qwy - cz * qwz,
    );
  }

  const miss = Math.abs(dT - reach);
  return { reached: miss <= REACH_TOLERANCE * full, miss };
}
