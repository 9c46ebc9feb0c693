/**
 * The footpath plan (design §2.2–2.4): the count of whole cycles over the whole path that
 * minimises the residual (`planGlobal`), end trims (`withTrims`), the plan between untouched
 * ends, and the ONE arc-length mapping of every output frame onto the carried path
 * (`mapPlan`, `mapGlobally`) with the untouched ends and the stride landing (strides.ts).
 */
import { len2 } from '../math/vec';
import type { EditBase, SpliceCandidate } from './base';
import { sameSegment } from './curve';
import {
  NO_ANCHORS,
  equaliseStrides,
  landFrames,
  mapScratch,
  ownArc,
  spanOf,
  type Anchor,
  type Anchors,
} from './strides';
import {
  buildTimeline,
  keptTotals,
  pickSplices,
  spliceCycles,
  wholeClipSpan,
  type SegmentPlan,
  type Splice,
  type Timeline,
} from './timeline';

/** Largest time-warp factor per segment; beyond it the stride changes instead. */
export const MAX_TIME_SCALE = 1.25;
/** Residual stride ratios closer to 1 than this are not time-warped. */
export const TIME_WARP_DEAD_BAND = 0.02;

/**
 * Source frames [from, to) that absorb a length change: the whole clip, or the part between
 * untouched ends (the splices and trims stay inside it).
 */
interface Region {
  readonly from: number;
  readonly to: number;
}

/** The whole-path plan of the footpath method (design §2.3–2.4, issue 4 speed ratio). */
interface GlobalPlan {
  /** Whole-clip splices (wholeClipSpan), sorted, trims included. */
  readonly splices: readonly Splice[];
  /** Uniform stretch C′ / K of the kept source arc length onto the carried path. */
  readonly stretch: number;
  /** Output frames per kept frame (1 inside the dead band, clamped). */
  readonly timeScale: number;
}

/** Residual stride change (|ln C′/K|) whole cycles may leave before the clip's ends are trimmed. */
export const TRIM_BAND = Math.log(1.08);
/** Added to the pose cost of a splice in a segment that changed the other way (rad²). */
const WRONG_SEGMENT_COST = 4;
/** Added to the pose cost of a splice that touches a control frame (rad²): a last resort. */
const NEAR_CONTROL_COST = 16;

/**
 * Chooses the deleted / inserted cycles over the WHOLE path: the total k (k > 0 deletes)
 * minimising |C′ − K| — C′ the length of the fine path carried through the edit, K the kept
 * source fine-path travel — from the whole-clip candidates (base.globalCandidates), those in
 * segments whose carried length changed the same way preferred (deletions where the path
 * shrank, insertions where it grew). When whole cycles leave the stride more than TRIM_BAND
 * off, the clip's steady ends are trimmed (base.trim) so K meets C′: a path 20 % shorter
 * walked with the clip's own stride, rather than a stride 20 % shorter.
 */
