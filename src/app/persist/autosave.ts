/**
 * Autosave (issue 5 "Keep", issue 6): the document and the last opened clip go to a key-value
 * store (IndexedDB in the browser) shortly after every change, and come back on reload. What
 * comes back is untrusted like a link: validated before use. A corrupt autosave is moved aside
 * under another key (kept, never deleted) and the app starts clean with a notice.
 */

import { DocError } from '../../core/doc/errors';
import { validateDocument, validateSource } from '../../core/doc/validate';
import type { EditDocument, SourceRef } from '../../core/doc/types';
import type { EditorStore } from '../state/store';
import { describeError } from '../state/errors';
import type { AsyncKeyValue } from './kv';

export const AUTOSAVE_DOC_KEY = 'autosave.doc';
export const AUTOSAVE_CLIP_KEY = 'autosave.clip';
/** Prefix of set-aside records: `autosave.corrupt.<time>.doc` / `.clip`. */
export const CORRUPT_PREFIX = 'autosave.corrupt.';
/** Where the previous autosave goes when a link replaces the work (so a link loses nothing). */
export const PREVIOUS_PREFIX = 'autosave.previous.';

/** Largest clip text kept in the autosave (characters). */
export const MAX_AUTOSAVE_CLIP_CHARS = 256 * 1024 * 1024;
const MAX_NAME = 255;

export interface SavedClip {
  readonly name: string;
  readonly source: SourceRef;
  readonly text: string;
}

export interface SavedWork {
  readonly doc: EditDocument;
  readonly clip: SavedClip;
}

export type ReadOutcome =
  | { readonly kind: 'none' }
  | { readonly kind: 'ok'; readonly work: SavedWork }
  | { readonly kind: 'corrupt'; readonly reason: string };

/** The doc record: JSON text, so reading it back is JSON.parse + validate like a link. */
function docRecord(doc: EditDocument): string {
  return JSON.stringify(doc);
}

function clipRecord(clip: SavedClip): { name: string; source: string; text: string } {
  return { name: clip.name, source: JSON.stringify(clip.source), text: clip.text };
}

function readClip(value: unknown): SavedClip {
  if (typeof value !== 'object' || value === null || Array.isArray(value)) {
    throw new DocError('schema', 'clip', 'not a saved clip');
  }
  const keys = Object.keys(value).sort().join(',');
  if (keys !== 'name,source,text') throw new DocError('schema', 'clip', 'unexpected fields');
  const v = value as { name: unknown; source: unknown; text: unknown };
  if (typeof v.name !== 'string' || v.name.length === 0 || v.name.length > MAX_NAME) {
    throw new DocError('schema', 'clip.name', 'not a file name');
  }
  if (typeof v.text !== 'string' || v.text.length > MAX_AUTOSAVE_CLIP_CHARS) {
    throw new DocError('schema', 'clip.text', 'not clip text');
  }
  if (typeof v.source !== 'string') throw new DocError('schema', 'clip.source', 'not a source');
  let source: unknown;
  try {
    source = JSON.parse(v.source);
  } catch {
    throw new DocError('json', 'clip.source', 'not JSON');
  }
  return { name: v.name, source: validateSource(source, 'clip.source'), text: v.text };
}

/** Read and validate the autosave without changing anything. */
export async function readAutosave(kv: AsyncKeyValue): Promise<ReadOutcome> {
  const [rawDoc, rawClip] = await Promise.all([
    kv.get(AUTOSAVE_DOC_KEY),
    kv.get(AUTOSAVE_CLIP_KEY),
  ]);
  if (rawDoc === undefined && rawClip === undefined) return { kind: 'none' };
  try {
    if (typeof rawDoc !== 'string') throw new DocError('schema', 'doc', 'missing or not text');
    let json: unknown;
    try {
      json = JSON.parse(rawDoc);
    } catch {
      throw new DocError('json', 'doc', 'not JSON');
    }
    const doc = validateDocument(json);
    const clip = readClip(rawClip);
    return { kind: 'ok', work: { doc, clip } };
  } catch (error) {
    return { kind: 'corrupt', reason: describeError(error) };
  }
}

/** Move the current autosave records under `prefix<time>.` (copies first, then removes). */
export async function setAside(kv: AsyncKeyValue, prefix: string, time: number): Promise<string> {
  const base = `${prefix}${time}`;
  const [rawDoc, rawClip] = await Promise.all([
    kv.get(AUTOSAVE_DOC_KEY),
    kv.get(AUTOSAVE_CLIP_KEY),
  ]);
  if (rawDoc !== undefined) await kv.set(`${base}.doc`, rawDoc);
  if (rawClip !== undefined) await kv.set(`${base}.clip`, rawClip);
  await kv.delete(AUTOSAVE_DOC_KEY);
  await kv.delete(AUTOSAVE_CLIP_KEY);
  return base;
}

export type RestoreOutcome = 'none' | 'restored' | 'corrupt';

