/// <reference lib="webworker" />
/** Entry of the compute worker (bundled by Vite: `new Worker(new URL(...), { type: 'module' })`). */

import { defaultCoreFns } from './core-fns';
import { createWorkerHandler } from './handler';
import { INSTANT_ENGINE_WORKER, replayingCore } from './replayCore';
import type { WorkerRequest, WorkerResponse } from './protocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;
// The browser benchmark's instant-engine floor replays one result (test/dev builds only).
const instant = import.meta.env.MODE !== 'production' && scope.name === INSTANT_ENGINE_WORKER;
const handle = createWorkerHandler(
  (message: WorkerResponse, transfer?: ArrayBuffer[]) =>
    scope.postMessage(message, transfer === undefined ? [] : transfer),
  instant ? replayingCore(defaultCoreFns) : defaultCoreFns,
  () => performance.now(),
);
scope.onmessage = (event: MessageEvent<WorkerRequest>) => handle(event.data);
// The browser benchmark reads how many edits reused a recycled output buffer (test/dev only).
if (import.meta.env.MODE !== 'production') {
  (scope as unknown as { __footpathPool?: unknown }).__footpathPool = handle.pool;
}
