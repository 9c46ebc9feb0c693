/** The editable ground path (paper §3.1–3.3). (x, z) pairs are packed as [x0, z0, x1, z1, ...]. */

export interface PathModel {
  /** Motion root (x, z) at every frame: F×2, i = f*2 — the fine path (paper Fig. 7). */
  readonly points: Float64Array;
  /**
   * Heading of every frame, radians: yaw about +Y of the travel direction, so the direction is
   * (sin h, cos h) in (x, z) — the slope of the fine path (paper §3.1 step 1).
   */
  readonly heading: Float64Array;
  /** Cumulative arc length of the fine path at every frame, clip units (F values, [0] = 0). */
  readonly arcLength: Float64Array;
  /** Editing control points: frame of each (0-based; first = 0, last = F-1) (paper §3.2). */
  readonly controlFrames: readonly number[];
  /** N×2 positions of the control points (the fine path at those frames). */
  readonly controlPoints: Float64Array;
  /** Length of the editing spline between control i and i+1 (N-1 values), clip units. */
  readonly segmentLengths: readonly number[];
  /** Frames where the slope dz/dx of the fine path is 0 (paper §3.4 step 1). */
  readonly slopeZeroFrames: readonly number[];
  /**
   * The paper's slope k = dz/dx at every frame, from `heading` (F values; ±Infinity when the
   * path runs exactly along z). Data for the ±m slope-sign test of §3.4 step 2. Optional so
   * hand-built PathModels stay valid; `slopeFromHeading` in path.ts computes it from heading.
   */
  readonly slope?: Float64Array;
}
