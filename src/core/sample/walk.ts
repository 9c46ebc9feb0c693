/**
 * The built-in sample (design §8): a procedural, deterministic walk on a CMU-like skeleton
 * with the paper's experiment as its default (Wang, Sun, Xuan 2014, §4): 740 frames at 60 fps,
 * walking from frame 1 to 660 (1-based) starting with the left foot, a right-leg hop in
 * 661–710, one more left step in 711–740, along a path with a gentle left turn.
 *
 * How it is made: foot plants are laid along the path (alternating sides, half the step width
 * off it), each foot follows stance kinematics (heel strike → flat → heel rise → toe off) and
 * swing curves between plants (`plan.ts`); the pelvis follows the path with vertical bob,
 * lateral sway, yaw and list; each leg is solved with analytic two-bone IK (knee towards the
 * foot's forward direction) onto its designed ankle, and the ankle and toe take the designed
 * foot pitch and toe bend; the spine counter-rotates and the arms swing against the legs.
 * Local rotations are computed as quaternions, then written as ZYX Euler channels.
 *
 * Default gait: 32 frames per step (112.5 steps/min), 26-frame swings, 6-frame double support,
 * step length 72 cm → 1.35 m/s; a motion cycle (left lift-off → right landing) spans 58 frames,
 * so λ ≈ 58 · 72 / 32 = 130.5 cm on the straight.
 *
 * Units: centimetres (cmPerUnit = 1), Y-up, ground y = 0. No randomness.
 */
import { quat as glQuat } from 'gl-matrix';
import type {
  Contacts,
  Cycle,
  FootContacts,
  GaitEvent,
  HalfCycle,
  Interval,
  Side,
} from '../gait/types';
import { RAD2DEG, eulerToQuat, quatToEuler } from '../math/euler';
import { conjugate, fromAxisAngle, multiply, rotateVec3 } from '../math/quat';
import { rootLoweringForReach } from '../ik/rootLowering';
import type { Motion, Skeleton } from '../motion/types';
import { SamplePath } from './groundPath';
import {
  NEVER,
  Swing,
  newFootState,
  stanceState,
  type FootState,
  type SideIndex,
  type Stance,
} from './plan';
import {
  ANKLE_HEIGHT,
  HIP_OFFSET,
  J,
  JOINT_COUNT,
  SHIN,
  STANDING_ROOT_HEIGHT,
  THIGH,
  sampleFeet,
  sampleSkeleton,
} from './skeleton';
import { smoothstep } from '../math/smoothstep';
import { Track } from './track';
import {
  SampleError,
  type SampleOptions,
  type SamplePlant,
  type SampleTruth,
  type SampleWalk,
} from './types';
import { writeBvh } from '../bvh/write';

/** Source id of the built-in sample in the edit document (`{ kind: 'sample', id }`). */
export const SAMPLE_ID = 'paper-walk';

export const DEFAULT_SAMPLE_OPTIONS: SampleOptions = {
  frames: 740,
  fps: 60,
  stepLength: 72,
  turnDeg: 40,
  headingDeg: 0,
  hop: true,
};

const DEG = Math.PI / 180;
/** Lateral offset of each foot's ankle from the path (half the step width), cm. */
const HALF_STEP_WIDTH = 5.5;
/** Toe-out of each foot from the path heading. */
const TOE_OUT = 6 * DEG;
/** Flat-foot ankle ahead of the root at heel strike, as a fraction of the step length. */
const PLANT_AHEAD = 0.46;
/** Flat-foot ankle ahead of the root at a hop landing, cm. */
const HOP_LAND_AHEAD = 6;
const HEEL_STRIKE_PITCH = 15 * DEG;
const TOE_OFF_PITCH = -50 * DEG;
const HOP_OFF_PITCH = -45 * DEG;
const HOP_LAND_PITCH = -20 * DEG;
/** Mean root height while walking and its vertical bob (half peak-to-peak), cm. */
const WALK_ROOT_DROP = 2.5;
const BOB = 2;
const SWAY = 2.5;
const PELVIS_YAW = 5 * DEG;
const PELVIS_LIST = 4 * DEG;
const PELVIS_TILT = 6 * DEG;
const TRUNK_LEAN = 3 * DEG;
const ARM_SWING = 16 * DEG;
const GRAVITY = 981; // cm/s²

function resolveOptions(options: Partial<SampleOptions>): SampleOptions {
  const o = { ...DEFAULT_SAMPLE_OPTIONS, ...options };
  const check = (ok: boolean, option: keyof SampleOptions, reason: string): void => {
    if (!ok) throw new SampleError('invalidOption', option, reason);
  };
  check(Number.isFinite(o.fps) && o.fps >= 24 && o.fps <= 240, 'fps', `${o.fps} is outside 24…240`);
  const minFrames = Math.round(((o.hop ? 260 : 140) * o.fps) / 60);
  check(
    Number.isInteger(o.frames) && o.frames >= minFrames && o.frames <= 100000,
    'frames',
    `${o.frames} is not an integer in ${minFrames}…100000`,
  );
  check(
    Number.isFinite(o.stepLength) && o.stepLength >= 30 && o.stepLength <= 95,
    'stepLength',
    `${o.stepLength} cm is outside 30…95`,
  );
  check(
    Number.isFinite(o.turnDeg) && Math.abs(o.turnDeg) <= 90,
    'turnDeg',
    `${o.turnDeg}° is outside ±90`,
  );
  check(
    Number.isFinite(o.headingDeg) && Math.abs(o.headingDeg) <= 360,
    'headingDeg',
    `${o.headingDeg}° is outside ±360`,
  );
  check(typeof o.hop === 'boolean', 'hop', 'must be true or false');
  return o;
}

