/** Number formatting for the header, metrics and timeline. */

export function fixed(value: number | null | undefined, digits = 1): string {
  if (value === null || value === undefined || !Number.isFinite(value)) return '–';
  return value.toFixed(digits);
}

/** "534 frames · 120 fps · 4.45 s" */
export function clipSummary(frames: number, fps: number, duration: number): string {
  const fpsText = Math.abs(fps - Math.round(fps)) < 0.05 ? String(Math.round(fps)) : fps.toFixed(2);
  return `${frames} frames · ${fpsText} fps · ${duration.toFixed(2)} s`;
}
