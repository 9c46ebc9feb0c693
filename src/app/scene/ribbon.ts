/**
 * A flat strip on the ground plane along a polyline of (x, z) points: reads better than a
 * 1-px WebGL line. The buffers grow when needed and are reused otherwise, so a recompute
 * during a drag does not allocate.
 *
 * Points closer than `minSpacing` to the last kept one are skipped: a 120 fps root path has a
 * point every ~1 cm, far denser than a strip a few cm wide needs, and on a CPU rasteriser
 * (SwiftShader) the cost of a frame grows with the triangle count — the five path strips of
 * cmu_01_01 were ~20 of ~35 ms per frame before thinning.
 */
import * as THREE from 'three';

/** Indices of the kept points, reused across calls. */
let _kept = new Int32Array(0);

export class Ribbon {
  readonly mesh: THREE.Mesh;
  private readonly geometry = new THREE.BufferGeometry();
  private capacity = 0;
  private position = new Float32Array(0);

  constructor(color: number, opacity = 1, renderOrder = 0) {
    const material = new THREE.MeshBasicMaterial({
      color,
      side: THREE.DoubleSide,
      transparent: opacity < 1,
      opacity,
      depthWrite: opacity >= 1,
    });
    this.mesh = new THREE.Mesh(this.geometry, material);
    this.mesh.frustumCulled = false;
    this.mesh.renderOrder = renderOrder;
  }

  /**
   * points: (x, z) pairs, i = k*2, over [start, end) of the pairs; y: height of the strip;
   * width in clip units.
   */
  set(
    points: ArrayLike<number>,
    start: number,
    end: number,
    y: number,
    width: number,
    minSpacing = 0,
  ): void {
    const n = this.thin(points, start, end, minSpacing);
    if (n < 2) {
      this.geometry.setDrawRange(0, 0);
      this.mesh.visible = false;
      return;
    }
    this.mesh.visible = true;
    if (n > this.capacity) this.grow(n);
    const pos = this.position;
    const half = width / 2;
    const kept = _kept;
    for (let k = 0; k < n; k++) {
      const i = kept[k] * 2;
      const prev = kept[Math.max(k - 1, 0)] * 2;
      const next = kept[Math.min(k + 1, n - 1)] * 2;
      let tx = points[next] - points[prev];
      let tz = points[next + 1] - points[prev + 1];
      const len = Math.hypot(tx, tz);
      if (len > 1e-12) {
        tx /= len;
        tz /= len;
      } else {
        tx = 1;
        tz = 0;
      }
      // Normal in the ground plane: (-tz, tx).
      const o = k * 6;
      pos[o] = points[i] - tz * half;
      pos[o + 1] = y;
      pos[o + 2] = points[i + 1] + tx * half;
      pos[o + 3] = points[i] + tz * half;
      pos[o + 4] = y;
      pos[o + 5] = points[i + 1] - tx * half;
    }
    const attribute = this.geometry.getAttribute('position') as THREE.BufferAttribute;
    attribute.needsUpdate = true;
    this.geometry.setDrawRange(0, (n - 1) * 6);
  }

  /**
   * Fills _kept with the points of [start, end) to draw: the first, every point at least
   * minSpacing from the previous kept one, and the last. Returns how many.
   */
  private thin(points: ArrayLike<number>, start: number, end: number, minSpacing: number): number {
    const total = Math.max(0, end - start);
    if (_kept.length < total) _kept = new Int32Array(Math.ceil(total * 1.25));
    if (total === 0) return 0;
    const kept = _kept;
    const min2 = minSpacing * minSpacing;
    let n = 0;
    kept[n++] = start;
    let lx = points[start * 2];
    let lz = points[start * 2 + 1];
    for (let p = start + 1; p < end - 1; p++) {
      const dx = points[p * 2] - lx;
      const dz = points[p * 2 + 1] - lz;
      if (dx * dx + dz * dz < min2) continue;
      kept[n++] = p;
      lx = points[p * 2];
      lz = points[p * 2 + 1];
    }
    if (total > 1) kept[n++] = end - 1;
    return n;
  }

  private grow(n: number): void {
    this.capacity = Math.max(n, Math.ceil(this.capacity * 1.5));
    this.position = new Float32Array(this.capacity * 6);
    const index = new Uint32Array((this.capacity - 1) * 6);
    for (let k = 0; k < this.capacity - 1; k++) {
      const a = k * 2;
      const o = k * 6;
      index[o] = a;
      index[o + 1] = a + 1;
      index[o + 2] = a + 2;
      index[o + 3] = a + 1;
      index[o + 4] = a + 3;
      index[o + 5] = a + 2;
    }
    this.geometry.setAttribute('position', new THREE.BufferAttribute(this.position, 3));
    this.geometry.setIndex(new THREE.BufferAttribute(index, 1));
  }

  dispose(): void {
    this.geometry.dispose();
    (this.mesh.material as THREE.Material).dispose();
  }
}
