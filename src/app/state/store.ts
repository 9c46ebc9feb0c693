/**
 * The editor store (style.md "App and state"): one vanilla zustand store holding the three
 * kinds of state — the undoable document, local preferences, the never-saved session — and
 * every action the UI calls. Derived data (analysis, result) is recomputed from the document,
 * memoised on its inputs and coalesced to one recompute per animation frame.
 */

import { createStore } from 'zustand/vanilla';
import type { Mutate, StoreApi } from 'zustand/vanilla';
import { subscribeWithSelector } from 'zustand/middleware';
import { analyzeMotion } from '../../core/analysis/analyze';
import type { Analysis } from '../../core/analysis/types';
import { DEFAULT_ANALYSIS_PARAMS } from '../../core/gait/types';
import {
  defaultDocument,
  documentsEqual,
  sameSource,
  unwalked,
  walkedOf,
  withMethod,
  withMove,
  withParams,
  withSource,
} from '../../core/doc/document';
import type { EditDocument, Method, SourceRef } from '../../core/doc/types';
import { validateParams } from '../../core/doc/validate';
import { METHODS } from '../../core/doc/types';
import type { AnyEditResult } from '../../core/edit/types';
import { EditError } from '../../core/edit/errors';
import { canWalk, withRootTravel, type TravelResult } from '../../core/edit/travel';
import { editedControlPoints, reshapesInPlace } from '../../core/edit/pipeline';
import { writeBvh } from '../../core/bvh/write';
import { sha256Hex } from '../../core/doc/sha256';
import { defaultSample } from '../worker/core-fns';
import type { SampleClip } from '../worker/core-fns';
import { createMainThreadEngine, paramsKey } from '../worker/engine';
import type { ComputeEngine, HandleFit } from '../worker/engine';
import { describeError } from './errors';
import { loadPreferences, savePreferences } from './prefs';
import type { KeyValueStorage } from './prefs';
import {
  followPlayhead,
  handlePositions,
  originalHandlePositions,
  sourceFrameAt,
} from './selectors';
import type {
  EditorData,
  EditorSnapshot,
  EditorState,
  LoadedClip,
  Preferences,
  Session,
  StatusMessage,
} from './types';
import { MAX_SPEED, MIN_SPEED } from './types';

/** Runs a callback once, soon (requestAnimationFrame in the browser). */
export type Scheduler = (callback: () => void) => void;

export interface EditorDeps {
  engine?: ComputeEngine;
  scheduler?: Scheduler;
  prefsStorage?: KeyValueStorage | null;
  /** Default: the engine's sample() when it has one (the worker), else defaultSample. */
  sample?: () => SampleClip | Promise<SampleClip>;
  now?: () => number;
}

/** The store with subscribeWithSelector's `subscribe(selector, listener, options)`. */
export type EditorStore = Mutate<StoreApi<EditorState>, [['zustand/subscribeWithSelector', never]]>;

/** Undo depth kept (older steps are dropped). */
export const HISTORY_LIMIT = 200;
/** A main edit slower than this (ms) defers the compare method's edit until the drag ends. */
const COMPARE_DEFER_MS = 16;
/** Edit results kept for instant undo/redo. */
const RESULT_CACHE = 8;
/** True when applyEdit would refuse the document's moves (in-place motion reshaped). */
function refusedMoves(analysis: Analysis, doc: EditDocument): boolean {
  try {
    return reshapesInPlace(analysis, editedControlPoints(analysis, doc)) !== null;
  } catch {
    return false; // a move the edit itself rejects, with its own message
  }
}

/** walkInPlace repeats a seamless cycle to about this many seconds, at most MAX_WALK_LOOPS times. */
const WALK_SECONDS = 8;
const MAX_WALK_LOOPS = 16;
/**
 * While dragging, the output metrics are computed at most this often (ms): the other drag
 * frames are previews (the same motion, no output metrics — ~15 % of an edit), since the
 * metrics panel follows a drag only every 250 ms anyway. The drag's end always gets them.
 */
export const DRAG_METRICS_MS = 250;

/** A drag preview: computed without the output metrics. */
function isPreview(result: AnyEditResult): boolean {
  return result.report.metrics.output === null;
}

const PLACEHOLDER_SOURCE: SourceRef = { kind: 'sample', id: 'none' };

