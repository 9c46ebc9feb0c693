import { describe, expect, it } from 'vitest';
import { intervalIndex, plantedFrames } from '../../../../src/app/scene/footprints';
import type { Interval } from '../../../../src/core/gait/types';

describe('footprints', () => {
  const intervals: Interval[] = [
    [0, 10],
    [20, 31],
    [50, 60],
  ];

  it('finds the interval holding a frame (half-open)', () => {
    expect(intervalIndex(intervals, 0)).toBe(0);
    expect(intervalIndex(intervals, 9)).toBe(0);
    expect(intervalIndex(intervals, 10)).toBe(-1);
    expect(intervalIndex(intervals, 30)).toBe(1);
    expect(intervalIndex(intervals, 59)).toBe(2);
    expect(intervalIndex(intervals, 60)).toBe(-1);
    expect(intervalIndex([], 3)).toBe(-1);
  });

  it('places one print per contact interval at its middle frame on the source', () => {
    expect(plantedFrames(intervals, null, 100)).toEqual([4, 25, 54]);
  });

  it('follows a frame map: a deleted stretch merges nothing, a repeated interval prints twice', () => {
    // Output 0..9 = source 0..9, output 10..20 = source 20..30, then source 20..30 again.
    const map: number[] = [];
    for (let f = 0; f < 10; f++) map.push(f);
    for (let f = 20; f < 31; f++) map.push(f);
    for (let f = 20; f < 31; f++) map.push(f);
    const frames = plantedFrames(intervals, map, map.length);
    expect(frames).toEqual([4, 15, 26]);
    for (const f of frames) expect(intervalIndex(intervals, map[f])).toBeGreaterThanOrEqual(0);
  });
});
