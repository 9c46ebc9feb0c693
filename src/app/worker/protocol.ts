/** Messages between the main thread (WorkerClient) and the compute worker (handler.ts). */

import type { Analysis } from '../../core/analysis/types';
import type { EditDocument } from '../../core/doc/types';
import type { AnyEditResult } from '../../core/edit/types';
import type { AnalysisParams } from '../../core/gait/types';
import type { Motion } from '../../core/motion/types';
import type { HandleFit } from './engine';

export type WorkerRequest =
  | { readonly id: number; readonly type: 'parse'; readonly clipId: number; readonly text: string }
  | {
      readonly id: number;
      readonly type: 'adopt';
      readonly clipId: number;
      readonly motion: Motion;
    }
  | {
      readonly id: number;
      readonly type: 'analyze';
      readonly clipId: number;
      readonly params: AnalysisParams;
    }
  | {
      readonly id: number;
      readonly type: 'edit';
      readonly clipId: number;
      readonly doc: EditDocument;
      /** Skip the output metrics (a drag frame between metric refreshes). */
      readonly preview?: boolean;
    }
  | {
      readonly id: number;
      readonly type: 'fit';
      readonly clipId: number;
      readonly params: AnalysisParams;
    }
  | { readonly id: number; readonly type: 'release'; readonly clipId: number }
  /** One-way (no response): transferred channel buffers of results the page has dropped. */
  | { readonly id: number; readonly type: 'recycle'; readonly buffers: readonly ArrayBuffer[] }
  | { readonly id: number; readonly type: 'sample' };

/** An error as plain data (Error objects lose their fields crossing the boundary). */
export interface WireError {
  readonly name: string;
  readonly message: string;
  readonly kind?: string;
  readonly line?: number;
  readonly reason?: string;
  readonly excerpt?: string;
}

export type WorkerResponse =
  | { readonly id: number; readonly type: 'progress'; readonly fraction: number }
  | {
      readonly id: number;
      readonly type: 'parsed';
      readonly motion: Motion;
      readonly warnings: readonly { readonly line: number; readonly message: string }[];
      readonly ms: number;
    }
  | {
      readonly id: number;
      readonly type: 'analysis';
      readonly value: Analysis;
      readonly ms: number;
    }
  | {
      readonly id: number;
      readonly type: 'result';
      readonly value: AnyEditResult;
      readonly ms: number;
    }
  | { readonly id: number; readonly type: 'fit'; readonly value: HandleFit; readonly ms: number }
  | { readonly id: number; readonly type: 'ok' }
  | {
      readonly id: number;
      readonly type: 'sample';
      readonly text: string;
      readonly sampleId: string;
      readonly name: string;
    }
  | { readonly id: number; readonly type: 'error'; readonly error: WireError };

export function toWireError(error: unknown): WireError {
  if (typeof error === 'object' && error !== null) {
    const e = error as {
      name?: unknown;
      message?: unknown;
      kind?: unknown;
      line?: unknown;
      reason?: unknown;
      excerpt?: unknown;
    };
    const wire: { -readonly [K in keyof WireError]: WireError[K] } = {
      name: typeof e.name === 'string' ? e.name : 'Error',
      message: typeof e.message === 'string' ? e.message : String(error),
    };
    if (typeof e.kind === 'string') wire.kind = e.kind;
    if (typeof e.line === 'number') wire.line = e.line;
    if (typeof e.reason === 'string') wire.reason = e.reason;
    if (typeof e.excerpt === 'string') wire.excerpt = e.excerpt;
    return wire;
  }
  return { name: 'Error', message: String(error) };
}

/** An Error carrying the wire fields, so describeError shows `line N: reason`. */
export class RemoteError extends Error {
  readonly kind: string | undefined;
  readonly line: number | undefined;
  readonly reason: string | undefined;
  readonly excerpt: string | undefined;
  constructor(wire: WireError) {
    super(wire.message);
    this.name = wire.name;
    this.kind = wire.kind;
    this.line = wire.line;
    this.reason = wire.reason;
    this.excerpt = wire.excerpt;
  }
}
