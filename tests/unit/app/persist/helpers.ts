import { createEditorStore } from '../../../../src/app/state/store';
import { createMainThreadEngine } from '../../../../src/app/worker/engine';
import { fakeClipText, fakeCore } from '../state/fakes';

export const SAMPLE_ID = 'fake-walk';

/** A store over the fake core whose scheduler runs recomputes on the next microtask. */
export function storeWithFakes(frames = 100) {
  const core = fakeCore();
  const store = createEditorStore({
    engine: createMainThreadEngine(core),
    scheduler: (cb) => queueMicrotask(cb),
    prefsStorage: null,
    sample: () => ({ text: fakeClipText(frames), id: SAMPLE_ID, name: 'Sample walk' }),
    now: () => 0,
  });
  return { store, core };
}

/** Drag handle `index` to an absolute position and release, waiting for the recompute. */
export async function dragHandle(
  store: ReturnType<typeof storeWithFakes>['store'],
  index: number,
  x: number,
  z: number,
): Promise<void> {
  store.getState().beginDrag(index);
  store.getState().dragTo(x, z);
  store.getState().endDrag();
  await store.getState().idle();
}
