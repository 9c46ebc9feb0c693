/**
 * applyEdit: the one pure function the browser, the worker, the CLI and the tests call
 * (design §1–2, §5–6; issue 4). Three methods, one pipeline:
 *
 * - `footpath` (default): path-relative placement by arc length (identity when nothing moved),
 *   per segment the cycle count that minimises the residual (deleting or inserting general
 *   cycles at matching poses), a time warp for the rest, slerp seam blending, rigid foot plants
 *   with two-bone IK and root lowering.
 * - `paper`: §3.3 placement by uniform u, §3.4 detection, eq. (2) deletion, eq. (5)/(6)
 *   retiming, §3.6 plants — see paper.ts.
 * - `naive`: the footpath placement alone (the baseline).
 *
 * Everything derived from the Analysis alone is cached per Analysis (base.ts); an edit
 * recomputes only the root, the legs and the frames it touches. Inputs are never mutated.
 *
 * N (doc.params.controls) must equal analysis.params.controls: handles are indices into the
 * analysis's control points, so a different N means the caller re-analyses first.
 */
import type { Analysis } from '../analysis/types';
import type { EditDocument } from '../doc/types';
import {
  MIN_LAMBDA_LEG_FRACTION,
  computeMetrics,
  cycleAveragedPath,
  cycleSpeedRatios,
  inSpeedBand,
  SPEED_RATIO_BAND,
} from '../metrics/metrics';
import type { CycleSpeed, MotionMetrics } from '../metrics/types';
import { nodePositions } from '../motion/fk';
import type { NodeRef, Pose } from '../motion/types';
import { len2 } from '../math/vec';
import type { FootJoints } from '../gait/types';
import { editBase, type EditBase } from './base';
import { buildCurve } from './curve';
import { EditError } from './errors';
import { buildOutputMotion } from './output';
import {
  cyclesToDelete,
  lengthShrank,
  paperDeletion,
  slopeDetector,
  type PaperDeletion,
} from './paper';
import { aimLimitedContacts, footpathPlants, paperPlants, type PlantResult } from './plants';
import { limitRotationRate } from './seams';
import { SHARED_STRIDE_BAND, SHARED_STRIDE_BANDS, laidRatios, setRunAims } from './strides';
import { buildTimeline, identityTimeline, type SegmentPlan, type Timeline } from './timeline';
import type {
  AnyEditResult,
  ControlReport,
  EditReport,
  EditResult,
  SegmentReport,
  SpliceReport,
} from './types';
import { lazyRotationsIfLazy, translationSlots } from './assemble';
import { carriedFinePath, carriedHeadingScratch, lastEditTurns } from './carried';
import {
  placeFootpath,
  placePaper,
  rootTurnRoom,
  seamJoints,
  type Placed,
  type StandBodies,
} from './placeFrames';
import {
  LOCAL_STRIDE_BAND,
  TRIM_BAND,
  cumulativeArc,
  mapPlan,
  movedSegments,
  planGlobal,
  samePlan,
  segmentTravelRatios,
  untouchedRegion,
} from './plan';

/** Handles closer than this many λ (one step: half a cycle) apart → the dense-handles warning. */
export const DENSE_HANDLES_STEPS = 0.5;
/** Root this many leg lengths from the spline (cycle-averaged) → the poor-fit warning. */
export const POOR_FIT_LEGS = 0.3;
/**
 * The N×2 control points after the document's moves (a new array; the analysis is untouched).
 * @throws EditError for a handle outside [0, N), a repeated handle or a non-finite move.
 */
export function editedControlPoints(analysis: Analysis, doc: EditDocument): Float64Array {
  const P = analysis.path.controlPoints.slice();
  const N = P.length >> 1;
  const seen = new Set<number>();
  for (const mv of doc.moves) {
    if (!Number.isInteger(mv.index) || mv.index < 0 || mv.index >= N) {
      throw new EditError('handleOutOfRange', `handle ${mv.index} is outside [0, ${N})`, {
        handle: mv.index,
      });
    }
    if (seen.has(mv.index)) {
      throw new EditError('duplicateHandle', 'more than one move for this handle', {
        handle: mv.index,
      });
    }
    if (!Number.isFinite(mv.dx) || !Number.isFinite(mv.dz)) {
      throw new EditError('badMove', 'move displacement is not a finite number', {
        handle: mv.index,
      });
    }
    seen.add(mv.index);
    P[mv.index * 2] += mv.dx;
    P[mv.index * 2 + 1] += mv.dz;
  }
  return P;
}

/**
 * For in-place motion (analysis.inPlace), the first handle a move reshapes the path with
 * (`moved`: editedControlPoints), else null. The spline there only follows the root's sway
 * about one spot: reshaping it by a few centimetres swings the heading round (64° a frame
 * for a 3 cm move on an in-place Mixamo walk), while moving or turning every handle together
 * (rigid to 0.1 mm a metre of leg) only places the clip.
 */
export function reshapesInPlace(analysis: Analysis, moved: Float64Array): number | null {
  if (analysis.inPlace !== true) return null;
  const P = analysis.path.controlPoints;
  if (rigidMove(P, moved, 1e-4 * analysis.legLength)) return null;
  for (let i = 0; i < P.length; i++) if (moved[i] !== P[i]) return i >> 1;
  return null;
}

/**
 * True when `after` is `before` (N×2 handles) turned and translated as a whole, every handle
 * within `tolerance` (clip units; at least 1e-9 of the handles' extent): an edit that places
 * the clip without reshaping its path.
 */
export function rigidMove(before: Float64Array, after: Float64Array, tolerance = 0): boolean {
  const N = before.length >> 1;
  if (N <= 1) return true;
  // The handle farthest from handle 0 fixes the turn.
  let far = 0,
    extent = 0;
  for (let i = 1; i < N; i++) {
    const d = len2(before[i * 2] - before[0], before[i * 2 + 1] - before[1]);
    if (d > extent) {
      extent = d;
      far = i;
    }
  }
  const tol = Math.max(tolerance, 1e-9 * Math.max(extent, 1e-12));
  const ux = before[far * 2] - before[0],
    uz = before[far * 2 + 1] - before[1];
  const vx = after[far * 2] - after[0],
    vz = after[far * 2 + 1] - after[1];
  let c = 1,
    s = 0;
  if (extent > 0) {
    const scale = 1 / (extent * extent);
    c = (ux * vx + uz * vz) * scale;
    s = (ux * vz - uz * vx) * scale;
  }
  for (let i = 0; i < N; i++) {
    const px = before[i * 2] - before[0],
      pz = before[i * 2 + 1] - before[1];
    const x = after[0] + c * px - s * pz,
      z = after[1] + s * px + c * pz;
    if (len2(x - after[i * 2], z - after[i * 2 + 1]) > tol) return false;
  }
  return extent === 0 || Math.abs(Math.sqrt(c * c + s * s) - 1) * extent <= tol;
}