/**
 * Restore the autosaved clip and document into the store. A record that does not validate,
 * or whose clip no longer parses, is set aside and the store keeps its state (the caller
 * then loads the sample); the status says what happened either way.
 */
export async function restoreAutosave(
  store: EditorStore,
  kv: AsyncKeyValue,
  now: () => number = Date.now,
): Promise<RestoreOutcome> {
  let outcome: ReadOutcome;
  try {
    outcome = await readAutosave(kv);
  } catch (error) {
    // The storage itself failed (blocked, private mode): nothing to restore.
    store.getState().setStatus('warning', `Autosave is unavailable: ${describeError(error)}`);
    return 'none';
  }
  if (outcome.kind === 'none') return 'none';
  if (outcome.kind === 'corrupt') {
    const key = await setAside(kv, CORRUPT_PREFIX, now());
    store
      .getState()
      .setStatus(
        'warning',
        `The autosave could not be read (${outcome.reason}); it was kept as "${key}" and the editor started clean.`,
      );
    return 'corrupt';
  }
  const { doc, clip } = outcome.work;
  const ok = await store.getState().loadClipText(clip.text, clip.name, clip.source, doc);
  if (!ok) {
    const reason = store.getState().session.status?.text ?? 'the clip did not open';
    const key = await setAside(kv, CORRUPT_PREFIX, now());
    store
      .getState()
      .setStatus(
        'warning',
        `The autosave could not be restored (${reason}); it was kept as "${key}" and the editor started clean.`,
      );
    return 'corrupt';
  }
  store.getState().setStatus('info', `Restored your last session: ${clip.name}`);
  return 'restored';
}

export interface AutosaveOptions {
  readonly debounceMs?: number;
  readonly setTimer?: (callback: () => void, ms: number) => unknown;
  readonly clearTimer?: (handle: unknown) => void;
  /** Called when a save fails (quota, blocked); the default shows a status warning. */
  readonly onError?: (error: unknown) => void;
  /**
   * Where to listen for `pagehide` / `visibilitychange` to write at once when the page goes
   * away (default: globalThis when it has addEventListener; null for none).
   */
  readonly lifecycle?: Pick<EventTarget, 'addEventListener' | 'removeEventListener'> | null;
}

export interface Autosave {
  /** Write anything pending now. */
  flush(): Promise<void>;
  detach(): void;
}

/**
 * Save the document (debounced) and the clip text (when the clip changes) on every change.
 * Nothing is saved while no clip is open or during a drag (the drag's end saves).
 */
export function attachAutosave(
  store: EditorStore,
  kv: AsyncKeyValue,
  options: AutosaveOptions = {},
): Autosave {
  const debounceMs = options.debounceMs ?? 250;
  const setTimer = options.setTimer ?? ((cb, ms) => setTimeout(cb, ms));
  const clearTimer =
    options.clearTimer ?? ((h) => clearTimeout(h as ReturnType<typeof setTimeout>));
  const onError =
    options.onError ??
    ((error: unknown) =>
      store.getState().setStatus('warning', `Autosave failed: ${describeError(error)}`));

  let timer: unknown = null;
  let savedClipId: number | null = null;
  let savedDoc: EditDocument | null = null;
  let writing: Promise<void> = Promise.resolve();

  const write = async (): Promise<void> => {
    const { doc, session } = store.getState();
    const clip = session.clip;
    if (clip === null || session.drag !== null) return;
    try {
      if (clip.id !== savedClipId) {
        await kv.set(AUTOSAVE_CLIP_KEY, clipRecord(clip));
        savedClipId = clip.id;
      }
      if (doc !== savedDoc) {
        await kv.set(AUTOSAVE_DOC_KEY, docRecord(doc));
        savedDoc = doc;
      }
    } catch (error) {
      onError(error);
    }
  };

  const flush = (): Promise<void> => {
    if (timer !== null) {
      clearTimer(timer);
      timer = null;
    }
    writing = writing.then(write);
    return writing;
  };

  const schedule = (): void => {
    if (timer !== null) clearTimer(timer);
    timer = setTimer(() => {
      timer = null;
      void flush();
    }, debounceMs);
  };

  const unsubscribe = store.subscribe(
    (s) => [s.doc, s.session.clip, s.session.drag] as const,
    () => schedule(),
    { equalityFn: (a, b) => a[0] === b[0] && a[1] === b[1] && a[2] === b[2] },
  );

  const lifecycle =
    options.lifecycle !== undefined
      ? options.lifecycle
      : typeof globalThis.addEventListener === 'function'
        ? globalThis
        : null;
  const onLeave = (): void => {
    if (timer !== null) void flush();
  };
  lifecycle?.addEventListener('pagehide', onLeave);
  lifecycle?.addEventListener('visibilitychange', onLeave);

  return {
    flush,
    detach: () => {
      lifecycle?.removeEventListener('pagehide', onLeave);
      lifecycle?.removeEventListener('visibilitychange', onLeave);
      unsubscribe();
      if (timer !== null) clearTimer(timer);
      timer = null;
    },
  };
}
