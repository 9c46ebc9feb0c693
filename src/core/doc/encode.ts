/**
 * The URL form of an edit document (design §7): compact JSON (tuples instead of keyed
 * objects), raw DEFLATE (fflate), base64url. Decoding treats the text as hostile: sizes are
 * checked before and while inflating, JSON.parse runs without a reviver, and the result goes
 * through validateDocument like any other untrusted document.
 *
 * Compact layout (v1): [v, source, method, params, moves]
 *   source  ["s", id] | ["u", url] | ["f", name, sha256], each of the last two with the
 *           loops of a walk on a still floor appended when there is one (SourceRef.walked)
 *   params  [controls, tension, contactHeight, contactSpeed, lambda|null, turnLimitDeg, slopeWindow]
 *   moves   flat [index0, dx0, dz0, index1, dx1, dz1, ...]
 */

import { Inflate, deflateSync } from 'fflate';
import { DocError } from './errors';
import type { EditDocument } from './types';
import { validateDocument } from './validate';

/** Longest accepted encoded text (characters of base64url). */
export const MAX_ENCODED_CHARS = 8192;
/** Largest accepted decompressed JSON, bytes. */
export const MAX_DECODED_BYTES = 65536;
/** Inflate this many compressed bytes at a time so a bomb is caught after ≤ ~1 MB of output. */
const INFLATE_SLICE = 256;

const ALPHABET = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';
const DECODE_TABLE = (() => {
  const table = new Int16Array(128).fill(-1);
  for (let i = 0; i < ALPHABET.length; i++) table[ALPHABET.charCodeAt(i)] = i;
  return table;
})();

/** base64url without padding. */
export function toBase64Url(bytes: Uint8Array): string {
  let out = '';
  let i = 0;
  for (; i + 2 < bytes.length; i += 3) {
    const n = (bytes[i]! << 16) | (bytes[i + 1]! << 8) | bytes[i + 2]!;
    out +=
      ALPHABET[n >> 18]! + ALPHABET[(n >> 12) & 63]! + ALPHABET[(n >> 6) & 63]! + ALPHABET[n & 63]!;
  }
  const rest = bytes.length - i;
  if (rest === 1) {
    const n = bytes[i]! << 16;
    out += ALPHABET[n >> 18]! + ALPHABET[(n >> 12) & 63]!;
  } else if (rest === 2) {
    const n = (bytes[i]! << 16) | (bytes[i + 1]! << 8);
    out += ALPHABET[n >> 18]! + ALPHABET[(n >> 12) & 63]! + ALPHABET[(n >> 6) & 63]!;
  }
  return out;
}

/** Strict base64url (no padding, no whitespace); throws DocError 'encoding'. */
export function fromBase64Url(text: string): Uint8Array {
  if (text.length % 4 === 1) throw new DocError('encoding', '', 'truncated base64url text');
  const out = new Uint8Array(Math.floor((text.length * 3) / 4));
  let bits = 0;
  let value = 0;
  let o = 0;
  for (let i = 0; i < text.length; i++) {
    const c = text.charCodeAt(i);
    const d = c < 128 ? DECODE_TABLE[c]! : -1;
    if (d < 0) {
      throw new DocError('encoding', '', `character ${i + 1} is not base64url`);
    }
    value = (value << 6) | d;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out[o++] = (value >> bits) & 0xff;
    }
    value &= 0xff;
  }
  return out.subarray(0, o);
}

/** The document in compact tuple form (see the layout above). */
export function compactDocument(doc: EditDocument): unknown[] {
  const s = doc.source;
  const source: unknown[] =
    s.kind === 'sample' ? ['s', s.id] : s.kind === 'url' ? ['u', s.url] : ['f', s.name, s.sha256];
  if (s.kind !== 'sample' && s.walked !== undefined) source.push(s.walked);
  const p = doc.params;
  const params = [
    p.controls,
    p.tension,
    p.contactHeight,
    p.contactSpeed,
    p.lambda,
    p.turnLimitDeg,
    p.slopeWindow,
  ];
  const moves: number[] = [];
  for (const m of doc.moves) moves.push(m.index, m.dx, m.dz);
  return [doc.v, source, doc.method, params, moves];
}

/** The list of `length` (or up to `most`) values a compact field must be. */
function tuple(value: unknown, path: string, length: number, most = length): unknown[] {
  if (!Array.isArray(value) || value.length < length || value.length > most) {
    const count = most > length ? `${length} or ${most}` : `${length}`;
    throw new DocError('schema', path, `expected a list of ${count} values`);
  }
  return value;
}

/**
 * The keyed document a compact tuple stands for, still unvalidated (validateDocument checks
 * types and bounds). Objects are built field by field from fixed keys.
 */
