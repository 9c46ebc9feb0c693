import { describe, expect, it } from 'vitest';
import {
  AUTOSAVE_CLIP_KEY,
  AUTOSAVE_DOC_KEY,
  CORRUPT_PREFIX,
  attachAutosave,
  readAutosave,
  restoreAutosave,
} from '../../../../src/app/persist/autosave';
import { createMemoryKeyValue } from '../../../../src/app/persist/kv';
import { fakeClipText } from '../state/fakes';
import { dragHandle, storeWithFakes } from './helpers';

const FILE_SOURCE = { kind: 'file', name: 'walk.bvh', sha256: 'f'.repeat(64) } as const;

describe('autosave', () => {
  it('saves the document and the clip, and a reload restores both exactly', async () => {
    const kv = createMemoryKeyValue();
    const first = storeWithFakes();
    await first.store.getState().loadClipText(fakeClipText(120), 'walk.bvh', FILE_SOURCE);
    const autosave = attachAutosave(first.store, kv, { debounceMs: 10_000 });
    await dragHandle(first.store, 2, 70, 12);
    await autosave.flush();
    expect(kv.map.has(AUTOSAVE_DOC_KEY)).toBe(true);
    expect(kv.map.has(AUTOSAVE_CLIP_KEY)).toBe(true);
    autosave.detach();

    const second = storeWithFakes();
    expect(await restoreAutosave(second.store, kv)).toBe('restored');
    const a = first.store.getState();
    const b = second.store.getState();
    expect(b.doc).toEqual(a.doc);
    expect(b.session.clip!.name).toBe('walk.bvh');
    expect(b.session.clip!.source).toEqual(FILE_SOURCE);
    expect(b.session.clip!.frameCount).toBe(120);
    expect(Array.from(b.session.result!.motion.data)).toEqual(
      Array.from(a.session.result!.motion.data),
    );
    expect(b.session.status!.text).toContain('Restored');
  });

  it('debounces: many changes, one write, and nothing mid-drag', async () => {
    const writes: string[] = [];
    const kv = createMemoryKeyValue();
    const set = kv.set;
    kv.set = (key, value) => {
      writes.push(key);
      return set(key, value);
    };
    const timers: (() => void)[] = [];
    const { store } = storeWithFakes();
    await store.getState().loadSample();
    attachAutosave(store, kv, {
      setTimer: (cb) => timers.push(cb),
      clearTimer: () => {
        timers.length = 0;
      },
    });
    store.getState().beginDrag(1);
    for (let i = 0; i < 5; i++) store.getState().dragTo(30 + i, i);
    expect(timers.length).toBeLessThanOrEqual(1);
    // A timer firing mid-drag writes nothing.
    timers.splice(0).forEach((cb) => cb());
    await Promise.resolve();
    expect(writes).toEqual([]);
    store.getState().endDrag();
    timers.splice(0).forEach((cb) => cb());
    await new Promise((r) => setTimeout(r, 0));
    expect(writes.sort()).toEqual([AUTOSAVE_CLIP_KEY, AUTOSAVE_DOC_KEY]);
  });

  it('a corrupt document is set aside (kept), the store is untouched and a notice says why', async () => {
    const kv = createMemoryKeyValue([
      [
        AUTOSAVE_DOC_KEY,
        '{"v":1,"source":{"kind":"sample","id":"x"},"method":"paper","params":{},"moves":[]}',
      ],
      [
        AUTOSAVE_CLIP_KEY,
        { name: 'walk.bvh', source: JSON.stringify(FILE_SOURCE), text: fakeClipText(10) },
      ],
    ]);
    const { store } = storeWithFakes();
    expect(await restoreAutosave(store, kv, () => 1234)).toBe('corrupt');
    expect(store.getState().session.clip).toBeNull();
    expect(kv.map.has(AUTOSAVE_DOC_KEY)).toBe(false);
    expect(kv.map.get(`${CORRUPT_PREFIX}1234.doc`)).toContain('"method":"paper"');
    expect(kv.map.get(`${CORRUPT_PREFIX}1234.clip`)).toMatchObject({ name: 'walk.bvh' });
    const status = store.getState().session.status!;
    expect(status.kind).toBe('warning');
    expect(status.text).toContain('params.controls: missing');
    expect(status.text).toContain(`${CORRUPT_PREFIX}1234`);
  });

  it('sets aside non-JSON, prototype-polluting, and wrongly shaped records', async () => {
    const bad: [unknown, unknown, string][] = [
      ['{not json', undefined, 'not JSON'],
      ['{"v":1,"__proto__":{"x":1}}', undefined, 'forbidden key'],
      [42, undefined, 'not text'],
      [
        JSON.stringify({
          v: 1,
          source: FILE_SOURCE,
          method: 'naive',
          params: {
            controls: 4,
            tension: 0,
            contactHeight: 0.1,
            contactSpeed: 1,
            lambda: null,
            turnLimitDeg: 60,
            slopeWindow: 5,
          },
          moves: [],
        }),
        { name: 'a', source: '{"kind":"url","url":"javascript:x"}', text: '' },
        'only http',
      ],
    ];
    for (const [doc, clip, reason] of bad) {
      const kv = createMemoryKeyValue();
      if (doc !== undefined) kv.map.set(AUTOSAVE_DOC_KEY, doc);
      if (clip !== undefined) kv.map.set(AUTOSAVE_CLIP_KEY, clip);
      const outcome = await readAutosave(kv);
      expect(outcome.kind).toBe('corrupt');
      expect(outcome.kind === 'corrupt' && outcome.reason).toContain(reason);
    }
    expect(({} as Record<string, unknown>).x).toBeUndefined();
  });

  it('a saved clip that no longer parses is set aside too', async () => {
    const kv = createMemoryKeyValue();
    const first = storeWithFakes();
    await first.store.getState().loadSample();
    const autosave = attachAutosave(first.store, kv);
    await autosave.flush();
    autosave.detach();
    kv.map.set(AUTOSAVE_CLIP_KEY, {
      ...(kv.map.get(AUTOSAVE_CLIP_KEY) as object),
      text: 'HIERARCHY broken',
    });
    const second = storeWithFakes();
    expect(await restoreAutosave(second.store, kv, () => 7)).toBe('corrupt');
    expect(second.store.getState().session.clip).toBeNull();
    expect(second.store.getState().session.status!.text).toContain('line 3');
    expect(kv.map.has(`${CORRUPT_PREFIX}7.clip`)).toBe(true);
  });

  it('nothing saved means nothing restored', async () => {
    const { store } = storeWithFakes();
    expect(await restoreAutosave(store, createMemoryKeyValue())).toBe('none');
    expect(store.getState().session.status).toBeNull();
  });

  it('a failing storage shows a warning instead of throwing', async () => {
    const kv = createMemoryKeyValue();
    kv.set = () => Promise.reject(new Error('QuotaExceededError'));
    const { store } = storeWithFakes();
    await store.getState().loadSample();
    const autosave = attachAutosave(store, kv);
    await autosave.flush();
    expect(store.getState().session.status!.text).toBe('Autosave failed: QuotaExceededError');
  });

  it('writes at once when the page is hidden or closed', async () => {
    const kv = createMemoryKeyValue();
    const { store } = storeWithFakes();
    await store.getState().loadSample();
    const lifecycle = new EventTarget();
    const autosave = attachAutosave(store, kv, { debounceMs: 60_000, lifecycle });
    await dragHandle(store, 1, 33, 3);
    expect(kv.map.has(AUTOSAVE_DOC_KEY)).toBe(false);
    lifecycle.dispatchEvent(new Event('pagehide'));
    await new Promise((r) => setTimeout(r, 0));
    expect(JSON.parse(kv.map.get(AUTOSAVE_DOC_KEY) as string)).toEqual(store.getState().doc);
    autosave.detach();
  });
});
