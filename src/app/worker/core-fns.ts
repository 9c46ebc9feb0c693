/**
 * The core functions the engines call. One place to bind them so the store, the worker and
 * the tests all use the same ones (and tests can inject fakes).
 */

import type { Analysis } from '../../core/analysis/types';
import type { EditDocument } from '../../core/doc/types';
import type { EditResult } from '../../core/edit/types';
import type { AnalysisParams } from '../../core/gait/types';
import type { Motion } from '../../core/motion/types';
import { parseBvh } from '../../core/bvh/parse';

export interface ParseOutput {
  readonly motion: Motion;
  readonly warnings: readonly { readonly line: number; readonly message: string }[];
}

export interface CoreFns {
  parse(text: string, onProgress?: (fraction: number) => void): ParseOutput;
  analyze(motion: Motion, params: AnalysisParams): Analysis;
  applyEdit(analysis: Analysis, doc: EditDocument): EditResult;
}

function notYet(name: string): never {
  throw new Error(`${name} is not available in this build`);
}

/** The real core functions. */
export const defaultCoreFns: CoreFns = {
  parse: (text, onProgress) => parseBvh(text, onProgress === undefined ? {} : { onProgress }),
  analyze: () => notYet('analyzeMotion'),
  applyEdit: () => notYet('applyEdit'),
};

export interface SampleClip {
  readonly text: string;
  readonly id: string;
  readonly name: string;
}

/** The built-in sample clip (core/sample/walk.ts). */
export function defaultSample(): SampleClip {
  return notYet('the sample walk');
}