const inputMetricsCache = new WeakMap<Analysis, MotionMetrics>();

function inputMetrics(analysis: Analysis): MotionMetrics {
  let m = inputMetricsCache.get(analysis);
  if (!m) {
    m = computeMetrics({ motion: analysis.motion, analysis });
    inputMetricsCache.set(analysis, m);
  }
  return m;
}

/**
 * Milliseconds spent in each stage of the last edit run (diagnostics for `npm run bench`); an
 * applyEdit that compares cycle counts or layouts runs the stages more than once, the last
 * run's figures stay.
 */
export const lastStageMs: Record<string, number> = {};
let _stageT = 0;
function stage(name: string): void {
  const now = performance.now();
  lastStageMs[name] = now - _stageT;
  _stageT = now;
}

export interface ApplyEditOptions {
  /**
   * False: skip the output metrics (report.metrics.output = null) and the output foot
   * positions only they use — a drag preview; the motion and everything else are the same.
   */
  readonly outputMetrics?: boolean;
  /**
   * Where the output channel data goes: returns a Float64Array of exactly `length` elements,
   * whose old contents are all overwritten. The editor's worker hands back buffers the page is
   * done with — fresh memory costs a page fault per 4 KiB on first touch (≈ 11 ms for
   * cmu_01_01's 2.6 MB on this VM, where Chromium maps every large buffer anew).
   */
  readonly outputData?: (length: number) => Float64Array;
}

/** Applies an edit document to an analysed clip. Pure: neither input is modified. */
export function applyEdit(analysis: Analysis, doc: EditDocument): EditResult;
export function applyEdit(
  analysis: Analysis,
  doc: EditDocument,
  options: ApplyEditOptions,
): AnyEditResult;
export function applyEdit(
  analysis: Analysis,
  doc: EditDocument,
  options: ApplyEditOptions = {},
): AnyEditResult {
  const t0 = performance.now();
  const bodies = _standBodies && doc.method === 'footpath' && editBase(analysis).stands.length > 0;
  if (!bodies) return chooseCounts(analysis, doc, options, 0);
  // A standing body faces as its own stand frames say (placeFrames.headingLanding), a stand
  // at the clip's start or end that the edit stretches holding the turn the walk brings in.
  // That turns the plants' contacts with it, so it is kept only where it misses no target
  // and leaves no foot unreached; else the kept stands' bodies alone, then the plain
  // placement, are tried, and a later one is kept where it misses no target the earlier met
  // and misses fewer, or leaves fewer feet unreached (cmu_131_01, 8 handles, S-curve: turning
  // the kept stands' bodies strode a cycle at 1.106 beside 1.053; plain). The output metrics
  // judge, so a preview computes them too (once: a preview's own run would be a second).
  const first = chooseCounts(analysis, doc, { ...options, outputMetrics: true }, 2) as EditResult;
  let best = first;
  for (const mode of [1, 0] as const) {
    const score = targetScore(best);
    const misses = best.report.metrics.output.reach.frames;
    if (score.missed === 0 && misses === 0) break;
    const other = chooseCounts(analysis, doc, {}, mode) as EditResult;
    const otherScore = targetScore(other);
    const otherMisses = other.report.metrics.output.reach.frames;
    if (
      (otherScore.missed & ~score.missed) === 0 &&
      (otherScore.missed !== score.missed || otherMisses < misses)
    )
      best = other;
  }
  if (best === first && options.outputMetrics !== false) return first;
  const metrics =
    options.outputMetrics === false
      ? { input: best.report.metrics.input, output: null }
      : best.report.metrics;
  return { ...best, report: { ...best.report, metrics, ms: performance.now() - t0 } };
}