/**
 * Default: start once the current task's store calls are done (a microtask). Recomputes never
 * pile up anyway — at most one is in flight and the newest document goes when it returns —
 * and pointer moves already arrive once per animation frame, so waiting for a frame would
 * only add latency.
 */
function defaultScheduler(): Scheduler {
  if (typeof queueMicrotask === 'function') return (callback) => queueMicrotask(callback);
  return (callback) => {
    setTimeout(callback, 0);
  };
}

function defaultNow(): number {
  return typeof performance !== 'undefined' ? performance.now() : Date.now();
}

function defaultPrefsStorage(): KeyValueStorage | null {
  try {
    return typeof localStorage !== 'undefined' ? localStorage : null;
  } catch {
    // Access to localStorage throws in some sandboxed frames.
    return null;
  }
}

/**
 * Handle moves are kept to 1/1000 of a clip unit (a millimetre in metre clips): the document
 * holds exactly what the link carries, and links stay short. `+ 0` turns -0 into 0.
 */
function roundMove(value: number): number {
  return Math.round(value * 1000) / 1000 + 0;
}

function clamp(value: number, lo: number, hi: number): number {
  return value < lo ? lo : value > hi ? hi : value;
}

/** The document and method a result is for: a memo key. */
function resultKey(clipId: number, doc: EditDocument, method: Method): string {
  const moves = doc.moves.map((m) => `${m.index}:${m.dx}:${m.dz}`).join(',');
  return `${clipId}/${method}/${paramsKey(doc.params)}/${moves}`;
}

function emptySession(): Session {
  return {
    clip: null,
    analysis: null,
    result: null,
    compareResult: null,
    playhead: 0,
    playing: false,
    hover: null,
    drag: null,
    status: null,
    loading: null,
    busy: false,
    pendingFile: null,
    timing: { parseMs: 0, analyzeMs: 0, editMs: 0, recomputeMs: 0, recomputes: 0, docAt: 0 },
    dragCount: 0,
  };
}

