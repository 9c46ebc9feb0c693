/** Derived values read by the UI and the scene; pure functions of the state. */

import type { AnyEditResult } from '../../core/edit/types';
import type { EditorData } from './types';

/** Original handle positions N×2 (x, z), i = k*2: the fine path at the control frames. */
export function originalHandlePositions(state: EditorData): Float64Array | null {
  const analysis = state.session.analysis;
  return analysis === null ? null : analysis.path.controlPoints;
}

/**
 * Where the handles are now, N×2 (x, z), i = k*2: the original positions plus the document's
 * moves. A new array each call; memoise on (analysis, doc) if you call it per frame.
 */
export function handlePositions(state: EditorData): Float64Array | null {
  const base = originalHandlePositions(state);
  if (base === null) return null;
  const out = new Float64Array(base);
  const count = base.length / 2;
  for (const move of state.doc.moves) {
    if (move.index >= count) continue;
    out[move.index * 2] = base[move.index * 2]! + move.dx;
    out[move.index * 2 + 1] = base[move.index * 2 + 1]! + move.dz;
  }
  return out;
}

/** The source frame whose pose the output frame shows (paper §3.5: deletions/insertions). */
export function sourceFrameAt(state: EditorData, outputFrame = state.session.playhead): number {
  const result = state.session.result;
  if (result === null) return outputFrame;
  const map = result.report.frameMap;
  if (map.length === 0) return 0;
  return map[Math.min(Math.max(0, outputFrame), map.length - 1)]!;
}

export function canUndo(state: EditorData): boolean {
  return state.session.drag === null && state.history.past.length > 0;
}

export function canRedo(state: EditorData): boolean {
  return state.session.drag === null && state.history.future.length > 0;
}

/**
 * The playhead in a new result: the output frame showing the source frame nearest the one
 * shown before (so the character stays put when cycles are deleted or inserted upstream).
 */
export function followPlayhead(
  previous: AnyEditResult | null,
  next: AnyEditResult,
  playhead: number,
): number {
  const count = next.report.framesOut;
  if (count <= 0) return 0;
  if (previous === null) return Math.min(Math.max(0, playhead), count - 1);
  const oldMap = previous.report.frameMap;
  if (oldMap.length === 0) return 0;
  const source = oldMap[Math.min(Math.max(0, playhead), oldMap.length - 1)]!;
  const map = next.report.frameMap;
  let best = Math.min(playhead, count - 1);
  let bestScore = Infinity;
  for (let i = 0; i < map.length; i++) {
    // Nearest source frame first, then nearest to the old output frame.
    const score = Math.abs(map[i]! - source) * 1e6 + Math.abs(i - playhead);
    if (score < bestScore) {
      bestScore = score;
      best = i;
    }
  }
  return best;
}
