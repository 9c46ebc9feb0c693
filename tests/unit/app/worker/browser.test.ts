import { describe, expect, it } from 'vitest';
import { createBrowserEngine } from '../../../../src/app/worker/browser';
import type { WorkerLike } from '../../../../src/app/worker/browser';
import { createWorkerHandler } from '../../../../src/app/worker/handler';
import type { WorkerRequest, WorkerResponse } from '../../../../src/app/worker/protocol';
import { createEditorStore } from '../../../../src/app/state/store';
import { defaultDocument, withMove } from '../../../../src/core/doc/document';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import { fakeClipText, fakeCore } from '../state/fakes';

/** A Worker stand-in: messages are structured-cloned and delivered on a later task. */
function fakeWorker(core = fakeCore(), sampleFrames = 40) {
  const received: WorkerRequest['type'][] = [];
  let terminated = false;
  const worker: WorkerLike & { crash(): void } = {
    onmessage: null,
    onerror: null,
    postMessage(message, transfer) {
      received.push(message.type);
      const copy = structuredClone(message, { transfer: transfer ?? [] });
      setTimeout(() => {
        if (!terminated) handle(copy);
      }, 0);
    },
    terminate() {
      terminated = true;
    },
    crash() {
      terminated = true;
      worker.onerror?.(new Event('error'));
    },
  };
  const handle = createWorkerHandler(
    (message: WorkerResponse) => {
      const copy = structuredClone(message);
      setTimeout(() => worker.onmessage?.({ data: copy }), 0);
    },
    core,
    () => performance.now(),
    () => ({ text: fakeClipText(sampleFrames), id: 'w', name: 'worker sample' }),
  );
  return { worker, received, core };
}

const SOURCE = { kind: 'sample', id: 'w' } as const;

