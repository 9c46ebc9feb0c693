import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { createEditorStore } from '../../../../src/app/state/store';
import { handlePositions } from '../../../../src/app/state/selectors';
import { openLaunchRequest, readLaunchRequest, shareUrl } from '../../../../src/app/persist/share';
import { SAMPLE_ID } from '../../../../src/core/sample/walk';
import { writeBvh } from '../../../../src/core/bvh/write';
import { sha256Hex } from '../../../../src/core/doc/sha256';
import { inPlaceWalk } from '../../core/edit/fixtures';

const utf8 = (text: string) => new TextEncoder().encode(text);

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');

/** The real core on the main thread; recomputes run on the next macrotask. */
function realStore() {
  return createEditorStore({ scheduler: (cb) => setTimeout(cb, 0), prefsStorage: null });
}

describe('editor store with the real core', () => {
  it('loads the sample, drags a handle (one undo step), and a link reproduces the motion exactly', async () => {
    const store = realStore();
    expect(await store.getState().loadSample()).toBe(true);
    const s0 = store.getState();
    expect(s0.session.status!.kind).not.toBe('error');
    expect(s0.session.clip!.source).toEqual({ kind: 'sample', id: SAMPLE_ID });
    const framesIn = s0.session.clip!.frameCount;
    expect(s0.session.result!.report.framesOut).toBeGreaterThan(0);

    const handles = handlePositions(s0)!;
    const k = 2;
    store.getState().beginDrag(k);
    for (let i = 1; i <= 5; i++)
      store.getState().dragTo(handles[k * 2]! - 20 * i, handles[k * 2 + 1]! - 10 * i);
    store.getState().endDrag();
    await store.getState().idle();
    const s1 = store.getState();
    expect(s1.history.past).toHaveLength(1);
    expect(s1.doc.moves).toEqual([{ index: k, dx: -100, dz: -50 }]);
    expect(s1.session.status === null || s1.session.status.kind !== 'error').toBe(true);
    const edited = s1.session.result!;
    expect(edited.report.framesIn).toBe(framesIn);
    expect(edited.report.controls[k]!.after).toEqual([
      handles[k * 2]! - 100,
      handles[k * 2 + 1]! - 50,
    ]);

    const link = shareUrl(s1.doc, 'http://127.0.0.1:4173/');
    const other = realStore();
    expect(await openLaunchRequest(other, readLaunchRequest(link), { sampleId: SAMPLE_ID })).toBe(
      true,
    );
    const again = other.getState().session.result!;
    expect(again.report.framesOut).toBe(edited.report.framesOut);
    expect(Array.from(again.motion.data)).toEqual(Array.from(edited.motion.data));
    console.info(
      `sample edit link: ${link.length - 'http://127.0.0.1:4173/'.length} characters after the page URL`,
    );

    store.getState().undo();
    await store.getState().idle();
    expect(store.getState().session.result!.report.framesOut).toBe(
      s0.session.result!.report.framesOut,
    );
  });

  it('an in-place clip: a handle drag says there is no path to edit and changes nothing', async () => {
    const store = realStore();
    const source = { kind: 'file', name: 'treadmill.bvh', sha256: 'a'.repeat(64) } as const;
    expect(await store.getState().loadClipText(writeBvh(inPlaceWalk()), source.name, source)).toBe(
      true,
    );
    const s0 = store.getState();
    expect(s0.session.analysis!.inPlace).toBe(true);
    expect(s0.session.status!.text).toMatch(/no travel.*"walk it on a still floor"/);
    const handles = handlePositions(s0)!;
    store.getState().beginDrag(1);
    store.getState().dragTo(handles[2]! + 50, handles[3]!);
    store.getState().endDrag();
    await store.getState().idle();
    const s1 = store.getState();
    expect(s1.session.drag).toBeNull();
    expect(s1.doc).toBe(s0.doc);
    expect(s1.history.past).toHaveLength(0);
    expect(s1.session.result).toBe(s0.session.result);
    expect(s1.session.status!.kind).toBe('warning');
    expect(s1.session.status!.text).toMatch(/moves in place.*no path to edit/);

    // A saved or shared edit with moves opens the clip without them, and says so.
    const linked = { ...s0.doc, moves: [{ index: 1, dx: 30, dz: 0 }] };
    const text = writeBvh(inPlaceWalk());
    expect(await store.getState().loadClipText(text, source.name, source, linked)).toBe(true);
    expect(store.getState().doc.moves).toEqual([]);
    expect(store.getState().session.status!.text).toMatch(/handle moves were dropped/);

    // Walked on a still floor it is a new clip with a path (not a loop: walked once).
    expect(await store.getState().walkInPlace()).toBe(true);
    const s2 = store.getState();
    expect(s2.session.clip!.name).toBe('treadmill walked.bvh');
    expect(s2.session.clip!.source.kind).toBe('file');
    expect(s2.session.clip!.frameCount).toBe(s0.session.clip!.frameCount);
    expect(s2.session.analysis!.inPlace).toBe(false);
    const walked = handlePositions(s2)!;
    expect(Math.hypot(walked[6]! - walked[0]!, walked[7]! - walked[1]!)).toBeGreaterThan(500);
    // Walking a clip that travels is refused and keeps it.
    expect(await store.getState().walkInPlace()).toBe(false);
    expect(store.getState().session.clip).toBe(s2.session.clip);
  });

  it('a walked clip’s link names the in-place file: opening that file walks it and applies the edit', async () => {
    const text = writeBvh(inPlaceWalk());
    const source = { kind: 'file', name: 'treadmill.bvh', sha256: sha256Hex(utf8(text)) } as const;
    const store = realStore();
    expect(await store.getState().loadClipText(text, source.name, source)).toBe(true);
    expect(await store.getState().walkInPlace()).toBe(true);
    const walked = store.getState().session.clip!;
    expect(walked.name).toBe('treadmill walked.bvh');
    expect(walked.source).toEqual({ ...source, walked: 1 });
    const handles = handlePositions(store.getState())!;
    store.getState().beginDrag(2);
    store.getState().dragTo(handles[4]! + 40, handles[5]! - 30);
    store.getState().endDrag();
    await store.getState().idle();
    const edited = store.getState();
    expect(edited.doc.moves).toHaveLength(1);
    expect(edited.doc.source).toEqual({ ...source, walked: 1 });

    const link = shareUrl(edited.doc, 'http://127.0.0.1:4173/');
    const other = realStore();
    expect(await openLaunchRequest(other, readLaunchRequest(link), { sampleId: SAMPLE_ID })).toBe(
      true,
    );
    expect(other.getState().session.status!.text).toBe(
      'This link edits treadmill.bvh walked ×1 on a still floor; open treadmill.bvh to see the edit.',
    );
    // The reader opens the in-place file they have (its own name, its content's hash).
    expect(await other.getState().loadClipText(text, 'treadmill.bvh', source)).toBe(true);
    const opened = other.getState();
    expect(opened.session.clip!.name).toBe('treadmill walked.bvh');
    expect(opened.session.clip!.source).toEqual({ ...source, walked: 1 });
    expect(opened.session.pendingFile).toBeNull();
    expect(opened.doc.moves).toEqual(edited.doc.moves);
    expect(opened.session.status!.text).toMatch(/applied the shared edit, of the clip walked ×1/);
    expect(Array.from(opened.session.result!.motion.data)).toEqual(
      Array.from(edited.session.result!.motion.data),
    );

    // An edit of it walked twice: this clip is no seamless cycle, so it cannot be; the
    // in-place clip stays open, as it is, and the status says why.
    const third = realStore();
    const twice = { ...edited.doc, source: { ...source, walked: 2 } };
    expect(await third.getState().loadClipText(text, 'treadmill.bvh', source, twice)).toBe(false);
    const kept = third.getState();
    expect(kept.session.clip!.name).toBe('treadmill.bvh');
    expect(kept.session.clip!.source).toEqual(source);
    expect(kept.session.status!.kind).toBe('error');
    expect(kept.session.status!.text).toMatch(/^Could not walk treadmill\.bvh: /);
  });

  it.skipIf(!existsSync(MOCAP))(
    'measures a drag recompute on cmu_01_01 on the main thread',
    async () => {
      const file = path.join(MOCAP, 'cmu_01_01.bvh');
      if (!existsSync(file)) return;
      const store = realStore();
      const text = readFileSync(file, 'utf8');
      expect(
        await store.getState().loadClipText(text, 'cmu_01_01.bvh', {
          kind: 'url',
          url: 'https://example.org/cmu_01_01.bvh',
        }),
      ).toBe(true);
      const s = store.getState();
      const handles = handlePositions(s)!;
      const times: number[] = [];
      store.getState().beginDrag(1);
      for (let i = 1; i <= 6; i++) {
        store.getState().dragTo(handles[2]! + i * 2, handles[3]! + i);
        await store.getState().idle();
        times.push(store.getState().session.timing.editMs);
      }
      store.getState().endDrag();
      times.sort((a, b) => a - b);
      console.info(
        `cmu_01_01 (${s.session.clip!.frameCount} frames): parse ${s.session.timing.parseMs.toFixed(0)} ms, analyse ${s.session.timing.analyzeMs.toFixed(0)} ms, applyEdit median ${times[3]!.toFixed(1)} ms, max ${times[5]!.toFixed(1)} ms`,
      );
      expect(store.getState().history.past).toHaveLength(1);
      expect(times.every((t) => Number.isFinite(t) && t >= 0)).toBe(true);
    },
  );
});
