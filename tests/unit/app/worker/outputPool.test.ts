import { describe, expect, it } from 'vitest';
import { OutputPool } from '../../../../src/app/worker/outputPool';

describe('OutputPool', () => {
  it('hands out a view of the asked length over a fresh buffer with room to grow', () => {
    const pool = new OutputPool();
    const a = pool.take(800);
    expect(a.length).toBe(800);
    expect(a.byteOffset).toBe(0);
    expect(a.buffer.byteLength).toBe(900 * 8); // 12.5 % headroom
    expect(pool.issuedBuffer(a.buffer)).toBe(true);
    expect(pool.issuedBuffer(new ArrayBuffer(8))).toBe(false);
    expect([pool.fresh, pool.reused]).toEqual([1, 0]);
  });

  it('reuses the smallest given buffer that fits, never one too small or far too big', () => {
    const pool = new OutputPool();
    const big = new ArrayBuffer(1000 * 8);
    const mid = new ArrayBuffer(600 * 8);
    const small = new ArrayBuffer(100 * 8);
    for (const b of [big, mid, small]) pool.give(b);
    const a = pool.take(550);
    expect(a.buffer).toBe(mid);
    expect(a.length).toBe(550);
    // 1000 doubles for 450 is more than twice the need: a fresh buffer instead.
    const b = pool.take(450);
    expect(b.buffer).not.toBe(big);
    expect(b.buffer).not.toBe(small);
    expect(pool.take(900).buffer).toBe(big);
    expect([pool.fresh, pool.reused]).toEqual([1, 2]);
    expect(pool.size).toBe(1); // small is left
  });

  it('keeps at most its capacity (the oldest goes) and ignores detached or odd buffers', () => {
    const pool = new OutputPool(2);
    const first = new ArrayBuffer(80);
    const second = new ArrayBuffer(80);
    const third = new ArrayBuffer(80);
    pool.give(first);
    pool.give(first); // once only
    pool.give(second);
    pool.give(third);
    expect(pool.size).toBe(2);
    const taken = [pool.take(10).buffer, pool.take(10).buffer];
    expect(taken).toContain(second);
    expect(taken).toContain(third);
    const detached = new ArrayBuffer(80);
    structuredClone(detached, { transfer: [detached] });
    pool.give(detached);
    pool.give(new ArrayBuffer(12));
    expect(pool.size).toBe(0);
  });

  it('keeps at most maxBytes free, always the newest buffer', () => {
    const pool = new OutputPool(4, 1000);
    const a = new ArrayBuffer(400);
    const b = new ArrayBuffer(400);
    const c = new ArrayBuffer(400);
    pool.give(a);
    pool.give(b);
    expect(pool.size).toBe(2);
    pool.give(c); // 1200 bytes: the oldest goes
    expect(pool.size).toBe(2);
    expect(pool.take(50).buffer).not.toBe(a);
    const huge = new ArrayBuffer(8000);
    pool.give(huge); // over the limit alone: kept, the rest dropped
    expect(pool.size).toBe(1);
    expect(pool.take(1000).buffer).toBe(huge);
  });
});
