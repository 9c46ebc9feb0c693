/** The edit document (design §7): the whole edit, versioned, validated before use. */

import type { AnalysisParams } from '../gait/types';

export type Method = 'footpath' | 'paper' | 'naive';
export const METHODS: readonly Method[] = ['footpath', 'paper', 'naive'];

/**
 * The clip an edit is of. `walked` (url and file): the named clip moves in place, and the edit
 * is of it walked on a still floor with that many loops (edit/travel `withRootTravel`, the
 * editor's "walk it on a still floor") — so a link names the in-place clip its reader has,
 * not a walked file that exists only in the sender's editor.
 */
export type SourceRef =
  | { readonly kind: 'sample'; readonly id: string }
  | { readonly kind: 'url'; readonly url: string; readonly walked?: number }
  | {
      readonly kind: 'file';
      readonly name: string;
      readonly sha256: string;
      readonly walked?: number;
    };

/** A handle displacement in the ground plane, clip units; index is 0-based. */
export interface HandleMove {
  readonly index: number;
  readonly dx: number;
  readonly dz: number;
}

export interface EditDocument {
  readonly v: 1;
  readonly source: SourceRef;
  readonly method: Method;
  readonly params: AnalysisParams;
  /** At most one entry per handle; handles not listed stay where they are. */
  readonly moves: readonly HandleMove[];
}

export const DOC_VERSION = 1;
