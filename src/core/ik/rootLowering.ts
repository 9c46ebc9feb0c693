/**
 * Root lowering so both legs can reach their ankle targets (design §2.6, after Kovar, Schreiner
 * & Gleicher 2002, "Footskate cleanup for motion capture editing": lower the root just enough
 * where a leg cannot reach, then smooth the offset over time so it does not pop).
 */

export interface RootLoweringOptions {
  /** F×2, i = f*2 + s: non-zero = that leg's target applies at frame f. Default: all apply. */
  readonly active?: ArrayLike<number>;
  /** Half-width w of the smoothing window, frames (default 8; ≈ 0.1 s / frameTime is good). */
  readonly smoothFrames?: number;
  /** Cap on the lowering, clip units. Default 0.15 × the larger reach. */
  readonly maxDrop?: number;
}

export const DEFAULT_SMOOTH_FRAMES = 8;
export const DEFAULT_MAX_DROP_FRACTION = 0.15;

// Grow-only scratch for the filters.
let _a = new Float64Array(0);
let _b = new Float64Array(0);

/**
 * Smallest drop δ ≥ 0 such that |target − (hip − δ·ŷ)| ≤ reach (one leg, one frame).
 * When the horizontal distance alone exceeds the reach, the best is bringing the hip to the
 * target's height; lowering never helps a target above the hip's reach, so δ is then 0.
 */
export function requiredDrop(
  hipX: number,
  hipY: number,
  hipZ: number,
  targetX: number,
  targetY: number,
  targetZ: number,
  reach: number,
): number {
  const dx = targetX - hipX,
    dz = targetZ - hipZ;
  const h2 = dx * dx + dz * dz;
  const above = hipY - targetY; // how far the hip is above the target
  const r2 = reach * reach;
  if (h2 >= r2) return above > 0 ? above : 0;
  const vertical = Math.sqrt(r2 - h2);
  const drop = above - vertical;
  return drop > 0 ? drop : 0;
}

/**
 * Per-frame root lowering for reach (Kovar 2002 style). For each frame, the drop needed by the
 * worse leg (requiredDrop, capped at maxDrop), then smoothed as box_w(box_w(dilate_2w(δ))): the
 * max filter of half-width 2w makes every window average ≥ the need at its centre, so the
 * result still lets both legs reach at every frame, and the two moving averages give C¹-like
 * ramps instead of a pop. Window ends are clamped (edge frames repeat).
 *
 * hipPositions, ankleTargets: F×2×3, i = (f*2 + s)*3, s = 0 left, 1 right (world; hips BEFORE
 * lowering). reach: [left, right]. out: F, clip units, ≥ 0 (subtract from the root's y).
 */
export function rootLoweringForReach(
  out: Float64Array,
  hipPositions: ArrayLike<number>,
  ankleTargets: ArrayLike<number>,
  reach: ArrayLike<number>,
  options?: RootLoweringOptions,
): Float64Array {
  const F = out.length;
  const active = options?.active;
  const w = Math.max(0, Math.round(options?.smoothFrames ?? DEFAULT_SMOOTH_FRAMES));
  const maxDrop = options?.maxDrop ?? DEFAULT_MAX_DROP_FRACTION * Math.max(reach[0], reach[1]);
  if (_a.length < F) {
    _a = new Float64Array(F);
    _b = new Float64Array(F);
  }
  let any = false;
  _leftShort = false;
  for (let f = 0; f < F; f++) {
    let need = 0;
    for (let s = 0; s < 2; s++) {
      if (active && !active[f * 2 + s]) continue;
      const i = (f * 2 + s) * 3;
      const dx = ankleTargets[i] - hipPositions[i],
        dz = ankleTargets[i + 2] - hipPositions[i + 2];
      if (dx * dx + dz * dz >= reach[s] * reach[s]) _leftShort = true; // lowering cannot help
      const d = requiredDrop(
        hipPositions[i],
        hipPositions[i + 1],
        hipPositions[i + 2],
        ankleTargets[i],
        ankleTargets[i + 1],
        ankleTargets[i + 2],
        reach[s],
      );
      if (d > need) need = d;
    }
    if (need > maxDrop) {
      need = maxDrop;
      _leftShort = true;
    }
    if (!(need >= 0)) need = 0; // non-finite input never leaks out as NaN
    _a[f] = need;
    if (need > 0) any = true;
  }
  if (!any || w === 0) {
    for (let f = 0; f < F; f++) out[f] = _a[f];
    return out;
  }
  dilate(_b, _a, F, 2 * w);
  boxAverage(_a, _b, F, w);
  boxAverage(out, _a, F, w);
  return out;
}