/** applyEdit with the given stand bodies: the cycle counts beside the residual's. */
function chooseCounts(
  analysis: Analysis,
  doc: EditDocument,
  options: ApplyEditOptions,
  bodies: StandBodies,
): AnyEditResult {
  const t0 = performance.now();
  const choosing = _altCounts && doc.method === 'footpath' && analysis.lambda !== null;
  const first = editOnce(analysis, doc, options, null, choosing, bodies);
  if (!choosing) return first;
  // The count of whole cycles nearest the residual is not always one the carried path can
  // hold: where its length lies in an out-and-back excursion no cycle reaches its chord,
  // and squeezing the gaps to fit an inserted cycle moves the cycles into it (cmu_131_01,
  // 6 handles: every cycle at 0.64, the walk 1.5 m short of the path's end). Where a cycle
  // lands outside the speed band, the counts either side are edited too, and one is kept
  // that strides better (stridesBetter) and misses none of issue 4's targets the first
  // met (but the path fit, by less than the first misses the band: tradesNoTarget), with at
  // most ALT_COUNT_MISSES more IK misses and no stand gliding more than STAND_GLIDE_MAX, or
  // STAND_GLIDE_SLACK times the first's (a stretched stand is the other way to fill a path).
  // Missing fewer targets is not enough: two inserted cycles on cmu_131_01 (4 handles, one
  // moved 35 cm) fitted the path to 4.28 cm instead of 5.19 and strode 0.57 instead of 0.78.
  // Only failing edits pay; a preview chooses as the full edit does.
  if (cyclesInBand(analysis, first.rootPath, first.report.frameMap)) return first;
  const withMetrics = options.outputMetrics !== false;
  // A preview computed its metrics where a cycle left the band (editOnce's `offBandMetrics`).
  const full =
    first.report.metrics.output !== null
      ? (first as EditResult)
      : (editOnce(analysis, doc, {}, null, false, bodies) as EditResult);
  const total = full.report.segments.reduce((n, s) => n + s.cyclesDeleted - s.cyclesInserted, 0);
  const glide = standGlide(analysis, full);
  const misses = full.report.metrics.output.reach.frames;
  let best = full;
  let bestScore = targetScore(full);
  let bestTotal = total;
  /** Edits with `t` whole cycles and keeps it where it does better; true when kept. */
  const tryCount = (t: number): boolean => {
    const alt = editOnce(analysis, doc, {}, t, false, bodies) as EditResult;
    const altScore = targetScore(alt);
    if (
      alt.report.metrics.output.reach.frames <=
        misses + ALT_COUNT_MISSES * 2 * alt.report.framesOut &&
      standGlide(analysis, alt) <= Math.max(STAND_GLIDE_SLACK * glide, STAND_GLIDE_MAX) &&
      tradesNoTarget(altScore, bestScore) &&
      stridesBetter(altScore, bestScore)
    ) {
      best = alt;
      bestScore = altScore;
      bestTotal = t;
      return true;
    }
    return false;
  };
  tryCount(total - 1);
  tryCount(total + 1);
  // Where a count beside the residual's did better, the next ones that way may do better
  // still (the sample, 12 handles, four pulled 0.5–2.4 m: the count beside the residual's
  // strode 0.88–1.09, the next one every cycle within 0.99–1.05). Random five sets: edits
  // with every cycle in band 2135 → 2148 of 2205, cycles off the band 159 → 129.
  if (_furtherCounts && bestTotal !== total) {
    const dir = bestTotal > total ? 1 : -1;
    for (let k = 0; k < ALT_COUNT_STEPS && bestScore.excess > 0; k++)
      if (!tryCount(bestTotal + dir)) break;
  }
  // A preview's report has no output metrics, whichever run computed them.
  const asAsked = (r: AnyEditResult, ms: number): AnyEditResult => {
    const { input, output } = r.report.metrics;
    const metrics = withMetrics || output === null ? r.report.metrics : { input, output: null };
    return { ...r, report: { ...r.report, metrics, ms } };
  };
  return asAsked(best === full ? first : best, performance.now() - t0);
}

/** The speed ratio of every cycle of an output ground path (the metric's cycles). */
function outputCycleSpeeds(
  analysis: Analysis,
  ground: Float64Array,
  frameMap: ArrayLike<number>,
): CycleSpeed[] {
  const minLambda = MIN_LAMBDA_LEG_FRACTION * analysis.legLength;
  return cycleSpeedRatios(ground, frameMap, analysis.cycles, minLambda);
}

/** The largest |ln ratio| of the cycles (0 without one). */
function worstStride(speeds: readonly CycleSpeed[]): number {
  let worst = 0;
  for (const c of speeds) worst = Math.max(worst, Math.abs(Math.log(c.ratio)));
  return worst;
}

/** Σ over the cycles of how far each strides beyond the speed band (|ln| past its edge). */
function bandExcess(speeds: readonly CycleSpeed[]): number {
  let excess = 0;
  for (const c of speeds) {
    if (c.ratio < 1 - SPEED_RATIO_BAND) excess += Math.log((1 - SPEED_RATIO_BAND) / c.ratio);
    else if (c.ratio > 1 + SPEED_RATIO_BAND) excess += Math.log(c.ratio / (1 + SPEED_RATIO_BAND));
  }
  return excess;
}

/** True when every cycle of an output ground path is within inSpeedBand. */
function cyclesInBand(
  analysis: Analysis,
  ground: Float64Array,
  frameMap: ArrayLike<number>,
): boolean {
  return outputCycleSpeeds(analysis, ground, frameMap).every((c) => inSpeedBand(c.ratio));
}

/**
 * Whether another cycle count's targets may replace the kept one's: it misses none the kept
 * one met, or (`setPathFitTrade`) only the path fit, by less than the kept one's worst cycle
 * misses the band — each measured against its own target (|ln ratio| / ln 1.1, mean fit /
 * 5 cm). cmu_16_11, 6 handles, three moved: every cycle at 1.07 for a fit of 5.86 cm, kept
 * before it were strides of 0.80–0.93 for 4.75 cm.
 */
function tradesNoTarget(alt: TargetScore, kept: TargetScore): boolean {
  const newlyMissed = alt.missed & ~kept.missed;
  if (newlyMissed === 0) return true;
  return _pathFitTrade && newlyMissed === MISSED_PATH_FIT && alt.severity < kept.severity;
}

/** targetScore's bit for the path fit (mean beyond PATH_FIT_CM). */
const MISSED_PATH_FIT = 8;
/** Issue 4's path target: the output root path within 5 cm (mean) of the edited curve. */
const PATH_FIT_CM = 5;

/** How a run's cycles stride: its worst cycle's |ln ratio| and bandExcess. */
interface StrideScore {
  readonly worst: number;
  readonly excess: number;
}

interface TargetScore extends StrideScore {
  /** Bits of the targets missed: 1 speed band, 2 skate, 4 seams, MISSED_PATH_FIT path fit. */
  readonly missed: number;
  /** The larger of the worst cycle and the path fit, each over its target. */
  readonly severity: number;
}

/**
 * Whether another cycle count strides better than the kept one: less striding beyond the band
 * over all its cycles, its worst cycle at most the band's width (ln 1.1) further off. The
 * worst alone preferred squeezing every cycle: the sample, 12 handles, three pulled 2.4–3 m,
 * kept all 16 cycles at 0.66–0.81 over 12 at 0.99–1.00 and three at 0.64–0.75; the sum
 * alone took cmu_131_01 (7 handles) from 0.56–0.69 to a cycle at 0.46.
 */
function stridesBetter(alt: StrideScore, kept: StrideScore): boolean {
  if (!_stridesSummed) return alt.worst < kept.worst - 1e-9;
  return alt.excess < kept.excess - 1e-9 && alt.worst < kept.worst + Math.log(1 + SPEED_RATIO_BAND);
}

/**
 * Which of issue 4's targets an edit misses, one bit each (1 a cycle outside the speed band,
 * 2 skate above the input's, 4 a seam above the input's largest per-frame change, 8 the
 * path more than 5 cm off), and how its cycles stride. Another cycle count is kept only
 * where it misses no target the first one met but the path fit (tradesNoTarget): no trading
 * a stride for a skate.
 */
