/**
 * Tiny analytic gait for the gait/path tests: feet that plant, swing and plant again with
 * known contacts, in the F×4×3 layout of analysis/types.ts (k = 0 left ankle, 1 left toe,
 * 2 right ankle, 3 right toe). Stance positions are exactly still; swing follows a smooth
 * bump, so every contact boundary is known to the frame.
 */
import type { Interval } from '../../../../src/core/gait/types';
import { rng } from '../math/rng';

export interface SyntheticGait {
  readonly footPositions: Float64Array; // F×4×3, i = (f*4 + k)*3
  readonly rootXZ: Float64Array; // F×2, i = f*2
  readonly frameCount: number;
  readonly frameTime: number;
  readonly legLength: number;
  /** True contact intervals per foot (half-open). */
  readonly left: Interval[];
  readonly right: Interval[];
}

export interface GaitSpec {
  readonly fps?: number;
  /** Stride period, seconds. */
  readonly period?: number;
  /** Fraction of the period each foot is planted (> 0.5 walking, < 0.5 running). */
  readonly duty?: number;
  readonly strides?: number;
  /** Stride length (one foot's travel per stride), clip units; 0 = in place. */
  readonly stride?: number;
  readonly legLength?: number;
  /** Floor height. */
  readonly groundY?: number;
  /** Multiplies every coordinate and the leg length (unit change). */
  readonly scale?: number;
  /** Heading change per second, radians (a turning walk); 0 = straight along +z. */
  readonly turnRate?: number;
  /** Amplitude of uniform noise added to every coordinate (seeded), clip units. */
  readonly noise?: number;
}

const ANKLE_HEIGHT = 0.08; // × leg length, ankle joint above the floor when planted
const TOE_FORWARD = 0.15; // × leg length
const TOE_HEIGHT = 0.02;
const SWING_HEIGHT = 0.18;

/**
 * Builds the gait. Left foot phase 0 = its lift-off; the right foot runs half a period later.
 * Frame 0 starts with the left foot planted at phase `duty·0.5` (mid stance).
 */
export function syntheticGait(spec: GaitSpec = {}): SyntheticGait {
  const fps = spec.fps ?? 60;
  const period = spec.period ?? 1.0;
  const duty = spec.duty ?? 0.62;
  const strides = spec.strides ?? 5;
  const leg = spec.legLength ?? 90;
  const stride = spec.stride ?? 1.4 * leg;
  const ground = spec.groundY ?? 0;
  const scale = spec.scale ?? 1;
  const turnRate = spec.turnRate ?? 0;
  const noise = spec.noise ?? 0;
  const random = rng(7);
  const dt = 1 / fps;
  const F = Math.round(strides * period * fps);
  const P = Math.round(period * fps); // frames per stride
  const stance = Math.round(duty * P);
  const footPositions = new Float64Array(F * 4 * 3);
  const rootXZ = new Float64Array(F * 2);
  const left: Interval[] = [];
  const right: Interval[] = [];
  // Frame phase of each foot: left lifts at frames offset + j·P, right half a period later.
  const offsetLeft = Math.round(stance / 2);
  const offsetRight = offsetLeft + Math.round(P / 2);

  // Arc-length parameter along a (possibly turning) centre line, and its point/direction.
  const speed = stride / period;
  const centre = (t: number): [number, number, number] => {
    if (turnRate === 0) return [0, speed * t, 0];
    const r = speed / turnRate;
    const h = turnRate * t;
    return [r * (1 - Math.cos(h)), r * Math.sin(h), h];
  };

  const footAt = (f: number, offset: number, side: number): [number, number, number, boolean] => {
    // Stance of stride j spans frames [offset + j·P − stance, offset + j·P) (lift at offset + j·P).
    const rel = f - offset;
    const j = Math.floor(rel / P) + 1; // index of the next lift
    const liftFrame = offset + j * P;
    const stanceStart = liftFrame - stance;
    const plantTime = (s: number): number => (s * dt + (s + stance) * dt) / 2;
    if (f >= stanceStart) {
      const [x, z, h] = centre(plantTime(stanceStart));
      return [x + side * 0.1 * leg * Math.cos(h), z - side * 0.1 * leg * Math.sin(h), 0, true];
    }
    // Swing from the previous plant (stance that ended at liftFrame − P) to the next one.
    const prevLift = liftFrame - P;
    const u = (f - prevLift + 1) / (stanceStart - prevLift + 1); // 0 < u < 1 in the swing
    const [x0, z0, h0] = centre(plantTime(prevLift - stance));
    const [x1, z1, h1] = centre(plantTime(stanceStart));
    const ease = u * u * (3 - 2 * u);
    const h = h0 + (h1 - h0) * ease;
    return [
      x0 + (x1 - x0) * ease + side * 0.1 * leg * Math.cos(h),
      z0 + (z1 - z0) * ease - side * 0.1 * leg * Math.sin(h),
      SWING_HEIGHT * leg * Math.sin(Math.PI * u),
      false,
    ];
  };

  const track = (intervals: Interval[], f: number, on: boolean): void => {
    const last = intervals[intervals.length - 1];
    if (on) {
      if (last && last[1] === f) last[1] = f + 1;
      else intervals.push([f, f + 1]);
    }
  };

  for (let f = 0; f < F; f++) {
    const [rx, rz, rh] = centre(f * dt);
    rootXZ[f * 2] = rx * scale;
    rootXZ[f * 2 + 1] = rz * scale;
    for (let s = 0; s < 2; s++) {
      const side = s === 0 ? 1 : -1; // left foot on +x of a +z walker... any consistent side
      const [x, z, lift, on] = footAt(f, s === 0 ? offsetLeft : offsetRight, side);
      track(s === 0 ? left : right, f, on);
      const heading = turnRate === 0 ? 0 : rh;
      const ankle = (f * 4 + s * 2) * 3;
      const toe = ankle + 3;
      footPositions[ankle] = x;
      footPositions[ankle + 1] = ground + ANKLE_HEIGHT * leg + lift;
      footPositions[ankle + 2] = z;
      footPositions[toe] = x + TOE_FORWARD * leg * Math.sin(heading);
      footPositions[toe + 1] = ground + TOE_HEIGHT * leg + lift;
      footPositions[toe + 2] = z + TOE_FORWARD * leg * Math.cos(heading);
    }
  }
  for (let i = 0; i < footPositions.length; i++) {
    footPositions[i] = (footPositions[i] + (noise ? (random() * 2 - 1) * noise : 0)) * scale;
  }
  return {
    footPositions,
    rootXZ,
    frameCount: F,
    frameTime: dt,
    legLength: leg * scale,
    left,
    right,
  };
}