let _leftShort = false;

/**
 * Whether the last rootLoweringForReach call left some active target out of reach: its drop
 * hit maxDrop, or the target lay farther than the reach horizontally. Only then can
 * rootShiftForReach find a frame to move.
 */
export function loweringLeftShort(): boolean {
  return _leftShort;
}

let _deque = new Int32Array(0); // indices of a decreasing run of src values (sliding max)
let _nonZero = new Int32Array(0); // F + 1: count of non-zero src values before each index
let _arg = new Int32Array(0); // F: index of the window's largest value

/**
 * out[f] = max(0, max of src over [f−r, f+r] ∩ [0, F)). Exact (a max does not round).
 */
function dilate(out: Float64Array, src: Float64Array, F: number, r: number): void {
  if (_arg.length < F) _arg = new Int32Array(F);
  argDilate(_arg, src, F, r);
  for (let f = 0; f < F; f++) {
    const m = src[_arg[f]];
    out[f] = m > 0 ? m : 0;
  }
}

/**
 * out[f] = mean of src over [f−r, f+r], indices clamped to [0, F−1] (edges repeat), by a
 * running sum (O(F) whatever r). A window without a non-zero value (counted by prefix sums)
 * is exactly 0, and the sum restarts from exactly 0 there, so zeros stay zeros and the
 * rounding of the running sum cannot build up across a stretch of them.
 */
function boxAverage(out: Float64Array, src: Float64Array, F: number, r: number): void {
  const n = 2 * r + 1;
  if (_nonZero.length < F + 1) _nonZero = new Int32Array(F + 1);
  const nz = _nonZero;
  nz[0] = 0;
  for (let f = 0; f < F; f++) nz[f + 1] = nz[f] + (src[f] !== 0 ? 1 : 0);
  const at = (g: number): number => src[g < 0 ? 0 : g >= F ? F - 1 : g];
  let sum = 0;
  for (let g = -r; g <= r; g++) sum += at(g);
  for (let f = 0; f < F; f++) {
    if (f > 0) sum += at(f + r) - at(f - r - 1);
    const lo = f - r < 0 ? 0 : f - r;
    const hi = f + r >= F ? F - 1 : f + r;
    if (nz[hi + 1] === nz[lo]) {
      out[f] = 0;
      sum = 0;
      continue;
    }
    out[f] = sum / n;
  }
}

/**
 * Misses below this × the reach are what the IK counts as reached (twoBone's
 * REACH_TOLERANCE): not a reason to move the root. (1e-6 until 2026-12-21: a lowering at its
 * cap that left a miss of 1e-7–4e-6 × the reach then moved nothing, and the IK missed.)
 */
const SHIFT_TOLERANCE = 1e-9;
let _shift = new Float64Array(0); // F×2 raw shifts
let _shiftB = new Float64Array(0); // F×2: the longest shift in each frame's window
let _len = new Float64Array(0); // F: length of each raw shift
let _ranges = new Int32Array(0); // [start, end) pairs of frames a residual pass works on
let _next = new Int32Array(0); // the next pass's ranges
let _stamp = new Int32Array(0); // F: the pass that last evaluated each frame's residual

/**
 * Per-frame horizontal root shift (x, z) where the lowering alone leaves a leg out of reach
 * (Kovar, Schreiner & Gleicher 2002 move the root towards where the constraints can be met,
 * not only down): each active leg (both legs where the root is lowered: the IK solves both
 * there) whose target lies farther than its reach from the lowered hip moves the hip
 * horizontally towards the target until the distance is the reach (when the height
 * difference alone is within it; else as far as the height allows); the two legs' shifts
 * add. Smoothed like the lowering: the longest shift within ±2w, then two box averages of
 * half-width w per component; then what is still missed, the move applied, is added the same
 * way (SHIFT_PASSES). No frame moves more than SHIFT_MAX_REACH × the larger reach. Returns
 * false, out all zeros, when no frame needs a shift.
 *
 * out: F×2 (x, z). hipPositions, ankleTargets: F×2×3 as for rootLoweringForReach (hips
 * before lowering); drop: the lowering, F.
 */
