/**
 * Analytic two-bone leg IK, hip–knee–ankle (design §2.6; the per-frame IK of paper §3.6).
 *
 * The knee angle comes from the law of cosines, then the whole chain swings about the hip so
 * the ankle lands on the target, keeping the knee in its original bend plane; last, the ankle's
 * local rotation is set so its world rotation is the requested one. Only `lrot` of hip, knee
 * and ankle at one frame is written; `lpos` never changes, so bone lengths cannot.
 *
 * FK of the chain's ancestors (root → ankle) is computed here at that one frame into module
 * scratch: no allocation per call.
 */
import {
  conjugate,
  dot as quatDot,
  fromAxisAngle,
  identity,
  multiply,
  normalize,
  rotateVec3,
} from '../math/quat';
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
let _kHip = 0;
let _kKnee = 0;
let _n = 0;

const _v = new Float64Array(3 * 8); // vec3 scratch slots, slot s at s*3
const _q = new Float64Array(4 * 8); // quat scratch slots, slot s at s*4
// vec slots
const V_N = 0; // bend-plane normal
const V_U = 3; // unit hip→ankle after the knee step
const V_T = 6; // unit hip→target
const V_A1 = 9; // ankle after the knee step
const V_TMP = 12;
const V_FWD = 15;
const V_N1 = 18;
// quat slots
const Q_KNEE = 0; // world delta at the knee
const Q_HIP = 4; // world delta at the hip
const Q_TMP = 8;
const Q_TMP2 = 12;
const Q_PINV = 16;
const Q_WANT = 20;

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

