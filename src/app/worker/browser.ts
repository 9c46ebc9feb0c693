/**
 * The engine the browser app uses: a ComputeEngine that runs short clips on the main thread
 * and moves work to a Web Worker for big files (parse), long clips (> LONG_CLIP_FRAMES) and
 * clips whose main-thread edit turned out slow (> SLOW_EDIT_MS), so input is never blocked.
 * If the worker cannot start or dies, everything continues on the main thread.
 */

import type { Analysis } from '../../core/analysis/types';
import type { EditDocument } from '../../core/doc/types';
import type { AnyEditResult } from '../../core/edit/types';
import type { AnalysisParams } from '../../core/gait/types';
import type { Motion } from '../../core/motion/types';
import { defaultCoreFns, defaultSample } from './core-fns';
import type { CoreFns, SampleClip } from './core-fns';
import { ClipHolder } from './engine';
import { INSTANT_ENGINE_WORKER } from './replayCore';
import type { ComputeEngine, HandleFit, ParsedClip, Timed } from './engine';
import { RemoteError } from './protocol';
import type { WorkerRequest, WorkerResponse } from './protocol';

/**
 * Texts longer than this (characters) are parsed in the worker, and the clip then stays
 * there. Measured on this machine: applyEdit takes 50–600 ms on the 740-frame sample and
 * ~350 ms median on cmu_01_01 (2752 frames), far over a 16 ms frame, so every real clip
 * (all > 64 KB) is worked on off the main thread; only tiny test files stay.
 */
export const BIG_TEXT_CHARS = 64 * 1024;
/** Clips with more frames than this are edited in the worker. */
export const LONG_CLIP_FRAMES = 1000;
/** A main-thread edit slower than this (ms) moves the clip to the worker. */
export const SLOW_EDIT_MS = 16;

/** The part of a Worker the client uses (a fake in tests). */
export interface WorkerLike {
  postMessage(message: WorkerRequest, transfer?: Transferable[]): void;
  onmessage: ((event: { data: WorkerResponse }) => void) | null;
  onerror: ((event: unknown) => void) | null;
  terminate(): void;
}

interface Pending {
  resolve(response: WorkerResponse): void;
  reject(error: Error): void;
  onProgress?: (fraction: number) => void;
}

/** Request/response over a worker; rejects everything pending if the worker dies. */
export class WorkerClient {
  private nextRequest = 1;
  private readonly pending = new Map<number, Pending>();
  private dead: Error | null = null;

  constructor(private readonly worker: WorkerLike) {
    worker.onmessage = (event) => this.receive(event.data);
    worker.onerror = () => this.fail(new Error('the compute worker stopped'));
  }

  get alive(): boolean {
    return this.dead === null;
  }

  request(
    make: (id: number) => WorkerRequest,
    onProgress?: (fraction: number) => void,
  ): Promise<WorkerResponse> {
    if (this.dead !== null) return Promise.reject(this.dead);
    const id = this.nextRequest++;
    return new Promise<WorkerResponse>((resolve, reject) => {
      const entry: Pending = { resolve, reject };
      if (onProgress !== undefined) entry.onProgress = onProgress;
      this.pending.set(id, entry);
      try {
        this.worker.postMessage(make(id));
      } catch (error) {
        this.pending.delete(id);
        reject(error instanceof Error ? error : new Error(String(error)));
      }
    });
  }

  /** A one-way message (no response), moving `transfer` to the worker. */
  send(message: WorkerRequest, transfer: Transferable[] = []): void {
    if (this.dead !== null) return;
    this.worker.postMessage(message, transfer);
  }

  terminate(): void {
    this.worker.terminate();
    this.fail(new Error('the compute worker was stopped'));
  }

  private receive(message: WorkerResponse): void {
    const entry = this.pending.get(message.id);
    if (entry === undefined) return;
    if (message.type === 'progress') {
      entry.onProgress?.(message.fraction);
      return;
    }
    this.pending.delete(message.id);
    if (message.type === 'error') entry.reject(new RemoteError(message.error));
    else entry.resolve(message);
  }