export function planGlobal(
  base: EditBase,
  carriedArc: Float64Array,
  warnings: string[],
  region: Region = { from: 0, to: base.frames },
  forcedTotal: number | null = null,
): GlobalPlan {
  const S = base.segStart.length;
  const F = base.frames;
  const lambda = base.analysis.lambda;
  const arc = base.analysis.path.arcLength;
  const need = new Float64Array(S); // > 0: the segment's carried length shrank
  for (let k = 0; k < S; k++) {
    const end = k === S - 1 ? F - 1 : base.segEnd[k];
    need[k] = base.segTravel[k] - (carriedArc[end] - carriedArc[base.segStart[k]]);
  }
  const gap = 2 * base.blendHalf;
  // The lengths compared are the region's; outside it the walk stays its own (sumL − regionL
  // of kept travel matches the carried path there, which is the source's).
  const last = Math.min(F, region.to) - 1;
  const sumL = arc[last] - arc[region.from];
  const sumLn = carriedArc[last] - carriedArc[region.from];
  const outside = arc[F - 1] - arc[0] - sumL;
  const whole = region.from === 0 && region.to >= F;
  const inRegion = (c: SpliceCandidate): boolean =>
    whole || (c.start >= region.from + gap && c.end <= region.to - gap);
  // Splices away from the handles' control frames first (issue 4: "away from the segment
  // ends"), then in segments that changed the same way; the others only when nothing else fits.
  // Ranked per direction on first use only (this runs on every drag frame).
  const byDirection: (SpliceCandidate[] | null)[] = [null, null];
  const ranked = (sign: 1 | -1): SpliceCandidate[] => {
    const i = sign > 0 ? 1 : 0;
    byDirection[i] ??= base.globalCandidates
      .filter(inRegion)
      .map((c) => {
        const extra =
          (sign * need[c.segment] > 0 ? 0 : WRONG_SEGMENT_COST) +
          (c.nearControl ? NEAR_CONTROL_COST : 0);
        return extra === 0 ? c : { ...c, cost: c.cost + extra };
      })
      .sort((x, y) => x.cost - y.cost);
    return byDirection[i];
  };
  const spans = wholeClipSpan(base);
  const keptTravel = (splices: readonly Splice[]): number =>
    keptTotals(base, 0, splices, spans).travel - outside;
  const choose = (total: number): Splice[] => {
    if (total === 0 || lambda === null) return [];
    let chosen = pickSplices(ranked(total > 0 ? 1 : -1), total, gap);
    // Never delete so much that the clip loses most of its travel or its ends.
    while (chosen.length > 0 && total > 0) {
      const kt = keptTotals(base, 0, chosen, spans);
      if (kt.frames >= 2 * base.margin + 2 && kt.travel - outside > 0.1 * sumL) break;
      chosen = chosen.slice(0, -1);
    }
    return chosen;
  };
  // The residual of a plan, |ln C′/K| (∞ when nothing is kept).
  const residual = (kept: number): number =>
    kept > 0 ? Math.abs(Math.log(sumLn / kept)) : Infinity;

  let best: readonly Splice[] = [];
  let bestErr = residual(sumL);
  let wanted = 0;
  const options: (readonly Splice[])[] = [[]];
  if (lambda !== null && lambda > 0 && forcedTotal !== null) {
    // One cycle count only (applyEdit lands the counts beside the residual's best).
    const p = choose(forcedTotal);
    options.push(p);
    best = p;
    bestErr = residual(keptTravel(p));
  } else if (lambda !== null && lambda > 0) {
    wanted = Math.round((sumL - sumLn) / lambda);
    for (const total of [wanted - 1, wanted, wanted + 1]) {
      if (total === 0) continue;
      const p = choose(total);
      options.push(p);
      const err = residual(keptTravel(p));
      if (err < bestErr - 1e-12) {
        bestErr = err;
        best = p;
      }
    }
    // One more inserted cycle than needed leaves travel the trims can take away.
    if (sumLn > sumL) options.push(choose(wanted - 2));
  }
  if (bestErr > TRIM_BAND) {
    // Trim the steady ends: the option whose trimmed residual is smallest, fewest changes first.
    let bestScore = bestErr;
    for (const p of options) {
      const trimmed = withTrims(base, p, keptTravel(p) - sumLn, need, region);
      if (trimmed === p) continue;
      const cycles = spliceCycles(trimmed);
      const score = residual(keptTravel(trimmed)) + 0.002 * (cycles.deleted + cycles.inserted);
      if (score < bestScore - 1e-9) {
        bestScore = score;
        best = trimmed;
      }
    }
  }
  const K = keptTravel(best);
  const got = spliceCycles(best);
  if (wanted !== 0 && got.deleted + got.inserted < Math.abs(wanted) && residual(K) > TRIM_BAND) {
    warnings.push(
      `${Math.abs(wanted)} cycle(s) to ${wanted > 0 ? 'delete' : 'insert'}, ${got.deleted + got.inserted} usable general cycle(s)`,
    );
  }
  const stretch = K > 0 ? sumLn / K : 1;
  if (stretch < 0.9 || stretch > 1.1) {
    warnings.push(
      `stride stretched ×${stretch.toFixed(3)}: ` +
        (forcedTotal === null
          ? 'too few general cycles to delete or insert'
          : 'the cycle count nearest the path length squeezed or stretched the cycles more'),
    );
  }
  // Time is only ever stretched: compressing it (r < 1) makes every per-frame rotation change
  // 1/r times the input's, so the seams target could never hold; a shorter stride at the
  // input's cadence absorbs a shrink instead.
  let r = stretch > 1 ? stretch : 1;
  // Within TIME_WARP_DEAD_BAND the stride change is left to the foot plants: a warp that
  // small is invisible but would turn every frame into a blend.
  if (r - 1 < TIME_WARP_DEAD_BAND) r = 1;
  if (r > MAX_TIME_SCALE) {
    warnings.push(`time warp ×${r.toFixed(2)} clamped to ×${MAX_TIME_SCALE}`);
    r = MAX_TIME_SCALE;
  }
  return { splices: best, stretch, timeScale: r };
}