/** Gait timing in frames, from the 60 fps design. */
interface Timing {
  readonly fr: (frames60: number) => number;
  /** Step period (one step = half a gait cycle), swing and double-support durations. */
  readonly step: number;
  readonly swing: number;
  readonly double: number;
  /** Frame of the first left lift-off. */
  readonly firstLift: number;
  /** The last left lift-off before the hop (−1 without a hop). */
  readonly hopLift: number;
}

function timing(o: SampleOptions): Timing {
  const fr = (n: number): number => Math.round((n * o.fps) / 60);
  const step = fr(32);
  const swing = fr(26);
  const double = step - swing;
  const firstLift = double - 1; // the right heel struck just before frame 0
  let hopLift = -1;
  if (o.hop) {
    const latest = o.frames - fr(95);
    hopLift = firstLift + 2 * step * Math.floor((latest - firstLift) / (2 * step));
  }
  return { fr, step, swing, double, firstLift, hopLift };
}

const _v = new Float64Array(3 * 4);
const _m3 = new Float64Array(9);
const _qq = new Float64Array(4);

/**
 * Rotation taking the rest basis (axis r, forward rf) to (axis t, forward tf); the forwards
 * are made orthogonal to their axes first. Written to out at o.
 */
function quatFromBases(
  out: Float64Array,
  o: number,
  r: readonly number[],
  rf: readonly number[],
  t: ArrayLike<number>,
  tf: ArrayLike<number>,
): void {
  orthonormalBasis(r, rf, _rb);
  orthonormalBasis(t, tf, _tb);
  // M = T·Rᵀ, columns of T and R are the basis vectors; _m3 column-major: m[c*3 + row].
  for (let row = 0; row < 3; row++) {
    for (let c = 0; c < 3; c++) {
      _m3[c * 3 + row] = _tb[row] * _rb[c] + _tb[3 + row] * _rb[3 + c] + _tb[6 + row] * _rb[6 + c];
    }
  }
  glQuat.fromMat3(_qq, _m3);
  glQuat.normalize(_qq, _qq);
  out[o] = _qq[0];
  out[o + 1] = _qq[1];
  out[o + 2] = _qq[2];
  out[o + 3] = _qq[3];
}

/** dst = [axis, forward ⟂ axis, axis × forward], 9 values, from a (any length) and f. */
function orthonormalBasis(a: ArrayLike<number>, f: ArrayLike<number>, dst: Float64Array): void {
  const an = Math.hypot(a[0], a[1], a[2]);
  const ax = a[0] / an,
    ay = a[1] / an,
    az = a[2] / an;
  const d = f[0] * ax + f[1] * ay + f[2] * az;
  let fx = f[0] - d * ax,
    fy = f[1] - d * ay,
    fz = f[2] - d * az;
  const fn = Math.hypot(fx, fy, fz);
  fx /= fn;
  fy /= fn;
  fz /= fn;
  dst[0] = ax;
  dst[1] = ay;
  dst[2] = az;
  dst[3] = fx;
  dst[4] = fy;
  dst[5] = fz;
  dst[6] = ay * fz - az * fy;
  dst[7] = az * fx - ax * fz;
  dst[8] = ax * fy - ay * fx;
}
const _rb = new Float64Array(9);
const _tb = new Float64Array(9);

/** World rotation Ry(yaw)·Rz(roll)·Rx(pitch) (+pitch leans forward, +roll lifts the left side). */
function yawRollPitch(
  out: Float64Array,
  o: number,
  yaw: number,
  roll: number,
  pitch: number,
): void {
  eulerToQuat(out, o, yaw, roll, pitch, 'YZX');
}

