/**
 * Start-up order (main.ts calls `bootstrap`): a link or `?src=` in the URL wins; otherwise the
 * autosave is restored; otherwise the sample opens. Then autosave starts. A link never
 * silently destroys earlier work: the previous autosave is moved under `autosave.previous.*`.
 */

import { documentsEqual, sameSource } from '../../core/doc/document';
import type { EditorStore } from '../state/store';
import {
  PREVIOUS_PREFIX,
  attachAutosave,
  readAutosave,
  restoreAutosave,
  setAside,
} from './autosave';
import type { Autosave, AutosaveOptions } from './autosave';
import type { AsyncKeyValue } from './kv';
import { openLaunchRequest, readLaunchRequest } from './share';
import type { FetchOptions, LaunchRequest } from './share';

export interface BootstrapDeps extends FetchOptions {
  readonly href: string;
  readonly kv: AsyncKeyValue | null;
  readonly sampleId: string;
  readonly autosave?: AutosaveOptions;
  readonly now?: () => number;
}

export interface Bootstrapped {
  readonly request: LaunchRequest;
  readonly restored: 'none' | 'restored' | 'corrupt' | 'skipped';
  readonly autosave: Autosave | null;
  /** Open a new `#e=` / `?src=` (hashchange): same rules as at start-up. */
  openHref(href: string): Promise<boolean>;
}

export async function bootstrap(store: EditorStore, deps: BootstrapDeps): Promise<Bootstrapped> {
  const now = deps.now ?? Date.now;
  const request = readLaunchRequest(deps.href);
  const kv = deps.kv;
  let restored: Bootstrapped['restored'] = 'skipped';

  if (request.kind === 'none') {
    restored = kv === null ? 'none' : await restoreAutosave(store, kv, now);
    if (restored !== 'restored') {
      const notice = store.getState().session.status;
      await store.getState().loadSample();
      // Keep the corrupt-autosave notice visible over the "opened the sample" line.
      if (restored === 'corrupt' && notice !== null)
        store.getState().setStatus(notice.kind, notice.text);
    }
  } else {
    let handled = false;
    if (kv !== null) {
      const saved = await readAutosave(kv).catch(() => ({ kind: 'none' }) as const);
      // A link for the file that is in the autosave: use the saved text, no need to ask.
      if (
        request.kind === 'link' &&
        saved.kind === 'ok' &&
        sameSource(request.doc.source, saved.work.clip.source)
      ) {
        const clip = saved.work.clip;
        handled = await store
          .getState()
          .loadClipText(clip.text, clip.name, clip.source, request.doc);
      }
      if (!handled && saved.kind !== 'none')
        await setAside(kv, PREVIOUS_PREFIX, now()).catch(() => '');
    }
    if (!handled) await openLaunchRequest(store, request, deps);
  }

  const autosave = kv === null ? null : attachAutosave(store, kv, deps.autosave);
  return {
    request,
    restored,
    autosave,
    openHref: async (href) => {
      const next = readLaunchRequest(href);
      const { session, doc } = store.getState();
      // A link for the clip already open edits it in place (an undo step), no reload. Its
      // edit becomes what Revert returns to — also when it equals the current document.
      if (
        next.kind === 'link' &&
        session.clip !== null &&
        sameSource(next.doc.source, session.clip.source)
      ) {
        if (documentsEqual({ ...next.doc, source: session.clip.source }, doc)) {
          if (documentsEqual(store.getState().baseline, doc)) return true;
        }
        return store.getState().applySharedDocument(next.doc);
      }
      return openLaunchRequest(store, next, deps);
    },
  };
}