/**
 * `splices` plus head / tail trims removing `excess` of kept travel (none when excess ≤ 0 or
 * the ends may not be trimmed; returns `splices` itself then). The end whose segment shrank
 * more goes first; trims keep a seam blend's width from every splice.
 */
function withTrims(
  base: EditBase,
  splices: readonly Splice[],
  excess: number,
  need: Float64Array,
  region: Region,
): readonly Splice[] {
  const F = base.frames;
  const S = need.length;
  if (!(excess > 0) || S === 0) return splices;
  const arc = base.analysis.path.arcLength;
  const gap = 2 * base.blendHalf;
  // An end outside the region stays: no trim there.
  let headTo = region.from === 0 ? base.trim.headTo : 0,
    tailFrom = region.to >= F ? base.trim.tailFrom : F;
  for (const sp of splices) {
    headTo = Math.min(headTo, sp.start - gap);
    tailFrom = Math.max(tailFrom, sp.end + gap);
  }
  headTo = Math.max(0, headTo);
  tailFrom = Math.min(F, tailFrom);
  const headMax = headTo > 0 ? arc[headTo] - arc[0] : 0;
  const tailMax = tailFrom < F ? arc[F - 1] - arc[tailFrom - 1] : 0;
  if (headMax <= 0 && tailMax <= 0) return splices;
  const tailFirst = need[S - 1] >= need[0];
  let left = excess;
  let head = 0,
    tail = F;
  const takeTail = () => {
    if (left <= 0 || tailMax <= 0) return;
    // Smallest trim reaching `left`, or all there is; the nearer of the two bracketing frames.
    let T = F;
    while (T > tailFrom && arc[F - 1] - arc[T - 1] < left) T--;
    if (T < F) {
      const over = arc[F - 1] - arc[T - 1] - left;
      const under = left - (T + 1 < F ? arc[F - 1] - arc[T] : 0);
      if (under < over) T++;
    }
    tail = T;
    left -= T < F ? arc[F - 1] - arc[T - 1] : 0;
  };
  const takeHead = () => {
    if (left <= 0 || headMax <= 0) return;
    let H = 0;
    while (H < headTo && arc[H] - arc[0] < left) H++;
    if (H > 0) {
      const over = arc[H] - arc[0] - left;
      const under = left - (arc[H - 1] - arc[0]);
      if (under < over) H--;
    }
    head = H;
    left -= arc[H] - arc[0];
  };
  if (tailFirst) {
    takeTail();
    takeHead();
  } else {
    takeHead();
    takeTail();
  }
  if (head === 0 && tail === F) return splices;
  const out: Splice[] = [];
  const keptFrames = keptTotals(base, 0, splices, wholeClipSpan(base)).frames - head - (F - tail);
  if (keptFrames < 2 * base.margin + 2) return splices;
  if (head > 0) {
    out.push({
      kind: 'trimmed',
      start: 0,
      end: head,
      copies: 1,
      travel: arc[head] - arc[0],
      cycles: 0,
    });
  }
  out.push(...splices);
  if (tail < F) {
    out.push({
      kind: 'trimmed',
      start: tail,
      end: F,
      copies: 1,
      travel: arc[F - 1] - arc[tail - 1],
      cycles: 0,
    });
  }
  return out;
}

