import { describe, expect, it } from 'vitest';
import { DRAG_METRICS_MS, createEditorStore } from '../../../../src/app/state/store';
import type { EditorStore } from '../../../../src/app/state/store';
import { handlePositions, sourceFrameAt } from '../../../../src/app/state/selectors';
import { createMainThreadEngine } from '../../../../src/app/worker/engine';
import { defaultDocument, withMove } from '../../../../src/core/doc/document';
import type { SourceRef } from '../../../../src/core/doc/types';
import { fakeClipText, fakeCore, manualScheduler, memoryStorage } from './fakes';

const SAMPLE: SourceRef = { kind: 'sample', id: 'fake-walk' };

function setup(frames = 100) {
  const core = fakeCore();
  const scheduler = manualScheduler();
  const prefsStorage = memoryStorage();
  const store = createEditorStore({
    engine: createMainThreadEngine(core),
    scheduler,
    prefsStorage,
    sample: () => ({ text: fakeClipText(frames), id: 'fake-walk', name: 'Sample walk' }),
    now: () => 0,
  });
  /** Run scheduled recomputes until nothing is pending. */
  const settle = async (): Promise<void> => {
    for (let i = 0; i < 10; i++) {
      if (scheduler.flush() === 0 && !store.getState().session.busy) break;
      await store.getState().idle();
    }
  };
  return { core, scheduler, store, settle, prefsStorage };
}

async function loaded(frames = 100) {
  const ctx = setup(frames);
  expect(await ctx.store.getState().loadSample()).toBe(true);
  return ctx;
}

/** One undo and one redo, each settled. */
async function undoThenRedo(store: EditorStore, settle: () => Promise<void>) {
  store.getState().undo();
  await settle();
  store.getState().redo();
  await settle();
}

/** Drag handle `index` through the given absolute positions and release. */
async function drag(
  store: EditorStore,
  settle: () => Promise<void>,
  index: number,
  points: [number, number][],
) {
  const s = store.getState();
  s.beginDrag(index);
  for (const [x, z] of points) store.getState().dragTo(x, z);
  await settle();
  store.getState().endDrag();
  await settle();
}

