/** Metrics of design §5: the same definitions in the app, the CLI report and the tests. */

import type { Analysis } from '../analysis/types';
import type { Motion, Pose } from '../motion/types';

/** What computeMetrics measures (metrics/metrics.ts; definitions in metrics/CONTEXT.md). */
export interface MetricsInput {
  /** The clip measured: the input clip or an edit's output. */
  readonly motion: Motion;
  /** Its quaternion pose, if already at hand (else converted from motion, or analysis.pose). */
  readonly pose?: Pose;
  /** Analysis of the SOURCE clip: contacts, cycles, feet, units come from here. */
  readonly analysis: Analysis;
  /** Output frame → source frame whose pose it uses (F' values); identity for the input. */
  readonly frameMap?: ArrayLike<number>;
  /** M×2 polyline (x, z) the root should follow (the edited curve), i = m*2. */
  readonly targetCurve?: Float64Array;
  /** The measured motion's F'×4×3 foot positions (layout of Analysis.footPositions) if known. */
  readonly footPositions?: Float64Array;
  /** IK frames that missed their target and the largest miss, clip units (passed through). */
  readonly reach?: { readonly frames: number; readonly maxMiss: number };
  /**
   * J flags, 1 = the caller guarantees that joint's local translation is the same as in frame
   * 0 of analysis.pose at every measured frame (an edit keeps the bone offsets): the bone
   * length error measures those joints once instead of at every frame.
   */
  readonly fixedTranslations?: Uint8Array;
  /** Joints of `pose` assembled on demand (an edit's output): see LazyRotations. */
  readonly lazyRotations?: LazyRotations;
}

/**
 * A pose whose `lazy` joints' rotations at frame f are valid only after `ensure(f)` (an edit
 * assembles them where its output needs them); `bound[f]` is ≥ the largest rotation change
 * (radians) of any lazy joint from frame f − 1 to f (Infinity: unknown). The pose continuity
 * scans the lazy joints only at frames the bound cannot rule out — the same value and frame
 * as a scan of every joint.
 */
export interface LazyRotations {
  /** Ascending: the joints valid at every frame. */
  readonly eager: Int32Array;
  /** Ascending: the others. */
  readonly lazy: Int32Array;
  readonly bound: Float64Array;
  ensure(frame: number): void;
}

/** One source cycle found as a run in the output (speed ratio of design §5). */
export interface CycleSpeed {
  readonly sourceStart: number;
  readonly sourceEnd: number;
  /** Output frames of the run: source frame sourceStart at outputStart … sourceEnd at outputEnd. */
  readonly outputStart: number;
  readonly outputEnd: number;
  /** Output root (x, z) displacement over the run / the source cycle's λ. */
  readonly ratio: number;
}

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
  /** Clip units → cm factor used (analysis.cmPerUnit): divide any *Cm value by it for clip units. */
  readonly cmPerUnit?: number;
  /** Every output cycle behind speedRatio. */
  readonly cycleSpeeds?: readonly CycleSpeed[];
  /** Output frame f (≥ 1) where poseMaxDeltaDeg occurs: the change from f−1 to f; -1 if none. */
  readonly poseMaxDeltaFrame?: number;
}