/** Generates the sample walk. Pure and deterministic: equal options give equal output. */
export function generateSampleWalk(options: Partial<SampleOptions> = {}): SampleWalk {
  const o = resolveOptions(options);
  const T = timing(o);
  const F = o.frames;
  const { fr, step } = T;
  const stride = 2 * step;
  const v = o.stepLength / step; // cm per frame
  const hop = T.hopLift >= 0;
  const L = T.hopLift;
  const g = GRAVITY / (o.fps * o.fps); // cm/frame²

  // --- Root travel along the path: s(t), cm of arc length.
  const vHop = 0.75 * v;
  let sKeys: { t: number; v: number; s: number }[];
  let tStop = NEVER;
  if (hop) {
    const t1 = L - fr(10),
      t2 = L + fr(10),
      t3 = L + fr(64);
    tStop = L + fr(94);
    const s1 = v * t1;
    const s2 = s1 + ((v + vHop) / 2) * (t2 - t1);
    const s3 = s2 + vHop * (t3 - t2);
    const s4 = s3 + (vHop * (tStop - t3)) / 2;
    sKeys = [
      { t: -4 * stride, v: -4 * stride * v, s: v },
      { t: t1, v: s1, s: v },
      { t: t2, v: s2, s: vHop },
      { t: t3, v: s3, s: vHop },
      { t: tStop, v: s4, s: 0 },
      { t: F + 4 * stride, v: s4, s: 0 },
    ];
  } else {
    const tEnd = F + 4 * stride;
    sKeys = [
      { t: -4 * stride, v: -4 * stride * v, s: v },
      { t: tEnd, v: tEnd * v, s: v },
    ];
  }
  const sTrack = new Track(sKeys);
  const path = new SamplePath(
    Math.max(1, sTrack.value(F - 1)),
    o.headingDeg * DEG,
    o.turnDeg * DEG,
  );

  // --- Phases (walking sinusoids) and regime weights: walk → hop → stand.
  const tLeftStrike = T.firstLift - (step + T.double) + stride; // a left heel strike (mod stride)
  const tLeftMid = tLeftStrike + (T.double + step) / 2; // middle of left single support
  const w1 = (t: number): number => (hop ? smoothstep((t - (L - fr(4))) / fr(14)) : 0);
  const w2 = (t: number): number => (hop ? smoothstep((t - (L + fr(66))) / fr(16)) : 0);
  const weights = (t: number, out: Float64Array): void => {
    const a = w1(t),
      b = w2(t);
    out[0] = 1 - a;
    out[1] = a * (1 - b);
    out[2] = a * b;
  };
  const W = new Float64Array(3);
  const cosPhase = (t: number, t0: number, period: number): number =>
    Math.cos((2 * Math.PI * (t - t0)) / period);

  const sway = (t: number): number => {
    weights(t, W);
    return W[0] * SWAY * cosPhase(t, tLeftMid, stride) + W[1] * -(HALF_STEP_WIDTH - 1);
  };
  const pelvisYaw = (t: number): number => {
    weights(t, W);
    return W[0] * -PELVIS_YAW * cosPhase(t, tLeftStrike, stride);
  };
  const pelvisList = (t: number): number => {
    weights(t, W);
    return W[0] * PELVIS_LIST * cosPhase(t, tLeftMid - fr(6), stride) + W[1] * -2 * DEG;
  };

  // Root ground position and rotation, before the height is known.
  const rootXZ = new Float64Array(F * 2); // F×2, i = f*2
  const heading = new Float64Array(F);
  const hipsRot = new Float64Array(F * 4); // F×4 xyzw
  const P2 = new Float64Array(2);
  for (let f = 0; f < F; f++) {
    const s = sTrack.value(f);
    const h = path.heading(s);
    path.point(P2, 0, s);
    const sw = sway(f);
    rootXZ[f * 2] = P2[0] + sw * Math.cos(h);
    rootXZ[f * 2 + 1] = P2[1] - sw * Math.sin(h);
    heading[f] = h;
    weights(f, W);
    yawRollPitch(
      hipsRot,
      f * 4,
      h + pelvisYaw(f),
      pelvisList(f),
      PELVIS_TILT * (W[0] + W[1] * 1.2 + W[2] * 0.5),
    );
  }

  // --- Stances: walking heel strikes, the hop landings, the final left step.
  const stances: [Stance[], Stance[]] = [[], []];
  const plantAt = (side: SideIndex, arc: number): { x: number; z: number; yaw: number } => {
    const h = path.heading(arc);
    path.point(P2, 0, arc);
    const lat = side === 0 ? HALF_STEP_WIDTH : -HALF_STEP_WIDTH;
    return {
      x: P2[0] + lat * Math.cos(h),
      z: P2[1] - lat * Math.sin(h),
      yaw: h + (side === 0 ? TOE_OUT : -TOE_OUT),
    };
  };
  const heelStance = (
    side: SideIndex,
    td: number,
    lo: number,
    ho: number,
    thetaOff: number,
    arc: number,
  ): Stance => ({
    side,
    landing: 'heel',
    td,
    flat: td + fr(6),
    ho,
    lo,
    thetaLand: HEEL_STRIKE_PITCH,
    thetaOff,
    arc,
    ...plantAt(side, arc),
  });
  const stanceFrames = step + T.double;
  const ahead = PLANT_AHEAD * o.stepLength;
  const heelOff = fr(18);
  // Left walking stances end at lift-offs firstLift + k·stride; right ones half a stride later.
  const lastWalkLift = hop ? L : F + 2 * stride;
  for (let lo = T.firstLift; lo <= lastWalkLift; lo += stride) {
    const td = lo - stanceFrames;
    stances[0].push(heelStance(0, td, lo, td + heelOff, TOE_OFF_PITCH, sTrack.value(td) + ahead));
  }
  for (
    let lo = T.firstLift + step;
    hop ? lo - stanceFrames <= L - T.double : lo <= F + 3 * stride;
    lo += stride
  ) {
    const td = lo - stanceFrames;
    const hopStance = hop && td === L - T.double;
    const end = hopStance ? L + fr(24) : lo;
    stances[1].push(
      heelStance(
        1,
        td,
        end,
        hopStance ? L + fr(12) : td + heelOff,
        hopStance ? HOP_OFF_PITCH : TOE_OFF_PITCH,
        sTrack.value(td) + ahead,
      ),
    );
  }
  if (hop) {
    const toeStance = (td: number, lo: number): Stance => {
      const arc = sTrack.value(td) + HOP_LAND_AHEAD;
      return {
        side: 1,
        landing: 'toe',
        td,
        flat: td + fr(4),
        ho: lo === NEVER ? NEVER : lo - fr(7),
        lo,
        thetaLand: HOP_LAND_PITCH,
        thetaOff: HOP_OFF_PITCH,
        arc,
        ...plantAt(1, arc),
      };
    };
    stances[1].push(toeStance(L + fr(37), L + fr(51)));
    const last = toeStance(L + fr(64), NEVER);
    stances[1].push(last);
    // The final left step lands so that the root stops midway between the feet.
    const arc = 2 * sTrack.value(tStop) - last.arc;
    const td = L + fr(78);
    stances[0].push({ ...heelStance(0, td, NEVER, NEVER, TOE_OFF_PITCH, arc) });
  }

  // Swings between consecutive stances of a side.
  const swings: [Swing[], Swing[]] = [[], []];
  for (const side of [0, 1] as const) {
    const list = stances[side];
    for (let i = 0; i + 1 < list.length; i++) {
      const kind = list[i + 1].landing === 'toe' ? 'hop' : 'walk';
      swings[side].push(new Swing(list[i], list[i + 1], kind, o.fps / 60));
    }
  }

  // --- Foot state of every frame, hips before the height is known.
  const foot = [newFootState(), newFootState()];
  const ankle = new Float64Array(F * 2 * 3); // F×2×3, i = (f*2 + s)*3, world ankle targets
  const footPitch = new Float64Array(F * 2); // F×2, i = f*2 + s
  const footYaw = new Float64Array(F * 2); // F×2, i = f*2 + s
  const toeBend = new Float64Array(F * 2); // F×2, i = f*2 + s
  const inStance = new Uint8Array(F * 2); // F×2: 1 while the foot is on the ground
  const footAt = (side: SideIndex, t: number, out: FootState): boolean => {
    for (const st of stances[side]) {
      if (t >= st.td && t <= st.lo - 1) {
        stanceState(out, st, t);
        return true;
      }
    }
    for (const sw of swings[side]) {
      if (t > sw.t0 && t < sw.t1) {
        sw.state(out, t);
        return false;
      }
    }
    throw new Error(`sample plan has no foot state for side ${side} at frame ${t}`);
  };
  for (let f = 0; f < F; f++) {
    for (const side of [0, 1] as const) {
      const on = footAt(side, f, foot[side]);
      const i = (f * 2 + side) * 3;
      ankle[i] = foot[side].x;
      ankle[i + 1] = foot[side].y;
      ankle[i + 2] = foot[side].z;
      footPitch[f * 2 + side] = foot[side].pitch;
      footYaw[f * 2 + side] = foot[side].yaw;
      toeBend[f * 2 + side] = foot[side].toe;
      inStance[f * 2 + side] = on ? 1 : 0;
    }
  }

  // Hip joints relative to the root (depends on the pelvis rotation only).
  const hipRel = new Float64Array(F * 2 * 3); // F×2×3
  for (let f = 0; f < F; f++) {
    for (const side of [0, 1] as const) {
      _v[0] = side === 0 ? HIP_OFFSET[0] : -HIP_OFFSET[0];
      _v[1] = HIP_OFFSET[1];
      _v[2] = HIP_OFFSET[2];
      rotateVec3(hipRel, (f * 2 + side) * 3, hipsRot, f * 4, _v, 0);
    }
  }
  const legReach = THIGH + SHIN;
  /** Highest root y at frame f with that foot's ankle within `reach`. */
  const rootLimit = (f: number, side: SideIndex, reach: number): number => {
    const i = (f * 2 + side) * 3;
    const dx = ankle[i] - (rootXZ[f * 2] + hipRel[i]);
    const dz = ankle[i + 2] - (rootXZ[f * 2 + 1] + hipRel[i + 2]);
    const h2 = Math.max(0, reach * reach - dx * dx - dz * dz);
    return ankle[i + 1] + Math.sqrt(h2) - hipRel[i + 1];
  };

  // --- Root height: walking bob, then the hops (ballistic flights), then standing.
  const y0 = STANDING_ROOT_HEIGHT - WALK_ROOT_DROP;
  const yWalk = (t: number): number => y0 + BOB * cosPhase(t, tLeftMid, step);
  const yWalkSlope = (t: number): number =>
    ((-BOB * 2 * Math.PI) / step) * Math.sin((2 * Math.PI * (t - tLeftMid)) / step);
  let yTrack: Track | null = null;
  let tJoin = NEVER;
  if (hop) {
    tJoin = L + fr(2);
    const near = 0.985 * legReach;
    const takeoff = (lastContact: number, landing: number): { y: number; vy: number } => {
      const lim = Math.min(rootLimit(lastContact, 1, near), rootLimit(landing, 1, near));
      return { y: lim, vy: (g * (landing - lastContact)) / 2 };
    };
    const h1 = takeoff(L + fr(23), L + fr(37));
    const h2 = takeoff(L + fr(50), L + fr(64));
    const yEnd = Math.min(rootLimit(tStop, 0, legReach), rootLimit(tStop, 1, legReach)) - 0.6;
    yTrack = new Track([
      { t: tJoin, v: yWalk(tJoin), s: yWalkSlope(tJoin) },
      { t: L + fr(16), v: y0 - 4, s: 0 },
      { t: L + fr(23), v: h1.y, s: h1.vy },
      { t: L + fr(37), v: h1.y, s: -h1.vy },
      { t: L + fr(43), v: y0 - 5, s: 0 },
      { t: L + fr(50), v: h2.y, s: h2.vy },
      { t: L + fr(64), v: h2.y, s: -h2.vy },
      { t: L + fr(71), v: y0 - 5, s: 0 },
      { t: L + fr(78), v: y0 - 3 },
      { t: tStop, v: yEnd, s: 0 },
      { t: tStop + 1, v: yEnd, s: 0 },
    ]);
  }
  const rootY = new Float64Array(F);
  for (let f = 0; f < F; f++) rootY[f] = yTrack !== null && f >= tJoin ? yTrack.value(f) : yWalk(f);

  // Lower the root where a planted leg could not reach (Kovar 2002), then fix the height.
  const hipWorld = new Float64Array(F * 2 * 3); // F×2×3, i = (f*2 + s)*3
  for (let f = 0; f < F; f++) {
    for (let k = 0; k < 6; k++) {
      const side = k < 3 ? 0 : 1;
      const c = k % 3;
      const i = (f * 2 + side) * 3 + c;
      hipWorld[i] = hipRel[i] + (c === 0 ? rootXZ[f * 2] : c === 1 ? rootY[f] : rootXZ[f * 2 + 1]);
    }
  }
  const drop = new Float64Array(F);
  const maxStretch = 0.995;
  rootLoweringForReach(drop, hipWorld, ankle, [maxStretch * legReach, maxStretch * legReach], {
    active: inStance,
    smoothFrames: fr(3),
    maxDrop: 20,
  });
  for (let f = 0; f < F; f++) rootY[f] -= drop[f];

  // --- The held left foot during the hop: carried with the body, blended with its swing.
  if (hop) {
    for (let f = L; f < L + fr(78); f++) {
      const w =
        smoothstep((f - (L + fr(3))) / fr(15)) * (1 - smoothstep((f - (L + fr(55))) / fr(17)));
      if (w <= 0) continue;
      const h = heading[f];
      const fwd = -12,
        lat = 8;
      const i = f * 2 * 3;
      const hx = rootXZ[f * 2] + fwd * Math.sin(h) + lat * Math.cos(h);
      const hz = rootXZ[f * 2 + 1] + fwd * Math.cos(h) - lat * Math.sin(h);
      const hy = rootY[f] - 67;
      ankle[i] += w * (hx - ankle[i]);
      ankle[i + 1] += w * (hy - ankle[i + 1]);
      ankle[i + 2] += w * (hz - ankle[i + 2]);
      footPitch[f * 2] += w * (-25 * DEG - footPitch[f * 2]);
      toeBend[f * 2] += w * (0 - toeBend[f * 2]);
      footYaw[f * 2] += w * (h + TOE_OUT - footYaw[f * 2]);
    }
  }

  // --- Per-frame body parameters, then the pose: IK, spine, arms, Euler channels.
  const body = new Float64Array(F * BODY_STRIDE); // F×BODY_STRIDE, i = f*BODY_STRIDE + field
  for (let f = 0; f < F; f++) {
    weights(f, W);
    const b = f * BODY_STRIDE;
    body[b + B_YAW] = pelvisYaw(f);
    body[b + B_LIST] = pelvisList(f);
    body[b + B_LEAN] = TRUNK_LEAN * (W[0] + 2 * W[1] + 0.3 * W[2]);
    for (let side = 0; side < 2; side++) {
      const strikeOther = tLeftStrike + (side === 0 ? step : 0);
      const swingAngle =
        W[0] * (ARM_SWING * cosPhase(f, strikeOther, stride) - 4 * DEG) + W[1] * 8 * DEG;
      body[b + B_ARM + side] = swingAngle;
    }
    body[b + B_ABD] = (6 * W[0] + 22 * W[1] + 5 * W[2]) * DEG;
    body[b + B_ELBOW] = (W[0] * 16 + W[1] * 45 + W[2] * 10) * DEG;
    body[b + B_ELBOW_SWING] = W[0] * 0.5;
  }
  const skeleton = sampleSkeleton();
  const data = new Float64Array(F * skeleton.channelCount); // F×C, i = f*C + c
  const frames: FrameInputs = {
    rootXZ,
    rootY,
    heading,
    hipsRot,
    hipRel,
    ankle,
    footPitch,
    footYaw,
    toeBend,
    body,
    maxReach: maxStretch * legReach,
  };
  for (let f = 0; f < F; f++) {
    poseFrame(frames, f);
    writeChannels(skeleton, data, f, heading[f] + body[f * BODY_STRIDE + B_YAW]);
  }

  const motion: Motion = { skeleton, frameCount: F, frameTime: 1 / o.fps, data };
  const truth = groundTruth(o, stances, rootXZ, heading, v, hop ? [L + fr(15), L + fr(65)] : null);
  let text: string | null = null;
  return {
    motion,
    get text(): string {
      text ??= writeBvh(motion);
      return text;
    },
    truth,
    feet: sampleFeet(),
    options: o,
  };
}

