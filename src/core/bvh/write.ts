/**
 * BVH writer: the original names, hierarchy (joints and End Sites in `skeleton.order`), OFFSETs,
 * channel lists in their listed order, the frame time and the frame rows. Tabs for indentation,
 * LF line breaks, a final newline. No recursion: an explicit stack of open joints.
 *
 * Numbers:
 * - OFFSETs and Frame Time are always written in shortest round-trip form (`String(x)`), so the
 *   skeleton and the frame rate survive exactly (Bandai OFFSETs have 9 decimals, CMU frame times 7).
 * - Frame values use `precision` decimals (default 6, the precision CMU/Mixamo exporters write):
 *   a value whose shortest form has at most that many decimals is written in that form, others
 *   are rounded to `precision` decimals with trailing zeros dropped. So a file written at
 *   ≤ 6 decimals reads back bit-exactly, and any value comes back within 0.5·10^-precision.
 *   Default 6 rather than full because edited motion would otherwise print 17 digits per value
 *   (files ~2.5× larger) for precision no animation needs.
 * - `precision: 'full'` writes every value so that write → parse is bit-exact (−0 as `-0`): the
 *   6-decimal form when the value is exactly such a decimal, else the shortest round-trip form.
 * - Frame rows go into one ASCII byte buffer decoded once at the end; values that are exact short
 *   decimals (nearly all BVH data) are printed from their integer digits without a string each.
 *
 * Throws RangeError for a Motion that cannot be written faithfully (non-finite numbers, names
 * with line breaks or surrounding blanks, inconsistent sizes).
 */
import type { Motion } from '../motion/types';
import { CHANNEL_NAMES } from '../motion/types';
import { POW10 } from './number';

export interface WriteOptions {
  /** Decimals for frame values (0..20), or 'full' for shortest round-trip. Default 6. */
  readonly precision?: number | 'full';
}

export const DEFAULT_WRITE_PRECISION = 6;

/** Deeper levels are written with this many tabs: indentation is cosmetic, output stays linear. */
const MAX_INDENT = 64;

const INDENTS: string[] = [];
for (let i = 0; i <= MAX_INDENT; i++) INDENTS.push('\t'.repeat(i));

export function writeBvh(motion: Motion, options: WriteOptions = {}): string {
  const precision = options.precision ?? DEFAULT_WRITE_PRECISION;
  if (precision !== 'full' && !(Number.isInteger(precision) && precision >= 0 && precision <= 20)) {
    throw new RangeError(`precision must be 0..20 or 'full', got ${String(precision)}`);
  }
  const { skeleton, frameCount, frameTime, data } = motion;
  const { joints, endSites, order } = skeleton;
  const C = skeleton.channelCount;
  if (!(Number.isFinite(frameTime) && frameTime > 0)) {
    throw new RangeError(`frameTime must be a positive finite number, got ${frameTime}`);
  }
  if (!Number.isInteger(frameCount) || frameCount < 0 || data.length !== frameCount * C) {
    throw new RangeError(`data has ${data.length} values, expected ${frameCount} × ${C}`);
  }
  if (order.length !== joints.length + endSites.length) {
    throw new RangeError('skeleton.order must list every joint and End Site once');
  }

  const out: string[] = ['HIERARCHY'];
  // Joint indices of the open blocks, innermost last.
  const open: number[] = [];
  let channelTotal = 0;
  for (const node of order) {
    const parent =
      node.kind === 'joint' ? joints[node.index]?.parent : endSites[node.index]?.parent;
    if (parent === undefined) throw new RangeError(`skeleton.order names a missing ${node.kind}`);
    while (open.length > 0 && open[open.length - 1] !== parent) {
      open.pop();
      out.push(indent(open.length) + '}');
    }
    if (parent >= 0 && open.length === 0) {
      throw new RangeError(`skeleton.order lists ${node.kind} ${node.index} before its parent`);
    }
    const pad = indent(open.length);
    const inner = indent(open.length + 1);
    if (node.kind === 'end') {
      const e = endSites[node.index]!;
      out.push(pad + 'End Site', pad + '{', inner + 'OFFSET ' + vec3(e.offset), pad + '}');
      continue;
    }
    const j = joints[node.index]!;
    checkName(j.name, node.index);
    out.push(pad + (parent < 0 ? 'ROOT ' : 'JOINT ') + j.name, pad + '{');
    out.push(inner + 'OFFSET ' + vec3(j.offset));
    const names = j.channels.map((id) => CHANNEL_NAMES[id]);
    out.push(inner + 'CHANNELS ' + j.channels.length + (names.length ? ' ' + names.join(' ') : ''));
    if (j.channelStart < 0 || j.channelStart + j.channels.length > C) {
      throw new RangeError(`joint ${node.index} channels fall outside the frame row`);
    }
    channelTotal += j.channels.length;
    open.push(node.index);
  }
  while (open.length > 0) {
    open.pop();
    out.push(indent(open.length) + '}');
  }
  if (channelTotal !== C) {
    throw new RangeError(`joints list ${channelTotal} channels, skeleton.channelCount is ${C}`);
  }
  out.push('MOTION', 'Frames: ' + frameCount, 'Frame Time: ' + exact(frameTime));

  // Column of every written value in the stored row: joints in file order, channels as listed.
  const columns = new Int32Array(C);
  let w = 0;
  for (const node of order) {
    if (node.kind !== 'joint') continue;
    const j = joints[node.index]!;
    for (let k = 0; k < j.channels.length; k++) columns[w++] = j.channelStart + k;
  }
  out.push('');
  const header = out.join('\n');
  if (frameCount === 0) return header;
  return header + writeRows(data, frameCount, C, columns, precision);
}

