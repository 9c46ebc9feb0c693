/**
 * Output timeline: which source frames each output frame shows (design §2.2–2.4).
 *
 * Each segment's source frames become a "virtual" frame sequence — splices delete runs
 * [E, F) or repeat them — carrying their kept root travel (fine-path arc length with the
 * deleted travel removed, the repeated travel added). That sequence is then resampled to the
 * segment's output frame count (the time warp that keeps the root's speed per frame); an
 * output frame between two virtual frames blends their poses (slerp) with weight w.
 */
import type { EditBase, SpliceCandidate } from './base';
import { frameFraction } from './base';

/**
 * A run of source frames deleted once or repeated `copies` times; 'trimmed' removes the
 * clip's head [0, H) or tail [T, F) with no seam (travel: arc[H] − arc[0], arc[F−1] − arc[T−1]).
 */
export interface Splice {
  readonly kind: 'deleted' | 'inserted' | 'trimmed';
  readonly start: number;
  readonly end: number;
  readonly copies: number;
  readonly travel: number;
  /** Motion cycles in [start, end). */
  readonly cycles: number;
}

/** How one segment is rebuilt. */
export interface SegmentPlan {
  readonly splices: readonly Splice[];
  /** Output frame count of the segment (the last segment includes the clip's last frame). */
  readonly outFrames: number;
  /**
   * Kept (virtual) frame intervals at the segment's start and end played one output frame
   * each; the time warp stretches only those between (the untouched ends of a footpath edit).
   */
  readonly hold?: { readonly head: number; readonly tail: number };
}

/** A splice as it lands in the output: pose of source x is followed by source y. */
export interface Seam {
  readonly segment: number;
  readonly splice: Splice;
  /** First output frame showing the far side (y onwards). */
  readonly output: number;
  readonly x: number;
  readonly y: number;
}

export interface Timeline {
  readonly count: number;
  /** F': pose = slerp(pose[fa], pose[fb], w). */
  readonly fa: Int32Array;
  readonly fb: Int32Array;
  readonly w: Float64Array;
  /** F': the frame whose timing the output frame stands for (w < ½ ? fa : fb). */
  readonly nearest: Int32Array;
  /** F': segment and arc-length fraction of the output frame on the edited curve. */
  readonly seg: Int32Array;
  readonly phi: Float64Array;
  /** F': 1 where output frame o does not continue o−1's source frames (a splice). */
  readonly jump: Uint8Array;
  readonly seams: readonly Seam[];
  /** Per segment: first output frame and output count. */
  readonly segOut: Int32Array;
  readonly segCount: Int32Array;
  /** Per segment: virtual (kept) frame count and kept travel. */
  readonly keptFrames: Int32Array;
  readonly keptTravel: Float64Array;
}

/**
 * The source frame ranges a timeline is built over: the segments between control frames
 * (paper: each segment has its own splices and warp), or one span over the whole clip
 * (footpath: mapGlobally then places every frame on the edited curve).
 */
export interface Spans {
  readonly start: Int32Array;
  /** Exclusive; the last span ends at F. */
  readonly end: Int32Array;
  /** Fine-path travel from start to the next span's start (the last: to frame F−1). */
  readonly travel: Float64Array;
}

export function segmentSpans(base: EditBase): Spans {
  return { start: base.segStart, end: base.segEnd, travel: base.segTravel };
}

const wholeSpans = new WeakMap<EditBase, Spans>();

/** One span [0, F) (cached per EditBase). */
export function wholeClipSpan(base: EditBase): Spans {
  let s = wholeSpans.get(base);
  if (!s) {
    const arc = base.analysis.path.arcLength;
    const F = base.frames;
    s = {
      start: Int32Array.of(0),
      end: Int32Array.of(F),
      travel: Float64Array.of(F > 0 ? arc[F - 1] - arc[0] : 0),
    };
    wholeSpans.set(base, s);
  }
  return s;
}

/** Virtual frames and kept travel of a span after its splices. */
export function keptTotals(
  base: EditBase,
  k: number,
  splices: readonly Splice[],
  spans: Spans = segmentSpans(base),
): { frames: number; travel: number } {
  let frames = spans.end[k] - spans.start[k];
  let travel = spans.travel[k];
  for (const s of splices) {
    const n = s.end - s.start;
    if (s.kind !== 'inserted') {
      frames -= n;
      travel -= s.travel;
    } else {
      frames += n * s.copies;
      travel += s.travel * s.copies;
    }
  }
  return { frames, travel };
}

/**
 * Cycle count of design §2.4: the k minimising |L′ − (L − kλ)| (k > 0 deletes, k < 0
 * inserts), i.e. k = round((L − L′)/λ); the residual is left to the time warp. The paper's
 * example (L = 531, L′ = 510, λ = 100) gives 0, where eq. (2) deletes a whole cycle.
 */
