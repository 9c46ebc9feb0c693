/**
 * Validating an untrusted edit document (design §7; issue 6 "Shared links"). The input is
 * whatever JSON.parse returned from a link, an autosave or a CLI `--edits` file. Nothing of
 * it is kept: every field is read, checked and copied into a new object, so keys such as
 * `__proto__` can never reach an object the app uses.
 */

import type { AnalysisParams } from '../gait/types';
import { DocError } from './errors';
import { DOC_VERSION, METHODS } from './types';
import type { EditDocument, HandleMove, Method, SourceRef } from './types';

/** Bounds of every number and length in a document. */
export const DOC_LIMITS = {
  controlsMin: 4,
  controlsMax: 64,
  tensionMin: -1,
  tensionMax: 1,
  /** Contact height as a fraction of leg length, (0, 1]. */
  contactHeightMax: 1,
  /** Contact speed in leg lengths per second, (0, 100]. */
  contactSpeedMax: 100,
  lambdaMax: 1e6,
  turnLimitMin: 0,
  turnLimitMax: 180,
  slopeWindowMin: 5,
  slopeWindowMax: 10,
  movesMax: 64,
  moveMax: 1e6,
  sampleIdMax: 64,
  urlMax: 2048,
  fileNameMax: 255,
  /** SourceRef.walked: loops of the walk on a still floor (edit/travel MAX_LOOPS). */
  walkedMax: 64,
} as const;

/** Keys that must never be copied, even as data (prototype pollution). */
const FORBIDDEN_KEYS = new Set(['__proto__', 'constructor', 'prototype']);

type Fields = Record<string, unknown>;

function fail(path: string, reason: string): never {
  throw new DocError('schema', path, reason);
}

function describe(value: unknown): string {
  if (value === null) return 'null';
  if (Array.isArray(value)) return 'an array';
  return typeof value === 'object' ? 'an object' : `a ${typeof value}`;
}

/**
 * A plain JSON object with exactly the allowed keys (all required unless listed optional).
 * Own keys are read with Object.keys on the parsed value; forbidden names are refused before
 * any other check.
 */
function record(value: unknown, path: string, allowed: readonly string[]): Fields {
  if (typeof value !== 'object' || value === null || Array.isArray(value)) {
    fail(path, `expected an object, got ${describe(value)}`);
  }
  const proto = Object.getPrototypeOf(value) as unknown;
  if (proto !== Object.prototype && proto !== null) fail(path, 'not a plain object');
  const keys = Object.keys(value);
  for (const key of keys) {
    if (FORBIDDEN_KEYS.has(key)) fail(join(path, key), 'forbidden key');
  }
  for (const key of keys) {
    if (!allowed.includes(key)) fail(join(path, key), 'unknown field');
  }
  for (const key of allowed) {
    if (!Object.prototype.hasOwnProperty.call(value, key)) fail(join(path, key), 'missing');
  }
  return value as Fields;
}

function join(path: string, key: string): string {
  return path === '' ? key : `${path}.${key}`;
}

function finite(value: unknown, path: string): number {
  if (typeof value !== 'number' || !Number.isFinite(value)) fail(path, 'not a finite number');
  return value;
}

function inRange(value: unknown, path: string, lo: number, hi: number): number {
  const n = finite(value, path);
  if (n < lo || n > hi) fail(path, `${n} is out of range [${lo}, ${hi}]`);
  return n;
}

/** lo < value ≤ hi. */
function positive(value: unknown, path: string, hi: number): number {
  const n = finite(value, path);
  if (n <= 0 || n > hi) fail(path, `${n} is out of range (0, ${hi}]`);
  return n;
}

function integer(value: unknown, path: string, lo: number, hi: number): number {
  const n = inRange(value, path, lo, hi);
  if (!Number.isInteger(n)) fail(path, `${n} is not an integer`);
  return n;
}

