import { describe, expect, it } from 'vitest';
import { DocError } from '../../../../src/core/doc/errors';
import { defaultDocument } from '../../../../src/core/doc/document';
import { DOC_LIMITS, validateDocument } from '../../../../src/core/doc/validate';
import type { EditDocument } from '../../../../src/core/doc/types';

const SHA = 'a'.repeat(64);

// eslint-disable-next-line @typescript-eslint/no-explicit-any -- tests poke arbitrary JSON shapes
type Loose = Record<string, any>;

function valid(): Record<string, unknown> {
  return {
    v: 1,
    source: { kind: 'file', name: 'walk 01.bvh', sha256: SHA },
    method: 'paper',
    params: {
      controls: 6,
      tension: 0.25,
      contactHeight: 0.05,
      contactSpeed: 0.5,
      lambda: null,
      turnLimitDeg: 60,
      slopeWindow: 7,
    },
    moves: [
      { index: 3, dx: -12.5, dz: 4 },
      { index: 1, dx: 0.001, dz: 1e5 },
    ],
  };
}

/** A deep copy with one change applied at `path` (dot/bracket-free list of keys). */
function mutate(change: (doc: Loose) => void): unknown {
  const doc = JSON.parse(JSON.stringify(valid())) as Loose;
  change(doc);
  return doc;
}

function rejection(input: unknown): DocError {
  try {
    validateDocument(input);
  } catch (error) {
    expect(error).toBeInstanceOf(DocError);
    return error as DocError;
  }
  throw new Error('expected a DocError');
}

