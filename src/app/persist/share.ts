/**
 * Share links and launch URLs (issue 5 "Share", issue 6 "Shared links"): `#e=<encoded doc>`
 * carries the whole edit; `?src=<http(s) URL>` opens a clip from the web. Both are untrusted:
 * decoded with size caps and validated, fetched with a size cap and a timeout; every failure
 * becomes a message in the page, and a bad link falls back to the sample.
 */

import { decodeBvhBytes } from '../../core/bvh/decode';
import { decodeDocument, encodeDocument } from '../../core/doc/encode';
import type { EditDocument } from '../../core/doc/types';
import { describeError } from '../state/errors';
import type { EditorStore } from '../state/store';

export const HASH_KEY = 'e';
export const SRC_PARAM = 'src';
/** Largest clip fetched from a URL, bytes. */
export const MAX_FETCH_BYTES = 64 * 1024 * 1024;
export const FETCH_TIMEOUT_MS = 15_000;

export type LaunchRequest =
  | { readonly kind: 'none' }
  | { readonly kind: 'link'; readonly doc: EditDocument }
  | { readonly kind: 'badLink'; readonly reason: string }
  | { readonly kind: 'src'; readonly url: string }
  | { readonly kind: 'badSrc'; readonly reason: string };

/** The `#e=` value of a hash like `#e=abc` or `#x=1&e=abc`, or null. */
function hashValue(hash: string): string | null {
  const body = hash.startsWith('#') ? hash.slice(1) : hash;
  for (const part of body.split('&')) {
    if (part.startsWith(`${HASH_KEY}=`)) return part.slice(HASH_KEY.length + 1);
  }
  return null;
}

/** Check a clip URL: absolute http(s) only. Returns the normalised URL or throws. */
export function checkClipUrl(text: string, base?: string): string {
  let url: URL;
  try {
    url = base === undefined ? new URL(text) : new URL(text, base);
  } catch {
    throw new Error(`"${text.slice(0, 60)}" is not a URL`);
  }
  if (url.protocol !== 'http:' && url.protocol !== 'https:') {
    throw new Error(`only http: and https: URLs can be opened, not ${url.protocol}`);
  }
  if (url.username !== '' || url.password !== '') {
    throw new Error('URLs with a user name or password are not opened');
  }
  return url.href;
}

/** What the page URL asks for: a shared edit (hash wins), a clip URL, or nothing. */
export function readLaunchRequest(href: string): LaunchRequest {
  let page: URL;
  try {
    page = new URL(href);
  } catch {
    return { kind: 'none' };
  }
  const encoded = hashValue(page.hash);
  if (encoded !== null) {
    try {
      return { kind: 'link', doc: decodeDocument(encoded) };
    } catch (error) {
      return { kind: 'badLink', reason: describeError(error) };
    }
  }
  const src = page.searchParams.get(SRC_PARAM);
  if (src !== null) {
    try {
      return { kind: 'src', url: checkClipUrl(src, page.href) };
    } catch (error) {
      return { kind: 'badSrc', reason: describeError(error) };
    }
  }
  return { kind: 'none' };
}

/** The page URL that opens `doc`: same page, `?src=` dropped (the doc names its source). */
export function shareUrl(doc: EditDocument, href: string): string {
  const url = new URL(href);
  url.searchParams.delete(SRC_PARAM);
  url.hash = `${HASH_KEY}=${encodeDocument(doc)}`;
  return url.href;
}

export interface FetchOptions {
  readonly fetch?: typeof fetch;
  readonly maxBytes?: number;
  readonly timeoutMs?: number;
}

export interface FetchedClip {
  readonly text: string;
  readonly name: string;
  readonly warnings: readonly string[];
}

/** A file name for a URL: its last path segment, else its host. */
export function nameFromUrl(href: string): string {
  const url = new URL(href);
  const last = url.pathname
    .split('/')
    .filter((s) => s !== '')
    .pop();
  let name = url.hostname;
  if (last !== undefined) {
    try {
      name = decodeURIComponent(last);
    } catch {
      name = last;
    }
  }
  return name.slice(0, 255) || 'clip.bvh';
}

/**
 * Fetch a clip with a byte cap and a timeout. Rejects with an Error whose message says what
 * went wrong (HTTP status, too big, timed out, network) in words fit for the page.
 */
