import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { describeBadNumber, scanNumber, scanned } from '../../../../src/core/bvh/number';
import { BvhError, parseBvh } from '../../../../src/core/bvh';

/** The grammar of issue 6, as a whole-token regex: the oracle for the scanner. */
const GRAMMAR = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;

/** A one-channel clip whose single row is `token`: goes through the parser's inlined fast path. */
const oneValue = (token: string) =>
  `HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1\n${token}\n`;

function scan(token: string): { end: number; value: number } {
  const end = scanNumber(token, 0);
  return { end, value: scanned[0]! };
}

describe('scanNumber', () => {
  it('equals Number() on every printed form of random doubles (scanner and parser fast path)', () => {
    fc.assert(
      fc.property(
        fc.double({ noNaN: true, noDefaultInfinity: true }),
        fc.integer({ min: 0, max: 20 }),
        (d, k) => {
          const forms = [String(d), d.toExponential(k), d.toPrecision(Math.max(1, k))];
          if (Math.abs(d) < 1e21) forms.push(d.toFixed(k));
          for (const s of forms) {
            const r = scan(s);
            expect(r.end).toBe(s.length);
            expect(Object.is(r.value, Number(s))).toBe(true);
            // Rounded forms of huge doubles can overflow ("-2e+308"): refused by name.
            if (!Number.isFinite(Number(s))) {
              expect(() => parseBvh(oneValue(s))).toThrow(/out of range/);
              continue;
            }
            const parsed = parseBvh(oneValue(s)).motion.data[0]!;
            expect(Object.is(parsed, Number(s)), `${s} → ${parsed}`).toBe(true);
          }
        },
      ),
      { numRuns: 400 },
    );
  });

  it('equals Number() on random tokens of the grammar, or rejects them as out of range', () => {
    const token = fc.stringMatching(/^[+-]?(\d{1,24}\.?\d{0,24}|\.\d{1,24})([eE][+-]?\d{1,4})?$/);
    fc.assert(
      fc.property(token, (s) => {
        const r = scan(s);
        expect(r.end).toBe(s.length);
        expect(Object.is(r.value, Number(s))).toBe(true);
        if (Number.isFinite(Number(s))) {
          expect(Object.is(parseBvh(oneValue(s)).motion.data[0], Number(s))).toBe(true);
        } else {
          expect(() => parseBvh(oneValue(s))).toThrow(/out of range/);
        }
      }),
      { numRuns: 600 },
    );
  });

  it('accepts a blank-free token exactly when the grammar regex matches it', () => {
    const chars = fc.constantFrom(...'0123456789+-.eE,#xnaNIf\u0000\u00a0{}'.split(''));
    fc.assert(
      fc.property(fc.string({ unit: chars, minLength: 1, maxLength: 10 }), (s) => {
        const end = scanNumber(s, 0);
        if (GRAMMAR.test(s)) {
          expect(end).toBe(s.length);
        } else {
          expect(end).toBe(-1);
          // The parser names it and never returns a value for it.
          let error: unknown;
          try {
            parseBvh(oneValue(s));
          } catch (e) {
            error = e;
          }
          expect(error).toBeInstanceOf(BvhError);
          expect((error as BvhError).kind).toBe('number');
        }
      }),
      { numRuns: 600 },
    );
  });

  it('stops at blanks and line breaks, and refuses a token glued to anything else', () => {
    expect(scanNumber('12.5 7', 0)).toBe(4);
    expect(scanNumber('12.5\t7', 0)).toBe(4);
    expect(scanNumber('-3\r\n', 0)).toBe(2);
    expect(scanNumber('3', 0)).toBe(1);
    expect(scanNumber('3}', 0)).toBe(-1);
    expect(scanNumber('0.0-7.5', 0)).toBe(-1);
    expect(scanNumber('1e', 0)).toBe(-1);
    expect(scanNumber('.', 0)).toBe(-1);
    expect(scanNumber('+', 0)).toBe(-1);
  });

  it('names the usual culprits', () => {
    expect(describeBadNumber('nan')).toBe('"nan" is not a finite number');
    expect(describeBadNumber('-1.#IND')).toBe('"-1.#IND" is not a finite number');
    expect(describeBadNumber('Infinity')).toBe('"Infinity" is not a finite number');
    expect(describeBadNumber('0,5')).toContain('comma as decimal separator?');
    expect(describeBadNumber('0.0-7.5')).toContain('two numbers glued together');
    expect(describeBadNumber('1e999')).toBe('"1e999" is out of range');
    expect(describeBadNumber('1e+')).toContain('malformed exponent');
    expect(describeBadNumber('abc')).toBe('"abc" is not a number');
  });
});
