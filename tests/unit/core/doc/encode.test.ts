import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { deflateSync } from 'fflate';
import { defaultDocument, withMove, withParams } from '../../../../src/core/doc/document';
import {
  MAX_DECODED_BYTES,
  MAX_ENCODED_CHARS,
  compactDocument,
  decodeDocument,
  encodeDocument,
  fromBase64Url,
  inflateBounded,
  toBase64Url,
} from '../../../../src/core/doc/encode';
import { DocError } from '../../../../src/core/doc/errors';
import type { EditDocument, Method } from '../../../../src/core/doc/types';

function encodeRaw(value: unknown): string {
  return toBase64Url(deflateSync(new TextEncoder().encode(JSON.stringify(value))));
}

function decodeError(text: string): DocError {
  try {
    decodeDocument(text);
  } catch (error) {
    expect(error).toBeInstanceOf(DocError);
    return error as DocError;
  }
  throw new Error('expected a DocError');
}

/** A typical shared edit: 6 handles, three of them dragged by hand (mm-rounded). */
function typicalEdit(): EditDocument {
  let doc = defaultDocument({ kind: 'sample', id: 'sample-walk' });
  doc = withParams(doc, { controls: 6 });
  doc = withMove(doc, 1, 48.213, -20.5);
  doc = withMove(doc, 3, -110.07, 35.902);
  doc = withMove(doc, 4, 12.5, 88.004);
  return doc;
}

const docArbitrary = fc
  .record({
    source: fc.oneof(
      fc.record({
        kind: fc.constant('sample' as const),
        id: fc.stringMatching(/^[A-Za-z0-9._-]{1,64}$/),
      }),
      fc.record(
        {
          kind: fc.constant('url' as const),
          url: fc.webUrl().filter((u) => u.length <= 2048),
          walked: fc.integer({ min: 1, max: 64 }),
        },
        { requiredKeys: ['kind', 'url'] },
      ),
      fc.record({
        kind: fc.constant('file' as const),
        name: fc
          .string({ minLength: 1, maxLength: 255 })
          .filter(
            (s) => ![...s].some((ch) => ch.charCodeAt(0) < 0x20 || ch.charCodeAt(0) === 0x7f),
          ),
        sha256: fc.stringMatching(/^[0-9a-f]{64}$/),
        walked: fc.option(fc.integer({ min: 1, max: 64 }), { nil: undefined }),
      }),
    ),
    method: fc.constantFrom<Method>('footpath', 'paper', 'naive'),
    controls: fc.integer({ min: 4, max: 64 }),
    tension: fc.double({ min: -1, max: 1, noNaN: true }),
    contactHeight: fc.double({ min: 1e-6, max: 1, noNaN: true }),
    contactSpeed: fc.double({ min: 1e-6, max: 100, noNaN: true }),
    lambda: fc.option(fc.double({ min: 1e-6, max: 1e6, noNaN: true })),
    turnLimitDeg: fc.double({ min: 0, max: 180, noNaN: true }),
    slopeWindow: fc.integer({ min: 5, max: 10 }),
    moves: fc.array(
      fc.record({
        index: fc.nat(),
        dx: fc.double({ min: -1e6, max: 1e6, noNaN: true }),
        dz: fc.double({ min: -1e6, max: 1e6, noNaN: true }),
      }),
      { maxLength: 64 },
    ),
  })
  .map((r): EditDocument => {
    const seen = new Set<number>();
    const moves = r.moves
      .map((m) => ({ ...m, index: m.index % r.controls, dx: m.dx + 0, dz: m.dz + 0 }))
      .filter((m) => (seen.has(m.index) ? false : (seen.add(m.index), true)))
      .sort((a, b) => a.index - b.index);
    return {
      v: 1,
      source: r.source,
      method: r.method,
      params: {
        controls: r.controls,
        tension: r.tension + 0,
        contactHeight: r.contactHeight,
        contactSpeed: r.contactSpeed,
        lambda: r.lambda,
        turnLimitDeg: r.turnLimitDeg + 0,
        slopeWindow: r.slopeWindow,
      },
      moves,
    };
  });