export function rootShiftForReach(
  out: Float64Array,
  hipPositions: ArrayLike<number>,
  ankleTargets: ArrayLike<number>,
  reach: ArrayLike<number>,
  drop: ArrayLike<number>,
  options?: Pick<RootLoweringOptions, 'active' | 'smoothFrames'>,
): boolean {
  const F = drop.length;
  const active = options?.active;
  const w = Math.max(0, Math.round(options?.smoothFrames ?? DEFAULT_SMOOTH_FRAMES));
  if (_len.length < F) {
    _shift = new Float64Array(F * 2);
    _shiftB = new Float64Array(F * 2);
    _len = new Float64Array(F);
    _ranges = new Int32Array(F * 2 + 2);
    _next = new Int32Array(F * 2 + 2);
    _stamp = new Int32Array(F);
  }
  if (_a.length < F) {
    _a = new Float64Array(F);
    _b = new Float64Array(F);
  }
  if (_arg.length < F) _arg = new Int32Array(F);
  if (!rawShifts(hipPositions, ankleTargets, reach, drop, null, active, 0, F)) {
    out.fill(0, 0, F * 2);
    return false;
  }
  const cap = SHIFT_MAX_REACH * Math.max(reach[0], reach[1]);
  if (w === 0) {
    out.set(_shift.subarray(0, F * 2));
    capShift(out, 0, F, cap);
    return true;
  }
  smoothShift(out, 0, F, w, false);
  capShift(out, 0, F, cap);
  // The averages fall short where the move turns or peaks inside a window, and a move may
  // take the other leg (planted, so it is IK'd with the moved root) out of reach: what is
  // still missed with the move applied is smoothed and added, a few times. The window halves
  // every second pass: a residual whose direction turns within the window averages short
  // again, and a small residual can take a shorter ramp. A pass looks only at the frames the
  // one before changed, and smooths only around the frames still missed (a residual moves
  // frames up to 4 half-widths away): elsewhere nothing changed.
  let ranges = _ranges,
    next = _next;
  ranges[0] = 0;
  ranges[1] = F;
  let nRanges = 1;
  _stamp.fill(-1, 0, F);
  for (let pass = 0; pass < SHIFT_PASSES && nRanges > 0; pass++) {
    let any = false;
    for (let r = 0; r < nRanges; r++) {
      const a = ranges[r * 2],
        b = ranges[r * 2 + 1];
      if (rawShifts(hipPositions, ankleTargets, reach, drop, out, active, a, b)) any = true;
      _stamp.fill(pass, a, b);
    }
    if (!any) break;
    const wp = w >> (pass >> 1);
    const pad = 4 * wp;
    let n = 0;
    for (let r = 0; r < nRanges; r++) {
      for (let f = ranges[r * 2], b = ranges[r * 2 + 1]; f < b; f++) {
        if (_len[f] === 0) continue;
        const lo = f - pad > 0 ? f - pad : 0,
          hi = f + pad + 1 < F ? f + pad + 1 : F;
        if (n > 0 && lo <= next[n * 2 - 1]) next[n * 2 - 1] = hi;
        else {
          next[n * 2] = lo;
          next[n * 2 + 1] = hi;
          n++;
        }
      }
    }
    for (let r = 0; r < n; r++) {
      const a = next[r * 2],
        b = next[r * 2 + 1];
      // Frames this pass did not evaluate are within reach (nothing moved them since).
      for (let f = a; f < b; f++) {
        if (_stamp[f] === pass) continue;
        _len[f] = 0;
        _shift[f * 2] = 0;
        _shift[f * 2 + 1] = 0;
      }
      smoothShift(out, a, b, wp, true);
      capShift(out, a, b, cap);
    }
    const t = ranges;
    ranges = next;
    next = t;
    nRanges = n;
  }
  return true;
}

/**
 * The longest move rootShiftForReach makes, × the reach: past it the plant gives way (the IK
 * misses) rather than the body chasing a foot target the edit put far off. The bench's tiled
 * 100k-frame clip, whose root teleports back at each lap, had its root moved 6.4 reaches by
 * one pass and 29 by the residual passes, each chasing the other leg's target (path off the
 * curve by 17 cm mean, then 94); capped, 0.11 cm. A random edit of cmu_131_01 that the
 * passes bring within reach (6 handles, handle 2 moved 41 cm) needs 0.54 reach.
 */
const SHIFT_MAX_REACH = 0.75;

/** Scales each move of frames [a, b) (out F×2) down to at most `cap` long. */
function capShift(out: Float64Array, a: number, b: number, cap: number): void {
  for (let f = a; f < b; f++) {
    const x = out[f * 2],
      z = out[f * 2 + 1];
    const l2 = x * x + z * z;
    if (l2 > cap * cap) {
      const k = cap / Math.sqrt(l2);
      out[f * 2] = x * k;
      out[f * 2 + 1] = z * k;
    }
  }
}