function targetScore(r: EditResult): TargetScore {
  const { input, output } = r.report.metrics;
  let missed = 0,
    worst = 0;
  if (output.speedRatio) {
    const { min, max } = output.speedRatio;
    if (!inSpeedBand(min) || !inSpeedBand(max)) missed |= 1;
    worst = Math.max(-Math.log(min), Math.log(max));
  }
  if (output.skate.meanCm > input.skate.meanCm + 1e-9) missed |= 2;
  if (output.poseMaxDeltaDeg > input.poseMaxDeltaDeg + 1e-6) missed |= 4;
  const fit = output.pathFidelity?.meanCm ?? 0;
  if (fit > PATH_FIT_CM) missed |= MISSED_PATH_FIT;
  const severity = Math.max(worst / Math.log(1 + SPEED_RATIO_BAND), fit / PATH_FIT_CM);
  return { missed, worst, severity, excess: bandExcess(output.cycleSpeeds ?? []) };
}

/**
 * One edit: applyEdit with the plan's whole-cycle count forced to `forcedTotal` (> 0
 * deletes; null: the residual's). `offBandMetrics`: a preview computes the output metrics
 * anyway where a cycle lands outside the speed band (applyEdit then compares counts by them).
 */
function editOnce(
  analysis: Analysis,
  doc: EditDocument,
  options: ApplyEditOptions,
  forcedTotal: number | null,
  offBandMetrics = false,
  standBodies: StandBodies = 0,
): AnyEditResult {
  let withMetrics = options.outputMetrics !== false;
  const t0 = performance.now();
  _stageT = t0;
  if (doc.params.controls !== analysis.params.controls) {
    throw new EditError(
      'controlsMismatch',
      `the document has ${doc.params.controls} handles, the analysis ${analysis.params.controls}: re-analyse with the document's parameters`,
    );
  }
  const moved = editedControlPoints(analysis, doc);
  const reshapes = reshapesInPlace(analysis, moved);
  if (reshapes !== null) {
    throw new EditError(
      'noTravel',
      'the clip moves in place (its root does not travel): there is no path to edit',
      { handle: reshapes },
    );
  }
  const base = editBase(analysis);
  const warnings: string[] = [];
  const method = doc.method;
  const edited = buildCurve(moved, analysis.params.tension, base.curve);
  const S = base.segStart.length;
  const lambda = analysis.lambda;

  if (S > 0 && analysis.legLength > 0 && base.maxSlowOffset > POOR_FIT_LEGS * analysis.legLength) {
    // Path-relative placement carries that offset through the edit; far from the curve it
    // swings with every change of the curve's heading (design §2.1 assumes a root near it).
    warnings.push(
      `the ${base.curve.count}-handle spline passes up to ${(base.maxSlowOffset * analysis.cmPerUnit).toFixed(0)} cm ` +
        `from the walk's cycle-averaged path, and an edit swings that offset round with the ` +
        `spline's heading: more handles fit it closer ("fit handles to the walk", --controls auto)`,
    );
  }
  const meanSegment = S > 0 ? base.curve.lengths.reduce((a, b) => a + b, 0) / S : 0;
  if (lambda !== null && analysis.inPlace !== true && meanSegment < DENSE_HANDLES_STEPS * lambda) {
    // Handles closer than a step follow the body's sway: an edit bends the path within a
    // step, and the body must turn as sharply (dense handles on bandai2's 102-frame turn:
    // hips at 21° a frame against the input's 17°).
    warnings.push(
      `${base.curve.count} handles put one every ${(meanSegment * analysis.cmPerUnit).toFixed(0)} cm of path, ` +
        `closer than a step (${(0.5 * lambda * analysis.cmPerUnit).toFixed(0)} cm): the spline follows the sway, ` +
        'so a drag bends the walk within a step; fewer handles edit more smoothly',
    );
  }
  if (method !== 'naive') {
    if (!base.legs) warnings.push('no feet found: foot plants skipped');
    if (lambda === null || analysis.cycles.length === 0) {
      warnings.push('no motion cycles (λ unknown): no cycles deleted or inserted, retiming only');
    }
  }

  const lengthsBefore = base.curve.lengths;
  const lengthsAfter = edited.lengths;
  const slopeFired =
    S > 0 && base.frames > 0
      ? slopeDetector(base, edited, analysis.params.slopeWindow, lengthsBefore, lengthsAfter)
      : [];
  const segments: SegmentReport[] = [];
  const splices: SpliceReport[] = [];
  let placed: Placed;
  let carried: Float64Array | null = null;
  let plants: PlantResult;
  let feetStale: Uint8Array | null = null;
  let rootPath: Float64Array | null = null; // F'×2: the root's ground path (groundPath)

  if (method === 'paper') {
    const deletions: PaperDeletion[] = [];
    for (let k = 0; k < S; k++) {
      if (!lengthShrank(lengthsBefore[k], lengthsAfter[k]) || lambda === null) continue;
      const wanted = cyclesToDelete(lengthsBefore[k], lengthsAfter[k], lambda);
      const d = paperDeletion(base, k, wanted);
      if (d.cycles < wanted) {
        warnings.push(
          `segment ${k}: eq. (2) asks for ${wanted} cycles, ${d.cycles} general cycles fit`,
        );
      }
      deletions.push(d);
    }
    placed = placePaper(base, edited, deletions);
    plants = paperPlants(base, placed.tl, placed.pose, placed.flags);
    const arc = analysis.path.arcLength;
    for (let k = 0; k < S; k++) {
      const d = deletions.find((x) => x.segment === k);
      const removed = d && d.F > d.E ? arc[d.F] - arc[d.E] : 0;
      segments.push(
        segmentReport(
          base,
          k,
          lengthsBefore[k],
          lengthsAfter[k],
          d?.cycles ?? 0,
          0,
          removed,
          0,
          slopeFired[k],
        ),
      );
      if (d && d.F > d.E) {
        let out = 0;
        while (out < placed.tl.count && placed.tl.fa[out] < d.F) out++;
        splices.push({
          kind: 'deleted',
          segment: k,
          sourceStart: d.E,
          sourceEnd: d.F,
          outputFrame: out,
        });
      }
    }
  } else {
    const anyMoved = moved.some((v, i) => v !== base.curve.points[i]);
    // In-place motion is only ever placed whole (rigidMove): its feet slide on a treadmill,
    // and pinning them would stretch the legs; the placed input is the answer.
    const reshaped = anyMoved && analysis.inPlace !== true;
    const carriedCS = S > 0 ? carriedHeadingScratch(base.frames) : null;
    carried = carriedCS !== null ? carriedFinePath(base, edited, carriedCS) : null;
    const carriedArc = carried !== null && anyMoved ? cumulativeArc(carried) : null;
    /**
     * The plan, the landing and the placement; `sharedBand` 0 leaves the shared
     * stride layout out of the landing (strides.equaliseStrides).
     */
    const planAndPlace = (sharedBand: number, forcedTotal: number | null = null) => {
      let planWarnings: string[] = [];
      let global =
        method === 'footpath' && carriedArc !== null
          ? planGlobal(base, carriedArc, planWarnings, undefined, forcedTotal)
          : null;
      let tl: Timeline;
      let shift: Float64Array | null = null;
      let land: Float64Array | null = null;
      let timeScale = global !== null ? global.timeScale : 1;
      let shared = false;
      const mapWarnings: string[] = [];
      if (global === null || carried === null || carriedArc === null || carriedCS === null) {
        // naive, or nothing moved: every frame kept in place (identity when nothing moved).
        const plans: SegmentPlan[] = [];
        for (let k = 0; k < S; k++)
          plans.push({ splices: [], outFrames: base.segEnd[k] - base.segStart[k] });
        tl = S > 0 ? buildTimeline(base, plans) : identityTimeline(base.frames);
      } else {
        const ends = movedSegments(base, moved);
        let mapped = mapPlan(base, global, carried, carriedArc, carriedCS, ends, sharedBand);
        // The whole clip shares the change although an end is untouched: plan the splices and
        // trims on the path between the untouched ends alone, and keep that plan when its
        // landing keeps the ends with the cycles as close to their λ.
        const region = untouchedRegion(base, ends);
        if (!mapped.map.endsWhole && region !== null && forcedTotal === null) {
          const regionWarnings: string[] = [];
          const plan = planGlobal(base, carriedArc, regionWarnings, region);
          // Only a plan that absorbs the change there (whole cycles and trims, the stride
          // within the trim band) is worth its cost; else the stand or the cycles would stretch.
          if (Math.abs(Math.log(plan.stretch)) <= TRIM_BAND && !samePlan(plan, global)) {
            const other = mapPlan(base, plan, carried, carriedArc, carriedCS, ends, sharedBand);
            if (
              other.map.endsWhole &&
              other.map.worst <= Math.max(mapped.map.worst, LOCAL_STRIDE_BAND)
            ) {
              mapped = other;
              global = plan;
              planWarnings = regionWarnings;
            }
          }
        }
        tl = mapped.tl;
        timeScale = mapped.timeScale;
        mapWarnings.push(...planWarnings, ...mapped.warnings);
        shift = mapped.map.shift;
        land = mapped.map.land;
        shared = mapped.map.shared;
      }
      stage('plan');
      const placedNow = placeFootpath(
        base,
        edited,
        tl,
        moved,
        method === 'footpath',
        shift,
        method === 'footpath' && reshaped && S > 0,
        carried !== null ? lastEditTurns().turn : null,
        land,
        method === 'footpath'
          ? rootTurnRoom(base, (inputMetrics(analysis).poseMaxDeltaDeg * Math.PI) / 180)
          : null,
        method === 'footpath' ? standBodies : 0,
        method === 'footpath' ? carriedCS : null,
      );
      if (method === 'footpath' && reshaped)
        limitRootRate(base, placedNow, inputMetrics(analysis).poseMaxDeltaDeg);
      stage('place');
      let plantsNow: PlantResult = { unreachable: 0, maxMiss: 0, maxDrop: 0 };
      let stale: Uint8Array | null = null;
      if (method === 'footpath') {
        plantsNow = footpathPlants(
          base,
          tl,
          placedNow.pose,
          placedNow.xf,
          placedNow.flags,
          reshaped,
        );
        // F': the frames rate limiting changes after the plants computed the feet.
        stale = staleScratch(tl.count);
        if (reshaped) limitRates(base, placedNow, inputMetrics(analysis).poseMaxDeltaDeg, stale);
      }
      stage('plants');
      return {
        global,
        tl,
        timeScale,
        warnings: mapWarnings,
        placed: placedNow,
        plants: plantsNow,
        stale,
        shared,
        land,
      };
    };
    // The shared layout spreads what whole cycles leave within its band as laid; where
    // placement and the plants (a root far off the curve swung round, the turn limit, the root
    // moved for reach) put a cycle outside the speed band instead, the next narrower band is
    // tried, then the plan's own landing (band 0). (Until 2026-12-21 one band of 5 %, left
    // beyond TRIM_BAND, 8 %: Walk-In-Circle "shorten 20 %" kept its last step at 0.68 for a
    // cycle at 0.91.)
    const bands = _sharedFallback ? [...SHARED_STRIDE_BANDS, 0] : [SHARED_STRIDE_BAND];
    let band = bands[0];
    let run = planAndPlace(band, forcedTotal);
    let ground = groundPath(run.placed.rootWorld, run.plants.rootShift, run.tl.count);
    for (let b = 1; b < bands.length && run.shared; b++) {
      if (cyclesInBand(analysis, ground, run.tl.nearest)) break;
      band = bands[b];
      run = planAndPlace(band, forcedTotal);
      ground = groundPath(run.placed.rootWorld, run.plants.rootShift, run.tl.count);
    }
    // The layout lays each cycle's chord on the root as landed (strides.landedRoot), which
    // leaves out the seam blends, the pop smoothing and the root moved for reach. Where those
    // put a cycle off the speed band, the landing is laid once more with each cycle aiming at
    // λ × laid / placed, and kept where its worst cycle lies nearer its λ with no more feet
    // left unreached (random five sets: cycles in band 2092 → 2121 of 2205).
    if (
      _strideAims &&
      run.land !== null &&
      carried !== null &&
      carriedCS !== null &&
      !cyclesInBand(analysis, ground, run.tl.nearest)
    ) {
      const laid = laidRatios(base, run.tl, carried, carriedCS, run.land);
      const speeds = outputCycleSpeeds(analysis, ground, run.tl.nearest);
      const aims = new Map<number, number>();
      for (const c of speeds) {
        const p = laid.get(c.outputStart);
        if (p !== undefined && c.ratio > 0 && Math.abs(Math.log(c.ratio / p)) > STRIDE_AIM_MIN)
          aims.set(c.outputStart, p / c.ratio);
      }
      if (aims.size > 0) {
        const first = run;
        setRunAims(aims);
        try {
          run = planAndPlace(band, forcedTotal);
        } finally {
          setRunAims(null);
        }
        const aimed = groundPath(run.placed.rootWorld, run.plants.rootShift, run.tl.count);
        const aimedSpeeds = outputCycleSpeeds(analysis, aimed, run.tl.nearest);
        const better =
          worstStride(aimedSpeeds) < worstStride(speeds) - 1e-9 &&
          run.plants.unreachable <= first.plants.unreachable;
        if (better) ground = aimed;
        else {
          // The placement scratch now holds the aimed run: place the first one again.
          run = planAndPlace(band, forcedTotal);
          ground = groundPath(run.placed.rootWorld, run.plants.rootShift, run.tl.count);
        }
      }
    }
    rootPath = ground;
    if (!withMetrics && offBandMetrics)
      withMetrics = !cyclesInBand(analysis, ground, run.tl.nearest);
    const { global, tl, timeScale } = run;
    placed = run.placed;
    plants = run.plants;
    feetStale = run.stale;
    warnings.push(...run.warnings);
    // Each splice belongs to the edited segment its seam lands on; trims to the end they cut.
    const deleted = new Int32Array(S),
      inserted = new Int32Array(S);
    const removed = new Float64Array(S),
      added = new Float64Array(S);
    for (const seam of tl.seams) {
      const k = S > 0 ? tl.seg[Math.min(seam.output, tl.count - 1)] : 0;
      const sp = seam.splice;
      if (sp.kind === 'deleted') {
        deleted[k] += sp.cycles;
        removed[k] += sp.travel;
      } else {
        inserted[k] += sp.cycles;
        added[k] += sp.travel;
      }
      splices.push({
        kind: sp.kind === 'inserted' ? 'inserted' : 'deleted',
        segment: k,
        sourceStart: sp.start,
        sourceEnd: sp.end,
        outputFrame: seam.output,
      });
    }
    for (const sp of global?.splices ?? []) {
      if (sp.kind !== 'trimmed') continue;
      const head = sp.start === 0;
      const k = head ? 0 : S - 1;
      removed[k] += sp.travel;
      splices.push({
        kind: 'deleted',
        trim: head ? 'head' : 'tail',
        segment: k,
        sourceStart: sp.start,
        sourceEnd: sp.end,
        outputFrame: head ? 0 : tl.count - 1,
      });
    }
    splices.sort((x, y) => x.outputFrame - y.outputFrame || x.sourceStart - y.sourceStart);
    const travelRatios = global !== null ? segmentTravelRatios(base, tl, ground, S) : null;
    for (let k = 0; k < S; k++) {
      segments.push(
        segmentReport(
          base,
          k,
          lengthsBefore[k],
          lengthsAfter[k],
          deleted[k],
          inserted[k],
          removed[k],
          added[k],
          slopeFired[k],
          timeScale,
          travelRatios !== null ? travelRatios[k] : undefined,
        ),
      );
    }
  }

  const { tl, pose, flags, rootWorld } = placed;
  const legJoints = base.legs ? base.legs.map((l) => [l.hip, l.knee, l.ankle]) : [];
  const motion = buildOutputMotion(
    analysis.motion,
    base.layout,
    pose,
    tl.nearest,
    flags,
    legJoints,
    base.motionRoot,
    tl,
    options.outputData,
  );
  stage('write');
  rootPath ??= groundPath(rootWorld, plants.rootShift, tl.count);
  const editedCurve = S > 0 ? (carried ?? carriedFinePath(base, edited)) : moved.slice();
  const footPositions =
    withMetrics && base.legs
      ? outputFeet(base, pose, base.legs, plants.feet, plants.feet ? feetStale : null)
      : undefined;
  const frameMap: number[] = [];
  for (let o = 0; o < tl.count; o++) frameMap.push(tl.nearest[o]);
  stage('feet');
  const metricsIn = inputMetrics(analysis);
  const metricsOut = withMetrics
    ? computeMetrics({
        motion,
        pose,
        analysis,
        frameMap,
        targetCurve: S > 0 ? swayFree(editedCurve, analysis) : editedCurve,
        footPositions,
        reach: { frames: plants.unreachable, maxMiss: plants.maxMiss },
        fixedTranslations: translationSlots(base).fixed,
        lazyRotations: lazyRotationsIfLazy(base, placed.lazy, tl, flags.blended),
      })
    : null;
  stage('metrics');
  if (plants.unreachable > 0) {
    warnings.push(`${plants.unreachable} leg-frames could not reach their foot target`);
  }
  // From the root's ground path, not the metrics: a preview without them warns alike.
  const offStride = offStrideWarning(
    outputCycleSpeeds(analysis, rootPath, tl.nearest),
    analysis.motion.frameTime,
  );
  if (offStride !== null) warnings.push(offStride);
  const controls: ControlReport[] = [];
  for (let i = 0; i < base.curve.count; i++) {
    controls.push({
      index: i,
      frame: base.controlFrames[i],
      before: [base.curve.points[i * 2], base.curve.points[i * 2 + 1]],
      after: [moved[i * 2], moved[i * 2 + 1]],
    });
  }
  const report: EditReport<MotionMetrics | null> = {
    method,
    framesIn: base.frames,
    framesOut: tl.count,
    frameMap,
    controls,
    segments,
    splices,
    metrics: { input: metricsIn, output: metricsOut },
    warnings: [...warnings],
    ms: performance.now() - t0,
  };
  return { motion, report, rootPath, editedCurve };
}