describe('editor store: loading', () => {
  it('loads the sample: clip facts, default document, result, empty history', async () => {
    const { store } = await loaded(100);
    const s = store.getState();
    expect(s.session.clip).toMatchObject({ name: 'Sample walk', frameCount: 100, source: SAMPLE });
    expect(s.session.clip!.fps).toBeCloseTo(30, 9);
    expect(s.session.clip!.duration).toBeCloseTo(100 / 30, 9);
    expect(s.doc).toEqual(defaultDocument(SAMPLE));
    expect(s.baseline).toBe(s.doc);
    expect(s.session.result!.report.framesOut).toBe(100);
    expect(s.history).toEqual({ past: [], future: [] });
    expect(s.session.status!.kind).toBe('info');
    expect(s.session.status!.text).toContain('100 frames');
    expect(s.session.loading).toBeNull();
  });

  it('a failed load keeps the clip, the document and the history exactly, and names the line', async () => {
    const { store, settle } = await loaded();
    await drag(store, settle, 1, [[40, 10]]);
    const before = store.getState();
    const ok = await before.loadClipText('garbage', 'broken.bvh', {
      kind: 'file',
      name: 'broken.bvh',
      sha256: 'c'.repeat(64),
    });
    expect(ok).toBe(false);
    const after = store.getState();
    expect(after.doc).toBe(before.doc);
    expect(after.history).toBe(before.history);
    expect(after.baseline).toBe(before.baseline);
    expect(after.session.clip).toBe(before.session.clip);
    expect(after.session.result).toBe(before.session.result);
    expect(after.session.status!.kind).toBe('error');
    expect(after.session.status!.text).toBe(
      'Could not open broken.bvh: line 3: 8 values, expected 9',
    );
    expect(after.session.loading).toBeNull();
  });

  it('a failed analysis also keeps everything', async () => {
    const { store, core } = await loaded();
    const before = store.getState();
    core.failEdits = true;
    expect(await before.loadClipText(fakeClipText(50), 'other.bvh', SAMPLE)).toBe(false);
    expect(store.getState().session.clip).toBe(before.session.clip);
    expect(store.getState().doc).toBe(before.doc);
    expect(store.getState().session.status!.text).toContain('the edit blew up');
  });

  it('a clip with one frame loads for viewing with editing disabled', async () => {
    const { store } = setup();
    expect(await store.getState().loadClipText(fakeClipText(1), 'pose.bvh', SAMPLE)).toBe(true);
    const s = store.getState();
    expect(s.session.analysis).toBeNull();
    expect(s.session.status!.text).toContain('editing disabled');
    s.beginDrag(0);
    expect(store.getState().session.drag).toBeNull();
  });

  it('analysis warnings appear in the load message', async () => {
    const { store } = setup();
    expect(await store.getState().loadClipText(fakeClipText(13), 'quadruped.bvh', SAMPLE)).toBe(
      true,
    );
    const status = store.getState().session.status!;
    expect(status.kind).toBe('warning');
    expect(status.text).toBe(
      'Opened quadruped.bvh: 13 frames at 30 fps; no feet found: editing moves the root only',
    );
  });

  it('a load with a shared document applies it and makes it the baseline', async () => {
    const { store } = setup();
    const shared = withMove(defaultDocument(SAMPLE), 2, 5, -5);
    expect(await store.getState().loadSample(shared)).toBe(true);
    const s = store.getState();
    expect(s.doc).toEqual(shared);
    expect(s.baseline).toEqual(shared);
    expect(s.session.result!.rootPath[1]).toBe(-5);
  });

  it('a file link waits for the file with the matching hash', async () => {
    const { store } = await loaded();
    const sha = 'd'.repeat(64);
    const fileSource: SourceRef = { kind: 'file', name: 'walk.bvh', sha256: sha };
    const shared = withMove(defaultDocument(fileSource), 1, 3, 4);
    store.getState().expectFile('walk.bvh', sha, shared);
    expect(store.getState().session.status!.text).toContain('This link edits walk.bvh');
    // A different file: default document, the link still waits.
    await store.getState().loadClipText(fakeClipText(80), 'other.bvh', {
      kind: 'file',
      name: 'other.bvh',
      sha256: 'e'.repeat(64),
    });
    expect(store.getState().doc.moves).toEqual([]);
    expect(store.getState().session.pendingFile).not.toBeNull();
    // The right content under another name.
    await store.getState().loadClipText(fakeClipText(80), 'renamed.bvh', {
      kind: 'file',
      name: 'renamed.bvh',
      sha256: sha,
    });
    expect(store.getState().doc.moves).toEqual(shared.moves);
    expect(store.getState().session.pendingFile).toBeNull();
    expect(store.getState().session.status!.text).toContain('applied the shared edit');
  });

  it('reports parse progress while loading', async () => {
    const { store } = setup();
    const seen: number[] = [];
    store.subscribe(
      (s) => s.session.loading,
      (loading) => {
        if (loading !== null) seen.push(loading.fraction);
      },
    );
    await store.getState().loadSample();
    expect(seen).toContain(0.5);
    expect(store.getState().session.loading).toBeNull();
  });
});

describe('editor store: overlapping loads', () => {
  it('the later load wins even when the earlier one finishes last', async () => {
    const core = fakeCore();
    const inner = createMainThreadEngine(core);
    const gates: (() => void)[] = [];
    const engine = {
      ...inner,
      // Each parse waits until the test opens its gate.
      parse: (text: string, onProgress?: (f: number) => void) =>
        new Promise<void>((resolve) => gates.push(resolve)).then(() =>
          inner.parse(text, onProgress),
        ),
    };
    const store = createEditorStore({ engine, scheduler: manualScheduler(), prefsStorage: null });
    const first = store.getState().loadClipText(fakeClipText(10), 'first.bvh', SAMPLE);
    const second = store.getState().loadClipText(fakeClipText(20), 'second.bvh', SAMPLE);
    gates[1]!();
    expect(await second).toBe(true);
    gates[0]!();
    expect(await first).toBe(false);
    expect(store.getState().session.clip!.name).toBe('second.bvh');
  });
});

