/**
 * The one error type the BVH reader throws, and the warnings it returns.
 *
 * A rejected file raises exactly one `BvhError` naming where (1-based line, optional column and
 * value index) and why (a short reason), with at most ~60 characters of the offending text, so
 * the app, the worker and the CLI can show `line 20: 8 values, expected 9` without a stack trace.
 */

/**
 * What went wrong, for UIs that switch over it exhaustively:
 * - `encoding`: not UTF-8 text (UTF-16, NUL bytes) — "save it as UTF-8".
 * - `syntax`: a keyword or token where another was expected (missing HIERARCHY, junk after OFFSET…).
 * - `number`: a token that is not a finite number (`nan`, `1.#IND`, `0,5`, `1e999`, `0.0-7.5`).
 * - `structure`: the joint tree is malformed (missing/extra `}`, End Site with children, no OFFSET…).
 * - `channels`: a CHANNELS line is wrong (count disagrees, unknown or repeated channel, missing).
 * - `frames`: the MOTION block disagrees with the skeleton (values per line, too few frames,
 *   Frame Time zero, negative or absurd).
 * - `limit`: a configured limit (file size, joints, depth, frames × channels) would be exceeded.
 * - `eof`: the text ended in the middle of the hierarchy or the MOTION header.
 */
export type BvhErrorKind =
  'encoding' | 'syntax' | 'number' | 'structure' | 'channels' | 'frames' | 'limit' | 'eof';

export interface BvhErrorLocation {
  /** 1-based line. */
  readonly line: number;
  /** 1-based column (UTF-16 code units from the line start). */
  readonly column?: number;
  /** 0-based index of the offending value in a frame row (the message says it 1-based). */
  readonly valueIndex?: number;
  /** At most ~60 characters of the offending line, around the column. */
  readonly excerpt?: string;
}

export class BvhError extends Error {
  override readonly name = 'BvhError';
  readonly kind: BvhErrorKind;
  readonly line: number;
  readonly column?: number;
  readonly valueIndex?: number;
  /** Short reason without the location, e.g. `8 values, expected 9`. */
  readonly reason: string;
  readonly excerpt: string;

  constructor(kind: BvhErrorKind, reason: string, location: BvhErrorLocation) {
    super(`line ${location.line}: ${reason}`);
    this.kind = kind;
    this.reason = reason;
    this.line = location.line;
    if (location.column !== undefined) this.column = location.column;
    if (location.valueIndex !== undefined) this.valueIndex = location.valueIndex;
    this.excerpt = location.excerpt ?? '';
  }
}

/** Something odd but harmless in an accepted file (duplicate names, extra frames, trailing text). */
export interface BvhWarning {
  /** 1-based line. */
  readonly line: number;
  /** Includes the location, e.g. `line 12: joint name "Hips" is also used on line 3`. */
  readonly message: string;
}

// C0 controls except tab, DEL and C1 controls, line/paragraph separators, bidi overrides.
const UNSAFE_CHARS =
  // eslint-disable-next-line no-control-regex
  /[\u0000-\u0008\u000b-\u001f\u007f-\u009f\u2028\u2029\u202a-\u202e\u2066-\u2069]/g;

/** A string quoted for a message: JSON escapes plus the characters UNSAFE_CHARS lists. */
export function quote(s: string): string {
  return JSON.stringify(s).replace(
    UNSAFE_CHARS,
    (ch) => '\\u' + ch.charCodeAt(0).toString(16).padStart(4, '0'),
  );
}

/** Longest excerpt quoted in an error. */
export const EXCERPT_MAX = 60;

/**
 * The text of the line holding `column` (1-based), cut to EXCERPT_MAX characters around it.
 * `lineStart` is the index of the line's first character in `text`.
 */
export function lineExcerpt(text: string, lineStart: number, column = 1): string {
  let end = lineStart;
  const limit = text.length;
  // Stop at the line break; never scan a huge line further than needed.
  const scanLimit = Math.min(limit, lineStart + column + EXCERPT_MAX);
  while (end < scanLimit) {
    const c = text.charCodeAt(end);
    if (c === 10 || c === 13) break;
    end++;
  }
  let start = lineStart;
  const at = lineStart + column - 1;
  if (end - start > EXCERPT_MAX) {
    start = Math.max(lineStart, Math.min(at - (EXCERPT_MAX >> 2), end - EXCERPT_MAX));
    end = Math.min(end, start + EXCERPT_MAX);
  }
  // Control and bidi characters would garble a terminal or a page: show them as U+FFFD.
  let s = text.slice(start, end).replace(UNSAFE_CHARS, '\uFFFD');
  if (start > lineStart) s = '…' + s.slice(1);
  if (end < limit && end - start >= EXCERPT_MAX) {
    const next = text.charCodeAt(end);
    if (next !== 10 && next !== 13) s = s.slice(0, -1) + '…';
  }
  return s;
}
