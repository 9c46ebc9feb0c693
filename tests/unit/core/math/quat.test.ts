import { describe, expect, it } from 'vitest';
import { Quaternion, Vector3, Matrix3, Matrix4 } from 'three';
import {
  angleBetween,
  conjugate,
  copy,
  dot,
  fromAxisAngle,
  fromYaw,
  identity,
  invert,
  multiply,
  normalize,
  rotateVec3,
  slerp,
  toMat3,
  transformPoint,
  yawOf,
} from '../../../../src/core/math/quat';

function randomUnit(seed: number): Float64Array {
  const s = Math.sin(seed * 12.9898) * 43758.5453;
  const v = [Math.sin(s), Math.cos(s * 1.3), Math.sin(s * 0.7 + 1), Math.cos(s * 2.1 + 2)];
  const q = new Float64Array(v);
  return normalize(q, 0, q, 0);
}

const tq = (q: ArrayLike<number>, o = 0) => new Quaternion(q[o], q[o + 1], q[o + 2], q[o + 3]);

describe('quat', () => {
  it('multiply matches three.js at offsets and allows aliasing', () => {
    for (let n = 1; n < 20; n++) {
      const a = randomUnit(n),
        b = randomUnit(n + 100);
      const buf = new Float64Array(12);
      buf.set(a, 0);
      buf.set(b, 4);
      multiply(buf, 8, buf, 0, buf, 4);
      const ref = tq(a).multiply(tq(b));
      expect(buf[8]).toBeCloseTo(ref.x, 14);
      expect(buf[9]).toBeCloseTo(ref.y, 14);
      expect(buf[10]).toBeCloseTo(ref.z, 14);
      expect(buf[11]).toBeCloseTo(ref.w, 14);
      multiply(buf, 0, buf, 0, buf, 4); // out aliases a
      for (let c = 0; c < 4; c++) expect(buf[c]).toBeCloseTo(buf[8 + c], 15);
    }
  });

  it('transformPoint is p + q·v like three.js applyQuaternion then add, and may alias p or v', () => {
    for (let n = 1; n < 20; n++) {
      const q = randomUnit(n);
      const p = [0.5 * n, -1, 3];
      const ref = new Vector3(1.5, -2, 0.25).applyQuaternion(tq(q)).add(new Vector3(...p));
      const buf = new Float64Array([9, 1.5, -2, 0.25, ...p]); // v at 1, p at 4
      transformPoint(buf, 1, q, 0, buf, 4, buf, 1); // out aliases v
      expect(buf[1]).toBeCloseTo(ref.x, 13);
      expect(buf[2]).toBeCloseTo(ref.y, 13);
      expect(buf[3]).toBeCloseTo(ref.z, 13);
      expect(buf[0]).toBe(9);
      const buf2 = new Float64Array([...p, 1.5, -2, 0.25]); // p at 0, v at 3
      transformPoint(buf2, 0, q, 0, buf2, 0, buf2, 3); // out aliases p
      expect(buf2[0]).toBeCloseTo(ref.x, 13);
      expect(buf2[1]).toBeCloseTo(ref.y, 13);
      expect(buf2[2]).toBeCloseTo(ref.z, 13);
    }
  });

  it('rotateVec3 matches three.js applyQuaternion', () => {
    for (let n = 1; n < 20; n++) {
      const q = randomUnit(n);
      const v = new Float64Array([0, 1.5, -2, 0.25]);
      rotateVec3(v, 1, q, 0, v, 1);
      const ref = new Vector3(1.5, -2, 0.25).applyQuaternion(tq(q));
      expect(v[1]).toBeCloseTo(ref.x, 13);
      expect(v[2]).toBeCloseTo(ref.y, 13);
      expect(v[3]).toBeCloseTo(ref.z, 13);
      expect(v[0]).toBe(0);
    }
  });

  it('conjugate and invert undo a rotation', () => {
    const q = randomUnit(5);
    const c = conjugate(new Float64Array(4), 0, q, 0);
    const p = multiply(new Float64Array(4), 0, q, 0, c, 0);
    expect(angleBetween(p, 0, [0, 0, 0, 1], 0)).toBeLessThan(1e-14);
    const scaled = new Float64Array([q[0] * 3, q[1] * 3, q[2] * 3, q[3] * 3]);
    const inv = invert(new Float64Array(4), 0, scaled, 0);
    multiply(p, 0, scaled, 0, inv, 0);
    expect(p[3]).toBeCloseTo(1, 14);
    expect(Math.hypot(p[0], p[1], p[2])).toBeLessThan(1e-14);
  });

  it('normalize never returns NaN', () => {
    const z = normalize(new Float64Array(4), 0, [0, 0, 0, 0], 0);
    expect(Array.from(z)).toEqual([0, 0, 0, 1]);
    const n = normalize(new Float64Array(4), 0, [0, 3, 0, 4], 0);
    expect(n[1]).toBeCloseTo(0.6, 15);
    expect(n[3]).toBeCloseTo(0.8, 15);
  });

  it('slerp: endpoints, constant angular speed, shortest path', () => {
    const a = fromAxisAngle(new Float64Array(4), 0, 0, 1, 0, 0.2);
    const b = fromAxisAngle(new Float64Array(4), 0, 0, 1, 0, 1.4);
    const out = new Float64Array(4);
    expect(angleBetween(slerp(out, 0, a, 0, b, 0, 0), 0, a, 0)).toBeLessThan(1e-14);
    expect(angleBetween(slerp(out, 0, a, 0, b, 0, 1), 0, b, 0)).toBeLessThan(1e-14);
    for (const t of [0.1, 0.25, 0.5, 0.9]) {
      slerp(out, 0, a, 0, b, 0, t);
      expect(angleBetween(out, 0, a, 0)).toBeCloseTo(1.2 * t, 12);
      expect(Math.hypot(out[0], out[1], out[2], out[3])).toBeCloseTo(1, 14);
    }
    // b and -b are the same rotation: the result must not take the long way round.
    const negB = new Float64Array([-b[0], -b[1], -b[2], -b[3]]);
    slerp(out, 0, a, 0, negB, 0, 0.5);
    expect(angleBetween(out, 0, a, 0)).toBeCloseTo(0.6, 12);
    // Matches three.js on random pairs.
    for (let n = 1; n < 10; n++) {
      const p = randomUnit(n),
        q = randomUnit(n + 50);
      slerp(out, 0, p, 0, q, 0, 0.3);
      const ref = tq(p).slerp(tq(q), 0.3);
      expect(Math.abs(dot(out, 0, [ref.x, ref.y, ref.z, ref.w], 0))).toBeCloseTo(1, 12);
    }
  });

  it('slerp of nearly equal quaternions stays unit and accurate', () => {
    const a = fromAxisAngle(new Float64Array(4), 0, 1, 0, 0, 0.3);
    const b = fromAxisAngle(new Float64Array(4), 0, 1, 0, 0, 0.3 + 1e-6);
    const out = slerp(new Float64Array(4), 0, a, 0, b, 0, 0.5);
    expect(Math.hypot(out[0], out[1], out[2], out[3])).toBeCloseTo(1, 15);
    expect(angleBetween(out, 0, a, 0)).toBeCloseTo(0.5e-6, 15);
  });

  it('fromYaw and yawOf', () => {
    const q = fromYaw(new Float64Array(4), 0, 0.8);
    const v = rotateVec3(new Float64Array(3), 0, q, 0, [0, 0, 1], 0);
    expect(v[0]).toBeCloseTo(Math.sin(0.8), 15); // +Z turns towards +X
    expect(v[2]).toBeCloseTo(Math.cos(0.8), 15);
    expect(yawOf(q, 0)).toBeCloseTo(0.8, 15);
    // A pitch on top of the yaw does not change the heading of +Z's ground projection.
    const pitch = fromAxisAngle(new Float64Array(4), 0, 1, 0, 0, 0.3);
    const both = multiply(new Float64Array(4), 0, q, 0, pitch, 0);
    expect(yawOf(both, 0)).toBeCloseTo(0.8, 14);
    expect(yawOf(identity(new Float64Array(4), 0), 0)).toBe(0);
  });

  it('angleBetween and toMat3', () => {
    const a = fromAxisAngle(new Float64Array(4), 0, 0, 0, 1, 0.5);
    const b = fromAxisAngle(new Float64Array(4), 0, 0, 0, 1, 0.5 + 1e-9);
    expect(angleBetween(a, 0, b, 0)).toBeCloseTo(1e-9, 15); // acos(dot) would be off by ~1e-8
    const m = toMat3(new Float64Array(10), 1, a, 0);
    const ref = new Matrix3().setFromMatrix4(new Matrix4().makeRotationFromQuaternion(tq(a)));
    for (let i = 0; i < 9; i++) expect(m[1 + i]).toBeCloseTo(ref.elements[i], 14);
    expect(copy(new Float64Array(4), 0, a, 0)[3]).toBe(a[3]);
  });
});