/** Passes of rootShiftForReach over what its smoothed move still leaves out of reach. */
const SHIFT_PASSES = 10;

/**
 * The raw move (_shift, its length in _len) of each frame of [from, to) that brings each
 * leg's target within reach from the hip lowered by drop and moved by `moved` (null: not
 * moved). A leg counts where it is active, or at any frame the root moves (both legs are
 * IK'd there). False when no frame needs one.
 */
function rawShifts(
  hipPositions: ArrayLike<number>,
  ankleTargets: ArrayLike<number>,
  reach: ArrayLike<number>,
  drop: ArrayLike<number>,
  moved: Float64Array | null,
  active: ArrayLike<number> | undefined,
  from: number,
  to: number,
): boolean {
  let any = false;
  const margin = moved === null ? 0 : SHIFT_TOLERANCE;
  for (let f = from; f < to; f++) {
    const mx = moved !== null ? moved[f * 2] : 0,
      mz = moved !== null ? moved[f * 2 + 1] : 0;
    const rootMoves = drop[f] > 0 || mx !== 0 || mz !== 0;
    let sx = 0,
      sz = 0;
    for (let s = 0; s < 2; s++) {
      if (active && !active[f * 2 + s] && !rootMoves) continue;
      const i = (f * 2 + s) * 3;
      const dx = ankleTargets[i] - hipPositions[i] - mx,
        dz = ankleTargets[i + 2] - hipPositions[i + 2] - mz;
      const v = hipPositions[i + 1] - drop[f] - ankleTargets[i + 1];
      const h2 = dx * dx + dz * dz;
      const room = reach[s] * reach[s] - v * v; // the horizontal reach, squared
      if (!(h2 > room) || !(h2 > 0)) continue; // within reach (the usual case: no sqrt)
      const h = Math.sqrt(h2);
      const hMax = room > 0 ? Math.sqrt(room) : 0;
      // A miss the IK counts as reached is no reason to move; a residual pass aims that much
      // inside the reach, so its smoothing rounds to a reach.
      if (h - hMax <= SHIFT_TOLERANCE * reach[s]) continue;
      const by = h - hMax + margin * reach[s];
      sx += (by * dx) / h;
      sz += (by * dz) / h;
    }
    if (!Number.isFinite(sx) || !Number.isFinite(sz)) sx = sz = 0;
    _shift[f * 2] = sx;
    _shift[f * 2 + 1] = sz;
    _len[f] = Math.sqrt(sx * sx + sz * sz);
    if (_len[f] > 0) any = true;
  }
  return any;
}

/**
 * out (F×2) over frames [a, b) = (add ? out + : ) box_w(box_w(the longest raw move within
 * ±2w)), per component, the window cut at a and b: whole when the raw moves are zero for 4w
 * frames inside each cut that is not the clip's end.
 */
function smoothShift(out: Float64Array, a: number, b: number, w: number, add: boolean): void {
  const n = b - a;
  argDilate(_arg, _len.subarray(a, b), n, 2 * w);
  for (let k = 0; k < n; k++) {
    const g = a + _arg[k];
    _shiftB[(a + k) * 2] = _shift[g * 2];
    _shiftB[(a + k) * 2 + 1] = _shift[g * 2 + 1];
  }
  const A = _a.subarray(0, n),
    B = _b.subarray(0, n);
  for (let c = 0; c < 2; c++) {
    for (let k = 0; k < n; k++) A[k] = _shiftB[(a + k) * 2 + c];
    boxAverage(B, A, n, w);
    boxAverage(A, B, n, w);
    for (let k = 0; k < n; k++) {
      const i = (a + k) * 2 + c;
      out[i] = add ? out[i] + A[k] : A[k];
    }
  }
}

/**
 * out[f] = the index of the largest src over [f−r, f+r] ∩ [0, F): a sliding-window maximum
 * with a deque of candidate indices, O(F) whatever r.
 */
function argDilate(out: Int32Array, src: Float64Array, F: number, r: number): void {
  if (_deque.length < F) _deque = new Int32Array(F);
  const dq = _deque;
  let head = 0,
    tail = 0,
    next = 0;
  for (let f = 0; f < F; f++) {
    const hi = f + r >= F ? F - 1 : f + r;
    for (; next <= hi; next++) {
      while (tail > head && src[dq[tail - 1]] <= src[next]) tail--;
      dq[tail++] = next;
    }
    while (dq[head] < f - r) head++;
    out[f] = dq[head];
  }
}
