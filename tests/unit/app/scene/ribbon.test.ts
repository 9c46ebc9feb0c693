import { describe, expect, it } from 'vitest';
import type * as THREE from 'three';
import { Ribbon } from '../../../../src/app/scene/ribbon';

/** A straight walk along +x with a point every `step`, plus a sideways sway. */
function walk(n: number, step: number): Float64Array {
  const p = new Float64Array(n * 2); // n×2, i = k*2
  for (let k = 0; k < n; k++) {
    p[k * 2] = k * step;
    p[k * 2 + 1] = 0.03 * Math.sin(k * 0.1);
  }
  return p;
}

function drawn(ribbon: Ribbon): { quads: number; xs: number[] } {
  const geometry = ribbon.mesh.geometry as THREE.BufferGeometry;
  const quads = geometry.drawRange.count / 6;
  const pos = geometry.getAttribute('position');
  const xs: number[] = [];
  for (let k = 0; k <= quads; k++) xs.push((pos.getX(k * 2) + pos.getX(k * 2 + 1)) / 2);
  return { quads, xs };
}

describe('Ribbon', () => {
  it('draws every point without a spacing', () => {
    const r = new Ribbon(0xffffff);
    r.set(walk(50, 0.01), 0, 50, 0, 0.05);
    expect(drawn(r).quads).toBe(49);
  });

  it('thins dense points to the spacing, keeping the first and last', () => {
    const points = walk(1000, 0.01);
    const r = new Ribbon(0xffffff);
    r.set(points, 100, 900, 0, 0.05, 0.04);
    const { quads, xs } = drawn(r);
    // 8 units at ≥ 0.04 apart: about 200 points instead of 800.
    expect(quads).toBeGreaterThan(150);
    expect(quads).toBeLessThan(260);
    expect(xs[0]).toBeCloseTo(points[100 * 2]!, 6);
    expect(xs[quads]).toBeCloseTo(points[899 * 2]!, 6);
    for (let k = 1; k < quads; k++) expect(xs[k]! - xs[k - 1]!).toBeGreaterThanOrEqual(0.04 - 1e-6);
    // The input is left as it was.
    expect(points).toEqual(walk(1000, 0.01));
  });

  it('hides itself for fewer than two points', () => {
    const r = new Ribbon(0xffffff);
    r.set(walk(1, 1), 0, 1, 0, 0.05, 0.04);
    expect(r.mesh.visible).toBe(false);
  });
});
