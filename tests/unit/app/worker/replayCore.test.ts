import { describe, expect, it } from 'vitest';
import { replayingCore } from '../../../../src/app/worker/replayCore';
import { defaultDocument, withMove } from '../../../../src/core/doc/document';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import { fakeClipText, fakeCore } from '../state/fakes';

describe('replayingCore (the browser benchmark instant engine)', () => {
  it('computes the first moved edit, then answers every edit with a copy of it', () => {
    const core = fakeCore();
    const replay = replayingCore(core);
    const analysis = replay.analyze(replay.parse(fakeClipText(30)).motion, DEFAULT_ANALYSIS_PARAMS);
    const source = { kind: 'sample', id: 's' } as const;
    const unmoved = replay.applyEdit(analysis, defaultDocument(source));
    const first = replay.applyEdit(analysis, withMove(defaultDocument(source), 1, 3, 4));
    const buffer = new Float64Array(first.motion.data.length + 8);
    const again = replay.applyEdit(analysis, withMove(defaultDocument(source), 1, 9, 9), {
      outputData: (n) => buffer.subarray(0, n),
    });
    expect(core.calls.applyEdit).toBe(2); // the unmoved one and the first moved one
    expect(Array.from(again.motion.data)).toEqual(Array.from(first.motion.data));
    expect(again.motion.data.buffer).toBe(buffer.buffer);
    expect(Array.from(unmoved.motion.data)).not.toEqual(Array.from(first.motion.data));
  });
});
