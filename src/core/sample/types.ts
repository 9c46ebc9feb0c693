/**
 * The generated built-in sample (design §8): options, result and ground truth.
 *
 * Units are CENTIMETRES (cmPerUnit = 1), Y-up, ground plane y = 0. Frames are 0-based and
 * ranges half-open, like everywhere in the core.
 */
import type { Contacts, Cycle, Feet, GaitEvent, Interval } from '../gait/types';
import type { Motion } from '../motion/types';

export interface SampleOptions {
  /** Frame count (default 740, the paper's experiment). */
  readonly frames: number;
  /** Frames per second (default 60). Gait timings scale with it. */
  readonly fps: number;
  /** Distance between successive foot plants along the path, cm (default 72). */
  readonly stepLength: number;
  /** Total heading change of the path, degrees, + = left (default 40), spread over the clip. */
  readonly turnDeg: number;
  /**
   * Heading at frame 0, degrees (yaw about +Y; 0 walks towards +Z, 90 towards +X), default 0.
   * The paper's slope dz/dx is 0 where the heading crosses ±90° (§3.4); e.g. 75 puts that
   * near frame 290, like the paper's clip (its frame 280). The root's Yrotation is the middle
   * ZYX angle, so there the root is near gimbal lock (as in real CMU files).
   */
  readonly headingDeg: number;
  /** Right-leg hop and one more left step at the end (default true), like the paper's clip. */
  readonly hop: boolean;
}

/** A foot plant of the design: where the flat foot's ankle sits while that stance lasts. */
export interface SamplePlant {
  readonly side: 'left' | 'right';
  /** Contact frames [start, end), clipped to the clip. */
  readonly contact: Interval;
  /** World ankle position of the flat foot, cm. */
  readonly ankle: readonly [number, number, number];
  /** Foot yaw, radians (heading convention: + turns +Z towards +X). */
  readonly yaw: number;
  /** 'heel': heel strike → flat → heel rise → toe off; 'toe': lands on the ball (hop). */
  readonly landing: 'heel' | 'toe';
}

export interface SampleTruth {
  /**
   * Contacts by construction. A foot is in contact when its heel or its toe is on the
   * ground: `intervals` is the union of `heel` (heel on the ground) and `toe` (ball of the
   * foot on the ground). groundY = 0.
   */
  readonly contacts: Contacts;
  /** Lift-off (first frame off) and touch-down (first frame on) events, by frame. */
  readonly events: readonly GaitEvent[];
  /** Motion cycles (paper §3.2): left lift-off → left landing → right lift-off → right landing. */
  readonly cycles: readonly Cycle[];
  /** Mean λ of the cycles, cm. */
  readonly lambdaMean: number;
  /** Design step length (plant to plant along the path), cm. */
  readonly stepLength: number;
  /** Walking speed, cm per second. */
  readonly speed: number;
  /** The hop section [start, end) (paper: frames 661–710 1-based = [660, 710)), or null. */
  readonly hop: Interval | null;
  /** Every foot plant of the design, in time order per side. */
  readonly plants: readonly SamplePlant[];
  /** Path heading of the root at every frame, radians (F values). */
  readonly heading: Float64Array;
  /** Centimetres per clip unit: 1. */
  readonly cmPerUnit: number;
}

export interface SampleWalk {
  readonly motion: Motion;
  /** The motion as BVH text (`writeBvh`, default precision), made on first access. */
  readonly text: string;
  readonly truth: SampleTruth;
  /** Foot joint indices of the sample skeleton. */
  readonly feet: Feet;
  readonly options: SampleOptions;
}

export type SampleErrorKind = 'invalidOption';

/** A sample option out of range: which option and why. */
export class SampleError extends Error {
  readonly kind: SampleErrorKind;
  readonly option: keyof SampleOptions;
  readonly reason: string;
  constructor(kind: SampleErrorKind, option: keyof SampleOptions, reason: string) {
    super(`${option}: ${reason}`);
    this.name = 'SampleError';
    this.kind = kind;
    this.option = option;
    this.reason = reason;
  }
}