export function createEditorStore(deps: EditorDeps = {}): EditorStore {
  const engine = deps.engine ?? createMainThreadEngine();
  const schedule = deps.scheduler ?? defaultScheduler();
  const prefsStorage = deps.prefsStorage === undefined ? defaultPrefsStorage() : deps.prefsStorage;
  const engineSample = engine.sample?.bind(engine);
  const sample: () => SampleClip | Promise<SampleClip> =
    deps.sample ?? engineSample ?? defaultSample;
  const now = deps.now ?? defaultNow;

  // ---- recompute machinery (closure state, not store state: never rendered) ----
  let scheduled = false;
  let running = false;
  let dirty = false;
  let requestedAt = 0;
  let loadSeq = 0;
  let loadsInFlight = 0;
  let playClock = 0;
  let compareDeferred = false;
  /** When the last result with output metrics was shown during the current drag. */
  let metricsAt = 0;
  let metricsTimer: ReturnType<typeof setTimeout> | null = null;
  const results = new Map<string, AnyEditResult>();
  /** resultKey of session.result (what a drag's end keeps in the cache). */
  let shownKey = '';
  let idleWaiters: (() => void)[] = [];

  const initialPrefs = loadPreferences(prefsStorage);
  const placeholder = defaultDocument(PLACEHOLDER_SOURCE);

  const store = createStore<EditorState>()(
    subscribeWithSelector((set, get) => {
      const setSession = (partial: Partial<Session>): void => {
        set((s) => ({ session: { ...s.session, ...partial } }));
      };

      const status = (kind: StatusMessage['kind'], text: string): StatusMessage => ({
        kind,
        text,
        at: now(),
      });

      const settleIdle = (): void => {
        if (scheduled || running || loadsInFlight > 0) return;
        const waiters = idleWaiters;
        idleWaiters = [];
        for (const resolve of waiters) resolve();
      };

      const rememberResult = (key: string, result: AnyEditResult): void => {
        results.delete(key);
        results.set(key, result);
        while (results.size > RESULT_CACHE) {
          results.delete(results.keys().next().value as string);
        }
      };

      /**
       * Queue a recompute of analysis/result for the current document. Latest wins: at most
       * one is in flight; requests meanwhile only mark the document dirty, and the newest
       * document is sent the moment the running one returns (recompute's finally).
       */
      const requestRecompute = (): void => {
        if (get().session.clip === null) return;
        if (!dirty) requestedAt = now();
        dirty = true;
        if (scheduled || running) return;
        scheduled = true;
        setSession({ busy: true });
        schedule(() => {
          scheduled = false;
          void recompute();
        });
      };

      const editFor = async (
        clipId: number,
        doc: EditDocument,
        method: Method,
        preview: boolean,
      ): Promise<{ result: AnyEditResult; ms: number }> => {
        const key = resultKey(clipId, doc, method);
        const cached = results.get(key);
        if (cached !== undefined) return { result: cached, ms: 0 };
        const target = method === doc.method ? doc : withMethod(doc, method);
        const { value, ms } = await engine.edit(clipId, target, preview);
        // Mid-drag results are never asked for again (undo goes to the drag's start or end):
        // keeping them would hold ~2.5 MB each on long clips and feed the garbage collector.
        if (get().session.drag === null && !isPreview(value)) rememberResult(key, value);
        return { result: value, ms };
      };

      /** A drag left still for DRAG_METRICS_MS on a preview gets its metrics then. */
      const refreshMetricsLater = (): void => {
        if (metricsTimer !== null) clearTimeout(metricsTimer);
        metricsTimer = setTimeout(() => {
          metricsTimer = null;
          const { session: s } = get();
          if (s.drag !== null && s.result !== null && isPreview(s.result)) requestRecompute();
        }, DRAG_METRICS_MS);
      };

      const recompute = async (): Promise<void> => {
        running = true;
        dirty = false;
        const started = requestedAt;
        const docAt = now();
        const { doc, session, prefs } = get();
        const clip = session.clip;
        try {
          if (clip === null || clip.frameCount < 2) return;
          let analysis: Analysis | null = session.analysis;
          let analyzeMs = session.timing.analyzeMs;
          if (analysis === null || paramsKey(analysis.params) !== paramsKey(doc.params)) {
            const analysed = await engine.analyze(clip.id, doc.params);
            analysis = analysed.value;
            analyzeMs = analysed.ms;
          }
          const preview = get().session.drag !== null && now() - metricsAt < DRAG_METRICS_MS;
          const main = await editFor(clip.id, doc, doc.method, preview);
          const compareMethod = prefs.compare;
          // While dragging, a slow edit (> one frame) defers the second method to the drag's
          // end so the dragged path keeps up; the ghost shows its last result meanwhile.
          const deferCompare = get().session.drag !== null && main.ms > COMPARE_DEFER_MS;
          let compare: { result: AnyEditResult } | null = null;
          if (compareMethod !== null && compareMethod !== doc.method) {
            if (deferCompare) {
              compareDeferred = true;
              compare = session.compareResult === null ? null : { result: session.compareResult };
            } else {
              compare = await editFor(clip.id, doc, compareMethod, preview);
            }
          }
          // A newer clip replaced this one while we computed: drop the result.
          if (get().session.clip !== clip) return;
          const s = get().session;
          const playhead = followPlayhead(s.result, main.result, s.playhead);
          shownKey = resultKey(clip.id, doc, doc.method);
          if (s.drag !== null) {
            if (isPreview(main.result)) refreshMetricsLater();
            else metricsAt = now();
          }
          setSession({
            analysis,
            result: main.result,
            compareResult: compare === null ? null : compare.result,
            playhead,
            timing: {
              parseMs: s.timing.parseMs,
              analyzeMs,
              editMs: main.ms,
              recomputeMs: now() - started,
              recomputes: s.timing.recomputes + 1,
              docAt,
            },
            status:
              s.status !== null &&
              s.status.kind === 'error' &&
              s.status.text.startsWith('Edit failed')
                ? null
                : s.status,
          });
        } catch (error) {
          if (get().session.clip === clip) {
            setSession({ status: status('error', `Edit failed: ${describeError(error)}`) });
          }
        } finally {
          running = false;
          // The newest document goes at once (no wait for a frame); busy stays on.
          if (dirty) void recompute();
          else setSession({ busy: false });
          settleIdle();
        }
      };

      /** Make `next` the document as one undo step; a new edit clears redo. */
      const commit = (next: EditDocument): void => {
        const { doc, history } = get();
        if (documentsEqual(doc, next)) return;
        const past = [...history.past, doc];
        if (past.length > HISTORY_LIMIT) past.splice(0, past.length - HISTORY_LIMIT);
        set({ doc: next, history: { past, future: [] } });
        requestRecompute();
      };

      const canEdit = (): boolean => {
        const { session } = get();
        return session.clip !== null && session.drag === null && session.clip.frameCount >= 2;
      };

      const openText = async (
        text: string,
        name: string,
        source: SourceRef,
        linkedDoc?: EditDocument,
      ): Promise<boolean> => {
        const seq = ++loadSeq;
        loadsInFlight++;
        setSession({ loading: { name, fraction: 0 } });
        let clipId: number | null = null;
        try {
          const parsed = await engine.parse(text, (fraction) => {
            if (seq !== loadSeq) return;
            const loading = get().session.loading;
            if (loading !== null && fraction - loading.fraction >= 0.01) {
              setSession({ loading: { name, fraction: clamp(fraction, 0, 1) } });
            }
          });
          clipId = parsed.clipId;
          const motion = parsed.motion;
          const pending = get().session.pendingFile;
          let doc: EditDocument;
          let matchedPending = false;
          if (linkedDoc !== undefined) {
            doc = withSource(linkedDoc, source);
          } else if (
            pending !== null &&
            sameSource(source, { kind: 'file', name: pending.name, sha256: pending.sha256 })
          ) {
            doc = withSource(pending.doc, source);
            matchedPending = true;
          } else {
            doc = defaultDocument(source);
          }

          let analysis: Analysis | null = null;
          let result: AnyEditResult | null = null;
          let compareResult: AnyEditResult | null = null;
          let analyzeMs = 0;
          let editMs = 0;
          let droppedMoves = false;
          const editable = motion.frameCount >= 2;
          if (editable) {
            const analysed = await engine.analyze(clipId, doc.params);
            analysis = analysed.value;
            analyzeMs = analysed.ms;
            // A saved or shared edit of a clip the analysis now calls in place: open the clip
            // without the moves applyEdit would refuse, and say so.
            if (doc.moves.length > 0 && refusedMoves(analysis, doc)) {
              doc = { ...doc, moves: [] };
              droppedMoves = true;
            }
            const main = await editFor(clipId, doc, doc.method, false);
            result = main.result;
            editMs = main.ms;
            const compareMethod = get().prefs.compare;
            if (compareMethod !== null && compareMethod !== doc.method) {
              compareResult = (await editFor(clipId, doc, compareMethod, false)).result;
            }
          }
          if (seq !== loadSeq) {
            // A later load started; this one is stale.
            engine.release(clipId);
            return false;
          }

          const fps = 1 / motion.frameTime;
          const clip: LoadedClip = {
            id: clipId,
            name,
            source,
            text,
            motion,
            warnings: parsed.warnings,
            frameCount: motion.frameCount,
            fps,
            duration: motion.frameCount * motion.frameTime,
          };
          const previous = get().session.clip;
          const notes: string[] = [
            `Opened ${name}: ${motion.frameCount} frames at ${Math.round(fps * 100) / 100} fps`,
          ];
          if (parsed.warnings.length > 0) {
            notes.push(
              `${parsed.warnings.length} warning${parsed.warnings.length === 1 ? '' : 's'} (first: ${parsed.warnings[0]!.message})`,
            );
          }
          if (!editable) notes.push('fewer than 2 frames: editing disabled');
          // What the analysis could not find (no feet, no cycles…) explains a flat result.
          const analysisWarnings = analysis === null ? [] : analysis.warnings;
          if (analysisWarnings.length > 0) {
            const more =
              analysisWarnings.length > 1 ? ` (+${analysisWarnings.length - 1} more)` : '';
            notes.push(`${analysisWarnings[0]!}${more}`);
          }
          if (analysis !== null && canWalk(analysis)) {
            notes.push('"walk it on a still floor" in the panel gives it the travel of its feet');
          }
          if (matchedPending) notes.push('applied the shared edit');
          if (droppedMoves) {
            notes.push("the edit's handle moves were dropped: the clip moves in place");
          }
          const prevSession = get().session;
          playClock = 0;
          shownKey = result === null ? '' : resultKey(clipId, doc, doc.method);
          set({
            doc,
            baseline: doc,
            history: { past: [], future: [] },
            session: {
              ...prevSession,
              clip,
              analysis,
              result,
              compareResult,
              playhead: 0,
              playing: false,
              hover: null,
              drag: null,
              loading: null,
              pendingFile: matchedPending ? null : prevSession.pendingFile,
              status: status(
                parsed.warnings.length > 0 ||
                  !editable ||
                  analysisWarnings.length > 0 ||
                  droppedMoves
                  ? 'warning'
                  : 'info',
                notes.join('; '),
              ),
              timing: {
                parseMs: parsed.ms,
                analyzeMs,
                editMs,
                recomputeMs: 0,
                recomputes: prevSession.timing.recomputes,
                docAt: now(),
              },
            },
          });
          if (previous !== null) engine.release(previous.id);
          return true;
        } catch (error) {
          if (clipId !== null) engine.release(clipId);
          if (seq === loadSeq) {
            setSession({
              loading: null,
              status: status('error', `Could not open ${name}: ${describeError(error)}`),
            });
          }
          return false;
        } finally {
          loadsInFlight--;
          settleIdle();
        }
      };

      /**
       * Walks the open in-place clip on a still floor — `loops` times, or (null) a seamless
       * cycle for about WALK_SECONDS and anything else once — and opens the walked clip, with
       * `linkedDoc` when given. Its source is the in-place clip's with the loops (walked), so
       * its links and autosave name the clip a reader has.
       */
      const walkOpenClip = async (
        loops: number | null,
        linkedDoc?: EditDocument,
      ): Promise<boolean> => {
        const { clip, analysis } = get().session;
        if (!canEdit() || clip === null || analysis === null) return false;
        if (analysis.inPlace !== true) {
          setSession({ status: status('warning', `${clip.name} travels already`) });
          return false;
        }
        // Walked as analysed with the default parameters (the spline's aside), so a link's
        // `walked`, which carries no parameters, walks it the same way.
        const p = analysis.params,
          d = DEFAULT_ANALYSIS_PARAMS;
        const defaults =
          p.contactHeight === d.contactHeight &&
          p.contactSpeed === d.contactSpeed &&
          p.lambda === d.lambda &&
          p.turnLimitDeg === d.turnLimitDeg &&
          p.slopeWindow === d.slopeWindow;
        const walkable = defaults ? analysis : analyzeMotion(clip.motion);
        const wanted =
          loops ?? Math.min(MAX_WALK_LOOPS, Math.max(1, Math.ceil(WALK_SECONDS / clip.duration)));
        let travelled: TravelResult;
        let laps = wanted;
        try {
          try {
            travelled = withRootTravel(walkable, { loops: wanted });
          } catch (error) {
            const fallBack =
              loops === null &&
              error instanceof EditError &&
              error.kind === 'badLoops' &&
              wanted > 1;
            if (!fallBack) throw error;
            travelled = withRootTravel(walkable);
            laps = 1;
          }
        } catch (error) {
          setSession({
            status: status('error', `Could not walk ${clip.name}: ${describeError(error)}`),
          });
          return false;
        }
        const text = writeBvh(travelled.motion);
        const name = `${clip.name.replace(/\.bvh$/i, '')} walked${laps > 1 ? ` ×${laps}` : ''}.bvh`;
        const from = unwalked(clip.source);
        const source: SourceRef =
          from.kind === 'sample'
            ? { kind: 'file', name, sha256: sha256Hex(new TextEncoder().encode(text)) }
            : { ...from, walked: laps };
        return openText(text, name, source, linkedDoc);
      };

      /**
       * openText, but an edit of the clip walked on a still floor (its source's `walked`: a
       * link, or the file a link asked for) first opens the in-place clip as it is, then walks
       * it so and opens the walked clip with the edit.
       */
      const loadClipText = async (
        text: string,
        name: string,
        source: SourceRef,
        linkedDoc?: EditDocument,
      ): Promise<boolean> => {
        const pending = get().session.pendingFile;
        const linked =
          linkedDoc ??
          (pending !== null &&
          sameSource(source, { kind: 'file', name: pending.name, sha256: pending.sha256 })
            ? pending.doc
            : undefined);
        const loops = linked !== undefined && walkedOf(source) === 0 ? walkedOf(linked.source) : 0;
        if (loops === 0) return openText(text, name, source, linkedDoc);
        if (linkedDoc === undefined) setSession({ pendingFile: null });
        if (!(await openText(text, name, source))) return false;
        if (!(await walkOpenClip(loops, linked))) return false;
        const shown = get().session.status;
        if (shown !== null) {
          setSession({
            status: status(
              shown.kind,
              `${shown.text}; applied the shared edit, of the clip walked ×${loops} on a still floor`,
            ),
          });
        }
        return true;
      };

      const data: EditorData = {
        doc: placeholder,
        history: { past: [], future: [] },
        baseline: placeholder,
        prefs: initialPrefs,
        session: emptySession(),
      };

      return {
        ...data,

        loadClipText,

        loadSample: async (doc) => {
          const seq = loadSeq;
          loadsInFlight++;
          if (get().session.loading === null)
            setSession({ loading: { name: 'sample', fraction: 0 } });
          let clip: SampleClip;
          try {
            clip = await sample();
          } catch (error) {
            setSession({
              loading: null,
              status: status('error', `Could not make the sample: ${describeError(error)}`),
            });
            return false;
          } finally {
            loadsInFlight--;
            settleIdle();
          }
          // Another load started while the sample was being made: it wins.
          if (seq !== loadSeq) return false;
          return loadClipText(clip.text, clip.name, { kind: 'sample', id: clip.id }, doc);
        },

        beginDrag: (index) => {
          const { session, doc } = get();
          const analysis = session.analysis;
          if (!canEdit() || analysis === null) return;
          if (!Number.isInteger(index) || index < 0 || index >= analysis.path.controlFrames.length)
            return;
          if (analysis.path.controlFrames.length !== doc.params.controls) return;
          if (analysis.inPlace === true) {
            // applyEdit would refuse every move: say why rather than start a dead drag.
            const text =
              'This clip moves in place (its root does not travel): there is no path to edit' +
              (canWalk(analysis)
                ? '. "walk it on a still floor" in the panel gives it the travel of its feet'
                : '');
            setSession({ status: status('warning', text) });
            return;
          }
          metricsAt = now(); // the result on screen has its metrics
          setSession({ drag: { index, startDoc: doc }, playing: false });
        },

        dragTo: (x, z) => {
          const { session } = get();
          const drag = session.drag;
          const analysis = session.analysis;
          if (drag === null || analysis === null) return;
          if (!Number.isFinite(x) || !Number.isFinite(z)) return;
          const points = analysis.path.controlPoints;
          const baseX = points[drag.index * 2]!;
          const baseZ = points[drag.index * 2 + 1]!;
          // Absolute: from the mark, never summed deltas (tldraw DraggingHandle).
          const next = withMove(
            drag.startDoc,
            drag.index,
            roundMove(x - baseX),
            roundMove(z - baseZ),
          );
          if (documentsEqual(next, get().doc)) return;
          set({ doc: next });
          requestRecompute();
        },

        endDrag: () => {
          const { session, doc, history } = get();
          const drag = session.drag;
          if (drag === null) return;
          if (documentsEqual(doc, drag.startDoc)) {
            set({ doc: drag.startDoc, session: { ...session, drag: null } });
            if (compareDeferred) {
              compareDeferred = false;
              requestRecompute();
            }
            return;
          }
          const past = [...history.past, drag.startDoc];
          if (past.length > HISTORY_LIMIT) past.splice(0, past.length - HISTORY_LIMIT);
          // The drag's last result is an undo/redo target: keep it (mid-drag ones are not);
          // a preview is recomputed with its metrics instead.
          let stale = compareDeferred;
          if (session.clip !== null && session.result !== null) {
            const key = resultKey(session.clip.id, doc, doc.method);
            if (key !== shownKey || isPreview(session.result)) stale = true;
            else rememberResult(key, session.result);
          }
          if (session.compareResult !== null && isPreview(session.compareResult)) stale = true;
          set({
            history: { past, future: [] },
            session: { ...session, drag: null, dragCount: session.dragCount + 1 },
          });
          compareDeferred = false;
          if (stale) requestRecompute();
        },

        cancelDrag: () => {
          const { session } = get();
          const drag = session.drag;
          if (drag === null) return;
          set({ doc: drag.startDoc, session: { ...session, drag: null } });
          compareDeferred = false;
          requestRecompute();
        },

        setMethod: (method) => {
          if (!canEdit() || !METHODS.includes(method)) return;
          commit(withMethod(get().doc, method));
        },

        fitHandles: async () => {
          const clip = get().session.clip;
          if (!canEdit() || clip === null) return;
          let fit: HandleFit;
          try {
            fit = (await engine.fit(clip.id, get().doc.params)).value;
          } catch (error) {
            setSession({ status: status('error', `Handles not fitted: ${describeError(error)}`) });
            return;
          }
          if (get().session.clip !== clip || !canEdit()) return;
          const text =
            `${fit.controls} handles: the walk stays within ${fit.maxOffsetCm.toFixed(0)} cm of the spline` +
            (fit.withinTolerance ? '' : ' (the closest fit up to 16 handles)');
          if (fit.controls !== get().doc.params.controls) {
            // One undo step, like moving the N slider (the handle moves reset with N).
            commit(withParams(get().doc, { controls: fit.controls }));
          }
          setSession({ status: status('info', text) });
        },

        walkInPlace: () => walkOpenClip(null),

        setParams: (partial) => {
          if (!canEdit()) return;
          const next = withParams(get().doc, partial);
          try {
            // The same bounds as a shared link: the panel cannot make a document a link can't carry.
            validateParams(next.params);
          } catch (error) {
            setSession({
              status: status('error', `Parameter not applied: ${describeError(error)}`),
            });
            return;
          }
          commit(next);
        },

        setCompare: (method) => {
          if (method !== null && !METHODS.includes(method)) return;
          set((s) => ({ prefs: { ...s.prefs, compare: method } }));
          if (method === null) setSession({ compareResult: null });
          else requestRecompute();
        },

        setCompareView: (view) => {
          set((s) => ({ prefs: { ...s.prefs, compareView: view } }));
        },

        setPrefs: (partial) => {
          const before = get().prefs.compare;
          set((s) => ({ prefs: { ...s.prefs, ...partial } }));
          const after = get().prefs;
          if (
            after.speed !== clamp(after.speed, MIN_SPEED, MAX_SPEED) ||
            !Number.isFinite(after.speed)
          ) {
            set({
              prefs: {
                ...after,
                speed: Number.isFinite(after.speed) ? clamp(after.speed, MIN_SPEED, MAX_SPEED) : 1,
              },
            });
          }
          if (after.compare !== before) {
            if (after.compare === null) setSession({ compareResult: null });
            else requestRecompute();
          }
        },

        undo: () => {
          const { history, doc, session } = get();
          if (session.drag !== null || history.past.length === 0) return;
          const previous = history.past[history.past.length - 1]!;
          set({
            doc: previous,
            history: { past: history.past.slice(0, -1), future: [doc, ...history.future] },
          });
          requestRecompute();
        },

        redo: () => {
          const { history, doc, session } = get();
          if (session.drag !== null || history.future.length === 0) return;
          const next = history.future[0]!;
          set({
            doc: next,
            history: { past: [...history.past, doc], future: history.future.slice(1) },
          });
          requestRecompute();
        },

        newDocument: () => {
          const { session } = get();
          if (session.clip === null || session.drag !== null) return;
          commit(defaultDocument(session.clip.source));
        },

        revert: () => {
          const { session, baseline } = get();
          if (session.clip === null || session.drag !== null) return;
          commit(baseline);
        },

        applySharedDocument: async (shared) => {
          const { session } = get();
          if (session.clip === null || session.drag !== null) return false;
          const next = withSource(shared, session.clip.source);
          commit(next);
          set({ baseline: next });
          await get().idle();
          const s = get().session.status;
          return !(s !== null && s.kind === 'error' && s.text.startsWith('Edit failed'));
        },

        expectFile: (name, sha256, doc) => {
          setSession({
            pendingFile: { name, sha256, doc },
            status: status(
              'info',
              walkedOf(doc.source) > 0
                ? `This link edits ${name} walked ×${walkedOf(doc.source)} on a still floor; open ${name} to see the edit.`
                : `This link edits ${name}; open that file to see the edit.`,
            ),
          });
        },

        setHover: (index) => {
          if (get().session.hover === index) return;
          setSession({ hover: index });
        },

        setPlayhead: (frame) => {
          const result = get().session.result;
          const last = result === null ? 0 : result.report.framesOut - 1;
          const next = Number.isFinite(frame) ? clamp(Math.round(frame), 0, Math.max(0, last)) : 0;
          playClock = 0;
          setSession({ playhead: next });
        },

        togglePlay: () => {
          get().setPlaying(!get().session.playing);
        },

        setPlaying: (on) => {
          const { session, prefs } = get();
          if (session.result === null) {
            if (session.playing) setSession({ playing: false });
            return;
          }
          const last = session.result.report.framesOut - 1;
          playClock = 0;
          if (on && !prefs.loop && session.playhead >= last) {
            setSession({ playing: true, playhead: 0 });
          } else {
            setSession({ playing: on });
          }
        },

        step: (delta) => {
          const { session, prefs } = get();
          if (session.result === null || !Number.isFinite(delta)) return;
          const count = session.result.report.framesOut;
          let next = session.playhead + Math.round(delta);
          if (prefs.loop) next = ((next % count) + count) % count;
          else next = clamp(next, 0, count - 1);
          playClock = 0;
          setSession({ playhead: next, playing: false });
        },

        tick: (dtSeconds) => {
          const { session, prefs } = get();
          if (!session.playing || session.result === null || session.clip === null) return;
          if (!Number.isFinite(dtSeconds) || dtSeconds <= 0) return;
          playClock += dtSeconds * prefs.speed * session.clip.fps;
          const whole = Math.floor(playClock);
          if (whole === 0) return;
          playClock -= whole;
          const count = session.result.report.framesOut;
          let next = session.playhead + whole;
          if (next >= count) {
            if (prefs.loop) next %= count;
            else {
              setSession({ playhead: count - 1, playing: false });
              return;
            }
          }
          setSession({ playhead: next });
        },

        setSpeed: (speed) => {
          if (!Number.isFinite(speed)) return;
          set((s) => ({ prefs: { ...s.prefs, speed: clamp(speed, MIN_SPEED, MAX_SPEED) } }));
        },

        setLoop: (loop) => {
          set((s) => ({ prefs: { ...s.prefs, loop } }));
        },

        setStatus: (kind, text) => {
          setSession({ status: status(kind, text) });
        },

        clearStatus: () => {
          setSession({ status: null });
        },

        idle: () =>
          new Promise<void>((resolve) => {
            idleWaiters.push(resolve);
            settleIdle();
          }),

        releaseResult: (result) => {
          const { session } = get();
          if (session.clip === null || result === session.result) return;
          if (result === session.compareResult) return;
          for (const kept of results.values()) if (kept === result) return;
          engine.recycle?.(session.clip.id, result);
        },

        snapshot: () => makeSnapshot(get()),
      };
    }),
  );

  // Preferences persist on every change (they are small).
  store.subscribe(
    (s) => s.prefs,
    (prefs: Preferences) => savePreferences(prefsStorage, prefs),
  );

  return store;
}