describe('validateDocument', () => {
  it('accepts a valid document and returns a new, sorted copy', () => {
    const input = valid();
    const before = JSON.stringify(input);
    const doc = validateDocument(input);
    expect(doc).not.toBe(input);
    expect(doc.moves.map((m) => m.index)).toEqual([1, 3]);
    expect(doc.source).toEqual({ kind: 'file', name: 'walk 01.bvh', sha256: SHA });
    expect(doc.params.controls).toBe(6);
    expect(JSON.stringify(input)).toBe(before);
  });

  it('accepts a walk on a still floor (source.walked) on a file or URL', () => {
    const file = { kind: 'file', name: 'walk 01.bvh', sha256: SHA, walked: 8 };
    expect(validateDocument({ ...valid(), source: file }).source).toEqual(file);
    const url = { kind: 'url', url: 'https://example.org/a.bvh', walked: 1 };
    expect(validateDocument({ ...valid(), source: url }).source).toEqual(url);
  });

  it('accepts every default document', () => {
    const doc = defaultDocument({ kind: 'sample', id: 'walk' });
    expect(validateDocument(JSON.parse(JSON.stringify(doc)))).toEqual(doc);
    const url = defaultDocument({ kind: 'url', url: 'https://example.org/a.bvh' });
    expect(validateDocument(url)).toEqual(url);
  });

  const cases: [string, (d: Loose) => void, string, string][] = [
    ['dx not finite', (d) => (d.moves[1].dx = 'x'), 'moves[1].dx', 'not a finite number'],
    ['dz too big', (d) => (d.moves[0].dz = 2e6), 'moves[0].dz', 'out of range'],
    ['index out of range', (d) => (d.moves[0].index = 6), 'moves[0].index', 'out of range'],
    ['index not integer', (d) => (d.moves[0].index = 1.5), 'moves[0].index', 'not an integer'],
    ['duplicate index', (d) => (d.moves[1].index = 3), 'moves[1].index', 'moved twice'],
    [
      'too many moves',
      (d) => (d.moves = Array.from({ length: 65 }, (_, i) => ({ index: i % 6, dx: 0, dz: 0 }))),
      'moves',
      'at most 64',
    ],
    ['moves not an array', (d) => (d.moves = {}), 'moves', 'expected an array'],
    ['move with extra field', (d) => (d.moves[0].dy = 1), 'moves[0].dy', 'unknown field'],
    ['move missing dz', (d) => delete d.moves[0].dz, 'moves[0].dz', 'missing'],
    ['controls too small', (d) => (d.params.controls = 3), 'params.controls', 'out of range'],
    ['controls too big', (d) => (d.params.controls = 65), 'params.controls', 'out of range'],
    ['tension', (d) => (d.params.tension = -1.5), 'params.tension', 'out of range'],
    [
      'contactHeight zero',
      (d) => (d.params.contactHeight = 0),
      'params.contactHeight',
      'out of range',
    ],
    ['contactSpeed', (d) => (d.params.contactSpeed = 1000), 'params.contactSpeed', 'out of range'],
    ['lambda zero', (d) => (d.params.lambda = 0), 'params.lambda', 'out of range'],
    ['lambda huge', (d) => (d.params.lambda = 1e7), 'params.lambda', 'out of range'],
    ['lambda string', (d) => (d.params.lambda = 'auto'), 'params.lambda', 'not a finite number'],
    ['turn limit', (d) => (d.params.turnLimitDeg = 181), 'params.turnLimitDeg', 'out of range'],
    ['slope window', (d) => (d.params.slopeWindow = 4), 'params.slopeWindow', 'out of range'],
    ['unknown param', (d) => (d.params.speed = 1), 'params.speed', 'unknown field'],
    ['missing param', (d) => delete d.params.tension, 'params.tension', 'missing'],
    ['method', (d) => (d.method = 'magic'), 'method', 'expected one of'],
    ['unknown top field', (d) => (d.extra = 1), 'extra', 'unknown field'],
    ['missing moves', (d) => delete d.moves, 'moves', 'missing'],
    ['source kind', (d) => (d.source = { kind: 'ftp', url: 'x' }), 'source.kind', 'expected'],
    ['sha not hex', (d) => (d.source.sha256 = 'Z'.repeat(64)), 'source.sha256', 'hex'],
    [
      'long name',
      (d) => (d.source.name = 'n'.repeat(DOC_LIMITS.fileNameMax + 1)),
      'source.name',
      'longer than',
    ],
    ['control char', (d) => (d.source.name = 'a\u0000b'), 'source.name', 'control character'],
    [
      'javascript url',
      (d) => (d.source = { kind: 'url', url: 'javascript:alert(1)' }),
      'source.url',
      'http',
    ],
    [
      'sample id chars',
      (d) => (d.source = { kind: 'sample', id: '../x' }),
      'source.id',
      'only letters',
    ],
    ['empty sample id', (d) => (d.source = { kind: 'sample', id: '' }), 'source.id', 'empty'],
    ['walked zero', (d) => (d.source.walked = 0), 'source.walked', 'expected 1 … 64 loops'],
    ['walked too many', (d) => (d.source.walked = 65), 'source.walked', 'expected 1 … 64'],
    ['walked fraction', (d) => (d.source.walked = 1.5), 'source.walked', 'expected an integer'],
    ['walked text', (d) => (d.source.walked = '2'), 'source.walked', 'expected an integer'],
    [
      'walked sample',
      (d) => (d.source = { kind: 'sample', id: 'x', walked: 2 }),
      'source.walked',
      'unknown field',
    ],
  ];
  for (const [name, change, path, reason] of cases) {
    it(`rejects ${name} at ${path}`, () => {
      const error = rejection(mutate(change));
      expect(error.kind).toBe('schema');
      expect(error.path).toBe(path);
      expect(error.reason).toContain(reason);
      expect(error.message).toBe(`${path}: ${error.reason}`);
    });
  }

  it('rejects non-finite numbers that JSON cannot carry but objects can', () => {
    for (const bad of [NaN, Infinity, -Infinity]) {
      const error = rejection(mutate((d) => (d.moves[0].dx = bad)));
      expect(error.path).toBe('moves[0].dx');
      expect(error.reason).toBe('not a finite number');
    }
  });

  it('rejects other versions with kind "version" and a missing one as schema', () => {
    for (const v of [2, 0, '1', null]) {
      const error = rejection(mutate((d) => (d.v = v)));
      expect(error.kind).toBe('version');
      expect(error.reason).toContain('not supported');
    }
    const missing = rejection(mutate((d) => delete d.v));
    expect(missing.kind).toBe('schema');
    expect(missing.path).toBe('v');
  });

  it('rejects non-objects', () => {
    for (const input of [null, 42, 'doc', [], undefined]) {
      expect(rejection(input).path).toBe('');
    }
  });

  it('refuses __proto__, constructor and prototype keys anywhere, without polluting', () => {
    const payloads = [
      '{"v":1,"__proto__":{"polluted":true}}',
      '{"v":1,"source":{"kind":"sample","id":"walk","__proto__":{"polluted":true}},"method":"naive","params":{},"moves":[]}',
      '{"v":1,"source":{"kind":"sample","id":"walk"},"method":"naive","params":{"constructor":{"prototype":{"polluted":true}}},"moves":[]}',
      '{"v":1,"source":{"kind":"sample","id":"walk"},"method":"naive","params":{"controls":4,"tension":0,"contactHeight":0.1,"contactSpeed":1,"lambda":null,"turnLimitDeg":60,"slopeWindow":5},"moves":[{"index":0,"dx":0,"dz":0,"prototype":1}]}',
    ];
    for (const text of payloads) {
      const error = rejection(JSON.parse(text));
      expect(error.reason).toBe('forbidden key');
      expect(error.path).toMatch(/(__proto__|constructor|prototype)$/);
    }
    expect(({} as Record<string, unknown>).polluted).toBeUndefined();
  });

  it('refuses objects that are not plain JSON objects', () => {
    class Fake {
      v = 1;
    }
    expect(rejection(Object.assign(new Fake(), valid())).reason).toContain('not a plain object');
  });

  it('copies values, so changing the input later does not change the result', () => {
    const input = valid() as { moves: { dx: number }[] };
    const doc: EditDocument = validateDocument(input);
    input.moves[0]!.dx = 999;
    expect(doc.moves.find((m) => m.index === 3)!.dx).toBe(-12.5);
  });
});