export function expandCompact(compact: unknown): unknown {
  if (!Array.isArray(compact) || compact.length < 1) {
    throw new DocError('schema', '', 'not a Footpath edit link');
  }
  // Version first: a newer link has a layout this build does not know.
  if (compact[0] !== 1) {
    return { v: compact[0] };
  }
  const [v, rawSource, method, rawParams, rawMoves] = tuple(compact, '', 5);
  if (!Array.isArray(rawSource) || rawSource.length < 1) {
    throw new DocError('schema', 'source', 'expected a source');
  }
  let source: unknown;
  if (rawSource[0] === 's') {
    const [, id] = tuple(rawSource, 'source', 2);
    source = { kind: 'sample', id };
  } else if (rawSource[0] === 'u') {
    const [, url, walked] = tuple(rawSource, 'source', 2, 3);
    source = rawSource.length === 3 ? { kind: 'url', url, walked } : { kind: 'url', url };
  } else if (rawSource[0] === 'f') {
    const [, name, sha256, walked] = tuple(rawSource, 'source', 3, 4);
    source =
      rawSource.length === 4
        ? { kind: 'file', name, sha256, walked }
        : { kind: 'file', name, sha256 };
  } else {
    throw new DocError('schema', 'source.kind', 'expected "s", "u" or "f"');
  }
  const [controls, tension, contactHeight, contactSpeed, lambda, turnLimitDeg, slopeWindow] = tuple(
    rawParams,
    'params',
    7,
  );
  const params = {
    controls,
    tension,
    contactHeight,
    contactSpeed,
    lambda,
    turnLimitDeg,
    slopeWindow,
  };
  if (!Array.isArray(rawMoves) || rawMoves.length % 3 !== 0) {
    throw new DocError('schema', 'moves', 'expected index, dx, dz triples');
  }
  const moves: unknown[] = [];
  for (let i = 0; i < rawMoves.length; i += 3) {
    moves.push({ index: rawMoves[i], dx: rawMoves[i + 1], dz: rawMoves[i + 2] });
  }
  return { v, source, method, params, moves };
}

/** The document as base64url text for a `#e=` link. */
export function encodeDocument(doc: EditDocument): string {
  const json = JSON.stringify(compactDocument(doc));
  const bytes = new TextEncoder().encode(json);
  return toBase64Url(deflateSync(bytes, { level: 9 }));
}

/** Inflate with the output capped at `maxBytes` (throws DocError 'size' past it). */
export function inflateBounded(data: Uint8Array, maxBytes: number): Uint8Array {
  const chunks: Uint8Array[] = [];
  let total = 0;
  let ended = false;
  const inflater = new Inflate((chunk, final) => {
    total += chunk.length;
    if (total > maxBytes) {
      throw new DocError('size', '', `expands to more than ${maxBytes} bytes`);
    }
    chunks.push(chunk);
    if (final) ended = true;
  });
  try {
    for (let i = 0; i < data.length; i += INFLATE_SLICE) {
      const end = Math.min(data.length, i + INFLATE_SLICE);
      inflater.push(data.subarray(i, end), end === data.length);
    }
    if (data.length === 0) inflater.push(data, true);
  } catch (error) {
    if (error instanceof DocError) throw error;
    throw new DocError('encoding', '', 'the link data is damaged (does not inflate)');
  }
  if (!ended) throw new DocError('encoding', '', 'the link data is truncated');
  const out = new Uint8Array(total);
  let o = 0;
  for (const chunk of chunks) {
    out.set(chunk, o);
    o += chunk.length;
  }
  return out;
}

/** Decode and validate a `#e=` value; throws DocError (kind, path, reason). */
export function decodeDocument(encoded: string): EditDocument {
  if (typeof encoded !== 'string' || encoded.length === 0) {
    throw new DocError('encoding', '', 'the link has no edit data');
  }
  if (encoded.length > MAX_ENCODED_CHARS) {
    throw new DocError(
      'size',
      '',
      `the link data is ${encoded.length} characters, at most ${MAX_ENCODED_CHARS}`,
    );
  }
  const compressed = fromBase64Url(encoded);
  const bytes = inflateBounded(compressed, MAX_DECODED_BYTES);
  let json: string;
  try {
    json = new TextDecoder('utf-8', { fatal: true }).decode(bytes);
  } catch {
    throw new DocError('encoding', '', 'the link data is not UTF-8 text');
  }
  let parsed: unknown;
  try {
    parsed = JSON.parse(json);
  } catch {
    throw new DocError('json', '', 'the link data is not JSON');
  }
  return validateDocument(expandCompact(parsed));
}
