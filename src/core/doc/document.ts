/** Building edit documents (design §7). Pure: new objects every time, inputs never changed. */

import { DEFAULT_ANALYSIS_PARAMS } from '../gait/types';
import type { AnalysisParams } from '../gait/types';
import type { EditDocument, HandleMove, Method, SourceRef } from './types';

/** The unedited document for a clip: default method and parameters, no moves. */
export function defaultDocument(source: SourceRef): EditDocument {
  return { v: 1, source, method: 'footpath', params: DEFAULT_ANALYSIS_PARAMS, moves: [] };
}

/**
 * The document with handle `index` displaced by (dx, dz); a zero move drops the entry.
 * Moves stay sorted by index so equal edits have equal encodings.
 */
export function withMove(doc: EditDocument, index: number, dx: number, dz: number): EditDocument {
  const moves: HandleMove[] = doc.moves.filter((m) => m.index !== index);
  if (dx !== 0 || dz !== 0) moves.push({ index, dx, dz });
  moves.sort((a, b) => a.index - b.index);
  return { ...doc, moves };
}

export function withMethod(doc: EditDocument, method: Method): EditDocument {
  return { ...doc, method };
}

/**
 * The document with some parameters replaced. Changing `controls` moves every handle to a
 * different frame, so the old moves no longer mean anything: they are dropped.
 */
export function withParams(doc: EditDocument, partial: Partial<AnalysisParams>): EditDocument {
  const params: AnalysisParams = { ...doc.params, ...partial };
  const moves = params.controls === doc.params.controls ? doc.moves : [];
  return { ...doc, params, moves };
}

export function withSource(doc: EditDocument, source: SourceRef): EditDocument {
  return { ...doc, source };
}

/** Structural equality of two documents (plain data, no functions). */
export function documentsEqual(a: EditDocument, b: EditDocument): boolean {
  if (a === b) return true;
  return JSON.stringify(a) === JSON.stringify(b);
}

/**
 * Same clip? (A file is identified by its content hash, not its name; a walk on a still floor
 * of it is another clip, by its loops.)
 */
export function sameSource(a: SourceRef, b: SourceRef): boolean {
  if (a.kind === 'sample' && b.kind === 'sample') return a.id === b.id;
  if (a.kind === 'url' && b.kind === 'url') return a.url === b.url && walkedOf(a) === walkedOf(b);
  if (a.kind === 'file' && b.kind === 'file')
    return a.sha256 === b.sha256 && walkedOf(a) === walkedOf(b);
  return false;
}

/** Loops the source clip is walked on a still floor before the edit (0: as it is). */
export function walkedOf(source: SourceRef): number {
  return source.kind === 'sample' ? 0 : (source.walked ?? 0);
}

/** The source as it is, without a walk on a still floor (the clip its reader opens). */
export function unwalked(source: SourceRef): SourceRef {
  if (source.kind === 'url') return { kind: 'url', url: source.url };
  if (source.kind === 'file') return { kind: 'file', name: source.name, sha256: source.sha256 };
  return source;
}
