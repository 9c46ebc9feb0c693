/**
 * The sample's gait plan: when each foot lands and lifts, where it is planted, and the foot
 * state (ankle position, foot pitch, toe bend) at any time, in stance and in swing.
 *
 * Stance of a heel-strike step (paper §3.6's "landing frames"), frames [td, lo):
 *   td ≤ t ≤ flat   heel strike: the foot rolls about the heel point from pitch θ_hs to flat;
 *   flat ≤ t < ho   flat foot;
 *   ho−1 ≤ t ≤ lo−1 heel rise: the foot rolls about the ball (toe joint), toes stay flat;
 * swing from the pose at lo−1 to the pose at the next td (the frames between are off the
 * ground). A hop landing ('toe') starts on the ball and lowers the heel until `flat`.
 * Times are frames (continuous), 0-based. Pitch θ: + = toes up.
 */
import { ANKLE_HEIGHT, HEEL_POINT, TOE_OFFSET } from './skeleton';
import { smoothstep } from '../math/smoothstep';
import { Track, hermite } from './track';

export type SideIndex = 0 | 1; // 0 left, 1 right

export interface Stance {
  readonly side: SideIndex;
  readonly landing: 'heel' | 'toe';
  /** First contact frame. */
  readonly td: number;
  /** First frame with the foot flat (heel and ball down). */
  readonly flat: number;
  /** First frame with the heel up (heel rise), or `never` when the stance lasts to the end. */
  readonly ho: number;
  /** First frame off the ground, or `never`. */
  readonly lo: number;
  /** Pitch at td (θ_hs > 0 for a heel strike, < 0 for a ball landing), radians. */
  readonly thetaLand: number;
  /** Pitch at lo−1 (< 0), radians. */
  readonly thetaOff: number;
  /** Flat-foot ankle position (world) and yaw. */
  readonly x: number;
  readonly z: number;
  readonly yaw: number;
  /** Arc length of the plant along the path. */
  readonly arc: number;
}

export const NEVER = 1e9;

/** Foot state: ankle world position, foot pitch and yaw, toe bend (toe local Rx angle). */
export interface FootState {
  x: number;
  y: number;
  z: number;
  pitch: number;
  yaw: number;
  toe: number;
}

export function newFootState(): FootState {
  return { x: 0, y: 0, z: 0, pitch: 0, yaw: 0, toe: 0 };
}

/**
 * v rotated by the foot rotation Ry(yaw)·Rx(−pitch), written to out[0..2].
 */
export function rotateFoot(
  out: Float64Array,
  yaw: number,
  pitch: number,
  v: readonly number[],
): Float64Array {
  const c = Math.cos(pitch),
    s = Math.sin(pitch);
  const y1 = v[1] * c + v[2] * s;
  const z1 = -v[1] * s + v[2] * c;
  const cy = Math.cos(yaw),
    sy = Math.sin(yaw);
  out[0] = v[0] * cy + z1 * sy;
  out[1] = y1;
  out[2] = -v[0] * sy + z1 * cy;
  return out;
}

const _a = new Float64Array(3);
const _b = new Float64Array(3);

/** Ankle placed so that `pivot` (a foot-local point) stays where it is with the foot flat. */
function pivotAnkle(out: FootState, st: Stance, pitch: number, pivot: readonly number[]): void {
  rotateFoot(_a, st.yaw, 0, pivot); // pivot − ankle, flat
  rotateFoot(_b, st.yaw, pitch, pivot); // pivot − ankle, pitched
  out.x = st.x + _a[0] - _b[0];
  out.y = ANKLE_HEIGHT + _a[1] - _b[1];
  out.z = st.z + _a[2] - _b[2];
}

/** Foot state during stance st at time t ∈ [td, lo−1]. */
export function stanceState(out: FootState, st: Stance, t: number): FootState {
  out.yaw = st.yaw;
  if (t < st.flat) {
    const u = (t - st.td) / (st.flat - st.td);
    const pitch = st.thetaLand * (1 - u) * (1 - u);
    out.pitch = pitch;
    if (st.landing === 'heel') {
      pivotAnkle(out, st, pitch, HEEL_POINT);
      out.toe = 0;
    } else {
      pivotAnkle(out, st, pitch, TOE_OFFSET);
      out.toe = pitch; // toes flat on the ground
    }
    return out;
  }
  if (t <= st.ho - 1) {
    out.x = st.x;
    out.y = ANKLE_HEIGHT;
    out.z = st.z;
    out.pitch = 0;
    out.toe = 0;
    return out;
  }
  const u = Math.min(1, (t - (st.ho - 1)) / (st.lo - st.ho));
  const pitch = st.thetaOff * u * (0.35 + 0.65 * u);
  pivotAnkle(out, st, pitch, TOE_OFFSET);
  out.pitch = pitch;
  out.toe = pitch;
  return out;
}

const EPS = 1e-3;
const _s0 = newFootState();
const _s1 = newFootState();