export async function fetchClip(href: string, options: FetchOptions = {}): Promise<FetchedClip> {
  const url = checkClipUrl(href);
  const doFetch = options.fetch ?? globalThis.fetch.bind(globalThis);
  const maxBytes = options.maxBytes ?? MAX_FETCH_BYTES;
  const timeoutMs = options.timeoutMs ?? FETCH_TIMEOUT_MS;
  const controller = new AbortController();
  let timedOut = false;
  let timer: ReturnType<typeof setTimeout> | undefined;
  // Raced against every await so even a fetch that ignores the abort signal cannot hang us.
  const deadline = new Promise<never>((_, reject) => {
    timer = setTimeout(() => {
      timedOut = true;
      controller.abort();
      reject(new Error(`no answer within ${timeoutMs / 1000} s`));
    }, timeoutMs);
  });
  deadline.catch(() => {});
  try {
    let response: Response;
    try {
      response = await Promise.race([
        doFetch(url, { signal: controller.signal, credentials: 'omit', redirect: 'follow' }),
        deadline,
      ]);
    } catch (error) {
      if (timedOut) throw new Error(`no answer within ${timeoutMs / 1000} s`, { cause: error });
      throw new Error(`network error (${describeError(error)})`, { cause: error });
    }
    if (!response.ok) {
      throw new Error(`the server answered ${response.status} ${response.statusText}`.trim());
    }
    const declared = Number(response.headers.get('content-length'));
    if (Number.isFinite(declared) && declared > maxBytes) {
      throw new Error(`the file is ${declared} bytes, more than the ${maxBytes} bytes allowed`);
    }
    const bytes = await readCapped(response, maxBytes, deadline);
    const decoded = decodeBvhBytes(bytes);
    return { text: decoded.text, name: nameFromUrl(url), warnings: decoded.warnings };
  } finally {
    clearTimeout(timer);
  }
}

async function readCapped(
  response: Response,
  maxBytes: number,
  deadline: Promise<never>,
): Promise<Uint8Array> {
  const tooBig = (): Error => new Error(`the file is more than the ${maxBytes} bytes allowed`);
  if (response.body === null) {
    const buffer = new Uint8Array(await Promise.race([response.arrayBuffer(), deadline]));
    if (buffer.length > maxBytes) throw tooBig();
    return buffer;
  }
  const reader = response.body.getReader();
  const chunks: Uint8Array[] = [];
  let total = 0;
  try {
    for (;;) {
      const { done, value } = await Promise.race([reader.read(), deadline]);
      if (done) break;
      total += value.length;
      if (total > maxBytes) throw tooBig();
      chunks.push(value);
    }
  } catch (error) {
    void reader.cancel().catch(() => {});
    throw error;
  }
  const out = new Uint8Array(total);
  let offset = 0;
  for (const chunk of chunks) {
    out.set(chunk, offset);
    offset += chunk.length;
  }
  return out;
}

export interface LaunchDeps extends FetchOptions {
  /** Id of the built-in sample (a link for another sample id is refused). */
  readonly sampleId: string;
}

/**
 * Carry out a launch request on the store. Never throws: every failure ends with the sample
 * (or the current clip) shown and a message saying why. Returns whether the request was met.
 */
export async function openLaunchRequest(
  store: EditorStore,
  request: LaunchRequest,
  deps: LaunchDeps,
): Promise<boolean> {
  const state = () => store.getState();
  const fallBack = async (message: string): Promise<false> => {
    if (state().session.clip === null) await state().loadSample();
    state().setStatus('error', message);
    return false;
  };
  switch (request.kind) {
    case 'none':
      return true;
    case 'badLink':
      return fallBack(
        `This link could not be opened (${request.reason}); showing the sample instead.`,
      );
    case 'badSrc':
      return fallBack(
        `The clip URL could not be opened (${request.reason}); showing the sample instead.`,
      );
    case 'src':
      return openUrl(store, request.url, undefined, deps, fallBack);
    case 'link': {
      const { doc } = request;
      const source = doc.source;
      if (source.kind === 'sample') {
        if (source.id !== deps.sampleId) {
          return fallBack(
            `This link is for a sample "${source.id}" this version does not have; showing the built-in sample.`,
          );
        }
        const ok = await state().loadSample(doc);
        if (!ok)
          return fallBack(
            `The shared edit could not be applied: ${state().session.status?.text ?? ''}`,
          );
        state().setStatus('info', 'Opened the shared edit of the sample.');
        return true;
      }
      if (source.kind === 'url') return openUrl(store, source.url, doc, deps, fallBack);
      // A local file: ask for it; the next file with the same content gets the edit.
      if (state().session.clip === null) await state().loadSample();
      state().expectFile(source.name, source.sha256, doc);
      return true;
    }
  }
}

async function openUrl(
  store: EditorStore,
  url: string,
  doc: EditDocument | undefined,
  deps: FetchOptions,
  fallBack: (message: string) => Promise<false>,
): Promise<boolean> {
  let fetched: FetchedClip;
  try {
    fetched = await fetchClip(url, deps);
  } catch (error) {
    return fallBack(`Could not fetch ${url.slice(0, 200)}: ${describeError(error)}`);
  }
  const ok = await store
    .getState()
    .loadClipText(fetched.text, fetched.name, { kind: 'url', url }, doc);
  if (!ok) {
    const message = store.getState().session.status?.text ?? `Could not open ${fetched.name}`;
    return fallBack(`${message}; showing the sample instead.`);
  }
  if (fetched.warnings.length > 0)
    store.getState().setStatus('warning', fetched.warnings.join('; '));
  return true;
}
