/**
 * The worker side: holds clips and answers requests. Written as a plain function of a `post`
 * callback so node tests drive it without a real Worker.
 */

import { defaultSample } from './core-fns';
import type { CoreFns, SampleClip } from './core-fns';
import { ClipHolder } from './engine';
import type { OutputPool } from './outputPool';
import { toWireError } from './protocol';
import type { WorkerRequest, WorkerResponse } from './protocol';
import { resultTransferables } from './transfer';

/**
 * Least time between two progress messages, ms: about one display frame, so the bar moves
 * at every step the user could see, and the channel stays quiet on huge files.
 */
const PROGRESS_INTERVAL_MS = 16;

/** Handles one request; `pool` is the output-buffer pool (its counters feed the benchmark). */
export type WorkerHandler = ((request: WorkerRequest) => void) & { readonly pool: OutputPool };

/**
 * `post(message, transfer)`: transfer lists only the fresh buffers of an edit result (see
 * transfer.ts); everything else is structured-cloned.
 */
export function createWorkerHandler(
  post: (message: WorkerResponse, transfer?: ArrayBuffer[]) => void,
  fns: CoreFns,
  now: () => number,
  sample: () => SampleClip = defaultSample,
): WorkerHandler {
  const holder = new ClipHolder(fns, now);
  const handle = (request: WorkerRequest): void => {
    try {
      switch (request.type) {
        case 'parse': {
          let last = -Infinity;
          const parsed = holder.parse(
            request.text,
            (fraction) => {
              const t = now();
              if (t - last < PROGRESS_INTERVAL_MS && fraction < 1) return;
              last = t;
              post({ id: request.id, type: 'progress', fraction });
            },
            request.clipId,
          );
          post({
            id: request.id,
            type: 'parsed',
            motion: parsed.motion,
            warnings: parsed.warnings,
            ms: parsed.ms,
          });
          return;
        }
        case 'adopt':
          holder.adopt(request.clipId, request.motion);
          post({ id: request.id, type: 'ok' });
          return;
        case 'analyze': {
          const { value, ms } = holder.analyze(request.clipId, request.params);
          post({ id: request.id, type: 'analysis', value, ms });
          return;
        }
        case 'edit': {
          const { value, ms } = holder.edit(request.clipId, request.doc, request.preview === true);
          const transfer = resultTransferables(value, holder.heldBuffers(request.clipId), (b) =>
            holder.pool.issuedBuffer(b),
          );
          post({ id: request.id, type: 'result', value, ms }, transfer);
          return;
        }
        case 'fit': {
          const { value, ms } = holder.fit(request.clipId, request.params);
          post({ id: request.id, type: 'fit', value, ms });
          return;
        }
        case 'sample': {
          const clip = sample();
          post({
            id: request.id,
            type: 'sample',
            text: clip.text,
            sampleId: clip.id,
            name: clip.name,
          });
          return;
        }
        case 'release':
          holder.release(request.clipId);
          post({ id: request.id, type: 'ok' });
          return;
        case 'recycle':
          // One-way: buffers of results the page has dropped, for the next edits' output.
          for (const buffer of request.buffers) holder.pool.give(buffer);
          return;
      }
    } catch (error) {
      post({ id: request.id, type: 'error', error: toWireError(error) });
    }
  };
  return Object.assign(handle, { pool: holder.pool });
}