/** Most cycles the off-stride warning names, worst first. */
export const OFF_STRIDE_LISTED = 3;

/**
 * The warning for the output cycles whose speed ratio leaves the band (inSpeedBand),
 * worst first with where they play, so the animator sees which steps the edit stretched or
 * squeezed (the metrics panel shows only the range); null when every cycle is within it.
 */
export function offStrideWarning(cycles: readonly CycleSpeed[], frameTime: number): string | null {
  const off = cycles.filter((c) => !inSpeedBand(c.ratio));
  if (off.length === 0) return null;
  off.sort((a, b) => Math.abs(Math.log(b.ratio)) - Math.abs(Math.log(a.ratio)));
  const at = (o: number) => (o * frameTime).toFixed(2);
  // Rounded away from 1, so a ratio just outside the band never reads as its edge.
  const shown = (r: number) => (r < 1 ? Math.floor(r * 100) : Math.ceil(r * 100)) / 100;
  const listed = off
    .slice(0, OFF_STRIDE_LISTED)
    .map((c) => `×${shown(c.ratio).toFixed(2)} at ${at(c.outputStart)}–${at(c.outputEnd)} s`);
  if (off.length > OFF_STRIDE_LISTED) listed.push(`${off.length - OFF_STRIDE_LISTED} more`);
  const pct = Math.round(SPEED_RATIO_BAND * 100);
  return (
    `${off.length} cycle${off.length === 1 ? ' strides' : 's stride'} beyond ±${pct} % of ` +
    `${off.length === 1 ? 'its' : 'their'} source: ${listed.join(', ')}`
  );
}

