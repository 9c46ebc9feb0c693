/**
 * How many handles a clip needs (paper §3.2 spaces N ≥ 4 of them evenly; it does not say how
 * many). Path-relative placement (design §2.1) carries each frame's offset from the spline
 * through the edit, which behaves only while the walk stays near the spline: a walk in a
 * circle is a leg length away from a 4-point spline. This picks the smallest N that keeps the
 * cycle-averaged root within a tolerance of the spline.
 */
import { analyzeMotion } from '../analysis/analyze';
import type { Analysis } from '../analysis/types';
import type { AnalysisParams } from '../gait/types';
import type { Motion } from '../motion/types';
import { editBase } from './base';

export interface FitControlsOptions {
  /** Largest offset allowed, in leg lengths (default 0.2). */
  readonly tolerance?: number;
  /** Most handles tried (default 16, the editor's panel limit). */
  readonly maxControls?: number;
}

export interface FitControls {
  readonly controls: number;
  /** The chosen spline's largest distance from the cycle-averaged root, cm. */
  readonly maxOffsetCm: number;
  /** Whether that distance is within the tolerance (else the best N up to maxControls). */
  readonly withinTolerance: boolean;
  /** The analysis with `controls` handles (reuse it: it is what the edit needs). */
  readonly analysis: Analysis;
}

/**
 * The smallest N in [4, maxControls] (and ≤ the frame count) whose spline the walk follows
 * within `tolerance` leg lengths; otherwise the N with the smallest offset. `params.controls`
 * is ignored. A clip without legs or travel gets 4.
 */
export function fitControls(
  motion: Motion,
  params: AnalysisParams,
  options: FitControlsOptions = {},
): FitControls {
  const tolerance = options.tolerance ?? 0.2;
  const maxControls = Math.max(4, Math.min(options.maxControls ?? 16, motion.frameCount));
  const measure = (N: number): FitControls => {
    const analysis = analyzeMotion(motion, { ...params, controls: N });
    const offset = editBase(analysis).maxSlowOffset;
    return {
      controls: analysis.params.controls,
      maxOffsetCm: offset * analysis.cmPerUnit,
      withinTolerance: !(analysis.legLength > 0) || offset <= tolerance * analysis.legLength,
      analysis,
    };
  };
  let best = measure(4);
  for (let N = 5; N <= maxControls && !best.withinTolerance; N++) {
    const fit = measure(N);
    if (fit.withinTolerance || fit.maxOffsetCm < best.maxOffsetCm) best = fit;
  }
  return best;
}
