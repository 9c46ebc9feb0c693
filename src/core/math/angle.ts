/** Plane angles in radians (headings: atan2(dx, dz), +Z = 0, turning towards +X positive). */

const TWO_PI = 2 * Math.PI;

/** Signed smallest difference a − b of two angles, in (−π, π] (a turn across ±π stays small). */
export function angleDifference(a: number, b: number): number {
  let d = a - b;
  // x % 2π is x itself for |x| < 2π; skipping it (a runtime call, not inlined) is the common case.
  if (!(d < TWO_PI && d > -TWO_PI)) d %= TWO_PI;
  if (d > Math.PI) d -= TWO_PI;
  else if (d <= -Math.PI) d += TWO_PI;
  return d;
}

/**
 * Heading of the ground direction (dx, dz): atan2(dx, dz), so +Z is 0 and +X is π/2 (paper
 * §3.1: the slope of the path is the motion direction). 0 for the zero vector, never NaN.
 */
export function headingOf(dx: number, dz: number): number {
  return dx === 0 && dz === 0 ? 0 : Math.atan2(dx, dz);
}