/** Fields of the per-frame body parameters. */
const B_YAW = 0; // pelvis yaw about the heading, rad
const B_LIST = 1; // pelvis list, rad
const B_LEAN = 2; // trunk lean, rad
const B_ARM = 3; // arm swing left, right (3, 4), rad, + = forward
const B_ABD = 5; // arm abduction, rad
const B_ELBOW = 6; // elbow flexion, rad
const B_ELBOW_SWING = 7; // extra elbow flexion per radian of forward swing
const BODY_STRIDE = 8;

interface FrameInputs {
  readonly rootXZ: Float64Array; // F×2
  readonly rootY: Float64Array; // F
  readonly heading: Float64Array; // F
  readonly hipsRot: Float64Array; // F×4
  readonly hipRel: Float64Array; // F×2×3, hip joint − root
  readonly ankle: Float64Array; // F×2×3, world ankle targets
  readonly footPitch: Float64Array; // F×2
  readonly footYaw: Float64Array; // F×2
  readonly toeBend: Float64Array; // F×2
  readonly body: Float64Array; // F×BODY_STRIDE
  readonly maxReach: number;
}

// Pose scratch for one frame: world and local rotations J×4, previous Euler angles J×3.
const _grot = new Float64Array(JOINT_COUNT * 4);
const _lrot = new Float64Array(JOINT_COUNT * 4);
const _prevEuler = new Float64Array(JOINT_COUNT * 3);
const _euler = new Float64Array(3);
const _rootNear = new Float64Array(3);
const _rootPos = new Float64Array(3);
const _knee = new Float64Array(3);
const _dir = new Float64Array(3);
const _pole = new Float64Array(3);
const _armDir = new Float64Array(3);
const _armFwd = new Float64Array(3);
const _qt = new Float64Array(4);
const DOWN = [0, -1, 0];
const FWD = [0, 0, 1];
const LEFT_AXIS = [1, 0, 0];
const RIGHT_AXIS = [-1, 0, 0];
const HIP_J = [J.leftUpLeg, J.rightUpLeg];
const KNEE_J = [J.leftLeg, J.rightLeg];
const ANKLE_J = [J.leftFoot, J.rightFoot];
const TOE_J = [J.leftToe, J.rightToe];
const HIP_JOINT_J = [J.lHipJoint, J.rHipJoint];
const SHOULDER_J = [J.leftShoulder, J.rightShoulder];
const ARM_J = [J.leftArm, J.rightArm];
const FOREARM_J = [J.leftForeArm, J.rightForeArm];
const HAND_J = [J.leftHand, J.rightHand];

