import { describe, expect, it } from 'vitest';
import { createMainThreadEngine, paramsKey } from '../../../../src/app/worker/engine';
import { createWorkerHandler } from '../../../../src/app/worker/handler';
import type { WorkerResponse } from '../../../../src/app/worker/protocol';
import { defaultDocument } from '../../../../src/core/doc/document';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import { fakeClipText, fakeCore } from '../state/fakes';

describe('main-thread engine', () => {
  it('memoises analyses per parameter set and keeps the last three', async () => {
    const core = fakeCore();
    const engine = createMainThreadEngine(core);
    const { clipId } = await engine.parse(fakeClipText(30));
    const a = await engine.analyze(clipId, DEFAULT_ANALYSIS_PARAMS);
    const b = await engine.analyze(clipId, { ...DEFAULT_ANALYSIS_PARAMS });
    expect(b.value).toBe(a.value);
    expect(core.calls.analyze).toBe(1);
    for (const tension of [0.1, 0.2, 0.3]) {
      await engine.analyze(clipId, { ...DEFAULT_ANALYSIS_PARAMS, tension });
    }
    expect(core.calls.analyze).toBe(4);
    await engine.analyze(clipId, DEFAULT_ANALYSIS_PARAMS); // evicted: computed again
    expect(core.calls.analyze).toBe(5);
    // edit() reuses the analysis for doc.params.
    await engine.edit(clipId, defaultDocument({ kind: 'sample', id: 's' }));
    expect(core.calls.analyze).toBe(5);
  });

  it('paramsKey distinguishes every field, including auto vs fixed λ', () => {
    const keys = new Set([
      paramsKey(DEFAULT_ANALYSIS_PARAMS),
      paramsKey({ ...DEFAULT_ANALYSIS_PARAMS, lambda: 100 }),
      paramsKey({ ...DEFAULT_ANALYSIS_PARAMS, slopeWindow: 6 }),
      paramsKey({ ...DEFAULT_ANALYSIS_PARAMS, contactSpeed: 0.7 }),
    ]);
    expect(keys.size).toBe(4);
  });

  it('a released clip is gone; errors reject the promise', async () => {
    const engine = createMainThreadEngine(fakeCore());
    const { clipId } = await engine.parse(fakeClipText(30));
    engine.release(clipId);
    await expect(engine.analyze(clipId, DEFAULT_ANALYSIS_PARAMS)).rejects.toThrow('not loaded');
    await expect(engine.parse('junk')).rejects.toMatchObject({ line: 3 });
  });
});

describe('worker handler', () => {
  it('passes a preview request on: the result comes back without output metrics', () => {
    const out: WorkerResponse[] = [];
    const handle = createWorkerHandler(
      (m) => out.push(m),
      fakeCore(),
      () => 0,
    );
    const doc = defaultDocument({ kind: 'sample', id: 's' });
    handle({ id: 1, type: 'parse', clipId: 7, text: fakeClipText(12) });
    handle({ id: 2, type: 'edit', clipId: 7, doc, preview: true });
    handle({ id: 3, type: 'edit', clipId: 7, doc });
    const results = out.filter((m) => m.type === 'result');
    expect(results.map((m) => m.type === 'result' && m.value.report.metrics.output)).toEqual([
      null,
      {},
    ]);
  });

  it('answers every request with its id, errors as data', () => {
    const out: WorkerResponse[] = [];
    const handle = createWorkerHandler(
      (m) => out.push(m),
      fakeCore(),
      () => 0,
    );
    handle({ id: 1, type: 'parse', clipId: 7, text: fakeClipText(12) });
    handle({ id: 2, type: 'analyze', clipId: 7, params: DEFAULT_ANALYSIS_PARAMS });
    handle({ id: 3, type: 'edit', clipId: 7, doc: defaultDocument({ kind: 'sample', id: 's' }) });
    handle({ id: 4, type: 'parse', clipId: 8, text: 'junk' });
    handle({ id: 7, type: 'fit', clipId: 7, params: DEFAULT_ANALYSIS_PARAMS });
    handle({ id: 5, type: 'release', clipId: 7 });
    handle({ id: 6, type: 'edit', clipId: 7, doc: defaultDocument({ kind: 'sample', id: 's' }) });
    const finals = out.filter((m) => m.type !== 'progress');
    expect(finals.map((m) => [m.id, m.type])).toEqual([
      [1, 'parsed'],
      [2, 'analysis'],
      [3, 'result'],
      [4, 'error'],
      [7, 'fit'],
      [5, 'ok'],
      [6, 'error'],
    ]);
    const fit = finals[4]!;
    expect(fit.type === 'fit' && fit.value.controls).toBeGreaterThanOrEqual(4);
    const error = finals[3]!;
    expect(error.type === 'error' && error.error).toMatchObject({
      line: 3,
      reason: '8 values, expected 9',
    });
  });
});
