/**
 * The core functions the engines call. One place to bind them so the store, the worker and
 * the tests all use the same ones (and tests can inject fakes).
 */

import type { Analysis } from '../../core/analysis/types';
import type { EditDocument } from '../../core/doc/types';
import type { AnyEditResult } from '../../core/edit/types';
import type { AnalysisParams } from '../../core/gait/types';
import type { Motion } from '../../core/motion/types';
import { parseBvh } from '../../core/bvh/parse';
import { analyzeMotion } from '../../core/analysis/analyze';
import { applyEdit, type ApplyEditOptions } from '../../core/edit/pipeline';
import { SAMPLE_ID, sampleBvhText } from '../../core/sample/walk';

export interface ParseOutput {
  readonly motion: Motion;
  readonly warnings: readonly { readonly line: number; readonly message: string }[];
}

export interface CoreFns {
  parse(text: string, onProgress?: (fraction: number) => void): ParseOutput;
  analyze(motion: Motion, params: AnalysisParams): Analysis;
  applyEdit(analysis: Analysis, doc: EditDocument, options?: ApplyEditOptions): AnyEditResult;
}

/** The real core functions. */
export const defaultCoreFns: CoreFns = {
  parse: (text, onProgress) => parseBvh(text, onProgress === undefined ? {} : { onProgress }),
  analyze: (motion, params) => analyzeMotion(motion, params),
  applyEdit: (analysis, doc, options) => applyEdit(analysis, doc, options ?? {}),
};

export interface SampleClip {
  readonly text: string;
  readonly id: string;
  readonly name: string;
}

let sampleText: string | null = null;

/**
 * The built-in sample clip (core/sample/walk.ts) as BVH text, so it goes through the same
 * parse path as any file (and a shared link reproduces it byte for byte). Generated once.
 */
export function defaultSample(): SampleClip {
  sampleText ??= sampleBvhText();
  return { text: sampleText, id: SAMPLE_ID, name: 'Sample walk (generated)' };
}