let _cumKept = new Float64Array(0);

/** Cumulative arc length of an F×2 polyline, F values ([0] = 0). */
export function cumulativeArc(xz: Float64Array): Float64Array {
  const F = xz.length >> 1;
  const out = new Float64Array(F);
  for (let f = 1; f < F; f++) {
    const dx = xz[f * 2] - xz[f * 2 - 2],
      dz = xz[f * 2 + 1] - xz[f * 2 - 1];
    out[f] = out[f - 1] + len2(dx, dz);
  }
  return out;
}

/** A plan's timeline and its landing on the carried path (mapPlan). */
interface MappedPlan {
  readonly tl: Timeline;
  readonly map: GlobalMap;
  /** Output frames per kept frame where the time warp plays (the report's timeScale). */
  readonly timeScale: number;
  readonly warnings: string[];
}

/**
 * The plan's one timeline over the whole clip, each frame put on the edited curve by
 * mapGlobally. A time warp plays every frame slower, the untouched ends too: it is then held
 * off them and the clip mapped again (kept only if the ends hold on the new timeline as well).
 */
export function mapPlan(
  base: EditBase,
  plan: GlobalPlan,
  carried: Float64Array,
  carriedArc: Float64Array,
  carriedCS: Float64Array,
  ends: readonly [number, number],
  sharedBand: number,
): MappedPlan {
  const spans = wholeClipSpan(base);
  const kept = keptTotals(base, 0, plan.splices, spans);
  // A synthetic T-pose before the motion plays as it is: a warp would blend it into the
  // first frames of the motion.
  const still = plan.timeScale > 1 ? leadingStill(base, plan.splices) : 0;
  const warped = kept.frames - 1 - still;
  const held = still > 0 && warped >= 2;
  const outFrames = held
    ? still + Math.round(warped * plan.timeScale) + 1
    : Math.max(1, Math.round((kept.frames - 1) * plan.timeScale) + 1);
  const plans: SegmentPlan[] = [
    held
      ? { splices: plan.splices, outFrames, hold: { head: still, tail: 0 } }
      : { splices: plan.splices, outFrames },
  ];
  const tl = buildTimeline(base, plans, spans);
  const warnings: string[] = [];
  const map = mapGlobally(base, tl, carried, carriedArc, carriedCS, ends, warnings, sharedBand);
  const warp = plan.timeScale > 1 ? localWarp(base, tl, map, kept.frames, still) : null;
  if (warp !== null) {
    const tlLocal = buildTimeline(
      base,
      [{ splices: plan.splices, outFrames: warp.outFrames, hold: warp.hold }],
      spans,
    );
    const localWarnings: string[] = [];
    const local = mapGlobally(
      base,
      tlLocal,
      carried,
      carriedArc,
      carriedCS,
      ends,
      localWarnings,
      sharedBand,
    );
    if (local.ends !== null) {
      return { tl: tlLocal, map: local, timeScale: warp.timeScale, warnings: localWarnings };
    }
  }
  return { tl, map, timeScale: plan.timeScale, warnings };
}

/**
 * Leading frames that are not motion (a synthetic T-pose, `analysis.firstFrame`) and are
 * still in the output (no head trim): the time warp leaves them as they are.
 */
function leadingStill(base: EditBase, splices: readonly Splice[]): number {
  const first = base.analysis.firstFrame ?? 0;
  if (first <= 0 || splices.some((s) => s.start < first)) return 0;
  return first;
}