describe('browser engine', () => {
  it('keeps short clips on the main thread', async () => {
    const { worker, received } = fakeWorker();
    const main = fakeCore();
    const engine = createBrowserEngine({
      createWorker: () => worker,
      fns: main,
      longClipFrames: 500,
    });
    const parsed = await engine.parse(fakeClipText(100));
    expect(engine.routeOf(parsed.clipId)).toBe('main');
    await engine.edit(parsed.clipId, defaultDocument(SOURCE));
    expect(received).toEqual([]);
    expect(main.calls.applyEdit).toBe(1);
  });

  it('moves long clips to the worker and edits there, same numbers as the main thread', async () => {
    const fake = fakeWorker();
    const engine = createBrowserEngine({
      createWorker: () => fake.worker,
      fns: fakeCore(),
      longClipFrames: 500,
    });
    const parsed = await engine.parse(fakeClipText(800));
    expect(engine.routeOf(parsed.clipId)).toBe('worker');
    expect(fake.received).toEqual(['adopt']);
    const doc = withMove(defaultDocument(SOURCE), 1, 3, 4);
    const analysis = await engine.analyze(parsed.clipId, DEFAULT_ANALYSIS_PARAMS);
    expect(analysis.value.path.controlFrames).toHaveLength(4);
    const remote = await engine.edit(parsed.clipId, doc);
    expect(fake.core.calls.applyEdit).toBe(1);
    const local = fakeCore().applyEdit(fakeCore().analyze(parsed.motion, doc.params), doc);
    expect(Array.from(remote.value.motion.data)).toEqual(Array.from(local.motion.data));
  });

  it('recycles a dropped result: moved back to the worker, or kept for the main thread', async () => {
    const fake = fakeWorker();
    const firstValues: number[] = []; // per worker edit: the output buffer's first value when taken
    const workerEdit = fake.core.applyEdit;
    fake.core.applyEdit = (analysis, doc, options) =>
      workerEdit(analysis, doc, {
        ...options,
        outputData: (length) => {
          const data = options!.outputData!(length);
          firstValues.push(data[0]!);
          return data;
        },
      });
    const engine = createBrowserEngine({
      createWorker: () => fake.worker,
      fns: fakeCore(),
      longClipFrames: 500,
    });
    const long = await engine.parse(fakeClipText(800));
    const a = await engine.edit(long.clipId, withMove(defaultDocument(SOURCE), 1, 3, 4));
    a.value.motion.data.fill(7.5); // what the page leaves in it
    engine.recycle!(long.clipId, a.value);
    expect(fake.received.at(-1)).toBe('recycle');
    expect(a.value.motion.data.length).toBe(0); // moved, not copied
    await engine.edit(long.clipId, withMove(defaultDocument(SOURCE), 1, 5, 4));
    expect(firstValues).toEqual([0, 7.5]); // a fresh buffer, then the recycled one

    const short = await engine.parse(fakeClipText(100));
    expect(engine.routeOf(short.clipId)).toBe('main');
    const b = await engine.edit(short.clipId, withMove(defaultDocument(SOURCE), 1, 3, 4));
    engine.recycle!(short.clipId, b.value);
    const c = await engine.edit(short.clipId, withMove(defaultDocument(SOURCE), 1, 6, 4));
    expect(c.value.motion.data.buffer).toBe(b.value.motion.data.buffer);
  });

  it('parses big texts in the worker with progress', async () => {
    const fake = fakeWorker();
    const engine = createBrowserEngine({
      createWorker: () => fake.worker,
      fns: fakeCore(),
      bigTextChars: 4,
    });
    const progress: number[] = [];
    const parsed = await engine.parse(fakeClipText(50), (f) => progress.push(f));
    expect(fake.received).toEqual(['parse']);
    expect(progress.length).toBeGreaterThan(0);
    expect(parsed.motion.frameCount).toBe(50);
    expect(engine.routeOf(parsed.clipId)).toBe('worker');
  });

  it('a parse error in the worker arrives with its line and reason', async () => {
    const fake = fakeWorker();
    const engine = createBrowserEngine({
      createWorker: () => fake.worker,
      fns: fakeCore(),
      bigTextChars: 4,
    });
    await expect(engine.parse('HIERARCHY broken')).rejects.toMatchObject({
      line: 3,
      reason: '8 values, expected 9',
    });
  });

  it('moves a clip to the worker after a slow main-thread edit', async () => {
    const fake = fakeWorker();
    let t = 0;
    let step = 1;
    const engine = createBrowserEngine({
      createWorker: () => fake.worker,
      fns: fakeCore(),
      now: () => (t += step), // every call to now() advances `step` ms
      slowEditMs: 5,
    });
    const parsed = await engine.parse(fakeClipText(100));
    await engine.edit(parsed.clipId, defaultDocument(SOURCE));
    expect(engine.routeOf(parsed.clipId)).toBe('main');
    step = 10;
    await engine.edit(parsed.clipId, withMove(defaultDocument(SOURCE), 1, 1, 1));
    expect(engine.routeOf(parsed.clipId)).toBe('worker');
    expect(fake.received).toEqual(['adopt']);
    await engine.edit(parsed.clipId, withMove(defaultDocument(SOURCE), 1, 2, 2));
    expect(fake.core.calls.applyEdit).toBe(1);
  });

  it('falls back to the main thread when the worker dies or cannot start', async () => {
    const fake = fakeWorker();
    const engine = createBrowserEngine({
      createWorker: () => fake.worker,
      fns: fakeCore(),
      longClipFrames: 10,
    });
    const parsed = await engine.parse(fakeClipText(50));
    expect(engine.routeOf(parsed.clipId)).toBe('worker');
    fake.worker.crash();
    const result = await engine.edit(parsed.clipId, defaultDocument(SOURCE));
    expect(result.value.report.framesOut).toBe(50);
    expect(engine.routeOf(parsed.clipId)).toBe('main');

    const none = createBrowserEngine({
      createWorker: () => {
        throw new Error('blocked by CSP');
      },
      fns: fakeCore(),
      longClipFrames: 10,
    });
    const p = await none.parse(fakeClipText(50));
    expect(none.routeOf(p.clipId)).toBe('main');
  });

  it('drives the store end to end through the worker', async () => {
    const fake = fakeWorker();
    const engine = createBrowserEngine({
      createWorker: () => fake.worker,
      fns: fakeCore(),
      longClipFrames: 10,
    });
    const store = createEditorStore({
      engine,
      scheduler: (cb) => setTimeout(cb, 0),
      prefsStorage: null,
      sample: () => ({ text: fakeClipText(60), id: 'w', name: 'walk' }),
    });
    expect(await store.getState().loadSample()).toBe(true);
    store.getState().beginDrag(2);
    store.getState().dragTo(50, 7);
    store.getState().endDrag();
    await store.getState().idle();
    expect(store.getState().session.result!.rootPath[1]).toBe(7);
    expect(fake.core.calls.applyEdit).toBe(2);
  });

  it('makes the sample in the worker, and the store uses it by default', async () => {
    const fake = fakeWorker(fakeCore(), 30);
    const engine = createBrowserEngine({ createWorker: () => fake.worker, fns: fakeCore() });
    const store = createEditorStore({
      engine,
      scheduler: (cb) => setTimeout(cb, 0),
      prefsStorage: null,
    });
    const loading: string[] = [];
    store.subscribe(
      (s) => s.session.loading,
      (l) => {
        if (l !== null) loading.push(l.name);
      },
    );
    expect(await store.getState().loadSample()).toBe(true);
    expect(fake.received[0]).toBe('sample');
    expect(loading[0]).toBe('sample');
    expect(store.getState().session.clip).toMatchObject({ name: 'worker sample', frameCount: 30 });
  });
});