describe('editor store: drag and history', () => {
  it('one drag is one undo step, however many moves it has', async () => {
    const { store, settle } = await loaded();
    const handles0 = handlePositions(store.getState())!;
    await drag(store, settle, 1, [
      [34, 1],
      [35, 2],
      [36, 3],
      [40, 8],
    ]);
    const s = store.getState();
    expect(s.history.past).toHaveLength(1);
    expect(s.session.dragCount).toBe(1);
    const handles = handlePositions(s)!;
    expect([handles[2], handles[3]]).toEqual([40, 8]);
    expect(s.doc.moves).toEqual([{ index: 1, dx: 40 - handles0[2]!, dz: 8 }]);
    s.undo();
    expect(store.getState().doc).toEqual(defaultDocument(SAMPLE));
    expect(store.getState().history.future).toHaveLength(1);
    store.getState().redo();
    expect(store.getState().doc.moves).toEqual(s.doc.moves);
  });

  it('positions are absolute: the last pointer position wins, not the sum of deltas', async () => {
    const { store, settle } = await loaded();
    const base = handlePositions(store.getState())!;
    await drag(store, settle, 2, [
      [base[4]! + 10, 10],
      [base[4]! + 20, 20],
      [base[4]! + 5, -3],
    ]);
    expect(store.getState().doc.moves).toEqual([{ index: 2, dx: 5, dz: -3 }]);
  });

  it('recomputes once per frame while dragging (coalesced), and shows the latest position', async () => {
    const { store, core, scheduler } = await loaded();
    const editsBefore = core.calls.applyEdit;
    store.getState().beginDrag(3);
    for (let i = 1; i <= 20; i++) store.getState().dragTo(99, i);
    expect(scheduler.pending).toBe(1);
    scheduler.flush();
    await store.getState().idle();
    expect(core.calls.applyEdit - editsBefore).toBe(1);
    expect(core.lastEditDoc!.moves).toEqual([{ index: 3, dx: 0, dz: 20 }]);
    expect(store.getState().session.result!.rootPath[1]).toBe(20);
    store.getState().endDrag();
  });

  it('latest wins: one edit in flight, the newest document goes the moment it returns', async () => {
    const core = fakeCore();
    const inner = createMainThreadEngine(core);
    const sent: number[] = [];
    const releases: (() => void)[] = [];
    let hold = false;
    let clock = 0;
    const scheduler = manualScheduler();
    const store = createEditorStore({
      engine: {
        ...inner,
        edit: async (clipId, doc) => {
          sent.push(doc.moves[0]?.dz ?? 0);
          if (hold) await new Promise<void>((resolve) => releases.push(resolve));
          return inner.edit(clipId, doc);
        },
      },
      scheduler,
      prefsStorage: null,
      sample: () => ({ text: fakeClipText(100), id: 'fake-walk', name: 'Sample walk' }),
      now: () => ++clock,
    });
    await store.getState().loadSample();
    sent.length = 0;
    hold = true;
    const x = handlePositions(store.getState())![2]!;
    store.getState().beginDrag(1);
    store.getState().dragTo(x, 1);
    scheduler.flush();
    await Promise.resolve();
    expect(sent).toEqual([1]);
    for (const z of [2, 3, 4]) store.getState().dragTo(x, z);
    const lastMoveAt = clock;
    // Nothing more is sent or even scheduled while one edit is in flight.
    expect(scheduler.pending).toBe(0);
    expect(sent).toEqual([1]);
    releases.shift()!();
    for (let i = 0; i < 5 && sent.length < 2; i++) await Promise.resolve();
    // The superseded documents (z = 2, 3) are never computed; z = 4 goes at once.
    expect(sent).toEqual([1, 4]);
    expect(scheduler.pending).toBe(0);
    expect(store.getState().session.busy).toBe(true);
    releases.shift()!();
    await store.getState().idle();
    const s = store.getState().session;
    expect(s.result!.rootPath[1]).toBe(4);
    expect(s.timing.docAt).toBeGreaterThan(lastMoveAt);
    expect(s.busy).toBe(false);
    store.getState().endDrag();
  });

  it('Escape (cancelDrag) restores the mark and leaves no history', async () => {
    const { store, settle } = await loaded();
    await drag(store, settle, 1, [[50, 5]]);
    const marked = store.getState().doc;
    store.getState().beginDrag(2);
    store.getState().dragTo(10, 10);
    await settle();
    expect(store.getState().doc).not.toEqual(marked);
    store.getState().cancelDrag();
    await settle();
    const s = store.getState();
    expect(s.doc).toBe(marked);
    expect(s.history.past).toHaveLength(1);
    expect(s.session.drag).toBeNull();
    expect(s.session.result!.rootPath[1]).toBe(5);
  });

  it('a drag that ends where it started makes no undo step', async () => {
    const { store, settle } = await loaded();
    const base = handlePositions(store.getState())!;
    await drag(store, settle, 1, [
      [base[2]! + 3, 1],
      [base[2]!, 0],
    ]);
    expect(store.getState().history.past).toHaveLength(0);
    expect(store.getState().session.dragCount).toBe(0);
  });

  it('a new edit clears redo', async () => {
    const { store, settle } = await loaded();
    await drag(store, settle, 1, [[40, 4]]);
    await drag(store, settle, 2, [[60, 6]]);
    store.getState().undo();
    expect(store.getState().history.future).toHaveLength(1);
    await drag(store, settle, 3, [[90, 9]]);
    expect(store.getState().history.future).toHaveLength(0);
    store.getState().redo();
    expect(store.getState().doc.moves.map((m) => m.index)).toEqual([1, 3]);
  });

  it('undo and redo are ignored during a drag', async () => {
    const { store, settle } = await loaded();
    await drag(store, settle, 1, [[40, 4]]);
    store.getState().beginDrag(2);
    store.getState().dragTo(70, 7);
    const during = store.getState().doc;
    store.getState().undo();
    expect(store.getState().doc).toBe(during);
    store.getState().endDrag();
    expect(store.getState().history.past).toHaveLength(2);
  });

  it('parameter changes are undo steps and re-analyse; controls change drops moves', async () => {
    const { store, settle, core } = await loaded();
    await drag(store, settle, 1, [[40, 4]]);
    const analyses = core.calls.analyze;
    store.getState().setParams({ tension: 0.5 });
    await settle();
    expect(core.calls.analyze).toBe(analyses + 1);
    expect(store.getState().session.analysis!.params.tension).toBe(0.5);
    expect(store.getState().doc.moves).toHaveLength(1);
    store.getState().setParams({ controls: 6 });
    await settle();
    expect(store.getState().doc.moves).toEqual([]);
    expect(handlePositions(store.getState())!.length).toBe(12);
    expect(store.getState().history.past).toHaveLength(3);
    store.getState().undo();
    await settle();
    expect(store.getState().doc.params.controls).toBe(4);
    expect(store.getState().doc.moves).toHaveLength(1);
    expect(store.getState().session.analysis!.params.controls).toBe(4);
    store.getState().undo();
    await settle();
    expect(store.getState().doc.params.tension).toBe(0);
    expect(store.getState().session.analysis!.params.tension).toBe(0);
  });

  it('fit handles: N becomes the fitted count in one undo step, with a message', async () => {
    const { store, settle } = await loaded();
    store.getState().setParams({ controls: 9 });
    await settle();
    const past = store.getState().history.past.length;
    await store.getState().fitHandles();
    await settle();
    const s = store.getState();
    // The fake clip walks a straight line: its 4-point spline already fits.
    expect(s.doc.params.controls).toBe(4);
    expect(s.history.past).toHaveLength(past + 1);
    expect(s.session.status?.kind).toBe('info');
    expect(s.session.status?.text).toMatch(
      /^4 handles: the walk stays within \d+ cm of the spline/,
    );
    store.getState().undo();
    await settle();
    expect(store.getState().doc.params.controls).toBe(9);
    // Already fitted: no new undo step.
    store.getState().redo();
    await settle();
    const again = store.getState().history.past.length;
    await store.getState().fitHandles();
    expect(store.getState().history.past).toHaveLength(again);
  });

  it('out-of-bounds parameters are refused with a message and no undo step', async () => {
    const { store } = await loaded();
    const doc = store.getState().doc;
    store.getState().setParams({ controls: 3 });
    expect(store.getState().doc).toBe(doc);
    expect(store.getState().session.status!.text).toBe(
      'Parameter not applied: params.controls: 3 is out of range [4, 64]',
    );
    store.getState().setParams({ tension: Number.NaN });
    expect(store.getState().doc).toBe(doc);
    expect(store.getState().history.past).toHaveLength(0);
  });

  it('undo back to a seen document reuses the memoised result (no applyEdit)', async () => {
    const { store, settle, core } = await loaded();
    await drag(store, settle, 1, [[40, 4]]);
    const edits = core.calls.applyEdit;
    await undoThenRedo(store, settle);
    expect(core.calls.applyEdit).toBe(edits);
    expect(store.getState().session.result!.rootPath[1]).toBe(4);
  });

  it('keeps the drag end in the result cache but not the positions passed through', async () => {
    const { store, settle, core } = await loaded();
    store.getState().beginDrag(1);
    store.getState().dragTo(40, 4);
    await settle();
    expect(store.getState().session.result!.rootPath[1]).toBe(4);
    store.getState().dragTo(40, 6);
    await settle();
    store.getState().endDrag();
    await settle();
    const edits = core.calls.applyEdit;
    await undoThenRedo(store, settle);
    expect(core.calls.applyEdit).toBe(edits);
    // A new drag to the position the first one passed through computes it again: a preview
    // while dragging, then the same document with its metrics at the drag's end.
    await drag(store, settle, 1, [[40, 4]]);
    expect(core.calls.applyEdit).toBe(edits + 2);
    expect(store.getState().session.result!.rootPath[1]).toBe(4);
    expect(store.getState().session.result!.report.metrics.output).not.toBeNull();
  });

  it('drag frames are previews between metric refreshes; the drag end gets the metrics', async () => {
    const core = fakeCore();
    const asked: boolean[] = []; // per applyEdit: were the output metrics asked for?
    const applyEdit = core.applyEdit;
    core.applyEdit = (analysis, doc, options) => {
      asked.push(options?.outputMetrics !== false);
      return applyEdit(analysis, doc, options);
    };
    let clock = 1000;
    const scheduler = manualScheduler();
    const store = createEditorStore({
      engine: createMainThreadEngine(core),
      scheduler,
      prefsStorage: null,
      sample: () => ({ text: fakeClipText(100), id: 'fake-walk', name: 'Sample walk' }),
      now: () => clock,
    });
    const step = async (): Promise<void> => {
      scheduler.flush();
      await store.getState().idle();
    };
    await store.getState().loadSample();
    expect(asked).toEqual([true]);
    store.getState().beginDrag(1);
    for (const z of [5, 10, 15]) {
      clock += 50;
      store.getState().dragTo(40, z);
      await step();
    }
    // Within DRAG_METRICS_MS of the drag's start: previews, the panel keeps its metrics.
    expect(asked).toEqual([true, false, false, false]);
    expect(store.getState().session.result!.report.metrics.output).toBeNull();
    clock += DRAG_METRICS_MS;
    store.getState().dragTo(40, 20);
    await step();
    expect(asked.at(-1)).toBe(true);
    expect(store.getState().session.result!.report.metrics.output).not.toBeNull();
    clock += 10;
    store.getState().dragTo(40, 25);
    await step();
    expect(asked.at(-1)).toBe(false);
    store.getState().endDrag();
    await step();
    // The last drag frame was a preview: the drag's end recomputes it with the metrics, and
    // that one is kept for undo/redo (the preview never is).
    expect(asked).toEqual([true, false, false, false, true, false, true]);
    const end = store.getState().session.result!;
    expect(end.rootPath[1]).toBe(25);
    expect(end.report.metrics.output).not.toBeNull();
    store.getState().undo();
    await step();
    store.getState().redo();
    await step();
    expect(asked).toHaveLength(7); // undo reused the load's result, redo the drag's end
    expect(store.getState().session.result).toBe(end);
  });

  it('releaseResult recycles only what the store no longer keeps', async () => {
    const core = fakeCore();
    const engine = createMainThreadEngine(core);
    const recycled: unknown[] = [];
    const scheduler = manualScheduler();
    const store = createEditorStore({
      engine: { ...engine, recycle: (_clipId, result) => recycled.push(result) },
      scheduler,
      prefsStorage: null,
      sample: () => ({ text: fakeClipText(100), id: 'fake-walk', name: 'Sample walk' }),
      now: () => 0,
    });
    const settle = async (): Promise<void> => {
      scheduler.flush();
      await store.getState().idle();
    };
    await store.getState().loadSample();
    const loadedResult = store.getState().session.result!;
    store.getState().beginDrag(1);
    store.getState().dragTo(40, 4);
    await settle();
    const midDrag = store.getState().session.result!;
    // Still shown: kept.
    store.getState().releaseResult(midDrag);
    expect(recycled).toEqual([]);
    store.getState().dragTo(40, 8);
    await settle();
    store.getState().endDrag();
    await settle();
    // The load's result is in the undo cache: kept; the mid-drag one is nobody's now.
    store.getState().releaseResult(loadedResult);
    store.getState().releaseResult(midDrag);
    expect(recycled).toEqual([midDrag]);
  });

  it('method changes are undo steps; compare computes a second result', async () => {
    const { store, settle } = await loaded();
    store.getState().setMethod('paper');
    await settle();
    expect(store.getState().session.result!.report.method).toBe('paper');
    store.getState().setCompare('naive');
    await settle();
    expect(store.getState().session.compareResult!.report.method).toBe('naive');
    expect(store.getState().history.past).toHaveLength(1);
    store.getState().undo();
    await settle();
    expect(store.getState().session.result!.report.method).toBe('footpath');
    store.getState().setCompare(null);
    expect(store.getState().session.compareResult).toBeNull();
  });

  it('while dragging with slow edits, the compare method waits for the drag to end', async () => {
    const core = fakeCore();
    const methods: string[] = [];
    const applyEdit = core.applyEdit;
    core.applyEdit = (analysis, doc) => {
      methods.push(doc.method);
      return applyEdit(analysis, doc);
    };
    let t = 0;
    const scheduler = manualScheduler();
    const store = createEditorStore({
      engine: createMainThreadEngine(core, () => (t += 20)), // every edit "takes" 20 ms
      scheduler,
      prefsStorage: null,
      sample: () => ({ text: fakeClipText(100), id: 'fake-walk', name: 'Sample walk' }),
    });
    await store.getState().loadSample();
    store.getState().setCompare('naive');
    scheduler.flush();
    await store.getState().idle();
    const ghostBefore = store.getState().session.compareResult;
    expect(ghostBefore!.report.method).toBe('naive');
    methods.length = 0;
    store.getState().beginDrag(1);
    for (const z of [5, 10, 15]) {
      store.getState().dragTo(40, z);
      scheduler.flush();
      await store.getState().idle();
    }
    expect(methods).toEqual(['footpath', 'footpath', 'footpath']);
    expect(store.getState().session.compareResult).toBe(ghostBefore);
    store.getState().endDrag();
    scheduler.flush();
    await store.getState().idle();
    expect(methods).toEqual(['footpath', 'footpath', 'footpath', 'naive']);
    expect(store.getState().session.compareResult!.rootPath[1]).toBe(15);
  });

  it('newDocument drops the edit and revert returns to the baseline, both undoable', async () => {
    const { store, settle } = setup();
    const shared = withMove(defaultDocument(SAMPLE), 2, 5, -5);
    await store.getState().loadSample(shared);
    await drag(store, settle, 1, [[40, 4]]);
    store.getState().newDocument();
    await settle();
    expect(store.getState().doc.moves).toEqual([]);
    store.getState().revert();
    await settle();
    expect(store.getState().doc).toEqual(shared);
    store.getState().undo();
    expect(store.getState().doc.moves).toEqual([]);
  });

  it('applySharedDocument applies to the current clip as an undo step and new baseline', async () => {
    const { store, settle } = await loaded();
    const shared = withMove(defaultDocument({ kind: 'url', url: 'https://x.org/a.bvh' }), 1, 2, 3);
    const applied = store.getState().applySharedDocument(shared);
    await settle();
    expect(await applied).toBe(true);
    const s = store.getState();
    expect(s.doc.moves).toEqual(shared.moves);
    expect(s.doc.source).toEqual(SAMPLE);
    expect(s.baseline).toBe(s.doc);
    expect(s.history.past).toHaveLength(1);
    expect(s.session.result!.rootPath[1]).toBe(3);
  });

  it('an edit that throws shows the error and keeps the last good result', async () => {
    const { store, settle, core } = await loaded();
    const good = store.getState().session.result;
    core.failEdits = true;
    await drag(store, settle, 1, [[40, 4]]);
    expect(store.getState().session.result).toBe(good);
    expect(store.getState().session.status!.text).toBe('Edit failed: the edit blew up');
    core.failEdits = false;
    await drag(store, settle, 1, [[41, 4]]);
    expect(store.getState().session.status).toBeNull();
  });

  it('never mutates the documents it replaces', async () => {
    const { store, settle } = await loaded();
    const first = store.getState().doc;
    const frozen = JSON.stringify(first);
    await drag(store, settle, 1, [[40, 4]]);
    store.getState().setParams({ tension: 0.3 });
    expect(JSON.stringify(first)).toBe(frozen);
    expect(store.getState().history.past[0]).toBe(first);
  });
});