  private fail(error: Error): void {
    this.dead = error;
    const entries = [...this.pending.values()];
    this.pending.clear();
    for (const entry of entries) entry.reject(error);
  }
}

type Route = 'main' | 'worker';

interface ClipRoute {
  route: Route;
  readonly motion: Motion;
  /** Consecutive slow main-thread edits. */
  slow: number;
}

export interface BrowserEngineOptions {
  /** Makes the worker; return null (or throw) to stay on the main thread. */
  readonly createWorker?: () => WorkerLike | null;
  readonly fns?: CoreFns;
  readonly now?: () => number;
  readonly bigTextChars?: number;
  readonly longClipFrames?: number;
  readonly slowEditMs?: number;
  /** Main-thread sample maker, used when there is no worker. */
  readonly sample?: () => SampleClip;
}

function defaultCreateWorker(): WorkerLike | null {
  if (typeof Worker === 'undefined') return null;
  // The browser benchmark's instant-engine floor (test/dev builds only, see replayCore.ts).
  const instant =
    import.meta.env.MODE !== 'production' &&
    typeof location !== 'undefined' &&
    new URLSearchParams(location.search).get('bench') === 'instant-engine';
  return new Worker(new URL('./engine.worker.ts', import.meta.url), {
    type: 'module',
    name: instant ? INSTANT_ENGINE_WORKER : 'footpath-compute',
  }) as unknown as WorkerLike;
}

function defaultNow(): number {
  return typeof performance !== 'undefined' ? performance.now() : Date.now();
}

export interface BrowserEngine extends ComputeEngine {
  /** Where a clip's edits run now (for the UI / tests). */
  routeOf(clipId: number): Route | null;
}