/**
 * Source frames between the untouched ends (the first moved segment's start to the last
 * moved segment's end), or null when neither end is untouched.
 */
export function untouchedRegion(base: EditBase, ends: readonly [number, number]): Region | null {
  const S = base.segStart.length;
  const [first, last] = ends;
  if (!_untouchedEnds || last < first || (first <= 0 && last >= S - 1)) return null;
  return {
    from: first > 0 ? base.segStart[first] : 0,
    to: last < S - 1 ? base.segEnd[last] : base.frames,
  };
}

/** True when two plans splice, trim and warp alike. */
export function samePlan(a: GlobalPlan, b: GlobalPlan): boolean {
  if (a.timeScale !== b.timeScale || a.splices.length !== b.splices.length) return false;
  return a.splices.every((x, i) => {
    const y = b.splices[i];
    return x.kind === y.kind && x.start === y.start && x.end === y.end && x.copies === y.copies;
  });
}

/** First and last segment of the edited spline whose Cardinal support moved ([S, −1]: none). */
export function movedSegments(base: EditBase, moved: Float64Array): [number, number] {
  const S = base.segStart.length;
  const n = base.curve.count;
  let first = S,
    last = -1;
  for (let k = 0; k < S; k++) {
    if (sameSegment(base.curve.points, moved, n, k)) continue;
    first = Math.min(first, k);
    last = k;
  }
  return [first, last];
}

/**
 * The output frames that stay where they were: the longest run from output frame 0 whose
 * source lies before the first moved segment (where the carried path is the source's own)
 * and whose kept travel is its own arc length there — no splice, trim or seam blend before
 * it. Moving a handle then leaves the walk before the spline's change as it was, instead of
 * restretching the whole clip (the rest of the path takes the length change). Null when
 * the first segment moved or output frame 0 is not its source's.
 */
function untouchedPrefix(
  base: EditBase,
  tl: Timeline,
  carriedArc: Float64Array,
  kept: Float64Array,
  firstMoved: number,
): Anchor | null {
  if (firstMoved <= 0 || firstMoved >= base.segStart.length) return null;
  const fA = base.segStart[firstMoved];
  const total = carriedArc[base.frames - 1];
  const tolerance = 1e-9 * total;
  // A seam blend reaches this many frames before its seam.
  let end = tl.count;
  for (const seam of tl.seams) end = Math.min(end, seam.output - 2 * base.blendHalf);
  let last = -1;
  for (let o = 0; o < end; o++) {
    const a = tl.fa[o],
      b = tl.fb[o],
      w = tl.w[o];
    if (b >= fA || (b !== a + 1 && w !== 0)) break;
    if (!(Math.abs(ownArc(tl, carriedArc, o) - kept[o]) <= tolerance)) break;
    last = o;
  }
  if (last < 1) return null;
  return { output: last, kept: kept[last] };
}

/**
 * The same at the clip's end: the longest run of output frames up to the last whose source
 * lies after the last moved segment and whose kept travel to the end is their own arc length
 * to the end (no splice, trim or seam blend after them). Null when the last segment moved.
 */
function untouchedSuffix(
  base: EditBase,
  tl: Timeline,
  carriedArc: Float64Array,
  kept: Float64Array,
  totalKept: number,
  lastMoved: number,
): Anchor | null {
  if (lastMoved < 0 || lastMoved >= base.segStart.length - 1) return null;
  const fB = base.segEnd[lastMoved];
  const total = carriedArc[base.frames - 1];
  const tolerance = 1e-9 * total;
  // A seam blend reaches this many frames after its seam.
  let start = 0;
  for (const seam of tl.seams) start = Math.max(start, seam.output + 2 * base.blendHalf);
  let first = tl.count;
  for (let o = tl.count - 1; o >= start; o--) {
    const a = tl.fa[o],
      b = tl.fb[o],
      w = tl.w[o];
    if (a < fB || (b !== a + 1 && w !== 0)) break;
    const toEnd = total - ownArc(tl, carriedArc, o);
    if (!(Math.abs(toEnd - (totalKept - kept[o])) <= tolerance)) break;
    first = o;
  }
  if (first > tl.count - 2) return null;
  return { output: first, kept: kept[first] };
}

