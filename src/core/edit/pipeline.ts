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
import type { CycleSpeed, LazyRotations, MotionMetrics } from '../metrics/types';
import { nodePositions } from '../motion/fk';
import type { NodeRef, Pose } from '../motion/types';
import { len2 } from '../math/vec';
import { smoothstep } from '../math/smoothstep';
import { angleBetween, fromYaw, multiply, conjugate, rotateVec3, slerp } from '../math/quat';
import type { FootJoints } from '../gait/types';
import { bridgeCusps, editBase, type EditBase, type SpliceCandidate } from './base';
import { buildCurve, pointAtFraction, sameSegment, type EditCurve } from './curve';
import { EditError } from './errors';
import { buildOutputMotion, farSteps, type OutputFlags } from './output';
import {
  cyclesToDelete,
  lengthShrank,
  paperDeletion,
  paperFrames,
  paperParameter,
  paperStep,
  slopeDetector,
  type PaperDeletion,
} from './paper';
import { angleDiff, placeDelta, referenceTransform } from './placement';
import { footpathPlants, paperPlants, type PlantResult } from './plants';
import { blendSeamJoints, limitRotationRate, seamWeight, smoothVelocitySteps } from './seams';
import {
  NO_ANCHORS,
  SHARED_STRIDE_BAND,
  SHARED_STRIDE_BANDS,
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
import type {
  AnyEditResult,
  ControlReport,
  EditReport,
  EditResult,
  SegmentReport,
  SpliceReport,
} from './types';

/** Largest time-warp factor per segment; beyond it the stride changes instead. */
export const MAX_TIME_SCALE = 1.25;
/** Handles closer than this many λ (one step: half a cycle) apart → the dense-handles warning. */
export const DENSE_HANDLES_STEPS = 0.5;
/** Root this many leg lengths from the spline (cycle-averaged) → the poor-fit warning. */
export const POOR_FIT_LEGS = 0.3;
/** Residual stride ratios closer to 1 than this are not time-warped. */
export const TIME_WARP_DEAD_BAND = 0.02;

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

/** Milliseconds spent in each stage of the last applyEdit call (diagnostics for the bench). */
export const lastStageMs: Record<string, number> = {};
let _stageT = 0;
function stage(name: string): void {
  const now = performance.now();
  lastStageMs[name] = now - _stageT;
  _stageT = now;
}

const _ref = new Float64Array(3);
const _q = new Float64Array(4);
const _v = new Float64Array(3);
const _p2 = new Float64Array(2);
const _cs = new Float64Array(2); // cos, sin of a heading

interface Placed {
  readonly tl: Timeline;
  readonly pose: Pose;
  /** The lazy joints assemblePose left out. */
  readonly lazy: LazyPose;
  readonly xf: Float64Array;
  readonly rootWorld: Float64Array; // F'×3
  readonly flags: OutputFlags;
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
  const choosing = _altCounts && doc.method === 'footpath' && analysis.lambda !== null;
  const first = editOnce(analysis, doc, options, null, choosing);
  if (!choosing) return first;
  // The count of whole cycles nearest the residual is not always one the carried path can
  // hold: where its length lies in an out-and-back excursion no cycle reaches its chord,
  // and squeezing the gaps to fit an inserted cycle moves the cycles into it (cmu_131_01,
  // 6 handles: every cycle at 0.64, the walk 1.5 m short of the path's end). Where a cycle
  // lands outside the speed band, the counts either side are edited too, and one is kept
  // that misses fewer of issue 4's targets (none the first met) or the same ones with its
  // worst cycle nearer its λ, with at most ALT_COUNT_MISSES more IK misses and no stand
  // gliding more than STAND_GLIDE_MAX, or STAND_GLIDE_SLACK times the first's (a stretched
  // stand is the other way to fill a path).
  // Only failing edits pay; a preview chooses as the full edit does.
  if (cyclesInBand(analysis, first.rootPath, first.report.frameMap)) return first;
  const withMetrics = options.outputMetrics !== false;
  // A preview computed its metrics where a cycle left the band (editOnce's `offBandMetrics`).
  const full =
    first.report.metrics.output !== null
      ? (first as EditResult)
      : (editOnce(analysis, doc, {}, null) as EditResult);
  const total = full.report.segments.reduce((n, s) => n + s.cyclesDeleted - s.cyclesInserted, 0);
  const glide = standGlide(analysis, full);
  const misses = full.report.metrics.output.reach.frames;
  let best = full;
  let bestScore = targetScore(full);
  for (const t of [total - 1, total + 1]) {
    const alt = editOnce(analysis, doc, {}, t) as EditResult;
    const altScore = targetScore(alt);
    if (
      alt.report.metrics.output.reach.frames <=
        misses + ALT_COUNT_MISSES * 2 * alt.report.framesOut &&
      standGlide(analysis, alt) <= Math.max(STAND_GLIDE_SLACK * glide, STAND_GLIDE_MAX) &&
      (altScore.missed & ~bestScore.missed) === 0 &&
      (altScore.missed !== bestScore.missed || altScore.worst < bestScore.worst - 1e-9)
    ) {
      best = alt;
      bestScore = altScore;
    }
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

/** True when every cycle of an output ground path is within inSpeedBand. */
function cyclesInBand(
  analysis: Analysis,
  ground: Float64Array,
  frameMap: ArrayLike<number>,
): boolean {
  return outputCycleSpeeds(analysis, ground, frameMap).every((c) => inSpeedBand(c.ratio));
}

/**
 * Which of issue 4's targets an edit misses, one bit each (1 a cycle outside the speed band,
 * 2 skate above the input's, 4 a seam above the input's largest per-frame change, 8 the
 * path more than 5 cm off), and its worst cycle's |ln ratio|. Another cycle count is kept
 * only where it misses no target the first one met: no trading a stride for a skate.
 */
function targetScore(r: EditResult): { missed: number; worst: number } {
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
  if (output.pathFidelity && output.pathFidelity.meanCm > 5) missed |= 8;
  return { missed, worst };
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
        carried !== null ? _editTurn : null,
        land,
      );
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
      };
    };
    // The shared layout spreads what whole cycles leave within its band as laid; where
    // placement and the plants (a root far off the curve swung round, the turn limit, the root
    // moved for reach) put a cycle outside the speed band instead, the next narrower band is
    // tried, then the plan's own landing (band 0). (Until 2026-12-21 one band of 5 %, left
    // beyond TRIM_BAND, 8 %: Walk-In-Circle "shorten 20 %" kept its last step at 0.68 for a
    // cycle at 0.91.)
    const bands = _sharedFallback ? [...SHARED_STRIDE_BANDS, 0] : [SHARED_STRIDE_BAND];
    let run = planAndPlace(bands[0], forcedTotal);
    let ground = groundPath(run.placed.rootWorld, run.plants.rootShift, run.tl.count);
    for (let b = 1; b < bands.length && run.shared; b++) {
      if (cyclesInBand(analysis, ground, run.tl.nearest)) break;
      run = planAndPlace(bands[b], forcedTotal);
      ground = groundPath(run.placed.rootWorld, run.plants.rootShift, run.tl.count);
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
        lazyRotations: _lazyAssembly
          ? lazyRotations(base, placed.lazy, tl, flags.blended)
          : undefined,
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
 * The warning for the output cycles whose speed ratio leaves the issue's band (inSpeedBand),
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
function planGlobal(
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
function cumulativeArc(xz: Float64Array): Float64Array {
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
function mapPlan(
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
function untouchedRegion(base: EditBase, ends: readonly [number, number]): Region | null {
  const S = base.segStart.length;
  const [first, last] = ends;
  if (!_untouchedEnds || last < first || (first <= 0 && last >= S - 1)) return null;
  return {
    from: first > 0 ? base.segStart[first] : 0,
    to: last < S - 1 ? base.segEnd[last] : base.frames,
  };
}

/** True when two plans splice, trim and warp alike. */
function samePlan(a: GlobalPlan, b: GlobalPlan): boolean {
  if (a.timeScale !== b.timeScale || a.splices.length !== b.splices.length) return false;
  return a.splices.every((x, i) => {
    const y = b.splices[i];
    return x.kind === y.kind && x.start === y.start && x.end === y.end && x.copies === y.copies;
  });
}

/** First and last segment of the edited spline whose Cardinal support moved ([S, −1]: none). */
function movedSegments(base: EditBase, moved: Float64Array): [number, number] {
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

let _sharedFallback = true;
/**
 * Test hook: false keeps the shared stride layout's landing even where placement puts a
 * cycle beyond TRIM_BAND (applyEdit's fallback to the plan's own landing off).
 */
export function setSharedFallback(on: boolean): void {
  _sharedFallback = on;
}

/** More leg-frames (a fraction of all) a cycle count beside the residual's may leave unreached. */
const ALT_COUNT_MISSES = 0.01;

let _altCounts = true;
/** Test hook: false keeps the residual's cycle count however its cycles land. */
export function setAlternativeCounts(on: boolean): void {
  _altCounts = on;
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
const LOCAL_STRIDE_BAND = Math.log(1.05);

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
function segmentTravelRatios(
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

/** F×2, i = f*2: cos, sin of the edited tangent heading at each source frame's place. */
let _carriedCS = new Float64Array(0);

function carriedHeadingScratch(F: number): Float64Array {
  if (_carriedCS.length < F * 2) _carriedCS = new Float64Array(F * 2);
  return _carriedCS;
}

/** A heading within this of the edited tangent's line takes the tangent's exact value (rad). */
const TANGENT_SNAP = 0.05;

let _editTurn = new Float64Array(0); // F: the edit's turn of each frame's reference
let _editTangent = new Float64Array(0); // F: the edited spline's tangent heading
let _editCS = new Float64Array(0); // F×2: its cos, sin
let _editPoint = new Float64Array(0); // F×2: the edited reference point (x, z)
let _editBridged = new Uint8Array(0); // F: 1 where the turn is bridged

/**
 * The edit's turn of each source frame's reference, F (into module scratch): the edited
 * spline's tangent heading minus the original's at the frame's own arc-length fraction. Past
 * a cusp a tangent flips by π (a handle where the path doubles back), and the two splines'
 * cusps rarely fall on the same frame: the turn is bridged over the frames around any frame
 * where either tangent flips (base.bridgeCusps), so the body turns smoothly there instead of
 * spinning round for the frames between.
 */
function editTurns(base: EditBase, edited: EditCurve): Float64Array {
  const F = base.frames;
  if (_editTurn.length < F) {
    _editTurn = new Float64Array(F);
    _editTangent = new Float64Array(F);
    _editCS = new Float64Array(F * 2);
    _editPoint = new Float64Array(F * 2);
    _editBridged = new Uint8Array(F);
  }
  const turn = _editTurn,
    tangent = _editTangent;
  const { segOf, phi } = base;
  const source = base.tangent;
  for (let f = 0; f < F; f++) {
    pointAtFraction(_ref, 0, edited, segOf[f], phi[f], _editCS, f * 2);
    _editPoint[f * 2] = _ref[0];
    _editPoint[f * 2 + 1] = _ref[1];
    tangent[f] = _ref[2];
    turn[f] = angleDiff(_ref[2], source[f]);
  }
  bridgeCusps(turn.subarray(0, F), tangent.subarray(0, F), source, base.blendHalf, _editBridged);
  return turn;
}

/**
 * The heading of the edited reference where a frame's source reference heading `h` (the
 * original's, past cusps turned on) is turned by `turn`: the edited tangent's own `tangent`
 * (or it turned by π) when within TANGENT_SNAP of that, else the turned heading. Its cos, sin
 * into out[o], out[o + 1] (the tangent's `c`, `s` where that is taken).
 */
function turnedHeading(
  h: number,
  turn: number,
  tangent: number,
  c: number,
  s: number,
  out: Float64Array,
  o: number,
  snap = TANGENT_SNAP,
): number {
  const target = h + turn;
  if (turn === 0 && target === tangent) {
    out[o] = c;
    out[o + 1] = s;
    return tangent;
  }
  if (turn !== 0) {
    const k = Math.round(angleDiff(target, tangent) / Math.PI);
    const snapped = k === 0 ? tangent : tangent + k * Math.PI;
    if (Math.abs(angleDiff(target, snapped)) < snap) {
      out[o] = k === 0 ? c : -c;
      out[o + 1] = k === 0 ? s : -s;
      return snapped;
    }
  }
  // Turned off the tangent's line (a bridged cusp), or nothing turned past a cusp of the
  // original: the turned heading itself (the source's exactly when nothing turned).
  out[o] = Math.cos(target);
  out[o + 1] = Math.sin(target);
  return target;
}

/**
 * The edited curve the animator sees (design §5 path fidelity): the source root's fine path
 * carried through the edit — every source frame's root placed by the path transform at its
 * own arc-length fraction on the edited spline, turned by `editTurns`, nothing deleted or
 * inserted — F×2, i = f*2. With no handle moved it is the source fine path.
 */
function carriedFinePath(
  base: EditBase,
  edited: EditCurve,
  headingCS: Float64Array | null = null,
): Float64Array {
  const F = base.frames;
  const out = new Float64Array(F * 2); // F×2, i = f*2
  const { rel, ref } = base;
  const turn = editTurns(base, edited);
  for (let f = 0; f < F; f++) {
    turnedHeading(
      ref[f * 3 + 2],
      turn[f],
      _editTangent[f],
      _editCS[f * 2],
      _editCS[f * 2 + 1],
      _cs,
      0,
    );
    const c = _cs[0],
      s = _cs[1];
    if (headingCS !== null) {
      headingCS[f * 2] = c;
      headingCS[f * 2 + 1] = s;
    }
    const lat = rel[f * 3],
      along = rel[f * 3 + 2];
    out[f * 2] = _editPoint[f * 2] + lat * c + along * s;
    out[f * 2 + 1] = _editPoint[f * 2 + 1] - lat * s + along * c;
  }
  return out;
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

function identityTimeline(F: number): Timeline {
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

/**
 * Below this |dot| of two consecutive frames' quaternions (≈ 4.6° of rotation) the time warp
 * interpolates with slerp; above it with the normalised lerp, which differs from slerp by
 * < 1e-6 rad there and costs no trigonometry.
 */
const NLERP_DOT = 0.9992;

let _poseRot = new Float64Array(0);
let _posePos = new Float64Array(0);
/**
 * The EditBase whose fixed translations (see translationSlots) _posePos holds at frames
 * [0, _fixedFrames): those slots are the same in every edit of the clip, so a drag's edits
 * write them once. Nothing after assemblePose writes a local translation but the motion
 * root's, which is never fixed.
 */
let _fixedOwner = -1;
let _fixedFrames = 0;
let _slotsId = 0;

interface TranslationSlots {
  /** Unique per EditBase (the scratch stamp names its owner without holding it). */
  readonly id: number;
  /** lpos components (j*3 + axis) not the same at every source frame: the time warp lerps these. */
  readonly moving: Int32Array;
  /** J: 1 when all three of joint j's components are the same bits at every source frame. */
  readonly fixed: Uint8Array;
  /** The components of the joints not fixed (the motion root's always), ascending. */
  readonly perFrame: Int32Array;
  /** The components of the fixed joints, ascending. */
  readonly fixedSlots: Int32Array;
}

const slotsCache = new WeakMap<EditBase, TranslationSlots>();

/**
 * How the output pose's local translations follow from the source's, cached per EditBase.
 * A joint is fixed (its bone offset, typically) when every frame holds the same bits as
 * frame 0 (Object.is: a −0 somewhere keeps it per-frame); the motion root never is, since
 * the placement rewrites it.
 */
function translationSlots(base: EditBase): TranslationSlots {
  const cached = slotsCache.get(base);
  if (cached) return cached;
  const lpos = base.analysis.pose.lpos;
  const F = base.analysis.pose.frameCount;
  const J = base.joints;
  const J3 = J * 3;
  const moving: number[] = [];
  const sameBits = new Uint8Array(J3);
  for (let i = 0; i < J3; i++) {
    let same = true;
    for (let f = 1; f < F; f++) {
      const v = lpos[f * J3 + i];
      if (v !== lpos[i]) {
        moving.push(i);
        same = false;
        break;
      }
      if (same && !Object.is(v, lpos[i])) same = false;
    }
    sameBits[i] = same ? 1 : 0;
  }
  const fixed = new Uint8Array(J);
  const perFrame: number[] = [];
  const fixedSlots: number[] = [];
  for (let j = 0; j < J; j++) {
    fixed[j] =
      j !== base.motionRoot && sameBits[j * 3] & sameBits[j * 3 + 1] & sameBits[j * 3 + 2] ? 1 : 0;
    for (let a = 0; a < 3; a++) (fixed[j] ? fixedSlots : perFrame).push(j * 3 + a);
  }
  const out = {
    id: _slotsId++,
    moving: Int32Array.from(moving),
    fixed,
    perFrame: Int32Array.from(perFrame),
    fixedSlots: Int32Array.from(fixedSlots),
  };
  slotsCache.set(base, out);
  return out;
}

interface LazySlots {
  /** Ascending: the joints every output frame assembles — the motion root and its ancestors,
   * the legs from the root down to the toes (the placement, FK, IK and feet read these). */
  readonly eager: Int32Array;
  /** Ascending: the others, assembled only where the output converts them (seams, jumps,
   * far-stepping channels) or the pose continuity metric asks (LazyRotations.ensure). */
  readonly lazy: Int32Array;
  readonly isLazy: Uint8Array;
}

const lazyCache = new WeakMap<EditBase, LazySlots>();

function lazySlots(base: EditBase): LazySlots {
  const cached = lazyCache.get(base);
  if (cached) return cached;
  const joints = base.skeleton.joints;
  const J = base.joints;
  const isLazy = new Uint8Array(J).fill(1);
  const upFrom = (j: number): void => {
    for (let k = j; k >= 0; k = joints[k].parent) isLazy[k] = 0;
  };
  upFrom(base.motionRoot);
  for (const leg of base.legs ?? []) {
    upFrom(leg.ankle);
    // The foot: every joint below the ankle.
    for (let j = 0; j < J; j++) {
      let k = joints[j].parent;
      while (k >= 0 && k !== leg.ankle) k = joints[k].parent;
      if (k === leg.ankle) isLazy[j] = 0;
    }
  }
  const eager: number[] = [];
  const lazy: number[] = [];
  for (let j = 0; j < J; j++) (isLazy[j] ? lazy : eager).push(j);
  const out = { eager: Int32Array.from(eager), lazy: Int32Array.from(lazy), isLazy };
  lazyCache.set(base, out);
  return out;
}

const stepCache = new WeakMap<EditBase, Float64Array>();

/**
 * F: the largest rotation (radians) of any lazy joint from source frame a to a + 1, cached
 * per EditBase — built on the first full edit only (F × lazy joints angles, ≈ 50 ms for a
 * 100k-frame clip), never for a drag preview.
 */
function lazyStep(base: EditBase, lazy: Int32Array): Float64Array {
  const cached = stepCache.get(base);
  if (cached) return cached;
  const F = base.frames;
  const J = base.joints;
  const srcRot = base.analysis.pose.lrot;
  const step = new Float64Array(F);
  for (let a = 0; a + 1 < F; a++) {
    let m = 0;
    for (const j of lazy) {
      const d = angleBetween(srcRot, (a * J + j) * 4, srcRot, ((a + 1) * J + j) * 4);
      if (!(d <= m)) m = d; // NaN propagates: no bound
    }
    step[a] = m;
  }
  stepCache.set(base, step);
  return step;
}

/**
 * lrot[ro..] = the time warp's blend at w of srcRot[ra..] and srcRot[rb..] (xyzw): the
 * normalised lerp in the first's hemisphere, slerp where they differ by more than ≈ 4.6°.
 */
function blendRotation(
  lrot: Float64Array,
  ro: number,
  srcRot: Float64Array,
  ra: number,
  rb: number,
  w: number,
): void {
  const ax = srcRot[ra],
    ay = srcRot[ra + 1],
    az = srcRot[ra + 2],
    aw = srcRot[ra + 3];
  let bx = srcRot[rb],
    by = srcRot[rb + 1],
    bz = srcRot[rb + 2],
    bw = srcRot[rb + 3];
  let d = ax * bx + ay * by + az * bz + aw * bw;
  if (d < 0) {
    d = -d;
    bx = -bx;
    by = -by;
    bz = -bz;
    bw = -bw;
  }
  if (d < NLERP_DOT) {
    slerp(lrot, ro, srcRot, ra, srcRot, rb, w);
    return;
  }
  const x = ax + w * (bx - ax),
    y = ay + w * (by - ay),
    z = az + w * (bz - az),
    v = aw + w * (bw - aw);
  const inv = 1 / Math.sqrt(x * x + y * y + z * z + v * v);
  lrot[ro] = x * inv;
  lrot[ro + 1] = y * inv;
  lrot[ro + 2] = z * inv;
  lrot[ro + 3] = v * inv;
}

// F': 1 where the output pose holds every joint (assemblePose; grow-only scratch).
let _full = new Uint8Array(0);

let _lazyAssembly = true;
/**
 * Test hook: false assembles every joint at every frame and measures the pose continuity over
 * all of them — the reference the lazy assembly must reproduce bit for bit.
 */
export function setLazyAssembly(on: boolean): void {
  _lazyAssembly = on;
}

/** What assemblePose left out, and how to fill it in (valid until the next assemblePose). */
interface LazyPose {
  readonly slots: LazySlots;
  /** F': 1 where every joint is assembled. */
  readonly full: Uint8Array;
  /** Assembles the lazy joints of output frame o (if not yet). */
  ensure(o: number): void;
}

/** Output pose buffers with every frame copied (w = 0) or slerped from its source frames. */
function assemblePose(
  base: EditBase,
  tl: Timeline,
): { pose: Pose; raw: Uint8Array; lazy: LazyPose } {
  const J = base.joints;
  const Fo = tl.count;
  const srcRot = base.analysis.pose.lrot;
  const srcPos = base.analysis.pose.lpos;
  // The output pose is scratch reused across edits: it never leaves applyEdit (the result
  // holds only the Motion), and allocating 6 MB per drag update costs more than the edit.
  if (_poseRot.length < Fo * J * 4) {
    _poseRot = new Float64Array(Fo * J * 4 + ((Fo * J * 4) >> 2));
    _posePos = new Float64Array(Fo * J * 3 + ((Fo * J * 3) >> 2));
    _fixedOwner = -1;
  }
  const lrot = _poseRot.subarray(0, Fo * J * 4); // F'×J×4, i = (o*J + j)*4, xyzw
  const lpos = _posePos.subarray(0, Fo * J * 3); // F'×J×3, i = (o*J + j)*3
  const raw = new Uint8Array(Fo);
  const { id, moving, perFrame, fixedSlots } = translationSlots(base);
  const { fa, fb, w: weights } = tl;
  const J4 = J * 4,
    J3 = J * 3;
  // The fixed joints' translations: the same values in every edit of this clip.
  if (_fixedOwner !== id) _fixedFrames = 0;
  for (let o = _fixedFrames; o < Fo; o++) {
    for (let k = 0; k < fixedSlots.length; k++)
      lpos[o * J3 + fixedSlots[k]] = srcPos[fixedSlots[k]];
  }
  if (Fo > _fixedFrames) _fixedFrames = Fo;
  _fixedOwner = id;
  // Frames that need every joint: seam windows (blended; the rate limit also reads the frame
  // before) and warped frames between non-adjacent source frames (converted whole).
  const slots = lazySlots(base);
  const { eager, lazy: lazyJoints, isLazy } = slots;
  const far = farSteps(base.analysis.motion, base.layout);
  if (_full.length < Fo) _full = new Uint8Array(Fo + (Fo >> 2));
  const full = _full.subarray(0, Fo);
  full.fill(_lazyAssembly ? 0 : 1);
  const half = base.blendHalf;
  for (const seam of tl.seams) {
    full.fill(1, Math.max(0, seam.output - half - 1), Math.min(Fo, seam.output + half + 1));
  }
  for (let o = 0; o < Fo; o++) if (weights[o] !== 0 && fb[o] !== fa[o] + 1) full[o] = 1;
  for (let o = 0; o < Fo; o++) {
    const a = fa[o];
    const w = weights[o];
    const ro = o * J4,
      po = o * J3;
    if (w === 0) {
      // Copy the whole run of consecutive source frames at once.
      let e = o + 1;
      while (e < Fo && weights[e] === 0 && fa[e] === a + (e - o)) e++;
      lrot.set(srcRot.subarray(a * J4, (a + e - o) * J4), ro);
      lpos.set(srcPos.subarray(a * J3, (a + e - o) * J3), po);
      raw.fill(1, o, e);
      full.fill(1, o, e);
      o = e - 1;
      continue;
    }
    const ra = a * J4,
      rb = fb[o] * J4;
    if (full[o] === 1) {
      for (let q = 0; q < J4; q += 4) blendRotation(lrot, ro + q, srcRot, ra + q, rb + q, w);
    } else {
      for (let k = 0; k < eager.length; k++) {
        const q = eager[k] * 4;
        blendRotation(lrot, ro + q, srcRot, ra + q, rb + q, w);
      }
      // Lazy joints the output converts here (the far-stepping ones).
      for (let k = far.start[a], e = far.start[a + 1]; k < e; k++) {
        const q = far.joints[k] * 4;
        if (isLazy[far.joints[k]] === 1) blendRotation(lrot, ro + q, srcRot, ra + q, rb + q, w);
      }
    }
    const pa = a * J3,
      pb = fb[o] * J3;
    // Translations constant over the clip are copied (the fixed joints' are already there),
    // the rest lerped (loops, not set(subarray): no view allocated per frame).
    for (let k = 0; k < perFrame.length; k++) lpos[po + perFrame[k]] = srcPos[pa + perFrame[k]];
    for (let k = 0; k < moving.length; k++) {
      const i = moving[k];
      lpos[po + i] = srcPos[pa + i] + w * (srcPos[pb + i] - srcPos[pa + i]);
    }
  }
  const ensure = (o: number): void => {
    if (full[o] === 1) return;
    const ro = o * J4,
      ra = fa[o] * J4,
      rb = fb[o] * J4;
    for (let k = 0; k < lazyJoints.length; k++) {
      const q = lazyJoints[k] * 4;
      blendRotation(lrot, ro + q, srcRot, ra + q, rb + q, weights[o]);
    }
    full[o] = 1;
  };
  return {
    pose: { frameCount: Fo, jointCount: J, lrot, lpos },
    raw,
    lazy: { slots, full, ensure },
  };
}

/**
 * LazyRotations for the metrics: per output frame f ≥ 1, a bound on any lazy joint's
 * rotation change from f − 1 to f. Both frames on the source timeline, forward, not blended
 * and no jump: each lazy joint moves along the arcs between the source frames they span (an
 * nlerp or slerp stays on its arc), so by at most the sum of those frames' `lazyStep`s;
 * elsewhere Infinity.
 */
function lazyRotations(
  base: EditBase,
  lazy: LazyPose,
  tl: Timeline,
  blended: Uint8Array,
): LazyRotations {
  const Fo = tl.count;
  if (_bound.length < Fo) _bound = new Float64Array(Fo + (Fo >> 2));
  const bound = _bound.subarray(0, Fo);
  const { fa, fb, w, jump } = tl;
  const step = lazyStep(base, lazy.slots.lazy);
  if (Fo > 0) bound[0] = Infinity;
  // Source position of frame f − 1 (NaN: between non-adjacent source frames).
  let p0 = Fo > 0 ? (w[0] === 0 ? fa[0] : fb[0] === fa[0] + 1 ? fa[0] + w[0] : NaN) : 0;
  for (let f = 1; f < Fo; f++) {
    const p1 = w[f] === 0 ? fa[f] : fb[f] === fa[f] + 1 ? fa[f] + w[f] : NaN;
    const prev = p0;
    p0 = p1;
    if (
      blended[f] === 1 ||
      blended[f - 1] === 1 ||
      jump[f] === 1 ||
      !(p1 >= prev && p1 - prev <= 4)
    ) {
      bound[f] = Infinity;
      continue;
    }
    let b = 0;
    for (let a = Math.floor(prev), e = Math.ceil(p1); a < e; a++) b += step[a];
    bound[f] = b;
  }
  return { eager: lazy.slots.eager, lazy: lazy.slots.lazy, bound, ensure: lazy.ensure };
}

let _bound = new Float64Array(0);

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

/** Joints blended at seams: every joint except the motion root and its ancestors. */
function seamJoints(base: EditBase): Int32Array {
  const skip = new Uint8Array(base.joints);
  for (let j = base.motionRoot; j >= 0; j = base.skeleton.joints[j].parent) skip[j] = 1;
  const list: number[] = [];
  for (let j = 0; j < base.joints; j++) if (!skip[j]) list.push(j);
  return Int32Array.from(list);
}

/** Writes the motion root's local transform at output frame o from its world transform. */
function setRootLocal(
  base: EditBase,
  pose: Pose,
  o: number,
  src: number,
  wp: Float64Array,
  wpo: number,
  wq: Float64Array,
  wqo: number,
): void {
  const J = base.joints;
  const m = base.motionRoot;
  const r = (o * J + m) * 4;
  const p = (o * J + m) * 3;
  if (base.rootParent < 0) {
    pose.lpos[p] = wp[wpo];
    pose.lpos[p + 1] = wp[wpo + 1];
    pose.lpos[p + 2] = wp[wpo + 2];
    pose.lrot[r] = wq[wqo];
    pose.lrot[r + 1] = wq[wqo + 1];
    pose.lrot[r + 2] = wq[wqo + 2];
    pose.lrot[r + 3] = wq[wqo + 3];
    return;
  }
  conjugate(_q, 0, base.parentRot, src * 4);
  multiply(pose.lrot, r, _q, 0, wq, wqo);
  _v[0] = wp[wpo] - base.parentPos[src * 3];
  _v[1] = wp[wpo + 1] - base.parentPos[src * 3 + 1];
  _v[2] = wp[wpo + 2] - base.parentPos[src * 3 + 2];
  rotateVec3(pose.lpos, p, _q, 0, _v, 0);
}

interface PlaceScratch {
  readonly xf: Float64Array;
  readonly refNew: Float64Array;
  readonly rootWorld: Float64Array;
  readonly rootRotW: Float64Array;
  readonly rel: Float64Array;
  readonly relRot: Float64Array;
  /** F'×2: cos, sin of the edited-curve heading refNew[o*3 + 2] (set with the slow shift). */
  readonly headCS: Float64Array;
  readonly composite: Uint8Array;
  readonly blended: Uint8Array;
  readonly rootChanged: Uint8Array;
  readonly legChanged: Uint8Array;
}

// Grow-only buffers of placeFootpath (capacity in output frames).
let _placeCap = 0;
let _place: PlaceScratch | null = null;

/** placeFootpath's per-frame buffers for Fo frames: views of module scratch, flags zeroed. */
function placeScratch(Fo: number): PlaceScratch {
  if (_place === null || _placeCap < Fo) {
    const n = Math.max(Fo, 1) + (Fo >> 2);
    _placeCap = n;
    _place = {
      xf: new Float64Array(n * 3),
      refNew: new Float64Array(n * 3),
      rootWorld: new Float64Array(n * 3),
      rootRotW: new Float64Array(n * 4),
      rel: new Float64Array(n * 3),
      relRot: new Float64Array(n * 4),
      headCS: new Float64Array(n * 2),
      composite: new Uint8Array(n),
      blended: new Uint8Array(n),
      rootChanged: new Uint8Array(n),
      legChanged: new Uint8Array(n * 2),
    };
  }
  const p = _place;
  const view = {
    xf: p.xf.subarray(0, Fo * 3),
    refNew: p.refNew.subarray(0, Fo * 3),
    rootWorld: p.rootWorld.subarray(0, Fo * 3),
    rootRotW: p.rootRotW.subarray(0, Fo * 4),
    rel: p.rel.subarray(0, Fo * 3),
    relRot: p.relRot.subarray(0, Fo * 4),
    headCS: p.headCS.subarray(0, Fo * 2),
    composite: p.composite.subarray(0, Fo),
    blended: p.blended.subarray(0, Fo),
    rootChanged: p.rootChanged.subarray(0, Fo),
    legChanged: p.legChanged.subarray(0, Fo * 2),
  };
  view.composite.fill(0);
  view.blended.fill(0);
  view.rootChanged.fill(0);
  view.legChanged.fill(0);
  return view;
}

/**
 * Footpath / naive placement (design §2.1–2.2, 2.5): each output frame's root from its source
 * frame's path-relative coordinates on the edited spline (delta form when the output frame is
 * exactly a source frame), then slerp blending across every seam (footpath only).
 */
function placeFootpath(
  base: EditBase,
  edited: EditCurve,
  tl: Timeline,
  moved: Float64Array,
  blend: boolean,
  shift: Float64Array | null = null,
  smoothPops = false,
  turn: Float64Array | null = null,
  land: Float64Array | null = null,
): Placed {
  const Fo = tl.count;
  const J = base.joints;
  const { pose, raw, lazy } = assemblePose(base, tl);
  // Module scratch: none of these leaves applyEdit (rootPath is copied out of rootWorld).
  const sc = placeScratch(Fo);
  const xf = sc.xf; // F'×3: angle, tx, tz
  const refNew = sc.refNew; // F'×3: x, z, heading on the edited curve
  const rootWorld = sc.rootWorld; // F'×3
  const rootRotW = sc.rootRotW; // F'×4, xyzw
  const composite = sc.composite; // F'
  const rel = sc.rel; // F'×3
  const relRot = sc.relRot; // F'×4
  const headCS = sc.headCS; // F'×2: cos, sin of refNew's heading
  const flags: OutputFlags = {
    raw,
    blended: sc.blended,
    rootChanged: sc.rootChanged,
    legChanged: sc.legChanged,
  };
  const S = base.segStart.length;
  const { ref } = base;
  const slide = base.slideHeading;
  // Single-frame clips or no segments: the path is one point; handle 0 translates everything.
  const shiftX = S === 0 && moved.length >= 2 ? moved[0] - base.curve.points[0] : 0;
  const shiftZ = S === 0 && moved.length >= 2 ? moved[1] - base.curve.points[1] : 0;
  const limitTurn = blend && S > 0;
  const maxTurn = base.maxTurnStep;
  let prevTurn = 0;
  let lag = 0; // how far the limited heading trails the tangent's
  for (let o = 0; o < Fo; o++) {
    const a = tl.fa[o],
      b = tl.fb[o],
      w = tl.w[o];
    let cx: number, cz: number, h: number;
    if (w === 0) {
      cx = ref[a * 3];
      cz = ref[a * 3 + 1];
      h = ref[a * 3 + 2];
    } else if (b === a + 1) {
      cx = ref[a * 3] + w * (ref[b * 3] - ref[a * 3]);
      cz = ref[a * 3 + 1] + w * (ref[b * 3 + 1] - ref[a * 3 + 1]);
      h = ref[a * 3 + 2] + w * angleDiff(ref[b * 3 + 2], ref[a * 3 + 2]);
    } else {
      const n = tl.nearest[o];
      cx = ref[n * 3];
      cz = ref[n * 3 + 1];
      h = ref[n * 3 + 2];
    }
    if (S > 0) {
      pointAtFraction(refNew, o * 3, edited, tl.seg[o], tl.phi[o], headCS, o * 2);
      if (turn !== null && base.frames > 1) {
        // The frame's own reference heading h turned by the edit where it lands (editTurns,
        // cusps bridged) and, landing away from its own place, by the original path's turn
        // between the two (base.slideHeading); the edited tangent's exact value where that
        // lies on the tangent's line.
        const own = w === 0 ? a : b === a + 1 ? a + w : tl.nearest[o];
        const L = land !== null ? land[o] : own;
        const F = base.frames;
        const sliding = L !== own;
        const e =
          lerpAngle(turn, F, L) + (sliding ? lerpAngle(slide, F, L) - lerpAngle(slide, F, own) : 0);
        // Off any bridge the turned heading is the edited tangent's line to the error of the
        // interpolation (large where the spline turns fast between frames): take the tangent's
        // exact value on the side of it the interpolation gives.
        const bridged =
          near(_editBridged, F, L) ||
          (sliding && (near(base.slideBridged, F, L) || near(base.slideBridged, F, own)));
        const c = headCS[o * 2],
          sn = headCS[o * 2 + 1];
        refNew[o * 3 + 2] = turnedHeading(
          h,
          e,
          refNew[o * 3 + 2],
          c,
          sn,
          headCS,
          o * 2,
          bridged ? TANGENT_SNAP : Math.PI / 2,
        );
      }
      let turned = false; // the heading is no longer the tangent's: headCS is stale
      if (limitTurn) {
        // Where the edited curve turns faster than the clip ever did (a cusp where a handle
        // was pulled back past its neighbour) the heading lags the tangent instead of
        // snapping the whole body round in one frame. At a seam the pose's own reference
        // jumps, so the step is not measured there: the lag behind the tangent carries over.
        const wanted = refNew[o * 3 + 2];
        const d = angleDiff(wanted, h);
        if (o > 0 && tl.jump[o] === 0) {
          const step = angleDiff(d, prevTurn);
          if (step > maxTurn || step < -maxTurn) {
            refNew[o * 3 + 2] = h + prevTurn + (step > 0 ? maxTurn : -maxTurn);
            turned = true;
          }
        } else if (o > 0 && lag !== 0) {
          refNew[o * 3 + 2] = wanted - lag;
          turned = true;
        }
        prevTurn = angleDiff(refNew[o * 3 + 2], h);
        lag = angleDiff(wanted, refNew[o * 3 + 2]);
      }
      if (shift !== null) {
        // The slow part of the root's offset from the carried path's frame (see mapGlobally).
        if (turned) {
          headCS[o * 2] = Math.cos(refNew[o * 3 + 2]);
          headCS[o * 2 + 1] = Math.sin(refNew[o * 3 + 2]);
        }
        const c = headCS[o * 2],
          sn = headCS[o * 2 + 1];
        const lat = shift[o * 2],
          along = shift[o * 2 + 1];
        refNew[o * 3] += lat * c + along * sn;
        refNew[o * 3 + 1] += -lat * sn + along * c;
      }
    } else {
      refNew[o * 3] = ref[a * 3] + shiftX;
      refNew[o * 3 + 1] = ref[a * 3 + 1] + shiftZ;
      refNew[o * 3 + 2] = ref[a * 3 + 2];
    }
    const nx = refNew[o * 3],
      nz = refNew[o * 3 + 1],
      nh = refNew[o * 3 + 2];
    referenceTransform(xf, o * 3, cx, cz, h, nx, nz, nh);
    if (w === 0) {
      if (xf[o * 3] === 0 && nx === cx && nz === cz) {
        rootWorld[o * 3] = base.rootPos[a * 3];
        rootWorld[o * 3 + 1] = base.rootPos[a * 3 + 1];
        rootWorld[o * 3 + 2] = base.rootPos[a * 3 + 2];
        rootRotW[o * 4] = base.rootRot[a * 4];
        rootRotW[o * 4 + 1] = base.rootRot[a * 4 + 1];
        rootRotW[o * 4 + 2] = base.rootRot[a * 4 + 2];
        rootRotW[o * 4 + 3] = base.rootRot[a * 4 + 3];
        continue;
      }
      placeDelta(
        _p2,
        0,
        base.rootPos[a * 3],
        base.rootPos[a * 3 + 2],
        cx,
        cz,
        h,
        nx,
        nz,
        h + xf[o * 3],
      );
      rootWorld[o * 3] = _p2[0];
      rootWorld[o * 3 + 1] = base.rootPos[a * 3 + 1];
      rootWorld[o * 3 + 2] = _p2[1];
      fromYaw(_q, 0, xf[o * 3]);
      multiply(rootRotW, o * 4, _q, 0, base.rootRot, a * 4);
      flags.rootChanged[o] = 1;
      continue;
    }
    composite[o] = 1;
    interpolateRel(base, rel, relRot, o, a, b, w);
  }
  if (blend) {
    const joints = seamJoints(base);
    const half = base.blendHalf;
    const srcRot = base.analysis.pose.lrot;
    const F = base.frames;
    for (const seam of tl.seams) {
      blendSeamJoints(pose.lrot, Fo, srcRot, F, J, joints, seam.output, seam.x, seam.y, half);
      const x1 = Math.min(F - 1, seam.x + 1),
        y0 = Math.max(0, seam.y - 1);
      for (let d = 0; d < half; d++) {
        const wgt = seamWeight(d, half);
        for (const [o, ao, bo] of [
          [seam.output + d, x1, seam.y],
          [seam.output - 1 - d, y0, seam.x],
        ]) {
          if (o < 0 || o >= Fo) continue;
          if (!composite[o]) {
            composite[o] = 1;
            interpolateRel(base, rel, relRot, o, tl.fa[o], tl.fb[o], tl.w[o]);
          }
          raw[o] = 0;
          flags.blended[o] = 1;
          for (let c = 0; c < 3; c++)
            rel[o * 3 + c] += wgt * (base.rel[ao * 3 + c] - base.rel[bo * 3 + c]);
          if (shift !== null) {
            // The slow part of the offset is continuous across the seam already (mapGlobally
            // swaps it for the landing point's): blend only the sway.
            const sl = base.relSlow;
            rel[o * 3] -= wgt * (sl[ao * 2] - sl[bo * 2]);
            rel[o * 3 + 2] -= wgt * (sl[ao * 2 + 1] - sl[bo * 2 + 1]);
          }
          conjugate(_q, 0, base.relRot, bo * 4);
          multiply(_q, 0, base.relRot, ao * 4, _q, 0);
          slerp(_q, 0, IDENTITY, 0, _q, 0, wgt);
          multiply(relRot, o * 4, _q, 0, relRot, o * 4);
        }
      }
    }
  }
  for (let o = 0; o < Fo; o++) {
    if (composite[o]) {
      const nh = refNew[o * 3 + 2];
      // The heading is unchanged since the shift was applied: reuse its cos / sin.
      const known = S > 0 && shift !== null;
      const c = known ? headCS[o * 2] : Math.cos(nh),
        s = known ? headCS[o * 2 + 1] : Math.sin(nh);
      const lat = rel[o * 3],
        along = rel[o * 3 + 2];
      rootWorld[o * 3] = refNew[o * 3] + lat * c + along * s;
      rootWorld[o * 3 + 1] = rel[o * 3 + 1];
      rootWorld[o * 3 + 2] = refNew[o * 3 + 1] - lat * s + along * c;
      fromYaw(_q, 0, nh);
      multiply(rootRotW, o * 4, _q, 0, relRot, o * 4);
      flags.rootChanged[o] = 1;
    }
  }
  if (smoothPops) {
    const limit = ROOT_POP_LIMIT * sourceRootStep(base);
    const half = Math.max(2, Math.round(ROOT_POP_HALF_WIDTH * base.blendHalf));
    smoothVelocitySteps(rootWorld, Fo, limit, half, ROOT_POP_SWEEPS, flags.rootChanged);
  }
  if (smoothPops && _turnChords) keepTurnChords(base, tl, xf, rootWorld, flags);
  for (let o = 0; o < Fo; o++) {
    if (flags.rootChanged[o])
      setRootLocal(base, pose, o, tl.nearest[o], rootWorld, o * 3, rootRotW, o * 4);
  }
  return { tl, pose, lazy, xf, rootWorld, flags };
}

let _turnChords = true;
/** Test hook: off leaves a turn on the spot path-relative (keepTurnChords), as before. */
export function setTurnChords(on: boolean): void {
  _turnChords = on;
}

/** A special cycle whose chord is under this many leg lengths turns on the spot. */
export const ON_THE_SPOT_LEGS = 0.5;

const _srcRoot = new Float64Array(3);
const _srcRoot0 = new Float64Array(3);

/** The ground distance the root covers from frame o0 to o1. */
function travelled(rootWorld: Float64Array, o0: number, o1: number): number {
  let d = 0;
  for (let o = o0 + 1; o <= o1; o++)
    d += len2(rootWorld[o * 3] - rootWorld[o * 3 - 3], rootWorld[o * 3 + 2] - rootWorld[o * 3 - 1]);
  return d;
}

/** The source root position output frame o shows (between its two source frames). */
function sourceRootAt(base: EditBase, tl: Timeline, o: number, out: Float64Array): void {
  const a = tl.fa[o];
  const b = tl.fb[o] === a + 1 ? a + 1 : a;
  const w = b === a ? 0 : tl.w[o];
  const p = base.rootPos;
  for (let c = 0; c < 3; c++) out[c] = p[a * 3 + c] + w * (p[b * 3 + c] - p[a * 3 + c]);
}

/**
 * A special cycle that turns on the spot (its chord under ON_THE_SPOT_LEGS leg lengths),
 * shown whole, keeps its source chord: the least root translation that restores the chord's
 * length, taken before and after the cycle as the root travels there, eased across it and
 * ramped out over half a cycle either side; after the pop smoothing, which would undo part
 * of it. Path-relative placement turns the root's offset from the spline with the edit's turn
 * across the cycle, and a chord of a few centimetres cannot absorb that: cmu_01_01's 163°
 * turn (24 cm, its root up to 1 m off a 4-handle spline) strode ×0.67–0.83 in 8 of its 50
 * random edits. Walking cycles keep their strides by the splices and the landing instead.
 */
function keepTurnChords(
  base: EditBase,
  tl: Timeline,
  xf: Float64Array,
  rootWorld: Float64Array,
  flags: OutputFlags,
): void {
  const { analysis } = base;
  const Fo = tl.count;
  for (const cycle of analysis.cycles) {
    if (cycle.general || !(cycle.lambda < ON_THE_SPOT_LEGS * analysis.legLength)) continue;
    let o0 = -1,
      o1 = -1;
    for (let o = 0; o < Fo; o++) {
      const at = tl.fb[o] === tl.fa[o] + 1 ? tl.fa[o] + tl.w[o] : tl.nearest[o];
      if (at < cycle.start || at > cycle.end) continue;
      if (o0 < 0) o0 = o;
      else if (tl.jump[o] === 1 || o !== o1 + 1) {
        o0 = -1; // broken by a seam: left path-relative
        break;
      }
      o1 = o;
    }
    if (o0 < 0 || o1 <= o0) continue;
    // δ: what the chord lacks of the source's between the same source instants.
    sourceRootAt(base, tl, o0, _srcRoot0);
    sourceRootAt(base, tl, o1, _srcRoot);
    const want = Math.hypot(_srcRoot[0] - _srcRoot0[0], _srcRoot[2] - _srcRoot0[2]);
    const cx = rootWorld[o1 * 3] - rootWorld[o0 * 3],
      cz = rootWorld[o1 * 3 + 2] - rootWorld[o0 * 3 + 2];
    const have = Math.hypot(cx, cz);
    if (!(have > 1e-9)) continue;
    const dx = (want / have - 1) * cx,
      dz = (want / have - 1) * cz;
    const ramp = Math.max(base.blendHalf, (o1 - o0) >> 1);
    const from = Math.max(0, o0 - ramp),
      to = Math.min(Fo - 1, o1 + ramp);
    let rigid = true; // one transform over the span already (an untouched part of the clip)
    for (let o = from; o <= to && rigid; o++)
      for (let c = 0; c < 3; c++) if (xf[o * 3 + c] !== xf[o0 * 3 + c]) rigid = false;
    if (rigid) continue;
    // The ramps share δ by how far the root travels in each, so a stand beside the cycle
    // takes little of it and does not glide.
    const before = travelled(rootWorld, from, o0),
      after = travelled(rootWorld, o1, to);
    const share = before + after > 0 ? before / (before + after) : 0.5;
    for (let o = from; o <= to; o++) {
      // −share·δ before the cycle, (1 − share)·δ after, each ramped in over `ramp` frames,
      // eased between.
      const k =
        o < o0
          ? -share * smoothstep((o - (o0 - ramp)) / ramp)
          : o > o1
            ? (1 - share) * smoothstep((o1 + ramp - o) / ramp)
            : smoothstep((o - o0) / (o1 - o0)) - share;
      if (k === 0) continue;
      rootWorld[o * 3] += k * dx;
      rootWorld[o * 3 + 2] += k * dz;
      xf[o * 3 + 1] += k * dx;
      xf[o * 3 + 2] += k * dz;
      flags.rootChanged[o] = 1;
    }
  }
}

/** True when flags[⌊x⌋] or flags[⌈x⌉] (of n) is set. */
function near(flags: Uint8Array, n: number, x: number): boolean {
  const i = Math.max(0, Math.min(n - 1, Math.floor(x)));
  return flags[i] === 1 || (i + 1 < n && x > i && flags[i + 1] === 1);
}

/** values[0..n) (angles, one per source frame) at fractional frame x: linear, the shorter way. */
function lerpAngle(values: Float64Array, n: number, x: number): number {
  const i = Math.max(0, Math.min(n - 2, Math.floor(x)));
  const t = x - i;
  return t === 0 ? values[i] : values[i] + t * angleDiff(values[i + 1], values[i]);
}

/** Root pops: a velocity step above this × the source's largest one is smoothed. */
const ROOT_POP_LIMIT = 1.2;
/** …over ± this × the seam blend's half-width of frames, in up to this many sweeps. */
const ROOT_POP_HALF_WIDTH = 3;
const ROOT_POP_SWEEPS = 3;

const _rootStep = new WeakMap<EditBase, number>();

/** Largest change of the source root's ground velocity between consecutive frames (cached). */
function sourceRootStep(base: EditBase): number {
  let worst = _rootStep.get(base);
  if (worst === undefined) {
    const p = base.rootPos;
    worst = 0;
    for (let f = 1; f + 1 < base.frames; f++) {
      const ax = p[f * 3 + 3] - 2 * p[f * 3] + p[f * 3 - 3],
        az = p[f * 3 + 5] - 2 * p[f * 3 + 2] + p[f * 3 - 1];
      worst = Math.max(worst, Math.sqrt(ax * ax + az * az));
    }
    _rootStep.set(base, worst);
  }
  return worst;
}

const IDENTITY = Float64Array.of(0, 0, 0, 1);

function interpolateRel(
  base: EditBase,
  rel: Float64Array,
  relRot: Float64Array,
  o: number,
  a: number,
  b: number,
  w: number,
): void {
  for (let c = 0; c < 3; c++)
    rel[o * 3 + c] = base.rel[a * 3 + c] + w * (base.rel[b * 3 + c] - base.rel[a * 3 + c]);
  slerp(relRot, o * 4, base.relRot, a * 4, base.relRot, b * 4, w);
}

/**
 * Paper placement (§3.3) with its deletion and retiming (§3.5): output frame o shows source
 * pose[o]; its root goes ON the edited spline at u of new-path frame root[o] (u = frame·step),
 * keeping the source root's height, turned by the change of slope there.
 */
function placePaper(
  base: EditBase,
  edited: EditCurve,
  deletions: readonly PaperDeletion[],
): Placed {
  const { pose: poseIdx, root: rootIdx } = paperFrames(base, deletions);
  const Fo = poseIdx.length;
  const tl: Timeline = {
    ...identityTimeline(Fo),
    fa: poseIdx,
    fb: poseIdx,
    nearest: poseIdx,
  };
  const jump = tl.jump;
  for (let o = 1; o < Fo; o++) if (poseIdx[o] !== poseIdx[o - 1] + 1) jump[o] = 1;
  const { pose, raw, lazy } = assemblePose(base, tl);
  const xf = new Float64Array(Fo * 3);
  const rootWorld = new Float64Array(Fo * 3);
  const rootRotW = new Float64Array(Fo * 4);
  const flags: OutputFlags = {
    raw,
    blended: new Uint8Array(Fo),
    rootChanged: new Uint8Array(Fo),
    legChanged: new Uint8Array(Fo * 2),
  };
  const N = base.curve.count;
  const step = paperStep(base.frames, N);
  for (let o = 0; o < Fo; o++) {
    const f = poseIdx[o];
    const px = base.rootPos[f * 3],
      pz = base.rootPos[f * 3 + 2];
    let nx = px,
      nz = pz,
      d = 0;
    if (N >= 2) {
      const uNew = paperParameter(rootIdx[o], step, N);
      const uOld = paperParameter(f, step, N);
      curveAt(_ref, edited, uNew);
      nx = _ref[0];
      nz = _ref[1];
      const hNew = _ref[2];
      curveAt(_ref, base.curve, uOld);
      d = angleDiff(hNew, _ref[2]);
    } else if (N === 1) {
      nx = px + edited.points[0] - base.curve.points[0];
      nz = pz + edited.points[1] - base.curve.points[1];
    }
    const c = Math.cos(d),
      s = Math.sin(d);
    xf[o * 3] = d;
    xf[o * 3 + 1] = nx - (c * px + s * pz);
    xf[o * 3 + 2] = nz - (-s * px + c * pz);
    rootWorld[o * 3] = nx;
    rootWorld[o * 3 + 1] = base.rootPos[f * 3 + 1];
    rootWorld[o * 3 + 2] = nz;
    fromYaw(_q, 0, d);
    multiply(rootRotW, o * 4, _q, 0, base.rootRot, f * 4);
    flags.rootChanged[o] = 1;
    setRootLocal(base, pose, o, f, rootWorld, o * 3, rootRotW, o * 4);
  }
  return { tl, pose, lazy, xf, rootWorld, flags };
}

/** Point (x, z) and tangent heading of a curve at global u. */
function curveAt(out: Float64Array, curve: EditCurve, u: number): void {
  curve.spline.evaluate(_p2, u);
  out[0] = _p2[0];
  out[1] = _p2[1];
  curve.spline.derivative(_p2, u);
  out[2] = _p2[0] === 0 && _p2[1] === 0 ? 0 : Math.atan2(_p2[0], _p2[1]);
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
