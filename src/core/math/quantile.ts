/**
 * Order statistics of a sample, shared by gait (ground level, floor velocity) and metrics
 * (p95 foot skate) so both report the same number for the same values.
 */

// Grow-only scratch copy for the selection (never returned): quantiles run on every
// analysis and every metrics recompute.
let _work = new Float64Array(16);

/**
 * The q-quantile (q clamped to 0..1) of values with linear interpolation between order
 * statistics at q·(n−1) — the value a sort of a copy would give, found by quickselect on a
 * scratch copy instead. Input unchanged; 0 for no values.
 */
export function quantile(values: ArrayLike<number>, q: number): number {
  const n = values.length;
  if (n === 0) return 0;
  if (_work.length < n) _work = new Float64Array(Math.ceil(n * 1.25));
  const a = _work;
  const pos = Math.min(Math.max(q, 0), 1) * (n - 1);
  const lo = Math.floor(pos);
  // Non-negative samples that are mostly exact zeros (the foot slides of planted feet) are
  // common: the zeros are the lowest order statistics, so only the rest is selected among.
  let zeros = 0,
    m = 0,
    negative = false;
  for (let i = 0; i < n; i++) {
    const v = values[i];
    if (v === 0) zeros++;
    else {
      if (v < 0) negative = true;
      a[m++] = v;
    }
  }
  if (negative) {
    for (let i = 0; i < n; i++) a[i] = values[i];
    return interpolated(a, n, lo, pos);
  }
  const upper = lo + 1 < n && pos !== lo ? lo + 1 : lo; // the highest order statistic needed
  if (upper < zeros) return 0;
  if (lo >= zeros) return interpolated(a, m, lo - zeros, pos - zeros);
  // a[lo] is 0 and a[lo+1] the smallest non-zero value.
  let vhi = Infinity;
  for (let i = 0; i < m; i++) if (a[i] < vhi) vhi = a[i];
  return vhi * (pos - lo);
}

/** The value at fractional order statistic pos (lo = ⌊pos⌋) of a[0, n), reordering a. */
function interpolated(a: Float64Array, n: number, lo: number, pos: number): number {
  const vlo = select(a, n, lo);
  if (lo + 1 >= n || pos === lo) return vlo;
  // After select, a[lo+1 … n) holds the values ≥ a[lo]: the next order statistic is their min.
  let vhi = Infinity;
  for (let i = lo + 1; i < n; i++) if (a[i] < vhi) vhi = a[i];
  return vlo + (vhi - vlo) * (pos - lo);
}

/** Hoare quickselect on a[0, n): reorders so a[k] is the k-th smallest, smaller before, larger after. */
function select(a: Float64Array, n: number, k: number): number {
  let left = 0,
    right = n - 1;
  while (right > left) {
    const pivot = a[(left + right) >> 1];
    let i = left,
      j = right;
    while (i <= j) {
      while (a[i] < pivot) i++;
      while (a[j] > pivot) j--;
      if (i <= j) {
        const t = a[i];
        a[i] = a[j];
        a[j] = t;
        i++;
        j--;
      }
    }
    if (k <= j) right = j;
    else if (k >= i) left = i;
    else break;
  }
  return a[k];
}