describe('encodeDocument / decodeDocument', () => {
  it('round-trips a typical edit exactly, in a short link', () => {
    const doc = typicalEdit();
    const encoded = encodeDocument(doc);
    expect(encoded).toMatch(/^[A-Za-z0-9_-]+$/);
    expect(decodeDocument(encoded)).toEqual(doc);
    // Typical link: reported in the helper's note; a share link must stay short.
    console.info(`typical edit link: #e=${encoded} (${encoded.length + 3} characters)`);
    expect(encoded.length).toBeLessThan(200);
  });

  it('round-trips random valid documents exactly (bit-for-bit numbers)', () => {
    fc.assert(
      fc.property(docArbitrary, (doc) => {
        const back = decodeDocument(encodeDocument(doc));
        expect(back).toEqual(doc);
        for (let i = 0; i < doc.moves.length; i++) {
          expect(Object.is(back.moves[i]!.dx, doc.moves[i]!.dx)).toBe(true);
        }
      }),
      { numRuns: 200 },
    );
  });

  it('does not change its input', () => {
    const doc = typicalEdit();
    const before = JSON.stringify(doc);
    encodeDocument(doc);
    expect(JSON.stringify(doc)).toBe(before);
  });

  it('rejects text that is not base64url', () => {
    for (const bad of ['abc$', 'a b', 'ab=', 'é']) {
      expect(decodeError(bad).kind).toBe('encoding');
    }
    expect(decodeError('').kind).toBe('encoding');
    expect(decodeError('A').reason).toContain('truncated');
  });

  it('rejects data that does not inflate or is truncated', () => {
    const good = encodeDocument(typicalEdit());
    expect(decodeError('AAAAAAAA').kind).toBe('encoding');
    expect(decodeError(good.slice(0, Math.floor(good.length / 2))).kind).toBe('encoding');
  });

  it('rejects an over-long link before decoding it', () => {
    const error = decodeError('A'.repeat(MAX_ENCODED_CHARS + 4));
    expect(error.kind).toBe('size');
    expect(error.reason).toContain(String(MAX_ENCODED_CHARS));
  });

  it('stops a compression bomb at the output cap', () => {
    // 50 MB of spaces deflates to ~50 kB: under the input cap only because we build it raw.
    const bomb = deflateSync(new Uint8Array(8 * 1024 * 1024).fill(0x20), { level: 9 });
    const started = performance.now();
    let caught: unknown;
    try {
      inflateBounded(bomb, MAX_DECODED_BYTES);
    } catch (error) {
      caught = error;
    }
    expect(caught).toBeInstanceOf(DocError);
    expect((caught as DocError).kind).toBe('size');
    expect(performance.now() - started).toBeLessThan(2000);
    // And through the public entry point with a bomb small enough to pass the input cap.
    const small = toBase64Url(
      deflateSync(new Uint8Array(2 * 1024 * 1024).fill(0x20), { level: 9 }),
    );
    expect(small.length).toBeLessThan(MAX_ENCODED_CHARS);
    expect(decodeError(small).kind).toBe('size');
  });

  it('rejects data that is not UTF-8 or not JSON', () => {
    expect(decodeError(toBase64Url(deflateSync(new Uint8Array([0xff, 0xfe, 0x00])))).kind).toBe(
      'encoding',
    );
    expect(decodeError(toBase64Url(deflateSync(new TextEncoder().encode('{nope'))))).toMatchObject({
      kind: 'json',
    });
  });

  it('rejects a newer version with a clear message', () => {
    const compact = compactDocument(typicalEdit());
    compact[0] = 2;
    const error = decodeError(encodeRaw(compact));
    expect(error.kind).toBe('version');
    expect(error.message).toContain('version 2 is not supported');
  });

  it('rejects out-of-bounds values with the document path', () => {
    const compact = compactDocument(typicalEdit()) as [
      number,
      unknown,
      string,
      unknown[],
      number[],
    ];
    compact[4][1] = 1e300;
    const error = decodeError(encodeRaw(compact));
    expect(error.kind).toBe('schema');
    expect(error.path).toBe('moves[0].dx');
  });

  it('carries a walk on a still floor (source.walked) after the file or URL, old links still read', () => {
    const sha = 'c'.repeat(64);
    for (const source of [
      { kind: 'file', name: 'treadmill.bvh', sha256: sha, walked: 8 },
      { kind: 'url', url: 'https://example.org/treadmill.bvh', walked: 3 },
    ] as const) {
      const doc = { ...typicalEdit(), source };
      const compact = compactDocument(doc) as unknown[];
      expect(compact[1]).toEqual(
        source.kind === 'file' ? ['f', source.name, sha, 8] : ['u', source.url, 3],
      );
      expect(decodeDocument(encodeDocument(doc))).toEqual(doc);
    }
    // A link from before: no loops, no walked field.
    const old = [1, ['f', 'treadmill.bvh', sha], 'footpath', compactDocument(typicalEdit())[3], []];
    expect(decodeDocument(encodeRaw(old)).source).toEqual({
      kind: 'file',
      name: 'treadmill.bvh',
      sha256: sha,
    });
    const bad = [1, ['f', 'treadmill.bvh', sha, 0], 'footpath', old[3], []];
    expect(decodeError(encodeRaw(bad)).path).toBe('source.walked');
  });

  it('rejects malformed compact layouts', () => {
    const base = compactDocument(typicalEdit());
    const shapes: [unknown, string][] = [
      [{ v: 1 }, ''],
      [[1, ['s', 'x'], 'paper'], ''],
      [[1, ['x', 'y'], 'paper', base[3], []], 'source.kind'],
      [[1, ['f', 'name'], 'paper', base[3], []], 'source'],
      [[1, ['f', 'name', 'a'.repeat(64), 2, 3], 'paper', base[3], []], 'source'],
      [[1, ['u', 'https://a/x', 2, 3], 'paper', base[3], []], 'source'],
      [[1, base[1], 'paper', [4, 0, 0.1], []], 'params'],
      [[1, base[1], 'paper', base[3], [0, 1]], 'moves'],
    ];
    for (const [shape, path] of shapes) {
      const error = decodeError(encodeRaw(shape));
      expect(error.kind).toBe('schema');
      expect(error.path).toBe(path);
    }
  });

  it('keeps prototype-polluting JSON out', () => {
    const text = '[1,["s","walk"],"paper",[4,0,0.06,0.6,null,60,5],[0,1,2]]'.replace(
      '"paper"',
      '{"__proto__":{"polluted":1}}',
    );
    const error = decodeError(toBase64Url(deflateSync(new TextEncoder().encode(text))));
    expect(error.kind).toBe('schema');
    expect(error.path).toBe('method.__proto__');
    expect(({} as Record<string, unknown>).polluted).toBeUndefined();
  });
});