let _untouchedEnds = true;
/**
 * Test hook: false lets the whole clip share a length change again (no untouched prefix or
 * suffix), so a test can measure a landing without them.
 */
export function setUntouchedEnds(on: boolean): void {
  _untouchedEnds = on;
}

/** |ln ratio| up to which a cycle may stray so that the walk around the edit stays put. */
export const LOCAL_STRIDE_BAND = Math.log(1.05);

/**
 * `anchors` with the untouched ends shortened, the longer one first, until the span between
 * them stretches by at most TRIM_BAND (null when it already does, or never does).
 */
function shorterAnchors(
  kept: Float64Array,
  Fo: number,
  anchors: Anchors,
  stretch: (a: Anchors) => number,
): Anchors | null {
  if (stretch(anchors) <= TRIM_BAND) return null;
  let { head, tail } = anchors;
  const total = kept[Fo - 1];
  while (head !== null || tail !== null) {
    const headLonger = head !== null && (tail === null || head.kept >= total - tail.kept);
    if (headLonger) {
      const o = head!.output - 1;
      head = o >= 1 ? { output: o, kept: kept[o] } : null;
    } else {
      const o = tail!.output + 1;
      tail = o <= Fo - 2 ? { output: o, kept: kept[o] } : null;
    }
    const next = { head, tail };
    if ((head !== null || tail !== null) && stretch(next) <= TRIM_BAND) return next;
  }
  return null;
}

/** Path left unreached beyond this fraction of the leg length is reported (≈ 9 cm). */
const STOP_SHORT_WARNING = 0.1;

/**
 * ONE arc-length mapping for the whole path: every output frame's kept source travel (the
 * kept travel of the segments before it plus its share of its own) is stretched uniformly by
 * C′/K onto the carried fine path, and the output frame takes the (seg, phi) on the edited
 * spline of the point of the carried path at that arc length. Frames slide along the curve
 * across handle boundaries. Cycles whose landing then covers a chord far from their λ (a
 * bend, a curl of the carried path) are evened out (`equaliseStrides`). Returns each
 * output frame's shift of the slow root offset (F'×2, lateral and along the edited tangent)
 * for placeFootpath.
 */
