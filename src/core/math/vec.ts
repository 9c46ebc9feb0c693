/**
 * Scalar vector lengths for hot loops over packed buffers. Math.hypot is several times slower
 * in V8 (it guards against overflow, which lengths in clip units never reach).
 */

/** √(x² + z²): a ground-plane (x, z) length. */
export function len2(x: number, z: number): number {
  return Math.sqrt(x * x + z * z);
}

/** √(x² + y² + z²). */
export function len3(x: number, y: number, z: number): number {
  return Math.sqrt(x * x + y * y + z * z);
}