function text(value: unknown, path: string, max: number): string {
  if (typeof value !== 'string') fail(path, `expected a string, got ${describe(value)}`);
  if (value.length === 0) fail(path, 'empty');
  if (value.length > max) fail(path, `longer than ${max} characters`);
  // Control characters never belong in ids, names or URLs; they hide text in messages.
  for (let i = 0; i < value.length; i++) {
    const c = value.charCodeAt(i);
    if (c < 0x20 || c === 0x7f) fail(path, 'contains a control character');
  }
  return value;
}

const SAMPLE_ID = /^[A-Za-z0-9._-]+$/;
const SHA256_HEX = /^[0-9a-f]{64}$/;

/** A clip reference from untrusted input (links, autosave); throws DocError. */
export function validateSource(value: unknown, path = 'source'): SourceRef {
  if (typeof value === 'object' && value !== null) refuseForbiddenKeys(value, path);
  if (typeof value !== 'object' || value === null || Array.isArray(value)) {
    fail(path, `expected an object, got ${describe(value)}`);
  }
  const kind = (value as Fields).kind;
  if (kind === 'sample') {
    const r = record(value, path, ['kind', 'id']);
    const id = text(r.id, `${path}.id`, DOC_LIMITS.sampleIdMax);
    if (!SAMPLE_ID.test(id)) fail(`${path}.id`, 'only letters, digits, ".", "_" and "-"');
    return { kind: 'sample', id };
  }
  // `walked` is optional: present, it must be a loop count.
  const walkedKey = Object.prototype.hasOwnProperty.call(value, 'walked') ? ['walked'] : [];
  if (kind === 'url') {
    const r = record(value, path, ['kind', 'url', ...walkedKey]);
    const url = text(r.url, `${path}.url`, DOC_LIMITS.urlMax);
    if (!/^https?:\/\//i.test(url)) fail(`${path}.url`, 'only http: and https: URLs');
    return r.walked === undefined
      ? { kind: 'url', url }
      : { kind: 'url', url, walked: walkedLoops(r.walked, `${path}.walked`) };
  }
  if (kind === 'file') {
    const r = record(value, path, ['kind', 'name', 'sha256', ...walkedKey]);
    const name = text(r.name, `${path}.name`, DOC_LIMITS.fileNameMax);
    if (typeof r.sha256 !== 'string' || !SHA256_HEX.test(r.sha256)) {
      fail(`${path}.sha256`, 'expected 64 lowercase hex digits');
    }
    return r.walked === undefined
      ? { kind: 'file', name, sha256: r.sha256 }
      : { kind: 'file', name, sha256: r.sha256, walked: walkedLoops(r.walked, `${path}.walked`) };
  }
  return fail(`${path}.kind`, 'expected "sample", "url" or "file"');
}

function walkedLoops(value: unknown, path: string): number {
  if (typeof value !== 'number' || !Number.isInteger(value)) fail(path, 'expected an integer');
  if (value < 1 || value > DOC_LIMITS.walkedMax) {
    fail(path, `expected 1 … ${DOC_LIMITS.walkedMax} loops, got ${value}`);
  }
  return value;
}

function method(value: unknown, path: string): Method {
  if (typeof value !== 'string' || !METHODS.includes(value as Method)) {
    fail(path, `expected one of ${METHODS.join(', ')}`);
  }
  return value as Method;
}

const PARAM_KEYS = [
  'controls',
  'tension',
  'contactHeight',
  'contactSpeed',
  'lambda',
  'turnLimitDeg',
  'slopeWindow',
] as const;

export function validateParams(value: unknown, path = 'params'): AnalysisParams {
  const r = record(value, path, PARAM_KEYS);
  const L = DOC_LIMITS;
  return {
    controls: integer(r.controls, `${path}.controls`, L.controlsMin, L.controlsMax),
    tension: inRange(r.tension, `${path}.tension`, L.tensionMin, L.tensionMax),
    contactHeight: positive(r.contactHeight, `${path}.contactHeight`, L.contactHeightMax),
    contactSpeed: positive(r.contactSpeed, `${path}.contactSpeed`, L.contactSpeedMax),
    lambda: r.lambda === null ? null : positive(r.lambda, `${path}.lambda`, L.lambdaMax),
    turnLimitDeg: inRange(r.turnLimitDeg, `${path}.turnLimitDeg`, L.turnLimitMin, L.turnLimitMax),
    slopeWindow: integer(r.slopeWindow, `${path}.slopeWindow`, L.slopeWindowMin, L.slopeWindowMax),
  };
}

function moves(value: unknown, controls: number): HandleMove[] {
  if (!Array.isArray(value)) fail('moves', `expected an array, got ${describe(value)}`);
  if (value.length > DOC_LIMITS.movesMax) {
    fail('moves', `${value.length} entries, at most ${DOC_LIMITS.movesMax}`);
  }
  const out: HandleMove[] = [];
  const seen = new Set<number>();
  for (let i = 0; i < value.length; i++) {
    const path = `moves[${i}]`;
    const r = record(value[i], path, ['index', 'dx', 'dz']);
    const index = integer(r.index, `${path}.index`, 0, controls - 1);
    if (seen.has(index)) fail(`${path}.index`, `handle ${index} is moved twice`);
    seen.add(index);
    const dx = inRange(r.dx, `${path}.dx`, -DOC_LIMITS.moveMax, DOC_LIMITS.moveMax);
    const dz = inRange(r.dz, `${path}.dz`, -DOC_LIMITS.moveMax, DOC_LIMITS.moveMax);
    out.push({ index, dx, dz });
  }
  out.sort((a, b) => a.index - b.index);
  return out;
}

/** Most nodes walked looking for forbidden keys (a valid document has about 300). */
const MAX_NODES = 10_000;

/**
 * Refuse `__proto__` / `constructor` / `prototype` anywhere in the tree before reading any
 * field, so the error names the key rather than whatever else is wrong. Iterative (no
 * recursion on attacker-controlled depth) and bounded in size.
 */
function refuseForbiddenKeys(root: object, basePath = ''): void {
  const stack: [unknown, string][] = [[root, basePath]];
  let visited = 0;
  while (stack.length > 0) {
    const [value, path] = stack.pop()!;
    if (typeof value !== 'object' || value === null) continue;
    if (++visited > MAX_NODES) fail('', `more than ${MAX_NODES} values`);
    if (Array.isArray(value)) {
      for (let i = 0; i < value.length; i++) stack.push([value[i], `${path}[${i}]`]);
      continue;
    }
    for (const key of Object.keys(value)) {
      const child = join(path, key);
      if (FORBIDDEN_KEYS.has(key)) fail(child, 'forbidden key');
      stack.push([(value as Fields)[key], child]);
    }
  }
}

/**
 * The document `json` describes, as a new object; throws DocError (kind, path, reason) for
 * the first problem found. Versions other than DOC_VERSION are refused with kind 'version'.
 */
export function validateDocument(json: unknown): EditDocument {
  if (typeof json !== 'object' || json === null || Array.isArray(json)) {
    fail('', `expected an edit document (an object), got ${describe(json)}`);
  }
  refuseForbiddenKeys(json);
  const version = (json as Fields).v;
  if (version === undefined) fail('v', 'missing (not an edit document?)');
  if (version !== DOC_VERSION) {
    const shown = typeof version === 'number' ? String(version) : JSON.stringify(version);
    throw new DocError(
      'version',
      'v',
      `version ${shown ?? describe(version)} is not supported (this build reads version ${DOC_VERSION})`,
    );
  }
  const r = record(json, '', ['v', 'source', 'method', 'params', 'moves']);
  const params = validateParams(r.params);
  return {
    v: DOC_VERSION,
    source: validateSource(r.source, 'source'),
    method: method(r.method, 'method'),
    params,
    moves: moves(r.moves, params.controls),
  };
}
