/** Metrics of design §5: the same definitions in the app, the CLI report and the tests. */

export interface FootSkate {
  /** Number of consecutive contact-frame pairs measured. */
  readonly frames: number;
  /** Horizontal slide of the planted point per contact frame, centimetres. */
  readonly meanCm: number;
  readonly p95Cm: number;
  /** Total slide per metre of root travel, centimetres per metre. */
  readonly cmPerMetre: number;
}

export interface MotionMetrics {
  readonly frames: number;
  readonly travelCm: number;
  readonly skate: {
    readonly left: FootSkate;
    readonly right: FootSkate;
    readonly meanCm: number;
    readonly p95Cm: number;
    readonly cmPerMetre: number;
  };
  /** Per output cycle root travel / source λ: min and max (null when no cycle). */
  readonly speedRatio: { readonly min: number; readonly max: number } | null;
  /** Mean and max distance of the cycle-averaged root path from the target curve, cm. */
  readonly pathFidelity: { readonly meanCm: number; readonly maxCm: number } | null;
  /** Largest per-frame joint rotation change, degrees. */
  readonly poseMaxDeltaDeg: number;
  /** Frames where IK could not reach its target, and the largest miss in cm. */
  readonly reach: { readonly frames: number; readonly maxMissCm: number };
  /** Largest relative change of any bone length against the input skeleton. */
  readonly boneLengthMaxError: number;
}
