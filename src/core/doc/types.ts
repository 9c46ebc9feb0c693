/** The edit document (design §7): the whole edit, versioned, validated before use. */

import type { AnalysisParams } from '../gait/types';

export type Method = 'footpath' | 'paper' | 'naive';
export const METHODS: readonly Method[] = ['footpath', 'paper', 'naive'];

export type SourceRef =
  | { readonly kind: 'sample'; readonly id: string }
  | { readonly kind: 'url'; readonly url: string }
  | { readonly kind: 'file'; readonly name: string; readonly sha256: string };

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