/** lrot[j] = grot[parent]⁻¹·grot[j]. */
function setLocal(j: number, parent: number): void {
  conjugate(_qt, 0, _grot, parent * 4);
  multiply(_lrot, j * 4, _qt, 0, _grot, j * 4);
}

/** grot[j] = grot[parent]·lrot[j]. */
function setWorld(j: number, parent: number): void {
  multiply(_grot, j * 4, _grot, parent * 4, _lrot, j * 4);
}

function setIdentity(j: number): void {
  _lrot[j * 4] = 0;
  _lrot[j * 4 + 1] = 0;
  _lrot[j * 4 + 2] = 0;
  _lrot[j * 4 + 3] = 1;
}

/**
 * World and local rotations of frame f into the pose scratch: root, legs by analytic
 * two-bone IK onto the designed ankles (knee towards the foot's forward direction), foot and
 * toe from the designed pitch and toe bend, spine counter-rotation, arm swing.
 */
function poseFrame(inp: FrameInputs, f: number): void {
  const h = inp.heading[f];
  const b = f * BODY_STRIDE;
  const alpha = inp.body[b + B_YAW];
  const list = inp.body[b + B_LIST];
  const lean = inp.body[b + B_LEAN];
  for (let k = 0; k < 4; k++) {
    _grot[J.hips * 4 + k] = inp.hipsRot[f * 4 + k];
    _lrot[J.hips * 4 + k] = inp.hipsRot[f * 4 + k];
  }
  _rootPos[0] = inp.rootXZ[f * 2];
  _rootPos[1] = inp.rootY[f];
  _rootPos[2] = inp.rootXZ[f * 2 + 1];
  for (let side = 0; side < 2; side++) {
    setIdentity(HIP_JOINT_J[side]);
    setWorld(HIP_JOINT_J[side], J.hips);
    solveLeg(inp, f, side);
  }
  // Spine and head: counter-rotate against the pelvis, keep the head level and forward.
  yawRollPitch(_grot, J.lowerBack * 4, h + 0.5 * alpha, 0.5 * list, 0.5 * PELVIS_TILT + 0.5 * lean);
  yawRollPitch(_grot, J.spine * 4, h + 0.05 * alpha, 0.2 * list, lean);
  yawRollPitch(_grot, J.spine1 * 4, h - 0.35 * alpha, 0, lean);
  yawRollPitch(_grot, J.neck * 4, h - 0.15 * alpha, 0, lean + 6 * DEG);
  yawRollPitch(_grot, J.neck1 * 4, h - 0.05 * alpha, 0, 2 * DEG);
  yawRollPitch(_grot, J.head * 4, h, 0, -3 * DEG);
  setLocal(J.lowerBack, J.hips);
  setLocal(J.spine, J.lowerBack);
  setLocal(J.spine1, J.spine);
  setLocal(J.neck, J.spine1);
  setLocal(J.neck1, J.neck);
  setLocal(J.head, J.neck1);
  // Arms: swing against the legs (left arm forward at the right heel strike).
  for (let side = 0; side < 2; side++) {
    const sh = SHOULDER_J[side],
      arm = ARM_J[side];
    setIdentity(sh);
    setWorld(sh, J.spine1);
    const swingAngle = inp.body[b + B_ARM + side];
    const abd = inp.body[b + B_ABD] * (side === 0 ? 1 : -1);
    // In the thorax frame: down, abducted about +Z, then swung forward (towards +Z).
    const sa = Math.sin(abd),
      ca = Math.cos(abd);
    const ss = Math.sin(swingAngle),
      cs = Math.cos(swingAngle);
    _armDir[0] = sa;
    _armDir[1] = -ca * cs;
    _armDir[2] = ca * ss;
    _armFwd[0] = 0;
    _armFwd[1] = ss;
    _armFwd[2] = cs;
    rotateVec3(_armDir, 0, _grot, J.spine1 * 4, _armDir, 0);
    rotateVec3(_armFwd, 0, _grot, J.spine1 * 4, _armFwd, 0);
    quatFromBases(_grot, arm * 4, side === 0 ? LEFT_AXIS : RIGHT_AXIS, FWD, _armDir, _armFwd);
    setLocal(arm, sh);
    const elbow = inp.body[b + B_ELBOW] + inp.body[b + B_ELBOW_SWING] * swingAngle;
    fromAxisAngle(_lrot, FOREARM_J[side] * 4, 0, 1, 0, side === 0 ? -elbow : elbow);
    fromAxisAngle(_lrot, HAND_J[side] * 4, 0, 0, 1, (side === 0 ? -1 : 1) * 4 * DEG);
  }
}