/** The root's ground path (x, z) per output frame, F'×2: placed, plus the plants' move for reach. */
function groundPath(rootWorld: Float64Array, shift: Float64Array | undefined, Fo: number) {
  const out = new Float64Array(Fo * 2); // F'×2, i = o*2
  for (let o = 0; o < Fo; o++) {
    out[o * 2] = rootWorld[o * 3] + (shift ? shift[o * 2] : 0);
    out[o * 2 + 1] = rootWorld[o * 3 + 2] + (shift ? shift[o * 2 + 1] : 0);
  }
  return out;
}

/** The most a stand before the first or after the last cycle may travel, × its source's. */
const STAND_GLIDE_MAX = 2.5;
/**
 * Where the first edit's stand already glides more, how much more another cycle count may
 * make it (cmu_131_01, 6 handles: 2.34× → 2.63× for every cycle at 1.01–1.02 from 0.68–0.75).
 */
const STAND_GLIDE_SLACK = 1.25;

/**
 * The root's ground travel over the frames before the clip's first cycle, and over those
 * after its last, each over its source's travel (the fine path's arc) there: the larger, or
 * 0 without cycles or where the source stands still (< 1 % of a leg).
 */
function standGlide(analysis: Analysis, r: AnyEditResult): number {
  const { cycles } = analysis;
  if (cycles.length === 0) return 0;
  const arc = analysis.path.arcLength;
  const F = analysis.motion.frameCount;
  const ground = r.rootPath;
  const map = r.report.frameMap;
  const first = Math.min(...cycles.map((c) => c.start));
  const last = Math.max(...cycles.map((c) => c.end));
  const tiny = 0.01 * analysis.legLength;
  let head = 0,
    tail = 0;
  for (let o = 1; o < map.length; o++) {
    const step = len2(ground[o * 2] - ground[o * 2 - 2], ground[o * 2 + 1] - ground[o * 2 - 1]);
    if (map[o] <= first) head += step;
    else if (map[o - 1] >= last) tail += step;
  }
  const headSrc = arc[Math.min(first, F - 1)] - arc[0];
  const tailSrc = arc[F - 1] - arc[Math.min(last, F - 1)];
  return Math.max(headSrc > tiny ? head / headSrc : 0, tailSrc > tiny ? tail / tailSrc : 0);
}