/** Bytes of room kept per value: the longest form is toFixed(20) of a value below 1e21 (43). */
const MAX_VALUE_BYTES = 48;

/** Digits of one value, least significant first (module scratch). */
const digitScratch = new Uint8Array(24);

/**
 * The frame rows as ASCII bytes in one growing buffer, decoded once at the end: no string per
 * value on the fast path (values that are exact short decimals, i.e. nearly all BVH data).
 */
function writeRows(
  data: Float64Array,
  frameCount: number,
  C: number,
  columns: Int32Array,
  precision: number | 'full',
): string {
  // Full precision tries 6 decimals first: a value equal to r / 10^6 prints exactly that way.
  const decimals = precision === 'full' ? DEFAULT_WRITE_PRECISION : precision;
  const scale = POW10[decimals]!;
  const tmp = digitScratch;
  let bytes = new Uint8Array(Math.max(1024, frameCount * C * 9));
  let w = 0;
  for (let f = 0; f < frameCount; f++) {
    if (w + C * MAX_VALUE_BYTES > bytes.length) {
      const grown = new Uint8Array(Math.max(bytes.length * 2, w + C * MAX_VALUE_BYTES));
      grown.set(bytes.subarray(0, w));
      bytes = grown;
    }
    const base = f * C;
    for (let c = 0; c < C; c++) {
      const x = data[base + columns[c]!]!;
      if (c > 0) bytes[w++] = 32;
      if (x === 0) {
        if (1 / x < 0) bytes[w++] = 45;
        bytes[w++] = 48;
        continue;
      }
      let r = Math.round(x * scale);
      // Below 1e15, floor(r / 10) is exact, so the digit loop is too.
      if (r / scale === x && Math.abs(r) < 1e15) {
        // x is exactly r / 10^d: print r with the point d digits from the right, no trailing 0s.
        if (r < 0) {
          bytes[w++] = 45;
          r = -r;
        }
        let len = 0;
        do {
          const q = Math.floor(r / 10);
          tmp[len++] = 48 + (r - q * 10);
          r = q;
        } while (r > 0);
        while (len <= decimals) tmp[len++] = 48;
        let zeros = 0;
        while (zeros < decimals && tmp[zeros] === 48) zeros++;
        for (let i = len - 1; i >= decimals; i--) bytes[w++] = tmp[i]!;
        if (zeros < decimals) {
          bytes[w++] = 46;
          for (let i = decimals - 1; i >= zeros; i--) bytes[w++] = tmp[i]!;
        }
        continue;
      }
      if (!Number.isFinite(x)) {
        throw new RangeError(`frame ${f}, channel ${columns[c]}: ${x} is not a finite number`);
      }
      const s = precision === 'full' ? String(x) : rounded(x, precision);
      for (let i = 0; i < s.length; i++) bytes[w++] = s.charCodeAt(i);
    }
    bytes[w++] = 10;
  }
  return new TextDecoder().decode(bytes.subarray(0, w));
}

function indent(depth: number): string {
  return INDENTS[Math.min(depth, MAX_INDENT)]!;
}

function checkName(name: string, index: number): void {
  if (/[\r\n]/.test(name) || name !== name.replace(/^[ \t]+|[ \t]+$/g, '')) {
    throw new RangeError(
      `joint ${index} name ${JSON.stringify(name)} cannot be written: line break or blanks around it`,
    );
  }
}

function vec3(v: readonly number[]): string {
  for (let i = 0; i < 3; i++) {
    if (!Number.isFinite(v[i])) throw new RangeError(`OFFSET value ${v[i]} is not finite`);
  }
  return exact(v[0]!) + ' ' + exact(v[1]!) + ' ' + exact(v[2]!);
}

/** Shortest round-trip form; keeps the sign of −0. */
function exact(x: number): string {
  return x === 0 && 1 / x < 0 ? '-0' : String(x);
}

/**
 * `x` with at most `decimals` decimals: its shortest form when that is short enough (then the
 * parse is bit-exact), else rounded with trailing zeros dropped.
 */
function rounded(x: number, decimals: number): string {
  if (x === 0) return 1 / x < 0 ? '-0' : '0';
  // Fast path: x is exactly r / 10^d for an integer r. Both that division and Number() of the
  // decimal r·10^-d round the same exact value once, so the text reads back as x.
  const scale = POW10[decimals]!;
  const r = Math.round(x * scale);
  if (r / scale === x && Math.abs(r) <= Number.MAX_SAFE_INTEGER) return decimalOf(r, decimals);
  const s = String(x);
  const dot = s.indexOf('.');
  const hasExponent = s.indexOf('e') >= 0;
  if (!hasExponent && (dot < 0 || s.length - dot - 1 <= decimals)) return s;
  if (hasExponent && s.indexOf('e-') < 0) return s; // |x| ≥ 1e21: an integer
  let t = x.toFixed(decimals);
  if (decimals > 0) {
    let e = t.length;
    while (t.charCodeAt(e - 1) === 48) e--;
    if (t.charCodeAt(e - 1) === 46) e--;
    t = t.slice(0, e);
  }
  return t;
}

/** The decimal r·10^-d with trailing zeros dropped; r is a safe integer, not 0. */
function decimalOf(r: number, d: number): string {
  const sign = r < 0 ? '-' : '';
  let digits = String(r < 0 ? -r : r);
  if (d === 0) return sign + digits;
  if (digits.length <= d) digits = '0'.repeat(d - digits.length + 1) + digits;
  const point = digits.length - d;
  let e = digits.length;
  while (e > point && digits.charCodeAt(e - 1) === 48) e--;
  return sign + digits.slice(0, point) + (e > point ? '.' + digits.slice(point, e) : '');
}
