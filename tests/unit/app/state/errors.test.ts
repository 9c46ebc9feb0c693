import { describe, expect, it } from 'vitest';
import { describeError } from '../../../../src/app/state/errors';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { RemoteError, toWireError } from '../../../../src/app/worker/protocol';

const BAD = `HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 3 Xposition Yposition Zposition
}
MOTION
Frames: 1
Frame Time: 0.033
0.0 nan 1.0
`;

function thrown(fn: () => unknown): unknown {
  try {
    fn();
  } catch (error) {
    return error;
  }
  throw new Error('expected a throw');
}

describe('describeError', () => {
  it('names the line and reason of a real BvhError, also after crossing the worker', () => {
    const error = thrown(() => parseBvh(BAD));
    const text = describeError(error);
    expect(text).toMatch(/^line 10: /);
    expect(text).toContain('nan');
    const remote = new RemoteError(structuredClone(toWireError(error)));
    expect(describeError(remote)).toBe(text);
  });

  it('flattens whitespace, caps the length and never returns an empty string', () => {
    expect(describeError(new Error('a\n  b'))).toBe('a b');
    expect(describeError(new Error('x'.repeat(1000))).length).toBeLessThanOrEqual(300);
    expect(describeError(new Error(''))).toBe('unknown error');
    expect(describeError('plain')).toBe('plain');
    expect(describeError({ message: 'from a worker' })).toBe('from a worker');
  });
});
