/**
 * Where the footpath method's output frames land on the carried path (issue 4, design §2):
 * the uniform landing (`landFrames`) and the stride equalisation that corrects it
 * (`equaliseStrides`: the direct layout `layStrides`, the reweighting passes). Used by
 * plan.mapGlobally; pure, with grow-only module scratch that never leaves applyEdit.
 */
import {
  MIN_LAMBDA_LEG_FRACTION,
  SPEED_RATIO_BAND,
  cycleRuns,
  type CycleRun,
} from '../metrics/metrics';
import { len2 } from '../math/vec';
import type { EditBase } from './base';
import type { Timeline } from './timeline';

/** Grow-only scratch of plan.mapGlobally (never leaves applyEdit). */
export interface MapScratch {
  /** F': kept source travel of each output frame. */
  kept: Float64Array;
  /** F': where it lands on the carried path, source frame f + u (u in [0, 1]). */
  landF: Int32Array;
  landU: Float64Array;
  /** F: the re-weighted cumulative measure of the carried path, its steps, their weights. */
  cum: Float64Array;
  inc: Float64Array;
  weight: Float64Array;
  /** F: the measure of the best landing so far. */
  bestCum: Float64Array;
}
let _map: MapScratch | null = null;

export function mapScratch(Fo: number, F: number): MapScratch {
  const m = _map;
  if (m !== null && m.kept.length >= Fo && m.cum.length >= F) return m;
  const o = Math.max(Fo, m?.kept.length ?? 0),
    f = Math.max(F, m?.cum.length ?? 0);
  _map = {
    kept: new Float64Array(o),
    landF: new Int32Array(o),
    landU: new Float64Array(o),
    cum: new Float64Array(f),
    inc: new Float64Array(f),
    weight: new Float64Array(f),
    bestCum: new Float64Array(f),
  };
  return _map;
}

/** An output frame that stands on its own source position, and its kept travel. */
export interface Anchor {
  readonly output: number;
  readonly kept: number;
}

/**
 * The untouched ends of the walk (plan.ts untouchedPrefix / untouchedSuffix: before the
 * first or after the last moved segment, no splice between them and the clip's end): output
 * frames 0 … head.output and tail.output … F′−1 land on their own source positions, and the
 * landings map the kept travel between them onto the path between them.
 */
export interface Anchors {
  readonly head: Anchor | null;
  readonly tail: Anchor | null;
}

export const NO_ANCHORS: Anchors = { head: null, tail: null };

/** Where output frame o's own source position fa + w lies on `measure`. */
export function ownArc(tl: Timeline, measure: Float64Array, o: number): number {
  const a = tl.fa[o],
    b = tl.fb[o];
  return measure[a] + tl.w[o] * (measure[b] - measure[a]);
}

/** Where an anchor frame stands on `measure`: its own source position. */
export function anchorArc(tl: Timeline, anchor: Anchor, measure: Float64Array): number {
  return ownArc(tl, measure, anchor.output);
}

/** The stretched span between the anchors: kept travel k0 … k1 onto t0 … t1 of `measure`. */
export interface Span {
  readonly k0: number;
  readonly t0: number;
  readonly k1: number;
  readonly t1: number;
}

export function spanOf(
  tl: Timeline,
  anchors: Anchors,
  measure: Float64Array,
  F: number,
  totalKept: number,
): Span {
  const { head, tail } = anchors;
  return {
    k0: head !== null ? head.kept : 0,
    t0: head !== null ? anchorArc(tl, head, measure) : 0,
    k1: tail !== null ? tail.kept : totalKept,
    t1: tail !== null ? anchorArc(tl, tail, measure) : measure[F - 1],
  };
}

/**
 * Lands every output frame's kept travel, stretched uniformly, on `cum`: the anchored ends on
 * their own source positions, the kept travel between them by (t1 − t0) / (k1 − k0).
 */
export function landFrames(
  sc: MapScratch,
  tl: Timeline,
  cum: Float64Array,
  F: number,
  totalKept: number,
  anchors: Anchors = NO_ANCHORS,
): void {
  const Fo = tl.count;
  const { k0, t0, k1, t1 } = spanOf(tl, anchors, cum, F, totalKept);
  const scale = k1 > k0 ? (t1 - t0) / (k1 - k0) : 0;
  const first = anchors.head !== null ? anchors.head.output + 1 : 0,
    end = anchors.tail !== null ? anchors.tail.output : Fo;
  for (let o = 0; o < first; o++) landOwn(sc, tl, o, F);
  for (let o = end; o < Fo; o++) landOwn(sc, tl, o, F);
  let f = first > 0 ? sc.landF[first - 1] : 0;
  for (let o = first; o < end; o++) {
    const t = t0 + (sc.kept[o] - k0) * scale;
    while (f > 0 && t < cum[f]) f--;
    while (f < F - 2 && t >= cum[f + 1]) f++;
    const span = cum[f + 1] - cum[f];
    sc.landF[o] = f;
    sc.landU[o] = span > 0 ? Math.min(1, Math.max(0, (t - cum[f]) / span)) : 0;
  }
}

/** Output frame o lands on its own source position fa + w (the last frame as F−2 + 1). */
function landOwn(sc: MapScratch, tl: Timeline, o: number, F: number): void {
  const a = tl.fa[o];
  const u = tl.fb[o] === a + 1 ? tl.w[o] : 0;
  if (a >= F - 1) {
    sc.landF[o] = F - 2;
    sc.landU[o] = 1;
  } else {
    sc.landF[o] = a;
    sc.landU[o] = u;
  }
}