export function chooseCycleCount(L: number, Lnew: number, lambda: number): number {
  if (!(lambda > 0) || !Number.isFinite(L) || !Number.isFinite(Lnew)) return 0;
  const k = Math.round((L - Lnew) / lambda);
  return k === 0 ? 0 : k; // no −0
}

/**
 * Picks the splices for k cycles from a segment's candidates: k > 0 deletes k cycles with the
 * fewest, cheapest disjoint splices (each may span several consecutive cycles; seams kept
 * `gap` frames apart); k < 0 repeats the cheapest single cycles round-robin. Returns fewer
 * cycles when the segment does not hold enough.
 */
export function pickSplices(
  candidates: readonly SpliceCandidate[],
  k: number,
  gap: number,
): Splice[] {
  const out: Splice[] = [];
  const clash = (a: SpliceCandidate, list: readonly SpliceCandidate[]): boolean =>
    list.some((s) => a.start < s.end + gap && s.start < a.end + gap);
  if (k > 0) {
    // Best set: fewest splices first, then lowest summed cost, with Σ cycles as close to k.
    // The cheapest few dozen candidates bound the search on long clips (≤ 3 splices deep).
    const pool = candidates.slice(0, SEARCH_POOL);
    let best: SpliceCandidate[] = [];
    let bestScore = Infinity;
    const search = (
      from: number,
      chosen: SpliceCandidate[],
      cycles: number,
      cost: number,
    ): void => {
      const score = (k - cycles) * 1e6 + chosen.length * 1e3 + cost;
      if (cycles <= k && score < bestScore) {
        bestScore = score;
        best = chosen.slice();
      }
      if (cycles >= k || chosen.length >= 3) return;
      for (let i = from; i < pool.length; i++) {
        const c = pool[i];
        if (cycles + c.cycles > k || clash(c, chosen)) continue;
        chosen.push(c);
        search(i + 1, chosen, cycles + c.cycles, cost + c.cost);
        chosen.pop();
      }
    };
    search(0, [], 0, 0);
    for (const c of best) {
      out.push({
        kind: 'deleted',
        start: c.start,
        end: c.end,
        copies: 1,
        travel: c.travel,
        cycles: c.cycles,
      });
    }
  } else if (k < 0) {
    const usable: SpliceCandidate[] = [];
    for (const c of candidates) if (c.cycles === 1 && !clash(c, usable)) usable.push(c);
    if (usable.length > 0) {
      const copies = new Array<number>(usable.length).fill(0);
      for (let n = 0; n < -k; n++) copies[n % usable.length]++;
      usable.forEach((c, i) => {
        if (copies[i] > 0) {
          out.push({
            kind: 'inserted',
            start: c.start,
            end: c.end,
            copies: copies[i],
            travel: c.travel,
            cycles: 1,
          });
        }
      });
    }
  }
  return out.sort((a, b) => a.start - b.start);
}

/** Cycles a plan removes (> 0) or adds (< 0). */
export function spliceCycles(splices: readonly Splice[]): { deleted: number; inserted: number } {
  let deleted = 0,
    inserted = 0;
  for (const s of splices) {
    if (s.kind === 'deleted') deleted += s.cycles;
    else inserted += s.cycles * s.copies;
  }
  return { deleted, inserted };
}

/** Candidates (cheapest first) the deletion search looks at. */
export const SEARCH_POOL = 40;

// Grow-only scratch for one segment's virtual sequence.
let _vf = new Int32Array(1024);
let _varc = new Float64Array(1024);

function ensureVirtual(n: number): void {
  if (_vf.length >= n) return;
  const size = Math.max(n, _vf.length * 2);
  _vf = new Int32Array(size);
  _varc = new Float64Array(size);
}

/**
 * Builds the timeline from one plan per segment. With no splices and outFrames equal to the
 * segment's frame count every output frame is exactly its source frame (w = 0): identity.
 */