function segmentReport(
  base: EditBase,
  k: number,
  L: number,
  Ln: number,
  deleted: number,
  inserted: number,
  removedTravel: number,
  addedTravel: number,
  slope: boolean | undefined,
  timeScale = 1,
  landedRatio?: number,
): SegmentReport {
  const T = base.segTravel[k];
  const keptTravel = T - removedTravel + addedTravel;
  const Lkept = T > 0 ? (L * keptTravel) / T : L;
  const detected: ('length' | 'slope')[] = [];
  if (lengthShrank(L, Ln)) detected.push('length');
  if (slope) detected.push('slope');
  return {
    from: k,
    to: k + 1,
    lengthBefore: L,
    lengthAfter: Ln,
    cyclesDeleted: deleted,
    cyclesInserted: inserted,
    speedRatio: landedRatio ?? (Lkept > 0 ? Ln / Lkept : 1),
    timeScale,
    detected,
  };
}

let _sharedFallback = true;
/**
 * Test hook: false keeps the shared stride layout's landing even where placement puts a
 * cycle beyond TRIM_BAND (applyEdit's fallback to the plan's own landing off).
 */
export function setSharedFallback(on: boolean): void {
  _sharedFallback = on;
}

/** How many counts further another cycle count is tried while each one strides better. */
const ALT_COUNT_STEPS = 2;

/** More leg-frames (a fraction of all) a cycle count beside the residual's may leave unreached. */
const ALT_COUNT_MISSES = 0.01;

let _strideAims = true;
/** Test hook: false keeps the first landing however far placement put a cycle off its chord. */
export function setStrideAims(on: boolean): void {
  _strideAims = on;
}
/** A cycle placed this far (|ln|) from its laid chord gets its own aim in the second landing. */
const STRIDE_AIM_MIN = 0.01;

let _standBodies = true;
/** Test hook: false places standing bodies by the landing's slide heading (as before 2026-12-21). */
export function setStandBodies(on: boolean): void {
  _standBodies = on;
}

let _stridesSummed = true;
/** Test hook: false compares another cycle count's strides by the worst cycle alone. */
export function setSummedStrides(on: boolean): void {
  _stridesSummed = on;
}

let _furtherCounts = true;
/** Test hook: false tries only the cycle counts next to the residual's. */
export function setFurtherCounts(on: boolean): void {
  _furtherCounts = on;
}

let _pathFitTrade = true;
/** Test hook: false never lets another cycle count miss a target the first met. */
export function setPathFitTrade(on: boolean): void {
  _pathFitTrade = on;
}

