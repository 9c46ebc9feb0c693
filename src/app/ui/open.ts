/**
 * Getting a clip in: the file picker, drag-and-drop anywhere, and `?src=<http(s) URL>`.
 * Bytes are decoded by the core (BOM, UTF-16, Windows-1252) and hashed (SHA-256) so a shared
 * link for a local file can be matched when the file is opened again.
 */
import { decodeBvhBytes } from '../../core/bvh/decode';
import { sha256Hex } from '../../core/doc/sha256';
import type { EditDocument, SourceRef } from '../../core/doc/types';

/** Largest file or download accepted (checked before reading it whole). */
export const MAX_CLIP_BYTES = 64 * 1024 * 1024;
export const FETCH_TIMEOUT_MS = 15_000;

export interface OpenTarget {
  loadClipText(text: string, name: string, source: SourceRef, doc?: EditDocument): Promise<boolean>;
  setStatus(kind: 'info' | 'warning' | 'error', text: string): void;
}

async function sha256(bytes: Uint8Array): Promise<string> {
  if (globalThis.crypto?.subtle) {
    const digest = await crypto.subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>);
    return Array.from(new Uint8Array(digest), (b) => b.toString(16).padStart(2, '0')).join('');
  }
  return sha256Hex(bytes);
}

export async function openFile(target: OpenTarget, file: File): Promise<boolean> {
  if (file.size > MAX_CLIP_BYTES) {
    target.setStatus(
      'error',
      `${file.name}: ${(file.size / 1e6).toFixed(1)} MB is over the ${MAX_CLIP_BYTES / 1e6} MB limit`,
    );
    return false;
  }
  let bytes: Uint8Array;
  try {
    bytes = new Uint8Array(await file.arrayBuffer());
  } catch (error) {
    target.setStatus('error', `${file.name}: could not be read (${String(error)})`);
    return false;
  }
  const decoded = decodeBvhBytes(bytes);
  const hash = await sha256(bytes);
  const ok = await target.loadClipText(decoded.text, file.name, {
    kind: 'file',
    name: file.name,
    sha256: hash,
  });
  if (ok && decoded.warnings.length > 0)
    target.setStatus('warning', `${file.name}: ${decoded.warnings.join('; ')}`);
  return ok;
}

/** Why a ?src= value cannot be fetched, or null when it is a plain http(s) URL. */
export function checkSourceUrl(raw: string): { url: URL } | { error: string } {
  let url: URL;
  try {
    url = new URL(raw, location.href);
  } catch {
    return { error: `?src= is not a URL: ${raw.slice(0, 60)}` };
  }
  if (url.protocol !== 'http:' && url.protocol !== 'https:') {
    return { error: `?src= must be an http: or https: URL, not ${url.protocol}` };
  }
  return { url };
}

/** Fetches clip text with a timeout and a size cap; throws an Error with a readable message. */
export async function fetchClipText(url: URL): Promise<string> {
  const controller = new AbortController();
  const timer = setTimeout(() => controller.abort(), FETCH_TIMEOUT_MS);
  try {
    let response: Response;
    try {
      response = await fetch(url, { signal: controller.signal, credentials: 'omit' });
    } catch {
      throw new Error(
        controller.signal.aborted
          ? `${url.href}: no answer within ${FETCH_TIMEOUT_MS / 1000} s`
          : `${url.href}: could not be fetched (network error or blocked by CORS)`,
      );
    }
    if (!response.ok)
      throw new Error(
        `${url.href}: the server answered ${response.status} ${response.statusText}`.trim(),
      );
    const declared = Number(response.headers.get('content-length') ?? '0');
    if (declared > MAX_CLIP_BYTES)
      throw new Error(`${url.href}: ${(declared / 1e6).toFixed(1)} MB is over the limit`);
    const reader = response.body?.getReader();
    if (!reader) return decodeBvhBytes(new Uint8Array(await response.arrayBuffer())).text;
    const chunks: Uint8Array[] = [];
    let total = 0;
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      total += value.length;
      if (total > MAX_CLIP_BYTES) {
        controller.abort();
        throw new Error(`${url.href}: more than ${MAX_CLIP_BYTES / 1e6} MB, refused`);
      }
      chunks.push(value);
    }
    const bytes = new Uint8Array(total);
    let o = 0;
    for (const c of chunks) {
      bytes.set(c, o);
      o += c.length;
    }
    return decodeBvhBytes(bytes).text;
  } finally {
    clearTimeout(timer);
  }
}

/** Name shown for a URL clip: the last path segment. */
export function nameFromUrl(url: URL): string {
  const last = decodeURIComponent(url.pathname.split('/').filter(Boolean).pop() ?? '') || url.host;
  return last.slice(0, 120);
}

/** File picker and drop-anywhere. */
export function wireFileInputs(
  input: HTMLInputElement,
  dropHint: HTMLElement,
  open: (file: File) => void,
): void {
  input.addEventListener('change', () => {
    const file = input.files?.[0];
    input.value = '';
    if (file) open(file);
  });
  let depth = 0;
  const hasFiles = (e: DragEvent) => Array.from(e.dataTransfer?.types ?? []).includes('Files');
  window.addEventListener('dragenter', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    depth++;
    dropHint.hidden = false;
  });
  window.addEventListener('dragover', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    if (e.dataTransfer) e.dataTransfer.dropEffect = 'copy';
  });
  window.addEventListener('dragleave', () => {
    depth = Math.max(0, depth - 1);
    if (depth === 0) dropHint.hidden = true;
  });
  window.addEventListener('drop', (e) => {
    e.preventDefault();
    depth = 0;
    dropHint.hidden = true;
    const file = e.dataTransfer?.files?.[0];
    if (file) open(file);
  });
}
