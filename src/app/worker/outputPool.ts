/**
 * Buffers for the edited motion's channel data, handed back by the page once it stops showing
 * a result and reused by the next edit (core applyEdit's `outputData`).
 *
 * Why: the first touch of fresh memory costs a page fault per 4 KiB. Chromium maps every large
 * ArrayBuffer anew, so on this VM writing cmu_01_01's 2.6 MB output into a fresh buffer took
 * 10–15 ms of a 17–27 ms edit in the browser, against 3.3 ms into a reused one (Node's
 * allocator reuses freed memory, so Node never showed it).
 *
 * A taken buffer may be longer than asked (HEADROOM), so the edits of one drag, whose frame
 * count moves with the cycles deleted or inserted, fit the same buffers.
 */

/** Fresh buffers get this much room over the asked length. */
const HEADROOM = 1.125;
/** A free buffer more than this many times the asked size is not used (a much longer clip's). */
const MAX_OVERSIZE = 2;
/**
 * Most bytes kept free: a 100k-frame clip's output is ~100 MB, so only two of those wait here
 * (the newest buffer is always kept).
 */
export const MAX_FREE_BYTES = 256 * 1024 * 1024;

export class OutputPool {
  private readonly free: ArrayBuffer[] = [];
  /** Buffers this pool handed out (a view over one is safe to transfer: nothing here keeps it). */
  private readonly issued = new WeakSet<ArrayBufferLike>();
  /** Buffers taken from the free list and fresh ones: for the tests and the benchmark. */
  reused = 0;
  fresh = 0;

  /**
   * capacity: free buffers kept (a drag's result and its compare, each one behind); maxBytes:
   * their total size.
   */
  constructor(
    private readonly capacity = 4,
    private readonly maxBytes = MAX_FREE_BYTES,
  ) {}

  /** A view of `length` doubles over a free buffer (contents unspecified) or a fresh one. */
  take(length: number): Float64Array {
    const bytes = length * Float64Array.BYTES_PER_ELEMENT;
    let best = -1;
    for (let i = 0; i < this.free.length; i++) {
      const size = this.free[i].byteLength;
      if (size < bytes || size > bytes * MAX_OVERSIZE) continue;
      if (best < 0 || size < this.free[best].byteLength) best = i;
    }
    let buffer: ArrayBuffer;
    if (best >= 0) {
      buffer = this.free.splice(best, 1)[0];
      this.reused++;
    } else {
      buffer = new ArrayBuffer(Math.ceil(length * HEADROOM) * Float64Array.BYTES_PER_ELEMENT);
      this.fresh++;
    }
    this.issued.add(buffer);
    return new Float64Array(buffer, 0, length);
  }

  /** True when `buffer` was handed out by take (and so may be transferred away). */
  issuedBuffer(buffer: ArrayBufferLike): boolean {
    return this.issued.has(buffer);
  }

  /**
   * Keep a buffer for a later take; the oldest go when there are more than `capacity` or more
   * than `maxBytes`. Detached or empty ones are ignored.
   */
  give(buffer: ArrayBuffer): void {
    if (buffer.byteLength === 0 || buffer.byteLength % Float64Array.BYTES_PER_ELEMENT !== 0) return;
    if (this.free.includes(buffer)) return;
    this.free.push(buffer);
    let bytes = 0;
    for (const b of this.free) bytes += b.byteLength;
    while (this.free.length > 1 && (this.free.length > this.capacity || bytes > this.maxBytes)) {
      bytes -= this.free.shift()!.byteLength;
    }
  }

  /** Free buffers held. */
  get size(): number {
    return this.free.length;
  }
}