/** Source frame f and fraction u where arc length t falls on `cum` (as landFrames finds it). */
function landAt(cum: Float64Array, F: number, t: number, out: Float64Array): void {
  let lo = 0,
    hi = F - 2; // the largest f in [0, F−2] with cum[f] ≤ t
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (cum[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  const span = cum[lo + 1] - cum[lo];
  out[0] = lo;
  out[1] = span > 0 ? Math.min(1, Math.max(0, (t - cum[lo]) / span)) : 0;
}

/**
 * Root (x, z) of output frame o as placeFootpath will put it when the frame lands at source
 * frame f + u of the carried path: the landing point plus the frame's own sway in place of
 * the landing frame's (left out: seam blends, the root-pop smoothing, the plants' move for
 * reach). Written to out[0], out[1].
 */
function landedRoot(
  base: EditBase,
  tl: Timeline,
  carried: Float64Array,
  carriedCS: Float64Array,
  o: number,
  f: number,
  u: number,
  out: Float64Array,
): void {
  const { rel, relSlow: slow } = base;
  const a = tl.fa[o],
    b = tl.fb[o],
    w = tl.w[o];
  const g = u < 0.5 ? f : f + 1;
  // Sway (offset minus its slow part) of the frame shown, minus that of the landing frame.
  const lat =
    rel[a * 3] +
    w * (rel[b * 3] - rel[a * 3]) -
    (slow[a * 2] + w * (slow[b * 2] - slow[a * 2])) -
    (rel[g * 3] - slow[g * 2]);
  const along =
    rel[a * 3 + 2] +
    w * (rel[b * 3 + 2] - rel[a * 3 + 2]) -
    (slow[a * 2 + 1] + w * (slow[b * 2 + 1] - slow[a * 2 + 1])) -
    (rel[g * 3 + 2] - slow[g * 2 + 1]);
  const c = carriedCS[g * 2],
    sn = carriedCS[g * 2 + 1];
  out[0] = carried[f * 2] + u * (carried[f * 2 + 2] - carried[f * 2]) + lat * c + along * sn;
  out[1] =
    carried[f * 2 + 1] + u * (carried[f * 2 + 3] - carried[f * 2 + 1]) - lat * sn + along * c;
}

const _land = new Float64Array(2);
const _rootA = new Float64Array(2);
const _rootB = new Float64Array(2);
/** Reweighting passes of `reweightStrides`. */
const STRIDE_PASSES = 4;
/** Bounds of a stretch of the carried path, relative to the uniform one (`layStrides`). */
const STRETCH_MIN = 0.5;
const STRETCH_MAX = 2;
/** Root-finding steps of `layStrides`: for the gap stretch, then bisections for a shared ratio. */
const STRIDE_SOLVE_STEPS = 8;
const STRIDE_BISECTIONS = 10;
/** Half-width of the stretch's turn at a knot, × the seam blend's half-width, in frames. */
const KNOT_TRANSITION = 3;
/**
 * |ln ρ| up to which the shared layout spreads the residual of whole cycles over the cycles
 * and the frames between them alike; beyond it the cycles stay at ρ = e^±band and the frames
 * between them take the rest. applyEdit tries the bands in order (pipeline.ts): 7 %, then,
 * where a cycle lands off the speed band as placed, 5 % (= LOCAL_STRIDE_BAND, as a kept
 * landing's), then the cycles' own λ. The wider band brings the first and last steps nearer
 * their source's (random edits: ends beyond ±10 % 93 → 58 of 717).
 */
export const SHARED_STRIDE_BANDS: readonly number[] = [Math.log(1.07), Math.log(1.05)];
/** The first band tried, the default of layStrides and equaliseStrides. */
export const SHARED_STRIDE_BAND = SHARED_STRIDE_BANDS[0];
/** Rounding of a cycle laid at the band's edge (its chord is found to ~1e-4 of the path). */
const STRIDE_BAND_SLACK = 1e-3;
/** A layout whose worst |ln ratio| is below this has every cycle on its λ. */
const STRIDE_EXACT = 1e-6;

/**
 * A landing's cost, to choose between landings: its worst cycle (|ln ratio|) while some cycle
 * lies beyond the shared `band` (1 + it, so such a landing loses to any within); within the
 * band, the worse of that and the gaps' weighted stretch (gapWeights × |ln stretch|), so the
 * landing that keeps every step of the walk nearest its own length is kept.
 */
function landingCost(cycles: number, gaps: number, band: number): number {
  if (!(cycles <= band + STRIDE_BAND_SLACK)) return 1 + cycles;
  return Math.max(cycles, gaps);
}

/** Least weight of a gap (a stand whose root hardly moves): its stretch may go 1/this as far. */
const GAP_WEIGHT_MIN = 0.05;

/**
 * How much each gap's stretch counts against a cycle's (gap i before run i, gap R after the
 * last run): its kept travel per output frame over the cycles', in [GAP_WEIGHT_MIN, 1] — 1
 * for a gap that walks as fast (a step into or out of the walk, a special cycle), little for a
 * stand, where a stretch hardly shows; 0 for an empty gap.
 */
export function gapWeights(ctx: StrideRuns): Float64Array {
  const { runs, ks, ke, tl } = ctx;
  const anchors = ctx.anchors ?? NO_ANCHORS;
  const { k0: kOrigin, k1: kEnd } = spanOf(
    tl,
    anchors,
    ctx.carriedArc,
    ctx.base.frames,
    ctx.totalKept,
  );
  const R = runs.length;
  let runKept = 0,
    runFrames = 0;
  for (let i = 0; i < R; i++) {
    runKept += ke[i] - ks[i];
    runFrames += runs[i].outputEnd - runs[i].outputStart;
  }
  const speed = runFrames > 0 ? runKept / runFrames : 0;
  const first = anchors.head !== null ? anchors.head.output : 0,
    last = anchors.tail !== null ? anchors.tail.output : tl.count - 1;
  const out = new Float64Array(R + 1);
  for (let i = 0; i <= R; i++) {
    const kept = (i < R ? ks[i] : kEnd) - (i > 0 ? ke[i - 1] : kOrigin);
    if (!(kept > 0)) continue;
    const frames = Math.max(
      1,
      (i < R ? runs[i].outputStart : last) - (i > 0 ? runs[i - 1].outputEnd : first),
    );
    out[i] = speed > 0 ? Math.min(1, Math.max(GAP_WEIGHT_MIN, kept / frames / speed)) : 1;
  }
  return out;
}

/** The weighted stretch of the gaps when all share one stretch g: max weight × |ln g|. */
function sharedGapCost(weights: Float64Array, g: number): number {
  let w = 0;
  for (let i = 0; i < weights.length; i++) w = Math.max(w, weights[i]);
  return w * Math.abs(Math.log(g));
}

/** What the two stride landings share: the output cycles and where they start and end. */
export interface StrideRuns {
  readonly base: EditBase;
  readonly tl: Timeline;
  readonly carried: Float64Array;
  readonly carriedArc: Float64Array;
  readonly carriedCS: Float64Array;
  readonly runs: readonly CycleRun[];
  /** Kept travel of each run's first and last output frame. */
  readonly ks: Float64Array;
  readonly ke: Float64Array;
  readonly totalKept: number;
  /** The untouched ends (the runs lie between them): the landings span the path between. */
  readonly anchors?: Anchors;
}

/**
 * Corrects the landing: a uniform stretch gives every cycle the same carried ARC, but its
 * speed ratio is the root's displacement over the cycle (its stride, design §5), and the
 * carried path bends and curls where the edit swings a large root offset round — there the
 * same arc is a shorter chord. Landings are tried, each measured on the root as placement
 * will put it (`landedRoot`): the direct layout (`layStrides`), shared and on the cycles' own
 * λ, and the reweighting passes (`reweightStrides`, which win where the carried path curls so
 * that no cycle-by-cycle layout reaches every λ); the one of least `landingCost` is kept, or
 * the uniform landing when none beats it. The plan (cycle count, splices, time warp) is unchanged. The
 * output cycles are the metric's (metrics.cycleRuns), in order. With `given` anchors, the
 * untouched ends keep their own places and the landings span the path between them.
 * Returns the carried arc the last frame leaves unreached (the layout may stop short rather
 * than let a stand glide) and the kept landing's worst |ln ratio| (0 with no cycle to
 * measure; ∞ for a layout that stops short of an untouched suffix). `sharedBand` is the
 * shared layout's band (0 leaves it out: pipeline's last fallback where it placed a cycle off
 * the speed band).
 */
export function equaliseStrides(
  base: EditBase,
  tl: Timeline,
  carried: Float64Array,
  carriedArc: Float64Array,
  carriedCS: Float64Array,
  sc: MapScratch,
  totalKept: number,
  given: Anchors = NO_ANCHORS,
  sharedBand = SHARED_STRIDE_BAND,
): StrideOutcome {
  const F = base.frames;
  const none = { unreached: 0, worst: 0, shared: false };
  if (_strides === 'uniform' || !(totalKept > 0) || !(carriedArc[F - 1] > 0) || F < 3) return none;
  const minLambda = MIN_LAMBDA_LEG_FRACTION * base.analysis.legLength;
  // Cycles may overlap (two of bandai2's running cycles share 5 frames); one that ends before
  // the one before it ends is left out. Those inside an untouched end keep their own
  // strides; one an end cuts through pulls the prefix back to the cycle's start, or the
  // suffix on past the cycle's end (overlapping cycles may do so more than once).
  let head = given.head,
    tail = given.tail;
  const all = cycleRuns(tl.nearest, base.analysis.cycles, minLambda);
  for (let i = all.length - 1; i >= 0 && head !== null; i--) {
    const r = all[i];
    if (r.outputStart < head.output && r.outputEnd > head.output)
      head = r.outputStart >= 1 ? { output: r.outputStart, kept: sc.kept[r.outputStart] } : null;
  }
  for (let i = 0; i < all.length && tail !== null; i++) {
    const r = all[i];
    if (r.outputStart < tail.output && r.outputEnd >= tail.output) {
      const o = r.outputEnd + 1;
      tail = o < tl.count - 1 ? { output: o, kept: sc.kept[o] } : null;
    }
  }
  if (head !== null && tail !== null && tail.output <= head.output + 1) tail = null;
  const anchors: Anchors = head === given.head && tail === given.tail ? given : { head, tail };
  if (anchors !== given) landFrames(sc, tl, carriedArc, F, totalKept, anchors);
  const runs: CycleRun[] = [];
  let lastEnd = head !== null ? head.kept : -Infinity;
  for (const r of all) {
    const k0 = sc.kept[r.outputStart],
      k1 = sc.kept[r.outputEnd];
    if (head !== null && r.outputEnd <= head.output) continue;
    if (tail !== null && r.outputStart >= tail.output) continue;
    if (!(k1 > k0) || !(k1 > lastEnd)) continue;
    const aim = _runAims?.get(r.outputStart);
    runs.push(aim !== undefined ? { ...r, lambda: r.lambda * aim } : r);
    lastEnd = k1;
  }
  const R = runs.length;
  if (R === 0) return none;
  const ks = new Float64Array(R),
    ke = new Float64Array(R);
  for (let i = 0; i < R; i++) {
    ks[i] = sc.kept[runs[i].outputStart];
    ke[i] = sc.kept[runs[i].outputEnd];
  }
  const ctx: StrideRuns = {
    base,
    tl,
    carried,
    carriedArc,
    carriedCS,
    runs,
    ks,
    ke,
    totalKept,
    anchors,
  };
  const ratio = new Float64Array(R),
    fromF = new Int32Array(R),
    toF = new Int32Array(R);
  const uniformWorst = landRuns(ctx, carriedArc, ratio, fromF, toF);
  const newKnots = (): Knots => ({
    k: new Float64Array(2 * R),
    t: new Float64Array(2 * R),
    n: 0,
    end: carriedArc[F - 1],
  });
  // The landing the plan is judged by (its choices of cycle count, trims and untouched ends
  // compare the worst cycle): of the uniform one, the direct layout on the cycles' own λ and
  // the reweighting passes, the one whose worst cycle is nearest 1.
  const ownKnots = newKnots();
  const laidOwn =
    _strides === 'best' || _strides === 'layout' ? layStrides(ctx, ownKnots, false) : Infinity;
  // The passes only where the layout left some cycle off its λ.
  const passes =
    laidOwn > STRIDE_EXACT && (_strides === 'best' || _strides === 'passes')
      ? reweightStrides(ctx, sc, uniformWorst, ratio, fromF, toF)
      : Infinity;
  const judged =
    laidOwn < Math.min(uniformWorst, passes)
      ? 'layout'
      : passes < uniformWorst
        ? 'passes'
        : 'uniform';
  const t1 = tail !== null ? anchorArc(tl, tail, carriedArc) : 0;
  // The frames before an untouched suffix cannot stop short of it: such a layout is no use.
  const stopsShort = (k: Knots): boolean => tail !== null && k.end < t1 - 1e-6 * t1;
  const judgedWorst = judged === 'layout' ? laidOwn : judged === 'passes' ? passes : uniformWorst;
  const worst = judged === 'layout' && stopsShort(ownKnots) ? Infinity : judgedWorst;
  // The landing applied: that one, or the shared layout where it costs less (landingCost,
  // which counts the gaps' weighted stretch too) — the same plan, its residual spread over
  // the walk instead of put into its first and last steps.
  const weights = gapWeights(ctx);
  const gapsOn = (measure: Float64Array): number => {
    const s = spanOf(tl, anchors, measure, F, totalKept);
    return sharedGapCost(weights, (s.t1 - s.t0) / (s.k1 - s.k0));
  };
  const judgedCost = landingCost(
    judgedWorst,
    judged === 'layout'
      ? (ownKnots.gapCost ?? 0)
      : gapsOn(judged === 'passes' ? sc.bestCum : carriedArc),
    sharedBand,
  );
  const sharedKnots = newKnots();
  const laidShared =
    sharedBand > 0 && (_strides === 'best' || _strides === 'shared')
      ? layStrides(ctx, sharedKnots, true, sharedBand)
      : Infinity;
  // Only with every cycle laid within the band: beyond it (a path the cycles cannot fill)
  // the judged landing stays.
  const shared =
    laidShared <= sharedBand + STRIDE_BAND_SLACK &&
    !stopsShort(sharedKnots) &&
    landingCost(laidShared, sharedKnots.gapCost ?? 0, sharedBand) < judgedCost;
  // The stretch turns over the pop smoothing's half-width around each knot, in kept travel.
  const transition = (KNOT_TRANSITION * base.blendHalf * totalKept) / tl.count;
  if (shared || judged === 'layout') {
    const knots = shared ? sharedKnots : ownKnots;
    landByKnots(ctx, sc, knots, transition);
    return { unreached: tail === null ? carriedArc[F - 1] - knots.end : 0, worst, shared };
  }
  if (judged === 'passes') landFrames(sc, tl, sc.bestCum, F, totalKept, anchors);
  return { unreached: 0, worst, shared: false };
}

/**
 * What equaliseStrides left: carried arc the last frame does not reach, worst |ln ratio| of
 * the landing judged, and whether the shared layout was applied.
 */
export interface StrideOutcome {
  readonly unreached: number;
  readonly worst: number;
  readonly shared: boolean;
}

/**
 * Lands the runs' end frames on `measure` (as landFrames would): each run's ratio and the
 * carried frames its ends land on; returns the worst |ln ratio|.
 */
function landRuns(
  ctx: StrideRuns,
  measure: Float64Array,
  ratio: Float64Array,
  fromF: Int32Array,
  toF: Int32Array,
): number {
  const { base, tl, carried, carriedCS, runs, ks, ke, totalKept } = ctx;
  const F = base.frames;
  const { k0, t0, k1, t1 } = spanOf(tl, ctx.anchors ?? NO_ANCHORS, measure, F, totalKept);
  const scale = (t1 - t0) / (k1 - k0);
  let worst = 0;
  for (let i = 0; i < runs.length; i++) {
    const r = runs[i];
    landAt(measure, F, t0 + (ks[i] - k0) * scale, _land);
    fromF[i] = _land[0];
    landedRoot(base, tl, carried, carriedCS, r.outputStart, _land[0], _land[1], _rootA);
    landAt(measure, F, t0 + (ke[i] - k0) * scale, _land);
    toF[i] = _land[0];
    landedRoot(base, tl, carried, carriedCS, r.outputEnd, _land[0], _land[1], _rootB);
    ratio[i] = len2(_rootB[0] - _rootA[0], _rootB[1] - _rootA[1]) / r.lambda;
    worst = Math.max(worst, Math.abs(Math.log(ratio[i])));
  }
  return worst;
}

/**
 * The reweighting passes: each weights every output cycle's stretch of the carried path by
 * its ratio (clamped to [½, 2]), so fewer frames land where a cycle strides too far and more
 * where it falls short — the frames between cycles (a turn on the spot, a stop) take up the
 * difference — and lands the cycles' ends again. Leaves the best measure in sc.bestCum and
 * returns its worst |ln ratio| (∞ when no pass beats `uniformWorst`). O(F + cycles log F) a
 * pass.
 */
function reweightStrides(
  ctx: StrideRuns,
  sc: MapScratch,
  uniformWorst: number,
  ratio: Float64Array,
  fromF: Int32Array,
  toF: Int32Array,
): number {
  const F = ctx.base.frames;
  const { carriedArc } = ctx;
  const { cum, inc, weight, bestCum } = sc;
  let best = uniformWorst,
    improved = false;
  for (let f = 1; f < F; f++) inc[f] = carriedArc[f] - carriedArc[f - 1];
  for (let pass = 0; pass < STRIDE_PASSES; pass++) {
    weight.fill(1, 0, F);
    for (let i = 0; i < ratio.length; i++) {
      const q = Math.min(2, Math.max(0.5, ratio[i]));
      const b = Math.min(F - 1, toF[i] + 1);
      for (let f = fromF[i] + 1; f <= b; f++) weight[f] *= q;
    }
    cum[0] = 0;
    for (let f = 1; f < F; f++) {
      inc[f] *= weight[f];
      cum[f] = cum[f - 1] + inc[f];
    }
    const worst = landRuns(ctx, cum, ratio, fromF, toF);
    if (worst < best) {
      best = worst;
      bestCum.set(cum.subarray(0, F));
      improved = true;
    }
  }
  return improved ? best : Infinity;
}

/**
 * The direct layout. In order, each output cycle gets, from where it starts on the carried
 * path, the stretch whose landed root covers ρ·λ — the crossing nearest its uniform stretch,
 * within [STRETCH_MIN, STRETCH_MAX] of it (else the frame nearest the target) — and each gap
 * (the frames before a cycle, after the last) a stretch of its own within the same bounds.
 * What whole cycles leave of the length change is taken up by one level c (a weighted
 * minimax): with `shared`, ρ = e^±c up to `band` and gap i's stretch e^±c/wᵢ
 * (gapWeights: a walking gap changes as the cycles do, a stand more), so no step of the walk
 * stands out; without it (the cycles on their own λ) ρ = 1 and every gap shares one stretch.
 * Where the bounds leave no such level, the cycles share the ρ nearest 1 that fits. Writes the
 * map's knots (each run's start and end) and their gapCost; returns the worst |ln ratio|.
 */
export function layStrides(
  ctx: StrideRuns,
  knots: Knots,
  shared = true,
  band = SHARED_STRIDE_BAND,
): number {
  const { base, tl, carried, carriedArc, carriedCS, runs, ks, ke, totalKept } = ctx;
  const F = base.frames;
  const R = runs.length;
  // The span laid: from the untouched prefix's end (or the path's start) to the untouched
  // suffix's start (or the path's end), in kept travel kOrigin … kEnd, carried arc … total.
  const {
    k0: kOrigin,
    t0: tOrigin,
    k1: kEnd,
    t1: total,
  } = spanOf(tl, ctx.anchors ?? NO_ANCHORS, carriedArc, F, totalKept);
  const uniform = (total - tOrigin) / (kEnd - kOrigin);
  const chord = new Float64Array(R);
  /** Chord from _rootA to output frame o landed at t (on carried frame f when t is its arc). */
  const chordTo = (o: number, t: number, f = -1): number => {
    if (f >= 0 && f < F - 1) landedRoot(base, tl, carried, carriedCS, o, f, 0, _rootB);
    else {
      landAt(carriedArc, F, t, _land);
      landedRoot(base, tl, carried, carriedCS, o, _land[0], _land[1], _rootB);
    }
    return len2(_rootB[0] - _rootA[0], _rootB[1] - _rootA[1]);
  };
  // Arc length the last lay's cycles without a crossing would need beyond what they took,
  // extrapolated from their nearest chord (negative when they overshoot).
  let deficit = 0,
    short = false; // a cycle of the last lay fell short of its target
  /**
   * Where on the carried path run i, starting at t0, has landed a chord of `target`, at or
   * after `floor` (the end of the run before it): the crossing nearest its uniform stretch,
   * searched outwards from there (both ways to the first crossing), within the stretch
   * bounds; without one, the frame whose chord is nearest the target.
   */
  const reach = (i: number, t0: number, target: number, floor: number): number => {
    const r = runs[i];
    const expected = (ke[i] - ks[i]) * uniform;
    const lo = Math.min(total, Math.max(floor, t0 + STRETCH_MIN * expected)),
      hi = Math.min(total, Math.max(floor, t0 + STRETCH_MAX * expected));
    landAt(carriedArc, F, t0, _land);
    landedRoot(base, tl, carried, carriedCS, r.outputStart, _land[0], _land[1], _rootA);
    const center = Math.min(hi, Math.max(lo, t0 + expected));
    const centerC = chordTo(r.outputEnd, center);
    landAt(carriedArc, F, center, _land);
    const centerF = _land[0];
    let crossing = -1,
      crossingCost = Infinity,
      nearestT = center,
      nearestC = centerC,
      nearestCost = Math.abs(Math.log(centerC / target));
    for (const dir of [1, -1]) {
      let prevT = center,
        prevC = centerC;
      for (
        let f = dir > 0 ? centerF + 1 : centerF;
        f >= 0 && f < F && (dir > 0 ? prevT < hi : prevT > lo);
        f += dir
      ) {
        const t = dir > 0 ? Math.min(carriedArc[f], hi) : Math.max(carriedArc[f], lo);
        if (!(dir > 0 ? t > prevT : t < prevT)) continue;
        const c = chordTo(r.outputEnd, t, t === carriedArc[f] ? f : -1);
        if ((prevC - target) * (c - target) <= 0 && c !== prevC) {
          const at = prevT + ((target - prevC) / (c - prevC)) * (t - prevT);
          const cost = Math.abs(Math.log((at - t0) / expected));
          if (cost < crossingCost) {
            crossingCost = cost;
            crossing = at;
          }
          break;
        }
        const miss = Math.abs(Math.log(c / target));
        if (miss < nearestCost) {
          nearestCost = miss;
          nearestT = t;
          nearestC = c;
        }
        prevT = t;
        prevC = c;
      }
    }
    if (crossing >= 0) {
      chord[i] = target;
      return crossing;
    }
    chord[i] = nearestC;
    if (chord[i] > 0) deficit += (nearestT - t0) * (target / chord[i] - 1);
    if (chord[i] < target) short = true;
    return nearestT;
  };
  const { k: K, t: T } = knots;
  const tolerance = 1e-4 * total;
  const gMin = STRETCH_MIN * uniform,
    gMax = STRETCH_MAX * uniform;
  const clampG = (x: number): number => Math.min(gMax, Math.max(gMin, x));
  // Each gap's stretch (gap i before run i, gap R after the last run) and weight.
  const weights = gapWeights(ctx);
  const stretch = new Float64Array(R + 1).fill(shared ? clampG(1) : uniform);
  /** Lays the cycles out with chords ρ·λ and the gaps at `stretch`; the carried arc length used. */
  const lay = (rho: number): number => {
    deficit = 0;
    short = false;
    let n = 0;
    for (let i = 0; i < R; i++) {
      // The start: after a gap at its stretch, or inside the run before it, on the map so far.
      let j = n - 1;
      while (j >= 0 && K[j] > ks[i]) j--;
      const k0 = j >= 0 ? K[j] : kOrigin,
        t0 = j >= 0 ? T[j] : tOrigin;
      const start =
        j === n - 1
          ? Math.min(total, t0 + stretch[i] * (ks[i] - k0))
          : t0 + ((ks[i] - k0) / (K[j + 1] - k0)) * (T[j + 1] - t0);
      K.copyWithin(j + 2, j + 1, n);
      T.copyWithin(j + 2, j + 1, n);
      K[j + 1] = ks[i];
      T[j + 1] = start;
      n++;
      K[n] = ke[i];
      T[n] = reach(i, start, rho * runs[i].lambda, T[n - 1]);
      n++;
    }
    knots.n = n;
    // The frames after the last cycle (a stand, a last step) stretch at most as far as a gap
    // may, and at most STRETCH_MAX times their own travel however far the path runs on (2×
    // the uniform stretch let cmu_131_01's closing stand glide 3.8× its travel, so the count
    // with an inserted cycle and strides of 0.73 was kept): beyond that they would glide, so
    // the map stops short of the path's end instead.
    knots.end = Math.min(total, T[n - 1] + Math.min(gMax, STRETCH_MAX) * (kEnd - K[n - 1]));
    return T[n - 1] + stretch[R] * (kEnd - K[n - 1]) + deficit;
  };
  /**
   * A root of fn from x (its excess hx) towards `bound`: a first step to `first`, steps on
   * along the secant towards the bound until the excess changes sign (where the cycles start
   * moves with the stretch, and not smoothly where a crossing appears or goes), then Illinois
   * regula falsi inside the bracket; at most STRIDE_SOLVE_STEPS of each. The lay left is the
   * last one tried.
   */
  const solve = (
    fn: (x: number) => number,
    x: number,
    hx: number,
    bound: number,
    first: number,
  ) => {
    const lo = Math.min(x, bound),
      hi = Math.max(x, bound);
    let a = x,
      ha = hx,
      b = Math.min(hi, Math.max(lo, first)),
      hb = fn(b);
    for (let it = 0; it < STRIDE_SOLVE_STEPS && ha * hb > 0 && b !== bound; it++) {
      const slope = (hb - ha) / (b - a);
      let next = slope > 0 ? b - hb / slope : bound;
      if ((next - b) * (bound - b) <= 0) next = bound; // keep heading for the bound
      next = Math.min(hi, Math.max(lo, next));
      a = b;
      ha = hb;
      b = next;
      hb = fn(b);
    }
    if (Math.abs(hb) <= tolerance || ha * hb > 0) return;
    let side = 0;
    for (let it = 0; it < STRIDE_SOLVE_STEPS; it++) {
      const xi = (a * hb - b * ha) / (hb - ha);
      const hxi = fn(xi);
      if (Math.abs(hxi) <= tolerance) return;
      if (hxi * hb > 0) {
        b = xi;
        hb = hxi;
        if (side === -1) ha *= 0.5;
        side = -1;
      } else {
        a = xi;
        ha = hxi;
        if (side === 1) hb *= 0.5;
        side = 1;
      }
    }
  };
  let rho = 1,
    h = lay(1) - total;
  if (shared && Math.abs(h) > tolerance) {
    // One level c of change for the whole walk (weighted minimax): the cycles' ratio is
    // e^±c (within the band: beyond it the cycles stay at its edge), gap i's
    // stretch e^±c/weight (within the bounds), so a gap that walks shares the cycles' change
    // (the residual of whole cycles spreads over the walk, not into its first and last
    // steps) and a stand takes up more of it first. Excess grows with c; the largest level
    // that matters puts every gap at its bound.
    const dir = h > 0 ? -1 : 1;
    const bound = Math.log(dir > 0 ? gMax : gMin);
    let top = band;
    for (let i = 0; i <= R; i++)
      if (weights[i] > 0) top = Math.max(top, weights[i] * Math.abs(bound));
    const level = (c: number): number => {
      for (let i = 0; i <= R; i++)
        stretch[i] = weights[i] > 0 ? clampG(Math.exp((dir * c) / weights[i])) : clampG(1);
      rho = Math.exp(dir * Math.min(c, band));
      return (h = lay(rho) - total);
    };
    solve(level, 0, h, top, Math.min(top, Math.abs(h) / total));
  }
  // On the cycles' own λ (ρ = 1): every gap shares one stretch g, from the uniform one, the
  // first step along the slope of the gaps alone.
  let runKept = 0; // kept travel inside some run (overlapping runs once)
  for (let i = 0; i < R; i++) runKept += ke[i] - Math.max(ks[i], i > 0 ? ke[i - 1] : kOrigin);
  const gapKept = kEnd - kOrigin - runKept;
  if (!shared && gapKept > 0 && Math.abs(h) > tolerance) {
    const g = uniform;
    const oneStretch = (x: number): number => {
      stretch.fill(x);
      return (h = lay(1) - total);
    };
    solve(oneStretch, g, h, h > 0 ? gMin : gMax, clampG(g - h / gapKept));
  }
  if (Math.abs(h) > tolerance) {
    // No stretch in bounds lets the cycles keep ρ: they share the ratio nearest 1 that fits
    // with every cycle reaching its chord (bisection: lay is not smooth in ρ where a crossing
    // appears or goes) — unless that puts them all below the speed band: then a cycle no chord
    // reaches (a hairpin of the carried path) takes its longest and the others the ratio
    // nearest 1 that fits. The sample with 6 handles, three pulled 3–5 m: 18 cycles at
    // 0.82–0.86 and the walk 255 cm short of the path's end; now one at 0.80, the others at
    // 1.02–1.03, the end reached.
    const shrink = h > 0;
    const bisect = (everyReached: boolean): number => {
      let lo = shrink ? STRETCH_MIN : rho,
        hi = shrink ? rho : STRETCH_MAX;
      for (let it = 0; it < STRIDE_BISECTIONS; it++) {
        const mid = 0.5 * (lo + hi);
        if (lay(mid) <= total && !(short && everyReached)) lo = mid;
        else hi = mid;
      }
      return shrink ? lo : hi;
    };
    let fitted = bisect(true);
    if (_unreachedCycles && shrink && fitted < 1 - SPEED_RATIO_BAND)
      fitted = Math.max(fitted, bisect(false));
    lay(fitted);
  }
  let gapCost = 0;
  for (let i = 0; i <= R; i++)
    gapCost = Math.max(gapCost, weights[i] * Math.abs(Math.log(stretch[i])));
  knots.gapCost = gapCost;
  let worst = 0;
  for (let i = 0; i < R; i++)
    worst = Math.max(worst, Math.abs(Math.log(chord[i] / runs[i].lambda)));
  return worst;
}

/** The knots of the map from kept travel (k) to carried arc length (t): each run's ends. */
export interface Knots {
  readonly k: Float64Array;
  readonly t: Float64Array;
  n: number;
  /**
   * Where the last frame lands: the carried path's end, or short of it when the frames after
   * the last cycle at the gaps' largest stretch do not reach it (they would glide there).
   */
  end: number;
  /** The gaps' weighted stretch laid last: max over gaps of gapWeights × |ln stretch|. */
  gapCost?: number;
}

/**
 * Lands every output frame by a monotone C¹ map from kept travel to the carried path through
 * the origin, the knots and `knots.end`. Each cycle's ends land where the layout put them, so its
 * chord is the one laid; between knots the map is straight (one stretch), but within
 * `transition` of a knot a cubic turns one side's stretch into the other's instead of a step
 * there — a step would be a velocity step of the root, which the pop smoothing would spread
 * over the cycle's ends and so shorten or lengthen its chord again. (A cubic over the whole
 * interval would vary the stretch inside the cycle: up to 1.5× its mean.)
 */
export function landByKnots(
  ctx: StrideRuns,
  sc: MapScratch,
  knots: Knots,
  transition: number,
): void {
  const { carriedArc, totalKept } = ctx;
  const F = ctx.base.frames;
  const { k: K, t: T, n } = knots;
  // The map's points: the origin, the knots and the end, plus inside every interval one
  // point `d` from each end on the straight line between them.
  const PK = new Float64Array(3 * (n + 1) + 1),
    PT = new Float64Array(3 * (n + 1) + 1);
  let P = 0;
  const push = (k: number, t: number) => {
    PK[P] = k;
    PT[P++] = t;
  };
  // From the origin (the untouched prefix's end, whose frames land on their own source
  // positions, or the path's start) to the untouched suffix's start or the end.
  const anchors = ctx.anchors ?? NO_ANCHORS;
  const span = spanOf(ctx.tl, anchors, carriedArc, F, totalKept);
  let k0 = span.k0,
    t0 = span.t0;
  push(k0, t0);
  for (let j = 0; j <= n; j++) {
    const k1 = j < n ? K[j] : span.k1,
      t1 = j < n ? T[j] : anchors.tail !== null ? span.t1 : knots.end;
    const h = k1 - k0,
      d = Math.min(0.25 * h, transition);
    if (h > 0 && d > 0) {
      push(k0 + d, t0 + ((t1 - t0) * d) / h);
      push(k1 - d, t1 - ((t1 - t0) * d) / h);
    }
    push(k1, t1);
    k0 = k1;
    t0 = t1;
  }
  const secant = (i: number): number => {
    const h = PK[i + 1] - PK[i];
    return h > 0 ? (PT[i + 1] - PT[i]) / h : NaN;
  };
  // Tangent at each point: the harmonic mean of the secants either side (0 where one is
  // flat), which keeps the cubic Hermite monotone (Fritsch & Butland 1984) and equal to the
  // stretch where both sides share it; one side only at the ends and beside a zero-length
  // interval.
  const slope = new Float64Array(P);
  for (let i = 0; i < P; i++) {
    const a = i > 0 ? secant(i - 1) : NaN,
      b = i < P - 1 ? secant(i) : NaN;
    let m: number;
    if (Number.isNaN(a)) m = Number.isNaN(b) ? 0 : b;
    else if (Number.isNaN(b)) m = a;
    else m = a > 0 && b > 0 ? (2 * a * b) / (a + b) : 0;
    slope[i] = m;
  }
  // The untouched ends run at their own stretch, 1: the map meets them with that slope
  // (within the cubic's monotone range, 3× the secant).
  const first = P > 1 ? secant(0) : NaN,
    last = P > 1 ? secant(P - 2) : NaN;
  if (anchors.head !== null && first > 0) slope[0] = Math.min(1, 3 * first);
  if (anchors.tail !== null && last > 0) slope[P - 1] = Math.min(1, 3 * last);
  const Fo = ctx.tl.count;
  const from = anchors.head !== null ? anchors.head.output + 1 : 0,
    to = anchors.tail !== null ? anchors.tail.output : Fo;
  for (let o = 0; o < from; o++) landOwn(sc, ctx.tl, o, F);
  for (let o = to; o < Fo; o++) landOwn(sc, ctx.tl, o, F);
  let i = 0, // the interval [PK[i], PK[i + 1]] holding the frame's kept travel
    f = from > 0 ? sc.landF[from - 1] : 0;
  for (let o = from; o < to; o++) {
    const k = sc.kept[o];
    while (i > 0 && k < PK[i]) i--;
    while (i < P - 2 && k >= PK[i + 1]) i++;
    const ka = PK[i],
      h = PK[i + 1] - ka;
    let t: number;
    if (k >= PK[P - 1]) t = PT[P - 1];
    else if (!(h > 0)) t = PT[i];
    else {
      const x = Math.min(1, Math.max(0, (k - ka) / h)),
        x2 = x * x,
        x3 = x2 * x;
      t =
        (2 * x3 - 3 * x2 + 1) * PT[i] +
        (x3 - 2 * x2 + x) * h * slope[i] +
        (-2 * x3 + 3 * x2) * PT[i + 1] +
        (x3 - x2) * h * slope[i + 1];
    }
    while (f > 0 && t < carriedArc[f]) f--;
    while (f < F - 2 && t >= carriedArc[f + 1]) f++;
    const span = carriedArc[f + 1] - carriedArc[f];
    sc.landF[o] = f;
    sc.landU[o] = span > 0 ? Math.min(1, Math.max(0, (t - carriedArc[f]) / span)) : 0;
  }
}

/**
 * Per output run start, a factor on the run's λ the layout aims at instead (null: none): the
 * pipeline's second landing, where placement and the plants put a cycle's chord off what the
 * layout laid (seam blends, pop smoothing, the root moved for reach) — set only around it.
 */
let _runAims: Map<number, number> | null = null;
export function setRunAims(aims: Map<number, number> | null): void {
  _runAims = aims;
}

/** The ratio (chord / λ) each output cycle run of `tl` has where frames land at `land` (f + u). */
export function laidRatios(
  base: EditBase,
  tl: Timeline,
  carried: Float64Array,
  carriedCS: Float64Array,
  land: Float64Array,
): Map<number, number> {
  const F = base.frames;
  const out = new Map<number, number>();
  const minLambda = MIN_LAMBDA_LEG_FRACTION * base.analysis.legLength;
  const at = (o: number, into: Float64Array) => {
    const f = Math.min(F - 2, Math.floor(land[o]));
    landedRoot(base, tl, carried, carriedCS, o, f, land[o] - f, into);
  };
  for (const r of cycleRuns(tl.nearest, base.analysis.cycles, minLambda)) {
    at(r.outputStart, _rootA);
    at(r.outputEnd, _rootB);
    out.set(r.outputStart, len2(_rootB[0] - _rootA[0], _rootB[1] - _rootA[1]) / r.lambda);
  }
  return out;
}

let _unreachedCycles = true;
/**
 * Test hook: false lays every cycle at the ratio all of them reach, however far below the
 * speed band a cycle no chord reaches takes the others.
 */
export function setUnreachedCycles(on: boolean): void {
  _unreachedCycles = on;
}

/** Which landings equaliseStrides may keep (a test hook; 'best' in use). */
export type StrideLanding = 'best' | 'layout' | 'shared' | 'passes' | 'uniform';
let _strides: StrideLanding = 'best';

/**
 * Test hook: 'uniform' lands every frame by the uniform stretch alone; 'layout' (the direct
 * layout on the cycles' own λ), 'shared' (the shared direct layout) or 'passes' let
 * equaliseStrides keep only that landing (or the uniform one); 'best' is the default.
 */
export function setStrideEqualisation(mode: StrideLanding): void {
  _strides = mode;
}