/** Analytic two-bone IK of one leg at frame f (law of cosines; knee in the pole plane). */
function solveLeg(inp: FrameInputs, f: number, side: number): void {
  const i = (f * 2 + side) * 3;
  const hx = _rootPos[0] + inp.hipRel[i],
    hy = _rootPos[1] + inp.hipRel[i + 1],
    hz = _rootPos[2] + inp.hipRel[i + 2];
  let dx = inp.ankle[i] - hx,
    dy = inp.ankle[i + 1] - hy,
    dz = inp.ankle[i + 2] - hz;
  let d = Math.hypot(dx, dy, dz);
  dx /= d;
  dy /= d;
  dz /= d;
  d = Math.min(Math.max(d, Math.abs(THIGH - SHIN) + 1e-6), inp.maxReach);
  const yaw = inp.footYaw[f * 2 + side];
  const poleX = Math.sin(yaw),
    poleZ = Math.cos(yaw);
  const pd = poleX * dx + poleZ * dz;
  let px = poleX - pd * dx,
    py = -pd * dy,
    pz = poleZ - pd * dz;
  const pn = Math.hypot(px, py, pz);
  px /= pn;
  py /= pn;
  pz /= pn;
  const along = (THIGH * THIGH - SHIN * SHIN + d * d) / (2 * d);
  const up = Math.sqrt(Math.max(0, THIGH * THIGH - along * along));
  _knee[0] = hx + along * dx + up * px;
  _knee[1] = hy + along * dy + up * py;
  _knee[2] = hz + along * dz + up * pz;
  _pole[0] = px;
  _pole[1] = py;
  _pole[2] = pz;
  const hj = HIP_J[side],
    kj = KNEE_J[side],
    aj = ANKLE_J[side];
  _dir[0] = _knee[0] - hx;
  _dir[1] = _knee[1] - hy;
  _dir[2] = _knee[2] - hz;
  quatFromBases(_grot, hj * 4, DOWN, FWD, _dir, _pole);
  _dir[0] = hx + d * dx - _knee[0];
  _dir[1] = hy + d * dy - _knee[1];
  _dir[2] = hz + d * dz - _knee[2];
  quatFromBases(_grot, kj * 4, DOWN, FWD, _dir, _pole);
  yawRollPitch(_grot, aj * 4, yaw, 0, -inp.footPitch[f * 2 + side]);
  setLocal(hj, HIP_JOINT_J[side]);
  setLocal(kj, hj);
  setLocal(aj, kj);
  fromAxisAngle(_lrot, TOE_J[side] * 4, 1, 0, 0, inp.toeBend[f * 2 + side]);
}