/** Ankle velocity and pitch rate (per frame) of stance st at t, one-sided towards the stance. */
function stanceRates(out: Float64Array, st: Stance, t: number, forward: boolean): Float64Array {
  const t0 = forward ? t : t - EPS;
  stanceState(_s0, st, t0);
  stanceState(_s1, st, t0 + EPS);
  out[0] = (_s1.x - _s0.x) / EPS;
  out[1] = (_s1.y - _s0.y) / EPS;
  out[2] = (_s1.z - _s0.z) / EPS;
  out[3] = (_s1.pitch - _s0.pitch) / EPS;
  return out;
}

export type SwingKind = 'walk' | 'hop';

/** Extra ankle velocity at lift-off (cm/frame at 60 fps: forward, up) and at touch-down (forward, down). */
export interface SwingShape {
  readonly kind: SwingKind;
  /** Peak ankle height above the higher end, cm. */
  readonly lift: number;
}

/**
 * A swing from stance a (last contact frame a.lo−1) to stance b (first contact b.td): ankle
 * x/z by cubic Hermite with the stance velocities (plus a lift-off kick and a heel-strike
 * impact) at the ends, height and pitch through keys.
 */
export class Swing {
  readonly a: Stance;
  readonly b: Stance;
  readonly t0: number;
  readonly t1: number;
  private readonly p0 = newFootState();
  private readonly p1 = newFootState();
  private readonly v0 = new Float64Array(4);
  private readonly v1 = new Float64Array(4);
  private readonly height: Track;
  private readonly pitch: Track;
  private readonly toe: Track;

  /** speedScale = frames per 60 Hz frame (fps / 60), for the per-frame kick and impact. */
  constructor(a: Stance, b: Stance, kind: SwingKind, speedScale: number) {
    this.a = a;
    this.b = b;
    this.t0 = a.lo - 1;
    this.t1 = b.td;
    stanceState(this.p0, a, this.t0);
    stanceState(this.p1, b, this.t1);
    stanceRates(this.v0, a, this.t0, false);
    stanceRates(this.v1, b, this.t1, true);
    const k = 1 / speedScale; // cm per 60 Hz frame → cm per frame
    const kickF = 0.8 * k,
      kickU = 0.6 * k;
    const impF = (kind === 'walk' ? 1.2 : 0.5) * k,
      impD = 1.0 * k;
    this.v0[0] += kickF * Math.sin(a.yaw);
    this.v0[2] += kickF * Math.cos(a.yaw);
    this.v0[1] += kickU;
    this.v1[0] += impF * Math.sin(b.yaw);
    this.v1[2] += impF * Math.cos(b.yaw);
    this.v1[1] -= impD;
    const n = this.t1 - this.t0;
    const y0 = this.p0.y,
      y1 = this.p1.y;
    const deg = Math.PI / 180;
    if (kind === 'walk') {
      this.height = new Track([
        { t: 0, v: y0, s: this.v0[1] * n },
        { t: 0.24, v: Math.max(y0, y1) + 8, s: 0 },
        { t: 0.6, v: ANKLE_HEIGHT + 2.8, s: -2 },
        { t: 1, v: y1, s: this.v1[1] * n },
      ]);
      this.pitch = new Track([
        { t: 0, v: this.p0.pitch, s: 0.5 * this.v0[3] * n },
        { t: 0.3, v: -20 * deg },
        { t: 0.62, v: 2 * deg },
        { t: 1, v: this.p1.pitch, s: 0 },
      ]);
      this.toe = new Track([
        { t: 0, v: this.p0.toe, s: 0 },
        { t: 0.3, v: 0, s: 0 },
        { t: 0.75, v: 0, s: 0 },
        { t: 1, v: this.p1.toe, s: 0 },
      ]);
    } else {
      this.height = new Track([
        { t: 0, v: y0, s: this.v0[1] * n },
        { t: 0.45, v: Math.max(y0, y1) + 5, s: 0 },
        { t: 1, v: y1, s: this.v1[1] * n },
      ]);
      this.pitch = new Track([
        { t: 0, v: this.p0.pitch, s: 0.5 * this.v0[3] * n },
        { t: 0.5, v: -15 * deg },
        { t: 1, v: this.p1.pitch, s: 0 },
      ]);
      this.toe = new Track([
        { t: 0, v: this.p0.toe, s: 0 },
        { t: 0.5, v: 0, s: 0 },
        { t: 1, v: this.p1.toe, s: 0 },
      ]);
    }
  }

  /** Foot state at t ∈ [t0, t1]. */
  state(out: FootState, t: number): FootState {
    const n = this.t1 - this.t0;
    const u = (t - this.t0) / n;
    out.x = hermite(this.p0.x, this.v0[0] * n, this.p1.x, this.v1[0] * n, u, 1);
    out.z = hermite(this.p0.z, this.v0[2] * n, this.p1.z, this.v1[2] * n, u, 1);
    out.y = this.height.value(u);
    out.pitch = this.pitch.value(u);
    out.toe = this.toe.value(u);
    out.yaw = this.a.yaw + (this.b.yaw - this.a.yaw) * smoothstep(u);
    return out;
  }
}
