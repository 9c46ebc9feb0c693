/** Plane angles in radians (headings: atan2(dx, dz), +Z = 0, turning towards +X positive). */

const TWO_PI = 2 * Math.PI;

/** Signed smallest difference a − b of two angles, in (−π, π] (a turn across ±π stays small). */
export function angleDifference(a: number, b: number): number {
  let d = (a - b) % TWO_PI;
  if (d > Math.PI) d -= TWO_PI;
  else if (d <= -Math.PI) d += TWO_PI;
  return d;
}