function mapGlobally(
  base: EditBase,
  tl: Timeline,
  carried: Float64Array,
  carriedArc: Float64Array,
  carriedCS: Float64Array,
  moved: readonly [number, number],
  warnings: string[],
  sharedBand: number,
): GlobalMap {
  const Fo = tl.count;
  const F = base.frames;
  const shift = new Float64Array(Fo * 2); // F'×2, i = o*2: lateral, along
  const slow = base.relSlow;
  const S = tl.keptTravel.length;
  const sc = mapScratch(Fo, F);
  if (_cumKept.length < S + 1) _cumKept = new Float64Array(S + 1);
  _cumKept[0] = 0;
  for (let k = 0; k < S; k++) _cumKept[k + 1] = _cumKept[k] + tl.keptTravel[k];
  const seg = tl.seg as Int32Array,
    phi = tl.phi as Float64Array;
  for (let o = 0; o < Fo; o++) sc.kept[o] = _cumKept[seg[o]] + phi[o] * tl.keptTravel[seg[o]];
  // The stride layout may stop short of the path's end rather than make a stand glide there.
  const K = _cumKept[S];
  landFrames(sc, tl, carriedArc, F, K);
  // Between untouched ends the shared layout keeps its cycles within LOCAL_STRIDE_BAND, the
  // band such a landing is kept by.
  const equalise = (anchors: Anchors) =>
    equaliseStrides(
      base,
      tl,
      carried,
      carriedArc,
      carriedCS,
      sc,
      K,
      anchors,
      anchors === NO_ANCHORS ? sharedBand : Math.min(sharedBand, LOCAL_STRIDE_BAND),
    );
  const whole = equalise(NO_ANCHORS);
  const worst = whole.worst;
  let short = whole.unreached;
  let sharedUsed = whole.shared;
  // The walk before the first and after the last moved segment stays as it was where that
  // lands the cycles better than when the whole clip shares the length change, or keeps
  // them within LOCAL_STRIDE_BAND with the span between stretched by at most TRIM_BAND (a
  // larger stretch there is spread by the seams and the pop smoothing onto the cycles'
  // chords). Both ends are tried, then the prefix, then the suffix, each also shortened
  // until its span stretches by at most TRIM_BAND; failing all, the whole clip shares it.
  const head = _untouchedEnds ? untouchedPrefix(base, tl, carriedArc, sc.kept, moved[0]) : null;
  const tail = _untouchedEnds ? untouchedSuffix(base, tl, carriedArc, sc.kept, K, moved[1]) : null;
  let ends: Anchors | null = null;
  let wholeEnds0: Anchors | null = null; // both untouched ends, or the one there is
  let landedWorst = worst;
  if (head !== null || tail !== null) {
    const landF = sc.landF.slice(0, Fo),
      landU = sc.landU.slice(0, Fo);
    const stretch = (a: Anchors): number => {
      const { k0, t0, k1, t1 } = spanOf(tl, a, carriedArc, F, K);
      return Math.abs(Math.log((t1 - t0) / (k1 - k0)));
    };
    const wholeEnds: Anchors[] = [];
    if (head !== null && tail !== null) wholeEnds.push({ head, tail });
    if (head !== null) wholeEnds.push({ head, tail: null });
    if (tail !== null) wholeEnds.push({ head: null, tail });
    wholeEnds0 = wholeEnds[0];
    const tries: Anchors[] = [];
    for (const ends of wholeEnds) {
      tries.push(ends);
      const shorter = shorterAnchors(sc.kept, Fo, ends, stretch);
      if (shorter !== null) tries.push(shorter);
    }
    for (const anchors of tries) {
      landFrames(sc, tl, carriedArc, F, K, anchors);
      const local = equalise(anchors);
      const fits =
        local.worst <= Math.max(worst, LOCAL_STRIDE_BAND) && stretch(anchors) <= TRIM_BAND;
      if (local.worst < worst || fits) {
        short = local.unreached;
        ends = anchors;
        landedWorst = local.worst;
        sharedUsed = local.shared;
        break;
      }
    }
    if (ends === null) {
      sc.landF.set(landF);
      sc.landU.set(landU);
    }
  }
  if (short > STOP_SHORT_WARNING * base.analysis.legLength) {
    warnings.push(
      `the walk stops ${(short * base.analysis.cmPerUnit).toFixed(0)} cm before the path's end: ` +
        'the frames after its last cycle would glide there',
    );
  }
  const { segOf } = base;
  const land = new Float64Array(Fo);
  for (let o = 0; o < Fo; o++) {
    const f = sc.landF[o],
      u = sc.landU[o];
    land[o] = f + u;
    const s0 = segOf[f];
    const p1 = segOf[f + 1] === s0 ? base.phi[f + 1] : 1;
    seg[o] = s0;
    phi[o] = base.phi[f] + u * (p1 - base.phi[f]);
    // The frame shows source pose fa..fb but stands where source frame f+u stood on the
    // carried path: swap the slow (cycle-averaged) part of its root offset for f+u's, so the
    // averaged root follows the carried path and only the sway comes from its own pose.
    const a = tl.fa[o],
      b = tl.fb[o],
      w = tl.w[o];
    for (let c = 0; c < 2; c++) {
      const here = slow[a * 2 + c] + w * (slow[b * 2 + c] - slow[a * 2 + c]);
      const there = slow[f * 2 + c] + u * (slow[(f + 1) * 2 + c] - slow[f * 2 + c]);
      shift[o * 2 + c] = there - here;
    }
  }
  const middle = ends !== null ? spanOf(tl, ends, carriedArc, F, K) : null;
  return {
    shift,
    ends,
    middleStretch: middle !== null ? (middle.t1 - middle.t0) / (middle.k1 - middle.k0) : 1,
    worst: landedWorst,
    endsWhole: (head === null && tail === null) || ends === wholeEnds0,
    land,
    shared: sharedUsed,
  };
}

