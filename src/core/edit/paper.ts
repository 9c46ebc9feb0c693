/**
 * The paper's method, equation by equation (Wang, Sun, Xuan 2014, §3.3–§3.6), so the paper and
 * the code can be read side by side. Frames are 0-based here; the paper counts from 1.
 */
import type { EditBase } from './base';
import type { EditCurve } from './curve';
import { slopeSignTest } from '../path/path';

/** §3.3: the increment of the spline parameter u per frame, step = (N − 1)/n. */
export function paperStep(frameCount: number, controlCount: number): number {
  return frameCount > 0 ? (controlCount - 1) / frameCount : 0;
}

/** §3.3: u of frame f (u advances by `step` per frame from 0), clamped to the spline's end. */
export function paperParameter(frame: number, step: number, controlCount: number): number {
  return Math.min(frame * step, Math.max(0, controlCount - 1));
}

/**
 * Eq. (2): the number of general motion cycles to delete in a segment,
 * N′ = ⌈|AB − AB′| / λ⌉.
 */
export function cyclesToDelete(AB: number, ABnew: number, lambda: number): number {
  if (!(lambda > 0)) return 0;
  return Math.ceil(Math.abs(AB - ABnew) / lambda);
}

/** §3.4 step 4: the edited segment is shorter, AB − AB′ > 0 (footstep disharmony). */
export function lengthShrank(AB: number, ABnew: number): boolean {
  return AB - ABnew > 0;
}

// Guards the floors of eq. (5)/(6) against products like 4.999999999 for an exact 5.
const FLOOR_EPS = 1e-9;

/**
 * Eq. (5): j_i = ⌊ i · (T_C′E + ½T_EF) / (n_C′E · Δt) ⌋, i = 1 … n_C′E — the new-path frame
 * (counted from C′) whose root position and heading the i-th frame after C′ takes.
 */
export function retimeBefore(
  i: number,
  T_CE: number,
  T_EF: number,
  n_CE: number,
  dt: number,
): number {
  if (n_CE <= 0) return 0;
  return Math.floor((i * (T_CE + 0.5 * T_EF)) / (n_CE * dt) + FLOOR_EPS);
}

/**
 * Eq. (6): l_k = ⌊ (k + 1) · (T_FD′ + ½T_EF) / (n_FD′ · Δt) ⌋ + j_{n_C′E}, k = 0 … n_FD′ — the
 * new-path frame (counted from C′) for the k-th frame after F. With n_FD′ = 0 the quotient is
 * undefined; the frame F then takes the middle of the deleted stretch, j_last + ⌈½n_EF⌉.
 */
export function retimeAfter(
  k: number,
  T_FD: number,
  T_EF: number,
  n_FD: number,
  dt: number,
  jLast: number,
): number {
  if (n_FD <= 0) return jLast + Math.ceil((0.5 * T_EF) / dt - FLOOR_EPS);
  return Math.floor(((k + 1) * (T_FD + 0.5 * T_EF)) / (n_FD * dt) + FLOOR_EPS) + jLast;
}

/** Slope dz/dx of a spline at global parameter u (paper §3.1: the slope is the heading). */
export function splineSlope(curve: EditCurve, u: number): number {
  curve.spline.derivative(_d, u);
  return _d[1] / _d[0];
}
const _d = new Float64Array(2);

/**
 * §3.4 steps 1–5, the slope-sign test: for every frame p_i where the original path's slope is
 * 0, the slopes at p_i ± m on the original and the edited spline (at the frames' u of §3.3);
 * when the edited ones have opposite signs and both changed, the segment holding p_i fires if
 * it also got shorter (AB − AB′ > 0). Returns one flag per segment.
 */
