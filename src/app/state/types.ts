/** The editor store's state and actions (see CONTEXT.md). */

import type { Analysis } from '../../core/analysis/types';
import type { EditDocument, Method, SourceRef } from '../../core/doc/types';
import type { AnyEditResult } from '../../core/edit/types';
import type { AnalysisParams } from '../../core/gait/types';
import type { Motion } from '../../core/motion/types';

/** Local, not undoable, never shared (theatre.js "ahistoric"). */
export interface Preferences {
  /** Second method shown beside the document's, or null for none. */
  readonly compare: Method | null;
  readonly compareView: 'ghost' | 'split';
  readonly followCamera: boolean;
  /** Playback speed multiplier, [MIN_SPEED, MAX_SPEED]. */
  readonly speed: number;
  readonly loop: boolean;
  readonly panels: {
    readonly params: boolean;
    readonly metrics: boolean;
    readonly timeline: boolean;
    readonly help: boolean;
  };
}

export const MIN_SPEED = 0.1;
export const MAX_SPEED = 4;

export const DEFAULT_PREFERENCES: Preferences = {
  compare: null,
  compareView: 'ghost',
  followCamera: false,
  speed: 1,
  loop: true,
  panels: { params: true, metrics: true, timeline: true, help: false },
};

export interface LoadedClip {
  /** Engine id of the held motion. */
  readonly id: number;
  readonly name: string;
  readonly source: SourceRef;
  /** The text as opened (kept for autosave). */
  readonly text: string;
  readonly motion: Motion;
  readonly warnings: readonly { readonly line: number; readonly message: string }[];
  readonly frameCount: number;
  readonly fps: number;
  /** Seconds: frameCount × frameTime. */
  readonly duration: number;
}

export interface StatusMessage {
  readonly kind: 'info' | 'warning' | 'error';
  /** Plain text, for a text node. */
  readonly text: string;
  /** now() when it was set, so the UI can fade it. */
  readonly at: number;
}

export interface DragState {
  readonly index: number;
  /** The document when the drag began: the undo mark, and what Escape restores. */
  readonly startDoc: EditDocument;
}

export interface PendingFile {
  readonly name: string;
  readonly sha256: string;
  readonly doc: EditDocument;
}

export interface Timing {
  readonly parseMs: number;
  readonly analyzeMs: number;
  /** The last applyEdit (engine-side time). */
  readonly editMs: number;
  /** From the request (dragTo, setParams…) to the result being in the store. */
  readonly recomputeMs: number;
  /**
   * When (performance.now) the recompute that produced the current result read the
   * document: every store action before it is in the result (the latency probe uses it).
   */
  readonly docAt: number;
  readonly recomputes: number;
}

/** Never saved (theatre.js "ephemeral"). */
export interface Session {
  readonly clip: LoadedClip | null;
  /** The analysis for (clip, doc.params); lags doc.params while a re-analysis runs. */
  readonly analysis: Analysis | null;
  readonly result: AnyEditResult | null;
  readonly compareResult: AnyEditResult | null;
  /** Output frame of `result` (0 when there is none). */
  readonly playhead: number;
  readonly playing: boolean;
  readonly hover: number | null;
  readonly drag: DragState | null;
  readonly status: StatusMessage | null;
  readonly loading: { readonly name: string; readonly fraction: number } | null;
  readonly busy: boolean;
  readonly pendingFile: PendingFile | null;
  readonly timing: Timing;
  readonly dragCount: number;
}

export interface History {
  readonly past: readonly EditDocument[];
  readonly future: readonly EditDocument[];
}

export interface EditorData {
  readonly doc: EditDocument;
  readonly history: History;
  readonly baseline: EditDocument;
  readonly prefs: Preferences;
  readonly session: Session;
}

export interface EditorActions {
  loadClipText(text: string, name: string, source: SourceRef, doc?: EditDocument): Promise<boolean>;
  loadSample(doc?: EditDocument): Promise<boolean>;
  beginDrag(index: number): void;
  dragTo(x: number, z: number): void;
  endDrag(): void;
  cancelDrag(): void;
  setMethod(method: Method): void;
  setParams(partial: Partial<AnalysisParams>): void;
  /** Sets N to the fewest handles whose spline the walk follows (core edit/fit.ts). */
  fitHandles(): Promise<void>;
  /**
   * For in-place motion (analysis.inPlace): opens, as a new clip, the motion walked on a
   * still floor (core edit/travel.ts) — repeated to about 8 s when it is one seamless cycle.
   */
  walkInPlace(): Promise<boolean>;
  setCompare(method: Method | null): void;
  setCompareView(view: 'ghost' | 'split'): void;
  setPrefs(partial: Partial<Preferences>): void;
  undo(): void;
  redo(): void;
  newDocument(): void;
  revert(): void;
  applySharedDocument(doc: EditDocument): Promise<boolean>;
  expectFile(name: string, sha256: string, doc: EditDocument): void;
  setHover(index: number | null): void;
  setPlayhead(frame: number): void;
  togglePlay(): void;
  setPlaying(on: boolean): void;
  step(delta: number): void;
  tick(dtSeconds: number): void;
  setSpeed(speed: number): void;
  setLoop(loop: boolean): void;
  setStatus(kind: StatusMessage['kind'], text: string): void;
  clearStatus(): void;
  idle(): Promise<void>;
  /**
   * The view has stopped showing `result`. Unless the store still keeps it (the session's
   * result or compare result, the undo cache), its channel buffer goes back to the engine for
   * reuse: nothing may read `result.motion.data` afterwards.
   */
  releaseResult(result: AnyEditResult): void;
  snapshot(): EditorSnapshot;
}

export type EditorState = EditorData & EditorActions;

/** Plain JSON-safe data for the test hook (window.__editor) and debugging. */
export interface EditorSnapshot {
  readonly clip: {
    readonly name: string;
    readonly source: SourceRef;
    readonly frameCount: number;
    readonly fps: number;
    readonly duration: number;
    readonly warnings: number;
  } | null;
  readonly doc: EditDocument;
  readonly baseline: EditDocument;
  readonly undoDepth: number;
  readonly redoDepth: number;
  readonly prefs: Preferences;
  readonly handles: readonly (readonly [number, number])[];
  readonly originalHandles: readonly (readonly [number, number])[];
  readonly result: {
    readonly method: Method;
    readonly framesOut: number;
    readonly segments: AnyEditResult['report']['segments'];
    readonly splices: AnyEditResult['report']['splices'];
    readonly metrics: AnyEditResult['report']['metrics'];
    /** Root (x, z) of the first, middle and last output frames. */
    readonly rootSamples: readonly (readonly [number, number])[];
    /** Sum of the output channel data: a cheap fingerprint of the edited motion. */
    readonly checksum: number;
  } | null;
  readonly compare: { readonly method: Method; readonly framesOut: number } | null;
  readonly playhead: number;
  readonly sourceFrame: number;
  readonly playing: boolean;
  readonly hover: number | null;
  readonly dragging: number | null;
  readonly dragCount: number;
  readonly status: StatusMessage | null;
  readonly loading: { readonly name: string; readonly fraction: number } | null;
  readonly busy: boolean;
  readonly pendingFile: { readonly name: string; readonly sha256: string } | null;
  readonly timing: Timing;
}
