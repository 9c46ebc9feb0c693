/**
 * Opening a local file (picker or drop): read the bytes with a size cap, hash them (a shared
 * link names a local file by content), decode to text, hand it to the store.
 */

import { decodeBvhBytes } from '../../core/bvh/decode';
import { sha256Hex } from '../../core/doc/sha256';
import { describeError } from '../state/errors';
import type { EditorStore } from '../state/store';

/** Largest local file opened, bytes. */
export const MAX_FILE_BYTES = 256 * 1024 * 1024;

/** What the store needs of a File (a Blob with a name). */
export interface NamedBlob {
  readonly name: string;
  readonly size: number;
  arrayBuffer(): Promise<ArrayBuffer>;
}

/** Lowercase hex SHA-256: crypto.subtle when the page has it (secure context), else pure TS. */
export async function sha256OfBytes(bytes: Uint8Array): Promise<string> {
  const subtle = typeof crypto !== 'undefined' ? crypto.subtle : undefined;
  if (subtle !== undefined) {
    try {
      const digest = new Uint8Array(
        await subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>),
      );
      let hex = '';
      for (const b of digest) hex += b.toString(16).padStart(2, '0');
      return hex;
    } catch {
      // Fall through to the pure implementation.
    }
  }
  return sha256Hex(bytes);
}

/**
 * Open `file` in the store. Never throws; false (with the status naming the problem) when it
 * could not be opened, and then the current work is untouched.
 */
export async function openFile(
  store: EditorStore,
  file: NamedBlob,
  maxBytes = MAX_FILE_BYTES,
): Promise<boolean> {
  const name = file.name.slice(0, 255) || 'clip.bvh';
  if (file.size > maxBytes) {
    store
      .getState()
      .setStatus(
        'error',
        `Could not open ${name}: ${file.size} bytes, more than the ${maxBytes} bytes allowed`,
      );
    return false;
  }
  let bytes: Uint8Array;
  try {
    bytes = new Uint8Array(await file.arrayBuffer());
  } catch (error) {
    store.getState().setStatus('error', `Could not read ${name}: ${describeError(error)}`);
    return false;
  }
  const sha256 = await sha256OfBytes(bytes);
  const decoded = decodeBvhBytes(bytes);
  const ok = await store
    .getState()
    .loadClipText(decoded.text, name, { kind: 'file', name, sha256 });
  if (ok && decoded.warnings.length > 0) {
    const current = store.getState().session.status?.text ?? '';
    store
      .getState()
      .setStatus('warning', [current, ...decoded.warnings].filter((s) => s !== '').join('; '));
  }
  return ok;
}
