import type { Motion, Pose } from '../motion/types';
import type { AnalysisParams, Contacts, Cycle, Feet, GaitEvent } from '../gait/types';
import type { PathModel } from '../path/types';

/**
 * Everything derived from a clip before any edit: computed once per clip and parameter set,
 * then shared by every recompute of an edit (design §4: data flows one way).
 */
export interface Analysis {
  readonly motion: Motion;
  readonly params: AnalysisParams;
  /** Local rotations/translations converted once from the Euler channels. */
  readonly pose: Pose;
  /** Topmost joint whose position travels (design §2.8). */
  readonly motionRoot: number;
  readonly feet: Feet | null;
  /** Leg length in clip units (hip to ankle plus ankle to ground), and the unit estimate. */
  readonly legLength: number;
  readonly cmPerUnit: number;
  /**
   * World positions of the feet at every frame, F×4×3, i = (f*4 + k)*3 with k = 0 left ankle,
   * 1 left toe (or toe End Site), 2 right ankle, 3 right toe. Empty when feet is null.
   */
  readonly footPositions: Float64Array;
  readonly contacts: Contacts | null;
  readonly events: readonly import('../gait/types').GaitEvent[];
  readonly cycles: readonly Cycle[];
  /** Mean λ of general cycles (or the fixed λ), clip units; null when there is none. */
  readonly lambda: number | null;
  readonly path: PathModel;
  readonly warnings: readonly string[];
  /**
   * First frame that is motion: 1 when frame 0 is a synthetic T-pose (cgspeed's CMU
   * conversions), else 0. Contacts never start before it. Optional for hand-built Analyses.
   */
  readonly firstFrame?: number;
  /**
   * True for in-place motion (the root stays within half a leg of its start, or its cycles
   * travel less than MIN_LAMBDA legs): there is no path to edit, and applyEdit refuses moves
   * that reshape it (edit/travel.ts can give the motion travel). Optional for hand-built
   * Analyses (absent: the clip travels).
   */
  readonly inPlace?: boolean;
}

export type { GaitEvent };
