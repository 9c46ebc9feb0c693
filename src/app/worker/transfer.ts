/**
 * Which buffers of an edit result may be transferred (moved, not copied) to the main thread.
 * applyEdit allocates the output channel data, the root path and the edited curve afresh on
 * every call (core/edit/pipeline.ts) and keeps none of them; transferring them saves copying
 * ~2.5 MB per drag frame on cmu_01_01. A buffer the worker still holds (the clip's motion, an
 * analysis, module scratch behind a view) must never be transferred: it would be detached
 * under the worker's feet. So a buffer is moved only when it is exactly one view's whole
 * buffer and is not reachable from anything the worker keeps.
 */
import type { AnyEditResult } from '../../core/edit/types';

/** Every ArrayBuffer reachable from a value (typed arrays, nested objects and arrays). */
export function reachableBuffers(
  value: unknown,
  out = new Set<ArrayBufferLike>(),
): Set<ArrayBufferLike> {
  const seen = new Set<object>();
  const stack: unknown[] = [value];
  while (stack.length > 0) {
    const v = stack.pop();
    if (typeof v !== 'object' || v === null || seen.has(v)) continue;
    seen.add(v);
    if (ArrayBuffer.isView(v)) {
      out.add(v.buffer);
      continue;
    }
    if (v instanceof ArrayBuffer) {
      out.add(v);
      continue;
    }
    if (Array.isArray(v)) {
      // Plain number arrays (frameMap…) hold no buffers: skip their elements cheaply.
      if (v.length > 0 && typeof v[0] !== 'object') continue;
      for (const item of v) stack.push(item);
      continue;
    }
    for (const key of Object.keys(v)) stack.push((v as Record<string, unknown>)[key]);
  }
  return out;
}

/**
 * The buffers of `result` that are safe to transfer: whole-buffer views (no scratch behind a
 * subarray) or buffers the output pool handed out (`pooled`: nothing else lives in them), not
 * in `held` (what the worker keeps), each once.
 */
export function resultTransferables(
  result: AnyEditResult,
  held: ReadonlySet<ArrayBufferLike>,
  pooled: (buffer: ArrayBufferLike) => boolean = () => false,
): ArrayBuffer[] {
  const out: ArrayBuffer[] = [];
  for (const view of [result.motion.data, result.rootPath, result.editedCurve]) {
    const buffer = view.buffer;
    if (!(buffer instanceof ArrayBuffer)) continue; // SharedArrayBuffer: never moved
    const whole = view.byteOffset === 0 && view.byteLength === buffer.byteLength;
    if (!whole && !pooled(buffer)) continue;
    if (buffer.byteLength === 0 || held.has(buffer) || out.includes(buffer)) continue;
    out.push(buffer);
  }
  return out;
}
