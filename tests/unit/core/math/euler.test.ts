import { describe, expect, it } from 'vitest';
import { Euler, Quaternion } from 'three';
import fc from 'fast-check';
import {
  DEG2RAD,
  EULER_ORDERS,
  degToRad,
  eulerToQuat,
  orderFromAxes,
  quatToEuler,
  quatToEulerNear,
  radToDeg,
  type EulerOrder,
} from '../../../../src/core/math/euler';
import { fromAxisAngle, multiply, angleBetween } from '../../../../src/core/math/quat';
import { rng } from './rng';

const AXES: Record<string, [number, number, number]> = {
  X: [1, 0, 0],
  Y: [0, 1, 0],
  Z: [0, 0, 1],
};

/** R(axis0)·R(axis1)·R(axis2) by explicit products of axis-angle quaternions. */
function referenceQuat(a: [number, number, number], order: EulerOrder): Float64Array {
  const q = new Float64Array([0, 0, 0, 1]);
  const t = new Float64Array(4);
  for (let c = 0; c < 3; c++) {
    const ax = AXES[order[c]];
    fromAxisAngle(t, 0, ax[0], ax[1], ax[2], a[c]);
    multiply(q, 0, q, 0, t, 0);
  }
  return q;
}

function sameRotation(p: ArrayLike<number>, q: ArrayLike<number>, eps: number): void {
  const d = p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3];
  expect(1 - Math.abs(d)).toBeLessThan(eps);
}

describe('eulerToQuat', () => {
  it.each(EULER_ORDERS)('%s equals the product of axis rotations in listed order', (order) => {
    const r = rng(1);
    const q = new Float64Array(8);
    for (let n = 0; n < 200; n++) {
      const a: [number, number, number] = [
        (r() * 2 - 1) * Math.PI,
        (r() * 2 - 1) * Math.PI,
        (r() * 2 - 1) * Math.PI,
      ];
      eulerToQuat(q, 4, a[0], a[1], a[2], order);
      const ref = referenceQuat(a, order);
      for (let c = 0; c < 4; c++) expect(q[4 + c]).toBeCloseTo(ref[c], 12);
      expect(q[0]).toBe(0); // offset respected, nothing else written
    }
  });

  it.each(EULER_ORDERS)('%s agrees with three.js Euler of the same order', (order) => {
    const r = rng(2);
    const q = new Float64Array(4);
    const tq = new Quaternion();
    for (let n = 0; n < 50; n++) {
      const a = [r() * 6 - 3, r() * 6 - 3, r() * 6 - 3];
      eulerToQuat(q, 0, a[0], a[1], a[2], order);
      // three's Euler takes x, y, z angles; ours are in listed order.
      const byAxis = [0, 0, 0];
      for (let c = 0; c < 3; c++) byAxis['XYZ'.indexOf(order[c])] = a[c];
      tq.setFromEuler(new Euler(byAxis[0], byAxis[1], byAxis[2], order));
      sameRotation(q, [tq.x, tq.y, tq.z, tq.w], 1e-12);
    }
  });

  it('BVH "Zrotation Xrotation Yrotation" is Rz·Rx·Ry', () => {
    const q = eulerToQuat(new Float64Array(4), 0, 0.3, -0.7, 1.1, 'ZXY');
    const ref = referenceQuat([0.3, -0.7, 1.1], 'ZXY');
    sameRotation(q, ref, 1e-14);
    const wrong = referenceQuat([1.1, -0.7, 0.3], 'YXZ'); // Ry·Rx·Rz, the reversed product
    expect(
      1 - Math.abs(q[0] * wrong[0] + q[1] * wrong[1] + q[2] * wrong[2] + q[3] * wrong[3]),
    ).toBeGreaterThan(1e-3);
  });
});

