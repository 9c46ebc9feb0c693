/**
 * Benchmark only (test/dev builds, `?bench=instant-engine`): core functions whose applyEdit
 * answers every edit after the first moved one with a copy of that result, so the browser
 * benchmark measures what a drag frame costs with an engine that takes no time — the floor
 * the page, the worker round trip and the compositor set (`INSTANT_ENGINE=1 npm run
 * bench:browser`).
 */
import type { AnyEditResult } from '../../core/edit/types';
import type { CoreFns } from './core-fns';

export const INSTANT_ENGINE_WORKER = 'footpath-compute instant-engine';

export function replayingCore(fns: CoreFns): CoreFns {
  let kept: AnyEditResult | null = null;
  return {
    parse: fns.parse,
    analyze: fns.analyze,
    applyEdit(analysis, doc, options) {
      if (kept === null || kept.motion.skeleton !== analysis.motion.skeleton) {
        const result = fns.applyEdit(analysis, doc, options);
        if (doc.moves.length === 0) return result;
        kept = { ...result, motion: { ...result.motion, data: result.motion.data.slice() } };
      }
      const source = kept.motion.data;
      const data = options?.outputData?.(source.length) ?? new Float64Array(source.length);
      data.set(source);
      return {
        ...kept,
        motion: { ...kept.motion, data },
        rootPath: kept.rootPath.slice(),
        editedCurve: kept.editedCurve.slice(),
      };
    },
  };
}
