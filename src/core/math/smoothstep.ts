/** 3u² − 2u³ on [0, 1], clamped outside: the ease every blend and ramp uses. */
export function smoothstep(u: number): number {
  if (u <= 0) return 0;
  if (u >= 1) return 1;
  return u * u * (3 - 2 * u);
}
