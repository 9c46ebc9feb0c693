/**
 * The compute engine: where parsing, analysis and editing run. The store talks only to this
 * interface, so the same store runs with everything on the main thread (node tests, short
 * clips) or in a Web Worker (long clips, big files) without knowing which.
 *
 * Clips are held by the engine under a numeric id so a worker keeps its copy of the motion and
 * analysis and only edit documents cross the thread boundary on every drag frame.
 */

import type { Analysis } from '../../core/analysis/types';
import type { EditDocument } from '../../core/doc/types';
import type { AnyEditResult } from '../../core/edit/types';
import type { AnalysisParams } from '../../core/gait/types';
import type { Motion } from '../../core/motion/types';
import { fitControls } from '../../core/edit/fit';
import { defaultCoreFns } from './core-fns';
import type { CoreFns, SampleClip } from './core-fns';
import { OutputPool } from './outputPool';
import { reachableBuffers } from './transfer';

export interface ParsedClip {
  readonly clipId: number;
  readonly motion: Motion;
  readonly warnings: readonly { readonly line: number; readonly message: string }[];
  readonly ms: number;
}

/** What `fit` answers: the handle count and how close its spline comes (cm). */
export interface HandleFit {
  readonly controls: number;
  readonly maxOffsetCm: number;
  readonly withinTolerance: boolean;
}

export interface Timed<T> {
  readonly value: T;
  readonly ms: number;
}

export interface ComputeEngine {
  /** Parse BVH text and keep the motion under a new clip id. Rejects with the parser's error. */
  parse(text: string, onProgress?: (fraction: number) => void): Promise<ParsedClip>;
  /** Analyse a held clip (memoised on the params). */
  analyze(clipId: number, params: AnalysisParams): Promise<Timed<Analysis>>;
  /**
   * Apply an edit document to a held clip's analysis for `doc.params`. `preview`: skip the
   * output metrics (report.metrics.output = null).
   */
  edit(clipId: number, doc: EditDocument, preview?: boolean): Promise<Timed<AnyEditResult>>;
  /** The fewest handles whose spline the clip's walk follows (core edit/fit.ts). */
  fit(clipId: number, params: AnalysisParams): Promise<Timed<HandleFit>>;
  /** Forget a clip (its motion and analyses). */
  release(clipId: number): void;
  /**
   * The page no longer uses this result of `edit` on the clip: its channel data buffer may be
   * reused by a later edit (it is detached or overwritten, so nothing may read it afterwards).
   */
  recycle?(clipId: number, result: AnyEditResult): void;
  /** The built-in sample's text, made wherever the engine works (it takes ~1 s to generate). */
  sample?(): Promise<SampleClip>;
}

/** Key of an analysis parameter set: the params in their fixed field order. */
export function paramsKey(params: AnalysisParams): string {
  return [
    params.controls,
    params.tension,
    params.contactHeight,
    params.contactSpeed,
    params.lambda === null ? 'auto' : params.lambda,
    params.turnLimitDeg,
    params.slopeWindow,
  ].join('|');
}

const heldByAnalysis = new WeakMap<Analysis, Set<ArrayBufferLike>>();

/** How many analyses to keep per clip (current + the one undo goes back to). */
const ANALYSES_PER_CLIP = 3;

interface HeldClip {
  readonly motion: Motion;
  /** paramsKey → analysis, oldest first. */
  readonly analyses: Map<string, Analysis>;
}

/**
 * Holds clips and computes synchronously; shared by the main-thread engine and the worker.
 */
export class ClipHolder {
  private readonly clips = new Map<number, HeldClip>();
  private nextId = 1;
  /** Output channel buffers of results the page has finished with (see outputPool.ts). */
  readonly pool = new OutputPool();

  constructor(
    private readonly fns: CoreFns,
    private readonly now: () => number,
  ) {}

  /** Parse and hold; `clipId` lets a caller that owns the id space choose it. */
  parse(text: string, onProgress?: (fraction: number) => void, clipId = this.nextId++): ParsedClip {
    const t0 = this.now();
    const { motion, warnings } = this.fns.parse(text, onProgress);
    if (clipId >= this.nextId) this.nextId = clipId + 1;
    this.clips.set(clipId, { motion, analyses: new Map() });
    return { clipId, motion, warnings, ms: this.now() - t0 };
  }

