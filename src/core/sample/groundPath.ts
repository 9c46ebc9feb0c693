/**
 * The sample's ground path: an arc-length table of a curve starting at the origin with
 * heading `start` whose heading turns smoothly (smoothstep of the arc fraction) by `turn`
 * radians over [0, length]; straight beyond both ends. Heading h turns +Z towards +X (left = +X when facing +Z), so + is a left turn.
 */
import { smoothstep } from '../math/smoothstep';

const STEP = 0.5; // cm between table points

export class SamplePath {
  readonly length: number;
  readonly start: number;
  readonly turn: number;
  private readonly xs: Float64Array; // n, x at s = i·STEP
  private readonly zs: Float64Array;

  constructor(length: number, start: number, turn: number) {
    this.length = length;
    this.start = start;
    this.turn = turn;
    const n = Math.ceil(length / STEP) + 1;
    this.xs = new Float64Array(n);
    this.zs = new Float64Array(n);
    for (let i = 1; i < n; i++) {
      const h = this.heading((i - 0.5) * STEP); // midpoint rule
      this.xs[i] = this.xs[i - 1] + STEP * Math.sin(h);
      this.zs[i] = this.zs[i - 1] + STEP * Math.cos(h);
    }
  }

  heading(s: number): number {
    return this.start + this.turn * smoothstep(s / this.length);
  }

  /** (x, z) at arc length s into out[o], out[o+1]. */
  point(out: Float64Array, o: number, s: number): Float64Array {
    const n = this.xs.length;
    if (s <= 0) {
      out[o] = s * Math.sin(this.heading(0));
      out[o + 1] = s * Math.cos(this.heading(0));
      return out;
    }
    const last = (n - 1) * STEP;
    if (s >= last) {
      const h = this.heading(last);
      out[o] = this.xs[n - 1] + (s - last) * Math.sin(h);
      out[o + 1] = this.zs[n - 1] + (s - last) * Math.cos(h);
      return out;
    }
    const f = s / STEP;
    const i = Math.floor(f);
    const u = f - i;
    out[o] = this.xs[i] + u * (this.xs[i + 1] - this.xs[i]);
    out[o + 1] = this.zs[i] + u * (this.zs[i + 1] - this.zs[i]);
    return out;
  }
}
