/**
 * Piecewise cubic Hermite curves through keys (t, value, slope): the sample's timing curves
 * (root travel, pelvis height, swing heights, foot pitch). A key without a slope takes the
 * Catmull–Rom one (finite difference of its neighbours; 0 at the ends).
 */

export interface Key {
  readonly t: number;
  readonly v: number;
  /** dv/dt at the key; omitted = Catmull–Rom. */
  readonly s?: number;
}

export class Track {
  private readonly t: Float64Array;
  private readonly v: Float64Array;
  private readonly s: Float64Array;

  /** Keys must have strictly increasing t. Outside [t0, tn] the end values hold. */
  constructor(keys: readonly Key[]) {
    const n = keys.length;
    this.t = new Float64Array(n);
    this.v = new Float64Array(n);
    this.s = new Float64Array(n);
    for (let i = 0; i < n; i++) {
      this.t[i] = keys[i].t;
      this.v[i] = keys[i].v;
    }
    for (let i = 0; i < n; i++) {
      const given = keys[i].s;
      if (given !== undefined) this.s[i] = given;
      else if (i > 0 && i < n - 1)
        this.s[i] = (this.v[i + 1] - this.v[i - 1]) / (this.t[i + 1] - this.t[i - 1]);
      else this.s[i] = 0;
    }
  }

  value(t: number): number {
    const { t: ts, v, s } = this;
    const n = ts.length;
    if (t <= ts[0]) return v[0];
    if (t >= ts[n - 1]) return v[n - 1];
    let i = 0;
    while (t > ts[i + 1]) i++;
    const h = ts[i + 1] - ts[i];
    const u = (t - ts[i]) / h;
    const u2 = u * u,
      u3 = u2 * u;
    return (
      (2 * u3 - 3 * u2 + 1) * v[i] +
      (u3 - 2 * u2 + u) * h * s[i] +
      (-2 * u3 + 3 * u2) * v[i + 1] +
      (u3 - u2) * h * s[i + 1]
    );
  }

  /** dv/dt. */
  slope(t: number): number {
    const { t: ts, v, s } = this;
    const n = ts.length;
    if (t <= ts[0] || t >= ts[n - 1]) return 0;
    let i = 0;
    while (t > ts[i + 1]) i++;
    const h = ts[i + 1] - ts[i];
    const u = (t - ts[i]) / h;
    const u2 = u * u;
    return (
      ((6 * u2 - 6 * u) * v[i] +
        (3 * u2 - 4 * u + 1) * h * s[i] +
        (-6 * u2 + 6 * u) * v[i + 1] +
        (3 * u2 - 2 * u) * h * s[i + 1]) /
      h
    );
  }
}

/** Cubic Hermite basis on one segment, u ∈ [0, 1], span h: value from (p0, m0) to (p1, m1). */
export function hermite(
  p0: number,
  m0: number,
  p1: number,
  m1: number,
  u: number,
  h: number,
): number {
  const u2 = u * u,
    u3 = u2 * u;
  return (
    (2 * u3 - 3 * u2 + 1) * p0 +
    (u3 - 2 * u2 + u) * h * m0 +
    (-2 * u3 + 3 * u2) * p1 +
    (u3 - u2) * h * m1
  );
}