export function slopeDetector(
  base: EditBase,
  edited: EditCurve,
  m: number,
  lengthsBefore: ArrayLike<number>,
  lengthsAfter: ArrayLike<number>,
): boolean[] {
  const S = base.segStart.length;
  const fired = new Array<boolean>(S).fill(false);
  const F = base.frames;
  const N = base.curve.count;
  const step = paperStep(F, N);
  const clamp = (f: number): number => Math.min(F - 1, Math.max(0, f));
  const original = (f: number): number =>
    splineSlope(base.curve, paperParameter(clamp(f), step, N));
  const after = (f: number): number => splineSlope(edited, paperParameter(clamp(f), step, N));
  for (const p of base.analysis.path.slopeZeroFrames) {
    if (p < 0 || p >= F) continue;
    const test = slopeSignTest(original, after, p, m);
    if (!test.fires) continue;
    const k = base.segOf[p];
    if (lengthShrank(lengthsBefore[k], lengthsAfter[k])) fired[k] = true;
  }
  return fired;
}

/** What the paper method does to one detected segment. */
export interface PaperDeletion {
  readonly segment: number;
  /** Deleted source frames [E, F); E = F when nothing could be deleted. */
  readonly E: number;
  readonly F: number;
  readonly cycles: number;
  readonly wanted: number;
}

/**
 * §3.5 steps (5)–(6): the first N′ general cycles of the segment, counted from its start
 * control point, give E (start of the first) and F (end of the last); fewer when the
 * segment holds fewer (the count actually deleted is returned).
 */
export function paperDeletion(base: EditBase, k: number, wanted: number): PaperDeletion {
  const a = base.segStart[k];
  const b = base.segEnd[k];
  let E = -1;
  let Fe = -1;
  let count = 0;
  for (const c of base.analysis.cycles) {
    if (count >= wanted) break;
    if (!c.general || c.start <= a || c.end >= b) continue;
    if (Fe >= 0 && c.start < Fe) continue;
    if (E < 0) E = c.start;
    Fe = c.end;
    count++;
  }
  if (E < 0) return { segment: k, E: a, F: a, cycles: 0, wanted };
  return { segment: k, E, F: Fe, cycles: count, wanted };
}

/**
 * §3.5 steps (1)–(4) over the whole clip: which source frame each output frame shows and
 * which frame of the new path (§3.3) lends it its root position and heading.
 * C = the control point before A (A itself for the first segment), D = the one after B.
 * Frames C+1 … E−1 take new-path frames C + j_i (eq. 5), frames F … D take C + l_k (eq. 6),
 * clamped to [C, D]; [E, F) is deleted.
 */
export function paperFrames(
  base: EditBase,
  deletions: readonly PaperDeletion[],
): { pose: Int32Array; root: Int32Array } {
  const F = base.frames;
  const dt = base.analysis.motion.frameTime;
  const cf = base.controlFrames;
  const N = cf.length;
  const root = new Int32Array(F);
  const deleted = new Uint8Array(F);
  for (let f = 0; f < F; f++) root[f] = f;
  for (const d of deletions) {
    if (d.F <= d.E) continue;
    const k = d.segment;
    const C = cf[Math.max(0, k - 1)];
    const D = cf[Math.min(N - 1, k + 2)];
    const nCE = Math.max(0, d.E - 1 - C);
    const nEF = d.F - d.E;
    const nFD = Math.max(0, D - d.F);
    const T_CE = nCE * dt,
      T_EF = nEF * dt,
      T_FD = nFD * dt;
    for (let f = d.E; f < d.F; f++) deleted[f] = 1;
    let jLast = 0;
    for (let i = 1; i <= nCE; i++) {
      jLast = retimeBefore(i, T_CE, T_EF, nCE, dt);
      root[C + i] = Math.min(D, C + jLast);
    }
    for (let kk = 0; kk <= nFD; kk++) {
      const l = retimeAfter(kk, T_FD, T_EF, nFD, dt, jLast);
      root[d.F + kk] = Math.min(D, C + l);
    }
  }
  let count = 0;
  for (let f = 0; f < F; f++) if (!deleted[f]) count++;
  const pose = new Int32Array(count);
  const rootOut = new Int32Array(count);
  for (let f = 0, o = 0; f < F; f++) {
    if (deleted[f]) continue;
    pose[o] = f;
    rootOut[o] = root[f];
    o++;
  }
  return { pose, root: rootOut };
}