/**
 * Channels of frame f from the pose scratch: root position, then each joint's ZYX Euler
 * angles in degrees, each nearest to the previous frame's (continuous curves).
 */
function writeChannels(skeleton: Skeleton, data: Float64Array, f: number, rootYaw: number): void {
  const row = f * skeleton.channelCount;
  data[row] = _rootPos[0];
  data[row + 1] = _rootPos[1];
  data[row + 2] = _rootPos[2];
  for (let j = 0; j < JOINT_COUNT; j++) {
    const col = row + skeleton.joints[j].channelStart + (j === 0 ? 3 : 0);
    if (j === 0) {
      // The root's yaw is the middle ZYX angle: stay near (0, yaw, 0) so walking past ±90°
      // keeps small roll/pitch channels and a continuous yaw instead of winding.
      _rootNear[0] = 0;
      _rootNear[1] = rootYaw;
      _rootNear[2] = 0;
      quatToEuler(_euler, _lrot, 0, 'ZYX', _rootNear);
    } else {
      quatToEuler(_euler, _lrot, j * 4, 'ZYX', f > 0 ? _prevEuler : undefined, 0, j * 3);
    }
    _prevEuler[j * 3] = _euler[0];
    _prevEuler[j * 3 + 1] = _euler[1];
    _prevEuler[j * 3 + 2] = _euler[2];
    data[col] = _euler[0] * RAD2DEG;
    data[col + 1] = _euler[1] * RAD2DEG;
    data[col + 2] = _euler[2] * RAD2DEG;
  }
}