describe('editor store: playback and preferences', () => {
  it('step, tick, loop and end-of-clip stop', async () => {
    const { store } = await loaded(10);
    const s = store.getState();
    s.step(-1);
    expect(store.getState().session.playhead).toBe(9); // loop wraps
    s.setLoop(false);
    store.getState().step(5);
    expect(store.getState().session.playhead).toBe(9);
    store.getState().setPlayhead(2);
    store.getState().togglePlay();
    store.getState().tick(0.1); // 3 frames at 30 fps
    expect(store.getState().session.playhead).toBe(5);
    store.getState().setSpeed(2);
    store.getState().tick(0.05); // 3 frames at double speed
    expect(store.getState().session.playhead).toBe(8);
    store.getState().tick(1);
    expect(store.getState().session.playhead).toBe(9);
    expect(store.getState().session.playing).toBe(false);
    store.getState().togglePlay();
    expect(store.getState().session.playhead).toBe(0);
  });

  it('the playhead keeps its source frame when an edit deletes frames', async () => {
    const { store, settle } = await loaded(100);
    store.getState().setPlayhead(80);
    expect(sourceFrameAt(store.getState())).toBe(80);
    // dx = 30 on handle 0 deletes 3 frames in the fake (second half shifted by 3).
    const base = handlePositions(store.getState())!;
    await drag(store, settle, 0, [[base[0]! + 30, 0]]);
    expect(store.getState().session.result!.report.framesOut).toBe(97);
    expect(store.getState().session.playhead).toBe(77);
    expect(sourceFrameAt(store.getState())).toBe(80);
  });

  it('preferences persist to storage and come back validated', async () => {
    const { store, prefsStorage } = await loaded();
    store.getState().setSpeed(9);
    expect(store.getState().prefs.speed).toBe(4);
    store.getState().setPrefs({ followCamera: true });
    store.getState().setCompareView('split');
    const again = createEditorStore({
      engine: createMainThreadEngine(fakeCore()),
      prefsStorage,
      scheduler: manualScheduler(),
    });
    expect(again.getState().prefs).toMatchObject({
      speed: 4,
      followCamera: true,
      compareView: 'split',
    });
    prefsStorage.setItem(
      'footpath.prefs.v1',
      '{"speed":"fast","loop":3,"compare":"magic","__proto__":{"x":1}}',
    );
    const third = createEditorStore({
      engine: createMainThreadEngine(fakeCore()),
      prefsStorage,
      scheduler: manualScheduler(),
    });
    expect(third.getState().prefs.speed).toBe(1);
    expect(third.getState().prefs.loop).toBe(true);
    expect(third.getState().prefs.compare).toBeNull();
  });

  it('snapshot is plain JSON data', async () => {
    const { store, settle } = await loaded();
    await drag(store, settle, 1, [[40, 4]]);
    const snap = store.getState().snapshot();
    expect(JSON.parse(JSON.stringify(snap))).toEqual(snap);
    expect(snap.undoDepth).toBe(1);
    expect(snap.handles[1]).toEqual([40, 4]);
    expect(snap.result!.framesOut).toBe(100);
    expect(snap.clip!.frameCount).toBe(100);
  });
});
