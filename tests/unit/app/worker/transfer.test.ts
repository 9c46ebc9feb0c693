import { describe, expect, it } from 'vitest';
import { defaultCoreFns, defaultSample } from '../../../../src/app/worker/core-fns';
import { createWorkerHandler } from '../../../../src/app/worker/handler';
import type { WorkerResponse } from '../../../../src/app/worker/protocol';
import { reachableBuffers, resultTransferables } from '../../../../src/app/worker/transfer';
import { defaultDocument, withMove } from '../../../../src/core/doc/document';
import type { EditResult } from '../../../../src/core/edit/types';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';

function fakeResult(data: Float64Array, rootPath: Float64Array, curve: Float64Array): EditResult {
  return {
    motion: {
      skeleton: { joints: [], endSites: [], order: [], channelCount: 1 },
      frameCount: data.length,
      frameTime: 1 / 30,
      data,
    },
    report: {} as EditResult['report'],
    rootPath,
    editedCurve: curve,
  };
}

describe('reachableBuffers', () => {
  it('finds typed arrays nested in objects and arrays of objects', () => {
    const a = new Float64Array(3);
    const b = new Int32Array(2);
    const c = new Uint8Array(4);
    const found = reachableBuffers({ x: { a }, list: [{ b }, { deeper: [c] }], n: [1, 2, 3] });
    expect(found.has(a.buffer)).toBe(true);
    expect(found.has(b.buffer)).toBe(true);
    expect(found.has(c.buffer)).toBe(true);
    expect(found.size).toBe(3);
  });
});

describe('resultTransferables', () => {
  it('moves whole fresh buffers only: never a held one, a subarray view or one twice', () => {
    const data = new Float64Array(6);
    const root = new Float64Array(4);
    const curve = new Float64Array(4);
    expect(resultTransferables(fakeResult(data, root, curve), new Set())).toEqual([
      data.buffer,
      root.buffer,
      curve.buffer,
    ]);
    // The curve is something the worker keeps.
    expect(resultTransferables(fakeResult(data, root, curve), new Set([curve.buffer]))).toEqual([
      data.buffer,
      root.buffer,
    ]);
    // A view into a bigger (scratch) buffer, and the same buffer twice.
    const scratch = new Float64Array(100);
    const view = scratch.subarray(10, 20);
    expect(resultTransferables(fakeResult(data, view, data), new Set())).toEqual([data.buffer]);
  });
});

describe('resultTransferables with the output pool', () => {
  it('moves a pooled buffer even behind a shorter view, but no other partial view', () => {
    const pooled = new ArrayBuffer(100 * 8);
    const data = new Float64Array(pooled, 0, 90);
    const root = new Float64Array(4);
    const other = new Float64Array(100).subarray(0, 10);
    const isPooled = (b: ArrayBufferLike) => b === pooled;
    expect(resultTransferables(fakeResult(data, root, other), new Set(), isPooled)).toEqual([
      pooled,
      root.buffer,
    ]);
    expect(resultTransferables(fakeResult(data, root, other), new Set())).toEqual([root.buffer]);
  });
});

/** A handler on the real core with the sample parsed as clip 1, and two edits of it. */
function sampleWorker() {
  const sent: { message: WorkerResponse; transfer: ArrayBuffer[] | undefined }[] = [];
  const handle = createWorkerHandler(
    (message, transfer) => sent.push({ message, transfer }),
    defaultCoreFns,
    () => performance.now(),
  );
  const { text, id } = defaultSample();
  const source = { kind: 'sample', id } as const;
  handle({ id: 1, type: 'parse', clipId: 1, text });
  const docA = withMove(defaultDocument(source), 1, 0.3, -0.2);
  const docB = withMove(defaultDocument(source), 2, -0.25, 0.4);
  return { sent, handle, text, docA, docB };
}

describe('worker handler transfers edit results', () => {
  it('detaches only fresh result buffers; the next edit still matches the in-thread core', () => {
    const { sent, handle, text, docA, docB } = sampleWorker();
    handle({ id: 2, type: 'analyze', clipId: 1, params: DEFAULT_ANALYSIS_PARAMS });
    handle({ id: 3, type: 'edit', clipId: 1, doc: docA });
    const parsed = sent[sent.findIndex((s) => s.message.type === 'parsed')]!;
    const analysis = sent.find((s) => s.message.type === 'analysis')!;
    // The motion and analysis stay in the worker: never transferred.
    expect(parsed.transfer ?? []).toEqual([]);
    expect(analysis.transfer ?? []).toEqual([]);
    const first = sent.find((s) => s.message.type === 'result')!;
    expect(first.transfer).toHaveLength(3);
    const delivered = structuredClone(first.message, { transfer: first.transfer });
    const value = first.message.type === 'result' ? first.message.value : null;
    // Moved, not copied: the worker's references are detached, the receiver has the data.
    expect(value!.motion.data.length).toBe(0);
    expect(value!.rootPath.length).toBe(0);
    expect(delivered.type === 'result' && delivered.value.motion.data.length).toBeGreaterThan(0);

    // The worker's motion and analysis must be intact: a second edit equals a fresh core run.
    handle({ id: 4, type: 'edit', clipId: 1, doc: docB });
    const second = sent.filter((s) => s.message.type === 'result')[1]!;
    const got = structuredClone(second.message, { transfer: second.transfer });
    const core = defaultCoreFns;
    const fresh = core.applyEdit(
      core.analyze(core.parse(text).motion, DEFAULT_ANALYSIS_PARAMS),
      docB,
    );
    expect(got.type).toBe('result');
    if (got.type !== 'result') return;
    expect(Array.from(got.value.motion.data)).toEqual(Array.from(fresh.motion.data));
    expect(Array.from(got.value.rootPath)).toEqual(Array.from(fresh.rootPath));
    expect(Array.from(got.value.editedCurve)).toEqual(Array.from(fresh.editedCurve));
  });
});

describe('worker handler recycles output buffers', () => {
  it('writes the next edit into a buffer the page gave back, every value overwritten', () => {
    const { sent, handle, text, docA, docB } = sampleWorker();
    handle({ id: 2, type: 'edit', clipId: 1, doc: docA });
    const first = sent.find((s) => s.message.type === 'result')!;
    const page = structuredClone(first.message, { transfer: first.transfer });
    if (page.type !== 'result') throw new Error('no result');
    // The page drops the result: its buffer goes back (moved again), full of stale values.
    const returned = page.value.motion.data.buffer as ArrayBuffer;
    new Float64Array(returned).fill(Number.NaN);
    const back = structuredClone({ buffers: [returned] }, { transfer: [returned] });
    expect(page.value.motion.data.length).toBe(0); // the page's view is detached
    handle({ id: 0, type: 'recycle', buffers: back.buffers });
    expect(sent.filter((s) => s.message.id === 0)).toEqual([]); // one-way: no answer
    handle({ id: 3, type: 'edit', clipId: 1, doc: docB });
    const second = sent.filter((s) => s.message.type === 'result')[1]!;
    if (second.message.type !== 'result') throw new Error('no result');
    expect(second.message.value.motion.data.buffer).toBe(back.buffers[0]);
    expect(second.transfer).toContain(back.buffers[0]);
    const core = defaultCoreFns;
    const fresh = core.applyEdit(
      core.analyze(core.parse(text).motion, DEFAULT_ANALYSIS_PARAMS),
      docB,
    );
    expect(Array.from(second.message.value.motion.data)).toEqual(Array.from(fresh.motion.data));
  });
});