/** Ground truth by construction: contacts, events, cycles (paper §3.2) and λ. */
function groundTruth(
  o: SampleOptions,
  stances: readonly [readonly Stance[], readonly Stance[]],
  rootXZ: Float64Array,
  heading: Float64Array,
  v: number,
  hop: Interval | null,
): SampleTruth {
  const F = o.frames;
  const clip = (a: number, b: number): Interval | null => {
    const s = Math.max(0, a),
      e = Math.min(F, b);
    return e > s ? [s, e] : null;
  };
  const plants: SamplePlant[] = [];
  const footContacts = (side: SideIndex): FootContacts => {
    const intervals: Interval[] = [];
    const heel: Interval[] = [];
    const toe: Interval[] = [];
    for (const st of stances[side]) {
      const all = clip(st.td, st.lo);
      if (all === null) continue;
      intervals.push(all);
      const heelPart = st.landing === 'heel' ? clip(st.td, st.ho) : clip(st.flat, st.ho);
      const toePart = st.landing === 'heel' ? clip(st.flat, st.lo) : clip(st.td, st.lo);
      if (heelPart) heel.push(heelPart);
      if (toePart) toe.push(toePart);
      plants.push({
        side: side === 0 ? 'left' : 'right',
        contact: all,
        ankle: [st.x, ANKLE_HEIGHT, st.z],
        yaw: st.yaw,
        landing: st.landing,
      });
    }
    return { intervals, heel, toe };
  };
  const contacts: Contacts = { left: footContacts(0), right: footContacts(1), groundY: 0 };
  const events: GaitEvent[] = [];
  for (const side of ['left', 'right'] as const) {
    for (const [s, e] of contacts[side].intervals) {
      if (s > 0) events.push({ frame: s, side, kind: 'touchDown' });
      if (e < F) events.push({ frame: e, side, kind: 'liftOff' });
    }
  }
  events.sort((a, b) => a.frame - b.frame || (a.side === b.side ? 0 : a.side === 'left' ? -1 : 1));
  const frames = (side: Side, kind: GaitEvent['kind']): number[] =>
    events.filter((e) => e.side === side && e.kind === kind).map((e) => e.frame);
  const next = (list: number[], after: number): number => list.find((x) => x > after) ?? -1;
  const lLift = frames('left', 'liftOff'),
    lLand = frames('left', 'touchDown'),
    rLift = frames('right', 'liftOff'),
    rLand = frames('right', 'touchDown');
  const turn = (a: number, b: number): number => (heading[b] - heading[a]) * RAD2DEG;
  const cycles: Cycle[] = [];
  for (const a of lLift) {
    const b = next(lLand, a);
    const c = next(rLift, a);
    if (b < 0 || c < 0 || c < b) continue; // the left foot must land before the right lifts
    const d = next(rLand, c);
    if (d < 0 || (next(lLift, a) !== -1 && next(lLift, a) < d)) continue;
    const halves: [HalfCycle, HalfCycle] = [
      { side: 'left', start: a, landing: b, turnDeg: turn(a, b) },
      { side: 'right', start: c, landing: d, turnDeg: turn(c, d) },
    ];
    const turnDeg =
      Math.abs(halves[0].turnDeg) >= Math.abs(halves[1].turnDeg)
        ? halves[0].turnDeg
        : halves[1].turnDeg;
    cycles.push({
      start: a,
      end: d,
      lambda: Math.hypot(rootXZ[d * 2] - rootXZ[a * 2], rootXZ[d * 2 + 1] - rootXZ[a * 2 + 1]),
      general: Math.abs(turnDeg) <= 60,
      turnDeg,
      halves,
    });
  }
  const lambdaMean =
    cycles.length > 0 ? cycles.reduce((acc, c) => acc + c.lambda, 0) / cycles.length : 0;
  return {
    contacts,
    events,
    cycles,
    lambdaMean,
    stepLength: o.stepLength,
    speed: v * o.fps,
    hop,
    plants,
    heading,
    cmPerUnit: 1,
  };
}

/** The sample as BVH text (through the project's writer), so it is also a real file. */
export function sampleBvhText(options: Partial<SampleOptions> = {}, precision?: number): string {
  const { motion } = generateSampleWalk(options);
  return writeBvh(motion, precision === undefined ? {} : { precision });
}
