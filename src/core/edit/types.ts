/** The result of applying an edit document (design §6 `edit` report). */

import type { Motion } from '../motion/types';
import type { Method } from '../doc/types';
import type { MotionMetrics } from '../metrics/types';

export interface SegmentReport {
  readonly from: number;
  readonly to: number;
  readonly lengthBefore: number;
  readonly lengthAfter: number;
  readonly cyclesDeleted: number;
  readonly cyclesInserted: number;
  /**
   * Residual stride ratio: the segment's root travel after / before per SOURCE frame shown
   * (i.e. per step of the gait; the footpath time warp keeps the travel per output frame).
   * Ideal 1.
   */
  readonly speedRatio: number;
  /** Output frames / kept source frames of the segment (footpath time warp; 1 = none). */
  readonly timeScale?: number;
  /** Which detector fired for this segment (paper §3.4): 'length', 'slope', both or none. */
  readonly detected: readonly ('length' | 'slope')[];
}

export interface ControlReport {
  readonly index: number;
  readonly frame: number;
  readonly before: [number, number];
  readonly after: [number, number];
}

/** A deleted or inserted run of source frames [start, end), and where it lands in the output. */
export interface SpliceReport {
  readonly kind: 'deleted' | 'inserted';
  /** Set when the run is the clip's head or tail trimmed away (no seam) rather than a cycle. */
  readonly trim?: 'head' | 'tail';
  readonly segment: number;
  readonly sourceStart: number;
  readonly sourceEnd: number;
  /** Output frame of the seam (a trim: the first or last output frame, beside the cut). */
  readonly outputFrame: number;
}

/**
 * `Out` is the output metrics' type: MotionMetrics for every full edit, null for a preview
 * (applyEdit with `outputMetrics: false`: the editor's drag frames between metric refreshes).
 */
export interface EditReport<Out extends MotionMetrics | null = MotionMetrics> {
  readonly method: Method;
  readonly framesIn: number;
  readonly framesOut: number;
  /** For each output frame, the source frame whose pose it uses. */
  readonly frameMap: readonly number[];
  readonly controls: readonly ControlReport[];
  readonly segments: readonly SegmentReport[];
  readonly splices: readonly SpliceReport[];
  readonly metrics: { readonly input: MotionMetrics; readonly output: Out };
  readonly warnings: readonly string[];
  readonly ms: number;
}

export interface EditResult<Out extends MotionMetrics | null = MotionMetrics> {
  readonly motion: Motion;
  readonly report: EditReport<Out>;
  /** Output root (x, z) per output frame, F'×2, and the edited spline sampled densely, M×2. */
  readonly rootPath: Float64Array;
  readonly editedCurve: Float64Array;
}

/** A full result or a preview's (output metrics skipped). */
export type AnyEditResult = EditResult<MotionMetrics | null>;
