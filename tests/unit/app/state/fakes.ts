/**
 * Small stand-ins for the core (parse / analyze / applyEdit) so the store can be tested on its
 * own: a clip walks straight along +x, handles sit on the path, an edit shifts the root.
 */

import type { Analysis } from '../../../../src/core/analysis/types';
import type { EditDocument } from '../../../../src/core/doc/types';
import type { EditResult } from '../../../../src/core/edit/types';
import type { AnalysisParams } from '../../../../src/core/gait/types';
import type { Motion } from '../../../../src/core/motion/types';
import type { CoreFns } from '../../../../src/app/worker/core-fns';
import type { Scheduler } from '../../../../src/app/state/store';

export class FakeBvhError extends Error {
  override readonly name = 'BvhError';
  constructor(
    readonly line: number,
    readonly reason: string,
  ) {
    super(`line ${line}: ${reason}`);
  }
}

/** Text "FAKE <frames>" is a clip of that many frames; anything else fails on line 3. */
export function fakeClipText(frames: number): string {
  return `FAKE ${frames}`;
}

export interface FakeCore extends CoreFns {
  readonly calls: { parse: number; analyze: number; applyEdit: number };
  /** Make the next applyEdit calls throw. */
  failEdits: boolean;
  lastEditDoc: EditDocument | null;
}

export function fakeCore(): FakeCore {
  const calls = { parse: 0, analyze: 0, applyEdit: 0 };
  const core: FakeCore = {
    calls,
    failEdits: false,
    lastEditDoc: null,
    parse(text, onProgress) {
      calls.parse++;
      const match = /^FAKE (\d+)$/.exec(text);
      if (match === null) throw new FakeBvhError(3, '8 values, expected 9');
      const frames = Number(match[1]);
      onProgress?.(0.5);
      onProgress?.(1);
      const data = new Float64Array(frames * 6);
      for (let f = 0; f < frames; f++) data[f * 6] = f; // x = frame
      const motion: Motion = {
        skeleton: {
          joints: [
            {
              name: 'Hips',
              parent: -1,
              offset: [0, 0, 0],
              channels: [0, 1, 2, 5, 3, 4],
              channelStart: 0,
              line: 2,
            },
          ],
          endSites: [],
          order: [{ kind: 'joint', index: 0 }],
          channelCount: 6,
        },
        frameCount: frames,
        frameTime: 1 / 30,
        data,
      };
      return { motion, warnings: [] };
    },
    analyze(motion, params: AnalysisParams) {
      calls.analyze++;
      const n = params.controls;
      const controlFrames: number[] = [];
      const controlPoints = new Float64Array(n * 2);
      for (let i = 0; i < n; i++) {
        const frame = Math.round((i * (motion.frameCount - 1)) / (n - 1));
        controlFrames.push(frame);
        controlPoints[i * 2] = frame;
        controlPoints[i * 2 + 1] = 0;
      }
      return {
        motion,
        params,
        path: { controlFrames, controlPoints },
        warnings: motion.frameCount === 13 ? ['no feet found: editing moves the root only'] : [],
      } as unknown as Analysis;
    },
    applyEdit(analysis, doc, options) {
      calls.applyEdit++;
      core.lastEditDoc = doc;
      if (core.failEdits) throw new Error('the edit blew up');
      const frames = analysis.motion.frameCount;
      let shiftX = 0;
      let shiftZ = 0;
      for (const m of doc.moves) {
        shiftX += m.dx;
        shiftZ += m.dz;
      }
      // Moving handle 0 deletes one frame per 10 units of dx (to exercise frame maps).
      const dropped = Math.min(frames - 2, Math.max(0, Math.floor(shiftX / 10)));
      const framesOut = frames - dropped;
      const frameMap: number[] = [];
      for (let f = 0; f < framesOut; f++) frameMap.push(f < framesOut / 2 ? f : f + dropped);
      // Like the core: the channel data goes where outputData says, every value written.
      const data = options?.outputData?.(framesOut * 6) ?? new Float64Array(framesOut * 6);
      data.fill(0);
      const rootPath = new Float64Array(framesOut * 2);
      for (let f = 0; f < framesOut; f++) {
        data[f * 6] = frameMap[f]! + shiftX;
        data[f * 6 + 2] = shiftZ;
        rootPath[f * 2] = data[f * 6]!;
        rootPath[f * 2 + 1] = shiftZ;
      }
      return {
        motion: { ...analysis.motion, frameCount: framesOut, data },
        report: {
          method: doc.method,
          framesIn: frames,
          framesOut,
          frameMap,
          controls: [],
          segments: [],
          splices: [],
          // Like the core: a preview (outputMetrics false) has no output metrics.
          metrics: { input: {}, output: options?.outputMetrics === false ? null : {} },
          warnings: [],
          ms: 0,
        },
        rootPath,
        editedCurve: new Float64Array(0),
      } as unknown as EditResult;
    },
  };
  return core;
}

/** A scheduler the test drives: callbacks wait until flush(). */
export function manualScheduler(): Scheduler & { flush(): number; readonly pending: number } {
  let queue: (() => void)[] = [];
  const schedule = ((callback: () => void) => {
    queue.push(callback);
  }) as Scheduler & { flush(): number; readonly pending: number };
  Object.defineProperty(schedule, 'pending', { get: () => queue.length });
  schedule.flush = () => {
    const run = queue;
    queue = [];
    for (const cb of run) cb();
    return run.length;
  };
  return schedule;
}

/** In-memory Web Storage stand-in. */
export function memoryStorage(): {
  getItem(k: string): string | null;
  setItem(k: string, v: string): void;
  map: Map<string, string>;
} {
  const map = new Map<string, string>();
  return {
    map,
    getItem: (k) => map.get(k) ?? null,
    setItem: (k, v) => {
      map.set(k, v);
    },
  };
}