/** out[o..o+3] = the minimal rotation taking unit vector u to unit vector v (both in _v). */
function rotationBetweenUnit(out: Float64Array, o: number, uo: number, vo: number): void {
  const ux = _v[uo],
    uy = _v[uo + 1],
    uz = _v[uo + 2];
  const vx = _v[vo],
    vy = _v[vo + 1],
    vz = _v[vo + 2];
  const d = ux * vx + uy * vy + uz * vz;
  if (d < -1 + 1e-12) {
    // Opposite: half turn about any axis perpendicular to u.
    perpendicularTo(V_TMP, ux, uy, uz);
    fromAxisAngle(out, o, _v[V_TMP], _v[V_TMP + 1], _v[V_TMP + 2], Math.PI);
    return;
  }
  out[o] = uy * vz - uz * vy;
  out[o + 1] = uz * vx - ux * vz;
  out[o + 2] = ux * vy - uy * vx;
  out[o + 3] = 1 + d;
  normalize(out, o, out, o);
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

/** Interior knee angle (0 … π) of a triangle with sides a, b and d opposite it (law of cosines). */
function kneeAngle(a: number, b: number, d: number): number {
  const c = (a * a + b * b - d * d) / (2 * a * b);
  return Math.acos(c > 1 ? 1 : c < -1 ? -1 : c);
}

/**
 * Foot forward direction into _v[V_FWD] (world, not normalised): ankle → toe joint, or
 * ankle → toe End Site, or the hip parent's +Z; used only to orient a straight leg's bend.
 */
function footForward(skeleton: Skeleton, pose: Pose, frame: number, leg: FootJoints): void {
  const J = pose.jointCount;
  const ka = (_n - 1) * 4;
  if (leg.toe >= 0 && skeleton.joints[leg.toe].parent === leg.ankle) {
    rotateVec3(_v, V_FWD, _grot, ka, pose.lpos, (frame * J + leg.toe) * 3);
    return;
  }
  if (leg.toeEnd >= 0 && skeleton.endSites[leg.toeEnd]?.parent === leg.ankle) {
    const off = skeleton.endSites[leg.toeEnd].offset;
    _v[V_TMP] = off[0];
    _v[V_TMP + 1] = off[1];
    _v[V_TMP + 2] = off[2];
    rotateVec3(_v, V_FWD, _grot, ka, _v, V_TMP);
    return;
  }
  _v[V_TMP] = 0;
  _v[V_TMP + 1] = 0;
  _v[V_TMP + 2] = 1;
  if (_kHip > 0) rotateVec3(_v, V_FWD, _grot, (_kHip - 1) * 4, _v, V_TMP);
  else rotateVec3(_v, V_FWD, _grot, _kHip * 4, _v, V_TMP);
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
 * Writes lrot of joint path[k] so its world rotation becomes D·G (D world delta at Q slot do,
 * G its current world rotation in _grot): L' = P⁻¹·D·G, P the parent's world rotation. Keeps
 * the quaternion in the old one's hemisphere so later slerps and Euler conversion stay smooth.
 */
function applyWorldDelta(pose: Pose, frame: number, k: number, dOff: number): void {
  const lr = (frame * pose.jointCount + _path[k]) * 4;
  multiply(_q, Q_TMP, _q, dOff, _grot, k * 4);
  if (k > 0) {
    conjugate(_q, Q_PINV, _grot, (k - 1) * 4);
    multiply(_q, Q_TMP, _q, Q_PINV, _q, Q_TMP);
  }
  writeLocal(pose, lr, Q_TMP);
}

function writeLocal(pose: Pose, lr: number, qo: number): void {
  normalize(_q, qo, _q, qo);
  const s = quatDot(_q, qo, pose.lrot, lr) < 0 ? -1 : 1;
  pose.lrot[lr] = s * _q[qo];
  pose.lrot[lr + 1] = s * _q[qo + 1];
  pose.lrot[lr + 2] = s * _q[qo + 2];
  pose.lrot[lr + 3] = s * _q[qo + 3];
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
  const maxStretch = options?.maxStretch ?? DEFAULT_MAX_STRETCH;
  const kA = _n - 1;
  const h = _kHip * 3,
    kn = _kKnee * 3,
    an = kA * 3;
  const hx = _gpos[h],
    hy = _gpos[h + 1],
    hz = _gpos[h + 2];
  const kx = _gpos[kn],
    ky = _gpos[kn + 1],
    kz = _gpos[kn + 2];
  const ax = _gpos[an],
    ay = _gpos[an + 1],
    az = _gpos[an + 2];
  // The wanted ankle world rotation, read before anything changes.
  if (ankleWorldRot) {
    for (let i = 0; i < 4; i++) _q[Q_WANT + i] = ankleWorldRot[i];
    normalize(_q, Q_WANT, _q, Q_WANT);
  } else {
    for (let i = 0; i < 4; i++) _q[Q_WANT + i] = _grot[kA * 4 + i];
  }

  const a = len3(kx - hx, ky - hy, kz - hz);
  const b = len3(ax - kx, ay - ky, az - kz);
  const full = a + b;
  const d0 = len3(ax - hx, ay - hy, az - hz);
  const tx = ankleTarget[0] - hx,
    ty = ankleTarget[1] - hy,
    tz = ankleTarget[2] - hz;
  const dT = len3(tx, ty, tz);
  const tiny = 1e-12 * (full + 1e-300);

  // Unit hip→target (fallback: current hip→ankle, then straight down).
  if (dT > tiny) {
    _v[V_T] = tx / dT;
    _v[V_T + 1] = ty / dT;
    _v[V_T + 2] = tz / dT;
  } else if (d0 > tiny) {
    _v[V_T] = (ax - hx) / d0;
    _v[V_T + 1] = (ay - hy) / d0;
    _v[V_T + 2] = (az - hz) / d0;
  } else {
    _v[V_T] = 0;
    _v[V_T + 1] = -1;
    _v[V_T + 2] = 0;
  }

  identity(_q, Q_KNEE);
  identity(_q, Q_HIP);
  let reach: number; // hip→ankle distance after solving

  if (!(full > 0) || a <= 1e-9 * full || b <= 1e-9 * full) {
    // One bone (or none): the length is fixed, only the swing at the hip can help.
    reach = d0;
    if (d0 > tiny && dT > tiny) {
      _v[V_U] = (ax - hx) / d0;
      _v[V_U + 1] = (ay - hy) / d0;
      _v[V_U + 2] = (az - hz) / d0;
      rotationBetweenUnit(_q, Q_HIP, V_U, V_T);
    }
  } else {
    const minReach = Math.min(Math.abs(a - b) + (1 - maxStretch) * full, d0);
    const maxReach = Math.min(full, Math.max(maxStretch * full, d0));
    reach = dT < minReach ? minReach : dT > maxReach ? maxReach : dT;

    // Bend-plane normal n ⊥ u = unit(hip − knee), oriented so that rotating u about n by the
    // interior knee angle gives the knee→ankle direction.
    const ux = (hx - kx) / a,
      uy = (hy - ky) / a,
      uz = (hz - kz) / a;
    const wx = (ax - kx) / b,
      wy = (ay - ky) / b,
      wz = (az - kz) / b;
    const nx = uy * wz - uz * wy,
      ny = uz * wx - ux * wz,
      nz = ux * wy - uy * wx;
    const nl = len3(nx, ny, nz); // sin of the knee's bend
    if (nl >= NEAR_STRAIGHT_SIN) {
      _v[V_N] = nx / nl;
      _v[V_N + 1] = ny / nl;
      _v[V_N + 2] = nz / nl;
    } else {
      // Nearly straight: the leg's own plane is ill-defined (noise), so lean it towards the
      // fallback plane (bend towards the foot's forward axis), fully at a straight leg and
      // not at all at NEAR_STRAIGHT_SIN, so the plane moves continuously as the leg straightens.
      _v[V_U] = ux;
      _v[V_U + 1] = uy;
      _v[V_U + 2] = uz;
      straightLegNormal(skeleton, pose, frame, leg, V_U);
      const g = 1 - nl / NEAR_STRAIGHT_SIN;
      const wgt = g * g * NEAR_STRAIGHT_SIN;
      const bx = nx + wgt * _v[V_N],
        by = ny + wgt * _v[V_N + 1],
        bz = nz + wgt * _v[V_N + 2];
      const bl = len3(bx, by, bz);
      if (bl > STRAIGHT_SIN * NEAR_STRAIGHT_SIN) {
        _v[V_N] = bx / bl;
        _v[V_N + 1] = by / bl;
        _v[V_N + 2] = bz / bl;
      } // else: a slight backward bend cancelled the lean exactly; keep the forward plane.
    }

    // Knee. The new knee→ankle direction is u turned about n by the wanted interior angle:
    // exact even when n came from the fallback (it is ⊥ u by construction). An unchanged
    // distance (to rounding) leaves the knee alone, so identity targets stay exact.
    if (Math.abs(reach - d0) > 1e-11 * full) {
      const theta = kneeAngle(a, b, reach);
      const c = Math.cos(theta),
        s = Math.sin(theta);
      const n0 = _v[V_N],
        n1 = _v[V_N + 1],
        n2 = _v[V_N + 2];
      // R(n, θ)·u = u cos θ + (n × u) sin θ   (n ⊥ u)
      _v[V_A1] = ux * c + (n1 * uz - n2 * uy) * s;
      _v[V_A1 + 1] = uy * c + (n2 * ux - n0 * uz) * s;
      _v[V_A1 + 2] = uz * c + (n0 * uy - n1 * ux) * s;
      _v[V_TMP] = wx;
      _v[V_TMP + 1] = wy;
      _v[V_TMP + 2] = wz;
      rotationBetweenUnit(_q, Q_KNEE, V_TMP, V_A1);
      _v[V_A1] = kx - hx + b * _v[V_A1];
      _v[V_A1 + 1] = ky - hy + b * _v[V_A1 + 1];
      _v[V_A1 + 2] = kz - hz + b * _v[V_A1 + 2];
    } else {
      _v[V_A1] = ax - hx;
      _v[V_A1 + 1] = ay - hy;
      _v[V_A1 + 2] = az - hz;
    }
    const d1 = len3(_v[V_A1], _v[V_A1 + 1], _v[V_A1 + 2]);

    if (d1 > tiny) {
      _v[V_U] = _v[V_A1] / d1;
      _v[V_U + 1] = _v[V_A1 + 1] / d1;
      _v[V_U + 2] = _v[V_A1 + 2] / d1;
      // Swing: hip→ankle onto hip→target ...
      rotationBetweenUnit(_q, Q_HIP, V_U, V_T);
      // ... then twist about hip→target so the plane normal is the old one projected off
      // that line (the bend plane turns as little as possible).
      rotateVec3(_v, V_N1, _q, Q_HIP, _v, V_N);
      const t0 = _v[V_T],
        t1 = _v[V_T + 1],
        t2 = _v[V_T + 2];
      const along = _v[V_N] * t0 + _v[V_N + 1] * t1 + _v[V_N + 2] * t2;
      const px = _v[V_N] - along * t0,
        py = _v[V_N + 1] - along * t1,
        pz = _v[V_N + 2] - along * t2;
      if (len3(px, py, pz) > 1e-9) {
        const n1x = _v[V_N1],
          n1y = _v[V_N1 + 1],
          n1z = _v[V_N1 + 2];
        const cx = n1y * pz - n1z * py,
          cy = n1z * px - n1x * pz,
          cz = n1x * py - n1y * px;
        const twist = Math.atan2(cx * t0 + cy * t1 + cz * t2, n1x * px + n1y * py + n1z * pz);
        if (twist !== 0) {
          fromAxisAngle(_q, Q_TMP2, t0, t1, t2, twist);
          multiply(_q, Q_HIP, _q, Q_TMP2, _q, Q_HIP);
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
  multiply(_q, Q_TMP, _q, Q_HIP, _q, Q_KNEE);
  multiply(_q, Q_TMP, _q, Q_TMP, _grot, (kA - 1) * 4);
  conjugate(_q, Q_TMP, _q, Q_TMP);
  multiply(_q, Q_TMP, _q, Q_TMP, _q, Q_WANT);
  writeLocal(pose, (frame * pose.jointCount + _path[kA]) * 4, Q_TMP);

  const miss = Math.abs(dT - reach);
  return { reached: miss <= REACH_TOLERANCE * full, miss };
}