let _altCounts = true;
/** Test hook: false keeps the residual's cycle count however its cycles land. */
export function setAlternativeCounts(on: boolean): void {
  _altCounts = on;
}

/**
 * The edited curve with the sway removed the same way the metric removes it from the output
 * root (a centred window of one mean cycle, metrics.cycleAveragedPath): path fidelity then
 * compares like with like, and the naive method (whose root IS the carried path) scores 0.
 */
function swayFree(curve: Float64Array, analysis: Analysis): Float64Array {
  const cycles = analysis.cycles;
  let sum = 0;
  for (const c of cycles) sum += c.end - c.start;
  const window = cycles.length > 0 ? Math.max(1, Math.round(sum / cycles.length)) : 1;
  // Leading frames before firstFrame (a synthetic T-pose) are not motion (as in the metric).
  const first = Math.min(analysis.firstFrame ?? 0, (curve.length >> 1) - 1);
  const motionPart = curve.subarray(Math.max(0, first) * 2);
  return cycleAveragedPath(new Float64Array(motionPart.length), motionPart, window);
}

let _active = new Uint8Array(0);
let _touched = new Uint8Array(0); // limitRates' clamp flags (grow-only, with _active)

/**
 * Keeps every rewritten frame's joint steps within the input's own largest per-frame rotation
 * change (issue 4 seams target): leg joints where IK ran, every blended joint at seams.
 */
function limitRates(base: EditBase, placed: Placed, inputMaxDeg: number, stale: Uint8Array): void {
  const { pose, flags } = placed;
  const Fo = pose.frameCount;
  const J = base.joints;
  const cap = (inputMaxDeg * Math.PI) / 180;
  if (!(cap > 0) || Fo < 2) return;
  if (_active.length < Fo) {
    _active = new Uint8Array(Fo + (Fo >> 2));
    _touched = new Uint8Array(Fo + (Fo >> 2));
  }
  const active = _active.subarray(0, Fo);
  const touched = _touched.subarray(0, Fo);
  if (base.legs) {
    for (let s = 0; s < 2; s++) {
      const leg = base.legs[s];
      for (let o = 0; o < Fo; o++) active[o] = flags.legChanged[o * 2 + s] | flags.blended[o];
      touched.fill(0);
      const joints = Int32Array.of(leg.hip, leg.knee, leg.ankle);
      if (limitRotationRate(pose.lrot, Fo, J, joints, cap, active, touched) > 0) {
        aimLimitedContacts(base, placed.tl, pose, s, touched, cap);
        for (let o = 0; o < Fo; o++) {
          if (touched[o]) {
            flags.legChanged[o * 2 + s] = 1;
            stale[o] = 1;
          }
        }
      }
    }
  }
  touched.fill(0);
  if (limitRotationRate(pose.lrot, Fo, J, seamJoints(base), cap, flags.blended, touched) > 0) {
    for (let o = 0; o < Fo; o++) stale[o] |= touched[o];
  }
}

/**
 * The motion root's rotation steps within the input's largest per-frame rotation change, on
 * the frames placement rewrote, before the plants read it. The turn room (rootTurnRoom)
 * bounds the heading's part, assuming the heading and the root's own rotation compose
 * exactly; slerped against a reference that swings fast between source frames (16 handles on
 * bandai2's turn) the hips still stepped 17.36° against the input's 17.2°.
 */
function limitRootRate(base: EditBase, placed: Placed, inputMaxDeg: number): void {
  const { pose, flags } = placed;
  const Fo = pose.frameCount;
  const cap = (inputMaxDeg * Math.PI) / 180;
  if (!(cap > 0) || Fo < 2) return;
  const touched = staleScratch(Fo); // reused: limitRates zeroes it again after the plants
  limitRotationRate(
    pose.lrot,
    Fo,
    base.joints,
    Int32Array.of(base.motionRoot),
    cap,
    flags.rootChanged,
    touched,
  );
}

let _stale = new Uint8Array(0);

/** limitRates' record of the frames it changed (F', zeroed; grow-only scratch). */
function staleScratch(Fo: number): Uint8Array {
  if (_stale.length < Fo) _stale = new Uint8Array(Fo + (Fo >> 2));
  const v = _stale.subarray(0, Fo);
  v.fill(0);
  return v;
}

/**
 * Output foot positions F'×4×3 in the layout of Analysis.footPositions: the plants' own
 * (`planted`, the solved ankles) with the frames rate limiting changed since (`stale`) redone
 * by FK, else FK of every frame.
 */
function outputFeet(
  base: EditBase,
  pose: Pose,
  legs: readonly [FootJoints, FootJoints],
  planted?: Float64Array,
  stale?: Uint8Array | null,
): Float64Array {
  const nodes: NodeRef[] = [];
  for (const foot of legs) {
    nodes.push({ kind: 'joint', index: foot.ankle }, toeNode(foot));
  }
  if (pose.frameCount === 0) return new Float64Array(0);
  if (planted !== undefined && planted.length === pose.frameCount * 12) {
    let redo = 0;
    if (stale) for (let o = 0; o < pose.frameCount; o++) redo += stale[o];
    if (redo * 4 <= pose.frameCount) {
      if (stale) {
        for (let o = 0; o < pose.frameCount; o++) {
          if (stale[o] === 1)
            nodePositions(
              base.skeleton,
              pose,
              nodes,
              o,
              o + 1,
              planted.subarray(o * 12, o * 12 + 12),
            );
        }
      }
      return planted;
    }
  }
  // Module scratch: the feet feed the output metrics only and never leave applyEdit.
  const n = pose.frameCount * nodes.length * 3;
  if (_feet.length < n) _feet = new Float64Array(n + (n >> 2));
  return nodePositions(base.skeleton, pose, nodes, 0, pose.frameCount, _feet.subarray(0, n));
}

let _feet = new Float64Array(0); // F'×4×3, i = (o*4 + k)*3

function toeNode(foot: FootJoints): NodeRef {
  if (foot.toe >= 0) return { kind: 'joint', index: foot.toe };
  if (foot.toeEnd >= 0) return { kind: 'end', index: foot.toeEnd };
  return { kind: 'joint', index: foot.ankle };
}