/** What mapGlobally did: the slow-offset shift per output frame, the untouched ends kept. */
interface GlobalMap {
  /** F'×2, i = o*2: lateral, along (for placeFootpath). */
  readonly shift: Float64Array;
  /** The untouched ends the landing kept, or null when the whole clip shares the change. */
  readonly ends: Anchors | null;
  /** Carried arc over kept travel between them (1 without). */
  readonly middleStretch: number;
  /** Largest |ln speed ratio| of a cycle in the landing kept (equaliseStrides' worst). */
  readonly worst: number;
  /** True when every untouched end was kept whole (also when there is none). */
  readonly endsWhole: boolean;
  /** F': where each output frame lands, as a fractional source frame (f + u). */
  readonly land: Float64Array;
  /** True when the landing kept is the shared stride layout (strides.equaliseStrides). */
  readonly shared: boolean;
}

/**
 * The time warp held off the untouched ends: their kept frames play one output frame each,
 * and only those between them are stretched, by their own spatial stretch (clamped as the
 * whole-clip warp is, none within its dead band). Null when no frame between them is left
 * or nothing would be stretched.
 */
function localWarp(
  base: EditBase,
  tl: Timeline,
  map: GlobalMap,
  keptFrames: number,
  still: number,
): { outFrames: number; hold: { head: number; tail: number }; timeScale: number } | null {
  const { ends } = map;
  if (ends === null) return null;
  const F = base.frames;
  const at = (a: Anchor) => tl.fa[a.output] + tl.w[a.output];
  const head = Math.max(still, ends.head !== null ? Math.floor(at(ends.head)) : 0);
  const tail = ends.tail !== null ? Math.floor(F - 1 - at(ends.tail)) : 0;
  const span = keptFrames - 1;
  const middle = span - head - tail;
  if (middle < 2 || head + tail === 0) return null;
  const r =
    map.middleStretch - 1 >= TIME_WARP_DEAD_BAND ? Math.min(MAX_TIME_SCALE, map.middleStretch) : 1;
  return {
    outFrames: head + tail + Math.round(middle * r) + 1,
    hold: { head, tail },
    timeScale: r,
  };
}

/**
 * Residual stride ratio of each edited segment (SegmentReport.speedRatio): the root's travel
 * over the output frames that land on it, over the source root's travel between the source
 * positions those frames show — per step of the gait, so a time warp does not count, and
 * measured on the root itself (a ratio of curve lengths misleads where the root walks far
 * from the spline). Steps across a splice (tl.jump) are left out; 1 where nothing is left.
 */
export function segmentTravelRatios(
  base: EditBase,
  tl: Timeline,
  ground: Float64Array,
  S: number,
): Float64Array {
  const out = new Float64Array(S),
    src = new Float64Array(S);
  const arc = base.analysis.path.arcLength;
  const shown = (o: number) => arc[tl.fa[o]] + tl.w[o] * (arc[tl.fb[o]] - arc[tl.fa[o]]);
  for (let o = 1; o < tl.count; o++) {
    const k = tl.seg[o];
    if (tl.seg[o - 1] !== k || tl.jump[o] === 1) continue;
    out[k] += len2(ground[o * 2] - ground[o * 2 - 2], ground[o * 2 + 1] - ground[o * 2 - 1]);
    src[k] += Math.abs(shown(o) - shown(o - 1));
  }
  for (let k = 0; k < S; k++) out[k] = src[k] > 0 ? out[k] / src[k] : 1;
  return out;
}