function pairs(points: Float64Array | null): [number, number][] {
  const out: [number, number][] = [];
  if (points === null) return out;
  for (let i = 0; i + 1 < points.length; i += 2) out.push([points[i]!, points[i + 1]!]);
  return out;
}

function makeSnapshot(state: EditorState): EditorSnapshot {
  const { session } = state;
  const clip = session.clip;
  const result = session.result;
  let resultSummary: EditorSnapshot['result'] = null;
  if (result !== null) {
    const root = result.rootPath;
    const frames = root.length / 2;
    const samples: [number, number][] = [];
    for (const f of frames > 0 ? [0, Math.floor(frames / 2), frames - 1] : []) {
      samples.push([root[f * 2]!, root[f * 2 + 1]!]);
    }
    let checksum = 0;
    const data = result.motion.data;
    for (let i = 0; i < data.length; i++) checksum += data[i]!;
    resultSummary = {
      method: result.report.method,
      framesOut: result.report.framesOut,
      segments: result.report.segments,
      splices: result.report.splices,
      metrics: result.report.metrics,
      rootSamples: samples,
      checksum,
    };
  }
  const compare = session.compareResult;
  return {
    clip:
      clip === null
        ? null
        : {
            name: clip.name,
            source: clip.source,
            frameCount: clip.frameCount,
            fps: clip.fps,
            duration: clip.duration,
            warnings: clip.warnings.length,
          },
    doc: state.doc,
    baseline: state.baseline,
    undoDepth: state.history.past.length,
    redoDepth: state.history.future.length,
    prefs: state.prefs,
    handles: pairs(handlePositions(state)),
    originalHandles: pairs(originalHandlePositions(state)),
    result: resultSummary,
    compare:
      compare === null
        ? null
        : { method: compare.report.method, framesOut: compare.report.framesOut },
    playhead: session.playhead,
    sourceFrame: sourceFrameAt(state),
    playing: session.playing,
    hover: session.hover,
    dragging: session.drag === null ? null : session.drag.index,
    dragCount: session.dragCount,
    status: session.status,
    loading: session.loading,
    busy: session.busy,
    pendingFile:
      session.pendingFile === null
        ? null
        : { name: session.pendingFile.name, sha256: session.pendingFile.sha256 },
    timing: session.timing,
  };
}