export function createBrowserEngine(options: BrowserEngineOptions = {}): BrowserEngine {
  const fns = options.fns ?? defaultCoreFns;
  const now = options.now ?? defaultNow;
  const bigText = options.bigTextChars ?? BIG_TEXT_CHARS;
  const longClip = options.longClipFrames ?? LONG_CLIP_FRAMES;
  const slowEdit = options.slowEditMs ?? SLOW_EDIT_MS;
  const holder = new ClipHolder(fns, now);
  const routes = new Map<number, ClipRoute>();
  let nextClip = 1;

  let client: WorkerClient | null | undefined;
  const worker = (): WorkerClient | null => {
    if (client === undefined) {
      try {
        const w = (options.createWorker ?? defaultCreateWorker)();
        client = w === null ? null : new WorkerClient(w);
      } catch {
        client = null;
      }
    }
    return client !== null && client.alive ? client : null;
  };

  /** Worker failed: run this clip on the main thread from now on. */
  const fallBackToMain = (clipId: number, route: ClipRoute): void => {
    route.route = 'main';
    if (!holder.has(clipId)) holder.adopt(clipId, route.motion);
  };

  const moveToWorker = async (clipId: number, route: ClipRoute): Promise<void> => {
    const w = worker();
    if (w === null) return;
    try {
      await w.request((id) => ({ id, type: 'adopt', clipId, motion: route.motion }));
      route.route = 'worker';
      holder.release(clipId);
    } catch {
      // Stay on the main thread.
    }
  };

  const expect = <T extends WorkerResponse['type']>(
    response: WorkerResponse,
    type: T,
  ): Extract<WorkerResponse, { type: T }> => {
    if (response.type !== type) throw new Error(`the compute worker answered ${response.type}`);
    return response as Extract<WorkerResponse, { type: T }>;
  };

  /** Run on the clip's route; a dead worker re-runs the step on the main thread. */
  const onRoute = async <T>(
    clipId: number,
    onMain: () => T,
    onWorker: (w: WorkerClient) => Promise<T>,
  ): Promise<T> => {
    const route = routes.get(clipId);
    if (route === undefined) throw new Error(`clip ${clipId} is not loaded`);
    const w = route.route === 'worker' ? worker() : null;
    if (w !== null) {
      try {
        return await onWorker(w);
      } catch (error) {
        if (w.alive) throw error;
      }
    }
    if (route.route === 'worker') fallBackToMain(clipId, route);
    return onMain();
  };

  return {
    routeOf: (clipId) => routes.get(clipId)?.route ?? null,

    async sample(): Promise<SampleClip> {
      const w = worker();
      if (w !== null) {
        try {
          const r = expect(await w.request((id) => ({ id, type: 'sample' })), 'sample');
          return { text: r.text, id: r.sampleId, name: r.name };
        } catch (error) {
          if (w.alive) throw error;
        }
      }
      return (options.sample ?? defaultSample)();
    },

    async parse(text, onProgress): Promise<ParsedClip> {
      const clipId = nextClip++;
      const w = text.length > bigText ? worker() : null;
      if (w !== null) {
        try {
          const response = expect(
            await w.request((id) => ({ id, type: 'parse', clipId, text }), onProgress),
            'parsed',
          );
          routes.set(clipId, { route: 'worker', motion: response.motion, slow: 0 });
          return { clipId, motion: response.motion, warnings: response.warnings, ms: response.ms };
        } catch (error) {
          if (w.alive) throw error;
          // The worker died: parse here instead.
        }
      }
      const parsed = holder.parse(text, onProgress, clipId);
      const route: ClipRoute = { route: 'main', motion: parsed.motion, slow: 0 };
      routes.set(clipId, route);
      if (parsed.motion.frameCount > longClip) await moveToWorker(clipId, route);
      return parsed;
    },

    analyze: (clipId, params: AnalysisParams): Promise<Timed<Analysis>> =>
      onRoute(
        clipId,
        () => holder.analyze(clipId, params),
        async (w) => {
          const r = expect(
            await w.request((id) => ({ id, type: 'analyze', clipId, params })),
            'analysis',
          );
          return { value: r.value, ms: r.ms };
        },
      ),

    fit: (clipId, params: AnalysisParams): Promise<Timed<HandleFit>> =>
      onRoute(
        clipId,
        () => holder.fit(clipId, params),
        async (w) => {
          const r = expect(await w.request((id) => ({ id, type: 'fit', clipId, params })), 'fit');
          return { value: r.value, ms: r.ms };
        },
      ),

    async edit(clipId, doc: EditDocument, preview = false): Promise<Timed<AnyEditResult>> {
      const result = await onRoute(
        clipId,
        () => holder.edit(clipId, doc, preview),
        async (w) => {
          const r = expect(
            await w.request((id) => ({ id, type: 'edit', clipId, doc, preview })),
            'result',
          );
          return { value: r.value, ms: r.ms };
        },
      );
      const route = routes.get(clipId);
      if (route !== undefined && route.route === 'main') {
        route.slow = result.ms > slowEdit ? route.slow + 1 : 0;
        if (route.slow >= 1) await moveToWorker(clipId, route);
      }
      return result;
    },

    recycle(clipId, result) {
      const route = routes.get(clipId);
      if (route === undefined) return;
      if (route.route === 'main') {
        holder.recycle(result);
        return;
      }
      const buffer = result.motion.data.buffer;
      const w = worker();
      if (w === null || !(buffer instanceof ArrayBuffer) || buffer.byteLength === 0) return;
      w.send({ id: 0, type: 'recycle', buffers: [buffer] }, [buffer]);
    },

    release(clipId) {
      const route = routes.get(clipId);
      routes.delete(clipId);
      holder.release(clipId);
      if (route !== undefined && route.route === 'worker') {
        const w = worker();
        if (w !== null) void w.request((id) => ({ id, type: 'release', clipId })).catch(() => {});
      }
    },
  };
}
