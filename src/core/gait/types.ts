/** Gait analysis results (paper §3.2, eq. 7; design §2.7). Frames are 0-based, ranges half-open. */

export type Side = 'left' | 'right';

/** Half-open frame range [start, end). */
export type Interval = [start: number, end: number];

export interface FootJoints {
  /** Ankle (heel) joint index. */
  readonly ankle: number;
  /** Toe joint index, or -1 when the ankle has none (then toeEnd is used). */
  readonly toe: number;
  /** End Site index under the toe (or under the ankle when there is no toe), -1 if none. */
  readonly toeEnd: number;
  /** Hip (first non-zero-length leg joint) and knee: the two-bone IK chain hip–knee–ankle. */
  readonly hip: number;
  readonly knee: number;
}

export interface Feet {
  readonly left: FootJoints;
  readonly right: FootJoints;
}

export interface GaitEvent {
  readonly frame: number;
  readonly side: Side;
  /** liftOff: first frame off the ground; touchDown: first frame on the ground. */
  readonly kind: 'liftOff' | 'touchDown';
}

/** One foot's contacts. heel/toe are the separate sub-contacts; `intervals` is their union. */
export interface FootContacts {
  readonly intervals: readonly Interval[];
  readonly heel: readonly Interval[];
  readonly toe: readonly Interval[];
}

export interface Contacts {
  readonly left: FootContacts;
  readonly right: FootContacts;
  /** Ground height (clip units, y) estimated from the clip. */
  readonly groundY: number;
  /**
   * Horizontal velocity of the floor, clip units per second, (x, z): [0, 0] on a normal clip,
   * the belt speed on a treadmill / in-place clip (feet slide back while planted). Optional
   * so hand-built Contacts stay valid.
   */
  readonly floorVelocity?: readonly [number, number];
}

/** Half of a motion cycle: one foot lifts (start) ... lands (landing) (paper §3.2). */
export interface HalfCycle {
  readonly side: Side;
  /** Frame where this foot lifts off. */
  readonly start: number;
  /** Frame where this foot touches down again. */
  readonly landing: number;
  /** Heading change in degrees between the lift frame and the landing frame. */
  readonly turnDeg: number;
  /**
   * Half-cycle step length (paper §3.2, "λ/2"): (x, z) distance of the motion root between
   * `start` and `landing`, clip units. Optional so hand-built HalfCycles stay valid.
   */
  readonly lambda?: number;
}

/**
 * A motion cycle (paper §3.2): starts where the left foot begins to lift, passes the left
 * landing and the right lift-off, ends where the right foot lands. [start, end) in frames.
 */
export interface Cycle {
  readonly start: number;
  readonly end: number;
  /** λ: (x, z) distance of the motion root between start and end, clip units. */
  readonly lambda: number;
  /** General: the heading changes ≤ turnLimit at each landing; otherwise special. */
  readonly general: boolean;
  /** Largest heading change of its two half-cycles, degrees (signed: + = left turn). */
  readonly turnDeg: number;
  readonly halves: readonly [HalfCycle, HalfCycle];
}

export interface AnalysisParams {
  /** Editing control points, N ≥ 4 (paper §3.2). */
  readonly controls: number;
  /** Cardinal tension t (paper: 0). */
  readonly tension: number;
  /** Contact height threshold as a fraction of leg length (eq. 7's H = this × leg length). */
  readonly contactHeight: number;
  /** Contact horizontal speed threshold in leg lengths per second. */
  readonly contactSpeed: number;
  /** Fixed λ in clip units, or null to measure it. */
  readonly lambda: number | null;
  /** Turn limit between general and special cycles, degrees (paper: 60). */
  readonly turnLimitDeg: number;
  /** m of the ±m slope-sign test (paper §3.4, 5 ≤ m ≤ 10). */
  readonly slopeWindow: number;
}

export const DEFAULT_ANALYSIS_PARAMS: AnalysisParams = {
  controls: 4,
  tension: 0,
  contactHeight: 0.06,
  contactSpeed: 0.6,
  lambda: null,
  turnLimitDeg: 60,
  slopeWindow: 5,
};
