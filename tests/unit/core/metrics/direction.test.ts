import { describe, expect, it } from 'vitest';
import {
  MOVING_LEG_PER_S,
  directionFidelity,
  rootTrack,
  type RootTrack,
} from '../../../../src/core/metrics/direction';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import { applyEdit } from '../../../../src/core/edit/pipeline';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import { generateSampleWalk } from '../../../../src/core/sample/walk';
import type { HandleMove } from '../../../../src/core/doc/types';

const LEG = 1;
const DT = 0.1; // a frame's step of 0.1 is 1 leg / s: moving

/** A root walking +x at `step` a frame, facing +x (yaw +90° about Y takes +z to +x). */
function straightWalk(frames: number, step = 0.1): RootTrack {
  const xz = new Float64Array(frames * 2);
  const rot = new Float64Array(frames * 4);
  for (let f = 0; f < frames; f++) {
    xz[f * 2] = f * step;
    rot.set([0, Math.sin(Math.PI / 4), 0, Math.cos(Math.PI / 4)], f * 4);
  }
  return { xz, rot };
}

/** The track turned by `yaw` about +Y: positions and world rotations both. */
function turned(track: RootTrack, yaw: number, turnRotations = true): RootTrack {
  const F = track.xz.length / 2;
  const c = Math.cos(yaw),
    s = Math.sin(yaw);
  const xz = new Float64Array(F * 2);
  const rot = new Float64Array(F * 4);
  const hy = Math.sin(yaw / 2),
    hw = Math.cos(yaw / 2);
  for (let f = 0; f < F; f++) {
    const x = track.xz[f * 2],
      z = track.xz[f * 2 + 1];
    xz[f * 2] = x * c + z * s;
    xz[f * 2 + 1] = -x * s + z * c;
    const [qx, qy, qz, qw] = track.rot.subarray(f * 4, f * 4 + 4);
    if (!turnRotations) {
      rot.set([qx, qy, qz, qw], f * 4);
      continue;
    }
    // (0, hy, 0, hw) · q
    rot.set([hw * qx + hy * qz, hw * qy + hy * qw, hw * qz - hy * qx, hw * qw - hy * qy], f * 4);
  }
  return { xz, rot };
}

const identityMap = (F: number) => Array.from({ length: F }, (_, f) => f);

describe('directionFidelity', () => {
  it('finds nothing off when the path and the body turn together', () => {
    const src = straightWalk(20);
    for (const yaw of [0.3, Math.PI / 2, -2.5]) {
      const d = directionFidelity(src, turned(src, yaw), identityMap(20), LEG, DT);
      expect(d.moving).toBe(19);
      expect(d.off).toBe(0);
      expect(d.maxDeg).toBeLessThan(1e-6);
    }
  });

  it('counts a root turned without its body as off by the turn', () => {
    const src = straightWalk(20);
    const d = directionFidelity(src, turned(src, Math.PI / 2, false), identityMap(20), LEG, DT);
    expect(d.off).toBe(19);
    expect(d.maxDeg).toBeCloseTo(90, 6);
    const small = directionFidelity(src, turned(src, 0.5, false), identityMap(20), LEG, DT);
    expect(small.off).toBe(0);
    expect(small.maxDeg).toBeCloseTo((0.5 * 180) / Math.PI, 6);
  });

  it('counts frames that walk back along the path the others walk forward', () => {
    const src = straightWalk(20);
    // Output frames 10..19 show source frames 10..19 but retrace the first half backwards.
    const out = straightWalk(20);
    for (let o = 10; o < 20; o++) out.xz[o * 2] = (19 - o) * 0.1;
    const d = directionFidelity(src, out, identityMap(20), LEG, DT);
    expect(d.off).toBe(10); // frame 9 stalls (90°), frames 10..18 walk back (180°)
    expect(d.maxDeg).toBeCloseTo(180, 6);
  });

  it('skips slow source frames and counts a stalled output root at 90°', () => {
    const slow = straightWalk(10, 0.5 * MOVING_LEG_PER_S * LEG * DT);
    expect(directionFidelity(slow, slow, identityMap(10), LEG, DT).moving).toBe(0);
    const src = straightWalk(10);
    const stalled = straightWalk(10, 0);
    const d = directionFidelity(src, stalled, identityMap(10), LEG, DT);
    expect(d.off).toBe(9);
    expect(d.maxDeg).toBeCloseTo(90, 9);
  });

  it('follows the frame map', () => {
    const src = straightWalk(20);
    // Every output frame shows source frame 19 − o: those walked +x, the output walks +x too,
    // but source frame 19 has no next frame and is skipped.
    const map = identityMap(20).map((f) => 19 - f);
    const d = directionFidelity(src, straightWalk(20), map, LEG, DT);
    expect(d.moving).toBe(18);
    expect(d.off).toBe(0);
    expect(() => directionFidelity(src, straightWalk(20), map.slice(1), LEG, DT)).toThrow(
      /frameMap has 19 frames/,
    );
  });
});

describe('rootTrack on the sample', () => {
  const { motion } = generateSampleWalk();
  const analysis = analyzeMotion(motion);
  const track = rootTrack(motion, analysis.motionRoot);

  it("reads the root's ground position and a unit rotation at every frame", () => {
    const C = motion.skeleton.channelCount;
    const F = motion.frameCount;
    expect(track.xz.length).toBe(F * 2);
    for (const f of [0, 100, F - 1]) {
      // The sample's root is the BVH ROOT with Xposition Yposition Zposition first.
      expect(track.xz[f * 2]).toBeCloseTo(motion.data[f * C], 9);
      expect(track.xz[f * 2 + 1]).toBeCloseTo(motion.data[f * C + 2], 9);
      expect(Math.hypot(...track.rot.subarray(f * 4, f * 4 + 4))).toBeCloseTo(1, 12);
    }
  });

  it('scores an unmoved edit and a naive bend with no frame off its direction', () => {
    const base = {
      v: 1 as const,
      source: { kind: 'file' as const, name: 'sample', sha256: '0'.repeat(64) },
      params: DEFAULT_ANALYSIS_PARAMS,
    };
    const fidelityOf = (method: 'footpath' | 'naive', moves: HandleMove[]) => {
      const r = applyEdit(analysis, { ...base, method, moves });
      return directionFidelity(
        track,
        rootTrack(r.motion, analysis.motionRoot),
        r.report.frameMap,
        analysis.legLength,
        motion.frameTime,
      );
    };
    const same = fidelityOf('footpath', []);
    expect(same.moving).toBeGreaterThan(600);
    expect(same.maxDeg).toBeLessThan(1e-6);
    const bent = fidelityOf('naive', [{ index: 1, dx: 0, dz: 120 }]);
    expect(bent.off).toBe(0);
    expect(bent.maxDeg).toBeGreaterThan(0.01); // the bend does change the root's path
  });
});
