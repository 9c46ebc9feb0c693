import { describe, expect, it } from 'vitest';
import {
  angleDiff,
  applyRigid,
  composeRigid,
  invertRigid,
  placeDelta,
  referenceTransform,
} from '../../../../src/core/edit/placement';

describe('path-relative placement (design §2.1)', () => {
  it('delta form returns the input exactly when the reference did not move', () => {
    const out = new Float64Array(2);
    for (const [px, pz, cx, cz, h] of [
      [1.1, 2.3, 0.7, 2.0, 0.3],
      [-55.25, 1e3, -50, 990.5, -2.9],
    ]) {
      placeDelta(out, 0, px, pz, cx, cz, h, cx, cz, h);
      expect(out[0]).toBe(px);
      expect(out[1]).toBe(pz);
    }
  });

  it('carries the offset from the reference, turned by the change of heading', () => {
    // reference (0, 0) heading 0 → reference (10, 5) heading +90° (towards +X)
    const out = new Float64Array(2);
    placeDelta(out, 0, 1, 2, 0, 0, 0, 10, 5, Math.PI / 2);
    // offset (1, 2) in a frame facing +Z becomes, facing +X: lateral x → −z, along z → +x
    expect(out[0]).toBeCloseTo(10 + 2, 12);
    expect(out[1]).toBeCloseTo(5 - 1, 12);
  });

  it('referenceTransform maps the old reference onto the new one', () => {
    const t = new Float64Array(3);
    referenceTransform(t, 0, 3, -1, 0.4, -7, 2, 2.1);
    const p = new Float64Array(2);
    applyRigid(p, 0, t, 0, 3, -1);
    expect(p[0]).toBeCloseTo(-7, 12);
    expect(p[1]).toBeCloseTo(2, 12);
    expect(t[0]).toBeCloseTo(1.7, 12);
    // agrees with placeDelta for any point
    const q = new Float64Array(2);
    applyRigid(p, 0, t, 0, 4.5, 0.5);
    placeDelta(q, 0, 4.5, 0.5, 3, -1, 0.4, -7, 2, 2.1);
    expect(p[0]).toBeCloseTo(q[0], 12);
    expect(p[1]).toBeCloseTo(q[1], 12);
  });

  it('compose and invert are consistent', () => {
    const a = Float64Array.of(0.7, 3, -2);
    const b = Float64Array.of(-1.9, 0.5, 8);
    const ab = new Float64Array(3);
    composeRigid(ab, 0, a, 0, b, 0);
    const p1 = new Float64Array(2),
      p2 = new Float64Array(2);
    applyRigid(p1, 0, b, 0, 1.5, -4);
    applyRigid(p1, 0, a, 0, p1[0], p1[1]);
    applyRigid(p2, 0, ab, 0, 1.5, -4);
    expect(p2[0]).toBeCloseTo(p1[0], 12);
    expect(p2[1]).toBeCloseTo(p1[1], 12);
    const inv = new Float64Array(3);
    invertRigid(inv, 0, a, 0);
    const id = composeRigid(new Float64Array(3), 0, inv, 0, a, 0);
    expect(id[0]).toBeCloseTo(0, 12);
    expect(id[1]).toBeCloseTo(0, 12);
    expect(id[2]).toBeCloseTo(0, 12);
  });

  it('angle differences wrap to (−π, π]', () => {
    expect(angleDiff(3.1, -3.1)).toBeCloseTo(6.2 - 2 * Math.PI, 12);
    expect(angleDiff(0.5, 0.25)).toBeCloseTo(0.25, 12);
    expect(angleDiff(-Math.PI, Math.PI)).toBeCloseTo(0, 15);
  });
});
