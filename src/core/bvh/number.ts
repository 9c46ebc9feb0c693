/**
 * The BVH number scanner: `[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?`, read by char codes.
 *
 * Exactness: the result always equals `Number(token)`. Tokens with at most 15–16 significant
 * digits and a net decimal exponent within ±22 take Clinger's fast path: mantissa and 10^k are
 * both exact doubles, so one IEEE division or multiplication rounds the exact decimal value once,
 * exactly as `Number` does. Everything else (long mantissas, big exponents) goes to `Number` on the
 * token, whose bounds the scanner has already validated (never a bare `parseFloat` on a prefix).
 */

import { quote } from './errors';

/** 10^k for k = 0..22, every one an exact double. */
export const POW10: readonly number[] = [
  1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17,
  1e18, 1e19, 1e20, 1e21, 1e22,
];

/** Mantissas stay below this so `m*10 + 9` is still an exact integer double (< 2^53). */
const MANTISSA_LIMIT = 900719925474099;

/**
 * Module scratch: `scanned[0]` is the value of the last successful `scanNumber`, read right after
 * the call. (A typed array rather than an exported `let`: no reliance on live bindings.)
 */
export const scanned = new Float64Array(1);

// Char codes used below (literals in the hot code): 9 tab, 10 LF, 13 CR, 32 space, 43 '+',
// 45 '-', 46 '.', 48..57 '0'..'9', 69 'E', 101 'e'.

/**
 * Scans one number starting at `p`. Returns the index just past it and sets `scanned[0]`, or
 * returns -1 when the text at `p` is not a whole number token (the grammar fails, or the number
 * is glued to something other than a space, tab, line break or the end of the text). The value
 * may be ±Infinity for huge exponents; callers check finiteness.
 */
export function scanNumber(text: string, p: number): number {
  const start = p;
  let c = text.charCodeAt(p);
  let negative = false;
  if (c === 45) {
    negative = true;
    c = text.charCodeAt(++p);
  } else if (c === 43) {
    c = text.charCodeAt(++p);
  }
  let mantissa = 0;
  let exact = true;
  let scale = 0;
  let digits = 0;
  while (c >= 48 && c <= 57) {
    if (mantissa < MANTISSA_LIMIT) mantissa = mantissa * 10 + (c - 48);
    else exact = false;
    digits++;
    c = text.charCodeAt(++p);
  }
  if (c === 46) {
    c = text.charCodeAt(++p);
    while (c >= 48 && c <= 57) {
      if (mantissa < MANTISSA_LIMIT) {
        mantissa = mantissa * 10 + (c - 48);
        scale++;
      } else {
        exact = false;
      }
      digits++;
      c = text.charCodeAt(++p);
    }
  }
  if (digits === 0) return -1;
  let exponent = 0;
  if (c === 101 || c === 69) {
    c = text.charCodeAt(++p);
    let expNegative = false;
    if (c === 45) {
      expNegative = true;
      c = text.charCodeAt(++p);
    } else if (c === 43) {
      c = text.charCodeAt(++p);
    }
    if (!(c >= 48 && c <= 57)) return -1;
    while (c >= 48 && c <= 57) {
      if (exponent < 100000) exponent = exponent * 10 + (c - 48);
      c = text.charCodeAt(++p);
    }
    if (expNegative) exponent = -exponent;
  }
  // The token must end here: separator, line break or end of text (charCodeAt gives NaN).
  if (!(c === 32 || c === 9 || c === 10 || c === 13 || c !== c)) {
    return -1;
  }
  const k = exponent - scale;
  if (exact && k >= -22 && k <= 22) {
    const v = k < 0 ? mantissa / POW10[-k]! : mantissa * POW10[k]!;
    scanned[0] = negative ? -v : v;
  } else {
    scanned[0] = Number(text.slice(start, p));
  }
  return p;
}

/** Why the token at `p` is not a number, naming the usual culprits. `token` is the raw token. */
export function describeBadNumber(token: string): string {
  const q = quote(token);
  if (/nan|inf|#ind|#qnan|#snan|#den/i.test(token)) return `${q} is not a finite number`;
  if (/^[+-]?\d*,\d/.test(token)) return `${q} is not a number (comma as decimal separator?)`;
  if (token.includes(',')) return `${q} is not a number (comma between values?)`;
  if (/^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?[+-][\d.]/.test(token)) {
    return `${q}: two numbers glued together (missing space?)`;
  }
  if (/^[+-]?(\d+\.?\d*|\.\d+)[eE]([+-]?$|[+-]?[^\d+-])/.test(token)) {
    return `${q} has a malformed exponent`;
  }
  if (/^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(token)) return `${q} is out of range`;
  return `${q} is not a number`;
}