describe('quatToEuler', () => {
  it.each(EULER_ORDERS)('%s round trip: quaternions equal up to sign', (order) => {
    const r = rng(3);
    const q = new Float64Array(4);
    const q2 = new Float64Array(4);
    const out = new Float64Array(3);
    for (let n = 0; n < 500; n++) {
      eulerToQuat(q, 0, r() * 20 - 10, r() * 20 - 10, r() * 20 - 10, order);
      quatToEuler(out, q, 0, order);
      expect(Math.abs(out[1])).toBeLessThanOrEqual(Math.PI / 2 + 1e-12);
      expect(Math.abs(out[0])).toBeLessThanOrEqual(Math.PI + 1e-12);
      expect(Math.abs(out[2])).toBeLessThanOrEqual(Math.PI + 1e-12);
      eulerToQuat(q2, 0, out[0], out[1], out[2], order);
      sameRotation(q, q2, 1e-13);
    }
  });

  it.each(EULER_ORDERS)('%s with near = input reproduces the input angles', (order) => {
    const r = rng(4);
    const q = new Float64Array(4);
    const out = new Float64Array(3);
    for (let n = 0; n < 500; n++) {
      // Any angles, including |a1| > 90° (the twin branch) and beyond ±180° (wraps).
      const a = [r() * 12 - 6, r() * 3 - 1.5 + (n % 2) * Math.PI, r() * 12 - 6];
      eulerToQuat(q, 0, a[0], a[1], a[2], order);
      quatToEuler(out, q, 0, order, a);
      for (let c = 0; c < 3; c++) expect(out[c]).toBeCloseTo(a[c], 9);
    }
  });

  it('picks the solution nearest to near: continuity across ±180°', () => {
    const q = new Float64Array(4);
    const out = new Float64Array(3);
    const prev = [179 * DEG2RAD, 10 * DEG2RAD, -5 * DEG2RAD];
    eulerToQuat(q, 0, 181 * DEG2RAD, 10 * DEG2RAD, -5 * DEG2RAD, 'ZYX');
    quatToEuler(out, q, 0, 'ZYX');
    expect(radToDeg(out[0])).toBeCloseTo(-179, 9); // principal
    quatToEuler(out, q, 0, 'ZYX', prev);
    expect(radToDeg(out[0])).toBeCloseTo(181, 9); // continuous with prev
  });

  it('the twin (a+π, π−b, c+π) is the same rotation and is chosen when nearer', () => {
    const q = new Float64Array(4);
    const t = new Float64Array(4);
    const out = new Float64Array(3);
    const a = [0.4, 0.3, -0.9];
    eulerToQuat(q, 0, a[0], a[1], a[2], 'YZX');
    eulerToQuat(t, 0, a[0] + Math.PI, Math.PI - a[1], a[2] + Math.PI, 'YZX');
    sameRotation(q, t, 1e-14);
    quatToEuler(out, q, 0, 'YZX', [a[0] + Math.PI, Math.PI - a[1], a[2] + Math.PI]);
    expect(out[0]).toBeCloseTo(a[0] + Math.PI, 12);
    expect(out[1]).toBeCloseTo(Math.PI - a[1], 12);
    expect(out[2]).toBeCloseTo(a[2] + Math.PI, 12);
  });

  it.each(EULER_ORDERS)(
    '%s in gimbal lock keeps a2 at near and still reproduces the rotation',
    (order) => {
      const q = new Float64Array(4);
      const q2 = new Float64Array(4);
      const out = new Float64Array(3);
      for (const b of [Math.PI / 2, -Math.PI / 2]) {
        eulerToQuat(q, 0, 0.7, b, -0.4, order);
        quatToEuler(out, q, 0, order, [0.2, b, -0.4]);
        expect(out[2]).toBeCloseTo(-0.4, 12);
        expect(out[0]).toBeCloseTo(0.7, 9);
        eulerToQuat(q2, 0, out[0], out[1], out[2], order);
        sameRotation(q, q2, 1e-13);
        quatToEuler(out, q, 0, order); // no near: a2 = 0, still the same rotation
        expect(out[2]).toBe(0);
        eulerToQuat(q2, 0, out[0], out[1], out[2], order);
        sameRotation(q, q2, 1e-13);
      }
    },
  );

  it('reads and writes at offsets and never returns NaN for an unnormalised quaternion', () => {
    const buf = new Float64Array([9, 9, 0, 0, 0, 2]); // 2× identity at offset 2
    const out = new Float64Array(5).fill(7);
    quatToEuler(out, buf, 2, 'XYZ', [1, 1, 1, 0, 0, 0], 1, 0);
    expect(out[0]).toBe(7);
    expect(out[4]).toBe(7);
    for (let c = 1; c < 4; c++) expect(Number.isNaN(out[c])).toBe(false);
    const q = eulerToQuat(new Float64Array(4), 0, out[1], out[2], out[3], 'XYZ');
    expect(angleBetween(q, 0, [0, 0, 0, 1], 0)).toBeLessThan(1e-12);
  });
});

describe('helpers', () => {
  it('degrees and radians', () => {
    expect(degToRad(180)).toBeCloseTo(Math.PI, 15);
    expect(radToDeg(degToRad(37.5))).toBeCloseTo(37.5, 12);
  });
  it('orderFromAxes', () => {
    expect(orderFromAxes(2, 0, 1)).toBe('ZXY');
    expect(orderFromAxes(2, 2, 1)).toBeNull();
  });
});

describe('quatToEulerNear', () => {
  const same = (a: Float64Array, b: Float64Array) => {
    for (let i = 0; i < 3; i++) expect(Object.is(a[i], b[i])).toBe(true);
  };

  it('equals quatToEuler bit for bit (near close, far, gimbal lock, zero angles, all orders)', () => {
    fc.assert(
      fc.property(
        fc.constantFrom(...EULER_ORDERS),
        fc.double({ min: -4, max: 4, noNaN: true }),
        fc.double({ min: -1.6, max: 1.6, noNaN: true }),
        fc.double({ min: -4, max: 4, noNaN: true }),
        fc.double({ min: -7, max: 7, noNaN: true }),
        fc.constantFrom(0, 0.01, 0.5, 0.999, 1.001, 3, 7),
        fc.constantFrom(0, 1, 2, 3),
        (order, a0, a1, a2, jitter, spread, special) => {
          const angles = [a0, special === 1 ? Math.PI / 2 : a1, special === 2 ? 0 : a2];
          if (special === 3) angles[0] = 0;
          const q = eulerToQuat(new Float64Array(4), 0, angles[0], angles[1], angles[2], order);
          const near = Float64Array.of(
            angles[0] + spread * Math.sin(jitter),
            angles[1] + spread * Math.cos(jitter),
            angles[2] - spread * Math.sin(2 * jitter),
          );
          const ref = quatToEuler(new Float64Array(3), q, 0, order, near);
          const got = quatToEulerNear(new Float64Array(3), q, 0, order, near);
          same(got, ref);
        },
      ),
      { numRuns: 3000, seed: 99 },
    );
  });

  it('honours the offsets and returns out', () => {
    const q = new Float64Array(8);
    eulerToQuat(q, 4, 0.3, -0.2, 0.1, 'ZXY');
    const near = Float64Array.of(9, 9, 0.31, -0.21, 0.12);
    const out = new Float64Array(6);
    expect(quatToEulerNear(out, q, 4, 'ZXY', near, 2, 2)).toBe(out);
    const ref = quatToEuler(new Float64Array(3), q, 4, 'ZXY', near, 0, 2);
    same(out.subarray(2, 5), ref);
    expect(out[0]).toBe(0);
    expect(out[5]).toBe(0);
  });
});
