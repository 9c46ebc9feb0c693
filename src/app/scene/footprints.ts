/**
 * Where feet are planted: one footprint per run of contact frames, placed at the middle
 * frame of the run. Pure functions (unit-tested in node), the mesh lives in pathView.
 */
import type { Interval } from '../../core/gait/types';

/**
 * Middle output frame of every run of output frames whose source frame lies in a contact
 * interval. frameMap: source frame of each output frame, or null for the source itself.
 * intervals: half-open source ranges, sorted.
 */
export function plantedFrames(
  intervals: readonly Interval[],
  frameMap: ArrayLike<number> | null,
  frameCount: number,
): number[] {
  const result: number[] = [];
  if (frameMap === null) {
    for (const [start, end] of intervals) {
      if (end > start) result.push(Math.min(frameCount - 1, (start + end - 1) >> 1));
    }
    return result;
  }
  let runStart = -1;
  let runInterval = -1;
  for (let f = 0; f <= frameCount; f++) {
    const k = f < frameCount ? intervalIndex(intervals, frameMap[f]) : -1;
    // A run breaks where contact stops, a splice jumps to another interval, or an inserted
    // copy starts the same interval again (the source frame goes back).
    const restart = k >= 0 && k === runInterval && frameMap[f] < frameMap[f - 1];
    if (k !== runInterval || restart) {
      if (runInterval >= 0) result.push((runStart + f - 1) >> 1);
      runStart = f;
      runInterval = k;
    }
  }
  return result;
}

/** Index of the interval holding frame, -1 if none (binary search on sorted intervals). */
export function intervalIndex(intervals: readonly Interval[], frame: number): number {
  let lo = 0;
  let hi = intervals.length - 1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    const [start, end] = intervals[mid];
    if (frame < start) hi = mid - 1;
    else if (frame >= end) lo = mid + 1;
    else return mid;
  }
  return -1;
}