export function buildTimeline(
  base: EditBase,
  plans: readonly SegmentPlan[],
  spans: Spans = segmentSpans(base),
): Timeline {
  const S = plans.length;
  const arc = base.analysis.path.arcLength;
  let total = 0;
  for (const p of plans) total += p.outFrames;
  if (S === 0) total = base.frames;
  const fa = new Int32Array(total);
  const fb = new Int32Array(total);
  const w = new Float64Array(total);
  const nearest = new Int32Array(total);
  const seg = new Int32Array(total);
  const phi = new Float64Array(total);
  const jump = new Uint8Array(total);
  const segOut = new Int32Array(S);
  const segCount = new Int32Array(S);
  const keptFrames = new Int32Array(S);
  const keptTravel = new Float64Array(S);
  const seams: Seam[] = [];
  if (S === 0) {
    for (let f = 0; f < total; f++) {
      fa[f] = f;
      fb[f] = f;
      nearest[f] = f;
    }
  }
  let o = 0;
  for (let k = 0; k < S; k++) {
    const plan = plans[k];
    const a = spans.start[k];
    const b = spans.end[k];
    const last = k === S - 1;
    const kept = keptTotals(base, k, plan.splices, spans);
    keptFrames[k] = kept.frames;
    keptTravel[k] = kept.travel;
    ensureVirtual(kept.frames + 2);
    // Virtual sequence: frames a … b−1 with the splices applied, then (not last) b itself.
    let v = 0;
    let offset = 0; // travel removed (−) or added (+) so far
    const spliceAt: { index: number; splice: Splice; x: number; y: number }[] = [];
    let si = 0;
    const splices = plan.splices;
    for (let f = a; f < b; f++) {
      const s = si < splices.length ? splices[si] : null;
      if (s !== null && s.kind !== 'inserted' && f === s.start) {
        offset -= s.travel;
        if (s.kind === 'deleted') spliceAt.push({ index: v, splice: s, x: s.start - 1, y: s.end });
        f = s.end - 1;
        si++;
        continue;
      }
      if (s !== null && s.kind === 'inserted' && f === s.end) {
        for (let c = 0; c < s.copies; c++) {
          offset += s.travel;
          spliceAt.push({ index: v, splice: s, x: s.end - 1, y: s.start });
          for (let g = s.start; g < s.end; g++) {
            _vf[v] = g;
            _varc[v] = arc[g] - arc[a] + offset;
            v++;
          }
        }
        si++;
      }
      _vf[v] = f;
      _varc[v] = arc[f] - arc[a] + offset;
      v++;
    }
    const nKept = v;
    if (!last) {
      _vf[v] = b;
      _varc[v] = kept.travel;
    }
    const nOut = plan.outFrames;
    segOut[k] = o;
    segCount[k] = nOut;
    const span = last ? nKept - 1 : nKept;
    const outSpan = last ? nOut - 1 : nOut;
    let spliceIdx = 0;
    let prevIdx = -1;
    const hold = plan.hold;
    const hh = hold !== undefined ? hold.head : 0,
      ht = hold !== undefined ? hold.tail : 0;
    const midOut = outSpan - hh - ht,
      midSpan = span - hh - ht;
    const held = hold !== undefined && midOut > 0 && midSpan > 0;
    for (let i = 0; i < nOut; i++, o++) {
      let q: number;
      if (nOut === nKept) q = i;
      else if (held) {
        if (i <= hh) q = i;
        else if (i >= outSpan - ht) q = span - (outSpan - i);
        else q = hh + ((i - hh) * midSpan) / midOut;
      } else q = outSpan > 0 ? (i * span) / outSpan : 0;
      let idx = Math.floor(q);
      let t = q - idx;
      if (last && idx >= nKept - 1) {
        idx = nKept - 1;
        t = 0;
      }
      const A = _vf[idx];
      fa[o] = A;
      w[o] = t;
      fb[o] = t > 0 ? _vf[idx + 1] : A;
      nearest[o] = t < 0.5 ? A : fb[o];
      const arcHere = t > 0 ? _varc[idx] + t * (_varc[idx + 1] - _varc[idx]) : _varc[idx];
      seg[o] = k;
      phi[o] = frameFraction(arcHere, kept.travel, q, span);
      // A jump when the nearest virtual frame crossed a splice since the previous output frame.
      const nIdx = t < 0.5 ? idx : idx + 1;
      while (spliceIdx < spliceAt.length && spliceAt[spliceIdx].index <= nIdx) {
        if (spliceAt[spliceIdx].index > prevIdx) {
          const sp = spliceAt[spliceIdx];
          jump[o] = 1;
          seams.push({ segment: k, splice: sp.splice, output: o, x: sp.x, y: sp.y });
        }
        spliceIdx++;
      }
      prevIdx = nIdx;
    }
  }
  return {
    count: total,
    fa,
    fb,
    w,
    nearest,
    seg,
    phi,
    jump,
    seams,
    segOut,
    segCount,
    keptFrames,
    keptTravel,
  };
}

/** Every frame its own source frame: the timeline of a clip with no segments (one point). */
export function identityTimeline(F: number): Timeline {
  const fa = new Int32Array(F);
  for (let f = 0; f < F; f++) fa[f] = f;
  return {
    count: F,
    fa,
    fb: fa.slice(),
    w: new Float64Array(F),
    nearest: fa.slice(),
    seg: new Int32Array(F),
    phi: new Float64Array(F),
    jump: new Uint8Array(F),
    seams: [],
    segOut: new Int32Array(0),
    segCount: new Int32Array(0),
    keptFrames: new Int32Array(0),
    keptTravel: new Float64Array(0),
  };
}