describe('decodeDocument on hostile input', () => {
  it('throws only DocError for random text and for mutated valid links', () => {
    const good = encodeDocument(typicalEdit());
    const check = (text: string) => {
      try {
        const doc = decodeDocument(text);
        // Anything accepted must be a valid document again.
        expect(decodeDocument(encodeDocument(doc))).toEqual(doc);
      } catch (error) {
        expect(error).toBeInstanceOf(DocError);
      }
    };
    fc.assert(fc.property(fc.string({ maxLength: 300 }), check), { numRuns: 300 });
    fc.assert(
      fc.property(fc.nat(good.length - 1), fc.constantFrom(...'Aa0-_Zz9'), (i, c) => {
        check(good.slice(0, i) + c + good.slice(i + 1));
      }),
      { numRuns: 300 },
    );
    fc.assert(
      fc.property(fc.jsonValue(), (value) => check(encodeRaw(value))),
      { numRuns: 300 },
    );
  });
});

describe('base64url', () => {
  it('round-trips every length 0..40 and matches Node base64url', () => {
    for (let n = 0; n <= 40; n++) {
      const bytes = Uint8Array.from({ length: n }, (_, i) => (i * 37 + n * 11) & 0xff);
      const text = toBase64Url(bytes);
      expect(text).toBe(Buffer.from(bytes).toString('base64url'));
      expect(Array.from(fromBase64Url(text))).toEqual(Array.from(bytes));
    }
  });
});
