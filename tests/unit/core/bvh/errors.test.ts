import { describe, expect, it } from 'vitest';
import { BvhError, EXCERPT_MAX, lineExcerpt, quote } from '../../../../src/core/bvh/errors';

describe('BvhError', () => {
  it('carries kind, location and reason, with the line in the message', () => {
    const e = new BvhError('frames', '8 values, expected 9', {
      line: 20,
      column: 18,
      valueIndex: 8,
      excerpt: '1 2 3',
    });
    expect(e).toBeInstanceOf(Error);
    expect(e.message).toBe('line 20: 8 values, expected 9');
    expect([e.kind, e.line, e.column, e.valueIndex, e.reason, e.excerpt]).toEqual([
      'frames',
      20,
      18,
      8,
      '8 values, expected 9',
      '1 2 3',
    ]);
    expect(new BvhError('eof', 'x', { line: 1 }).valueIndex).toBeUndefined();
  });
});

describe('lineExcerpt', () => {
  const long = 'a'.repeat(100) + 'BAD' + 'b'.repeat(100);
  it('returns a short line whole, without its line break', () => {
    expect(lineExcerpt('x\r\nOFFSET 0 0\r\nnext', 3, 8)).toBe('OFFSET 0 0');
  });
  it('cuts a long line to at most 60 characters around the column, marking the cuts', () => {
    const s = lineExcerpt(`head\n${long}\n`, 5, 101);
    expect(s.length).toBeLessThanOrEqual(EXCERPT_MAX);
    expect(s).toContain('BAD');
    expect(s.startsWith('…')).toBe(true);
    expect(s.endsWith('…')).toBe(true);
    const start = lineExcerpt(long, 0, 1);
    expect(start.length).toBeLessThanOrEqual(EXCERPT_MAX);
    expect(start.startsWith('aaa')).toBe(true);
  });
  it('shows control and bidi characters as U+FFFD', () => {
    expect(lineExcerpt('a\u0000b\u202ec\td', 0)).toBe('a\ufffdb\ufffdc\td');
  });
});

describe('quote', () => {
  it('escapes what JSON escapes plus C1 controls and bidi overrides', () => {
    expect(quote('a"b\u0007')).toBe('"a\\"b\\u0007"');
    expect(quote('x\u009b\u202e')).toBe('"x\\u009b\\u202e"');
  });
});