  /** Hold a motion parsed elsewhere (the main thread hands a clip over to the worker). */
  adopt(clipId: number, motion: Motion): void {
    this.clips.set(clipId, { motion, analyses: new Map() });
    if (clipId >= this.nextId) this.nextId = clipId + 1;
  }

  has(clipId: number): boolean {
    return this.clips.has(clipId);
  }

  analyze(clipId: number, params: AnalysisParams): Timed<Analysis> {
    const clip = this.get(clipId);
    const key = paramsKey(params);
    const cached = clip.analyses.get(key);
    if (cached !== undefined) {
      // Refresh its place in the LRU order.
      clip.analyses.delete(key);
      clip.analyses.set(key, cached);
      return { value: cached, ms: 0 };
    }
    const t0 = this.now();
    const analysis = this.fns.analyze(clip.motion, params);
    const ms = this.now() - t0;
    clip.analyses.set(key, analysis);
    while (clip.analyses.size > ANALYSES_PER_CLIP) {
      const oldest = clip.analyses.keys().next().value as string;
      clip.analyses.delete(oldest);
    }
    return { value: analysis, ms };
  }

  edit(clipId: number, doc: EditDocument, preview = false): Timed<AnyEditResult> {
    const analysis = this.analyze(clipId, doc.params).value;
    const t0 = this.now();
    const result = this.fns.applyEdit(analysis, doc, {
      outputMetrics: !preview,
      outputData: (length) => this.pool.take(length),
    });
    return { value: result, ms: this.now() - t0 };
  }

  fit(clipId: number, params: AnalysisParams): Timed<HandleFit> {
    const clip = this.get(clipId);
    const t0 = this.now();
    const fit = fitControls(clip.motion, params);
    return {
      value: {
        controls: fit.controls,
        maxOffsetCm: fit.maxOffsetCm,
        withinTolerance: fit.withinTolerance,
      },
      ms: this.now() - t0,
    };
  }

  release(clipId: number): void {
    this.clips.delete(clipId);
  }

  /** A result of `edit` the page is done with: its channel buffer goes back to the pool. */
  recycle(result: AnyEditResult): void {
    const buffer = result.motion.data.buffer;
    if (buffer instanceof ArrayBuffer && this.pool.issuedBuffer(buffer)) this.pool.give(buffer);
  }

  /**
   * Every ArrayBuffer the holder keeps for a clip (its motion and cached analyses): what
   * must never be transferred out. Cached per analysis object.
   */
  heldBuffers(clipId: number): Set<ArrayBufferLike> {
    const clip = this.get(clipId);
    const held = reachableBuffers(clip.motion);
    for (const analysis of clip.analyses.values()) {
      let buffers = heldByAnalysis.get(analysis);
      if (buffers === undefined) {
        buffers = reachableBuffers(analysis);
        heldByAnalysis.set(analysis, buffers);
      }
      for (const b of buffers) held.add(b);
    }
    return held;
  }

  private get(clipId: number): HeldClip {
    const clip = this.clips.get(clipId);
    if (clip === undefined) throw new Error(`clip ${clipId} is not loaded`);
    return clip;
  }
}

function defaultNow(): number {
  return typeof performance !== 'undefined' ? performance.now() : Date.now();
}

/** Everything on the calling thread; results arrive as already-settled promises. */
export function createMainThreadEngine(
  fns: CoreFns = defaultCoreFns,
  now: () => number = defaultNow,
): ComputeEngine {
  const holder = new ClipHolder(fns, now);
  const run = <T>(fn: () => T): Promise<T> =>
    new Promise<T>((resolve) => {
      resolve(fn());
    });
  return {
    parse: (text, onProgress) => run(() => holder.parse(text, onProgress)),
    analyze: (clipId, params) => run(() => holder.analyze(clipId, params)),
    edit: (clipId, doc, preview) => run(() => holder.edit(clipId, doc, preview)),
    fit: (clipId, params) => run(() => holder.fit(clipId, params)),
    release: (clipId) => holder.release(clipId),
    recycle: (_clipId, result) => holder.recycle(result),
  };
}
