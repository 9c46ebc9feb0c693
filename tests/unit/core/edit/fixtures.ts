/** Shared fixtures for the edit tests: the generated sample walk, analysed once. */
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import { setLazyAssembly } from '../../../../src/core/edit/assemble';
import { applyEdit } from '../../../../src/core/edit/pipeline';
import type { EditResult } from '../../../../src/core/edit/types';
import type { Analysis } from '../../../../src/core/analysis/types';
import type { EditDocument, HandleMove, Method } from '../../../../src/core/doc/types';
import { generateSampleWalk } from '../../../../src/core/sample/walk';
import type { SampleWalk } from '../../../../src/core/sample/types';
import type { ChannelId, Motion } from '../../../../src/core/motion/types';

let cached: { sample: SampleWalk; analysis: Analysis } | null = null;

export function sample(): { sample: SampleWalk; analysis: Analysis } {
  if (!cached) {
    const s = generateSampleWalk();
    cached = { sample: s, analysis: analyzeMotion(s.motion) };
  }
  return cached;
}

export function sampleAnalysis(): Analysis {
  return sample().analysis;
}

export function editDoc(
  analysis: Analysis,
  method: Method,
  moves: readonly HandleMove[],
): EditDocument {
  return {
    v: 1,
    source: { kind: 'sample', id: 'paper-walk' },
    method,
    params: analysis.params,
    moves,
  };
}

/** Moves every handle by (dx, dz). */
export function translateAll(analysis: Analysis, dx: number, dz: number): HandleMove[] {
  const N = analysis.path.controlPoints.length >> 1;
  return Array.from({ length: N }, (_, index) => ({ index, dx, dz }));
}

/** Unit vector of the clip's overall travel (first to last control point). */
export function travelDirection(analysis: Analysis): [number, number] {
  const P = analysis.path.controlPoints;
  const N = P.length >> 1;
  const dx = P[(N - 1) * 2] - P[0],
    dz = P[(N - 1) * 2 + 1] - P[1];
  const len = Math.hypot(dx, dz);
  return [dx / len, dz / len];
}

/** A bend: every interior handle sideways by `fraction` of the path length. */
export function bend(analysis: Analysis, fraction: number): HandleMove[] {
  const [ux, uz] = travelDirection(analysis);
  const total = analysis.path.segmentLengths.reduce((a, b) => a + b, 0);
  const N = analysis.path.controlPoints.length >> 1;
  return Array.from({ length: N - 2 }, (_, i) => ({
    index: i + 1,
    dx: -uz * fraction * total,
    dz: ux * fraction * total,
  }));
}

/** The last handle moved `distance` clip units along the clip's overall travel (< 0: back). */
export function endPull(analysis: Analysis, distance: number): HandleMove[] {
  const [ux, uz] = travelDirection(analysis);
  const N = analysis.path.controlPoints.length >> 1;
  return [{ index: N - 1, dx: ux * distance, dz: uz * distance }];
}

/** The edit with every joint assembled at every frame (the lazy assembly's reference). */
export function fullAssemblyEdit(analysis: Analysis, doc: EditDocument): EditResult {
  setLazyAssembly(false);
  try {
    return applyEdit(analysis, doc);
  } finally {
    setLazyAssembly(true);
  }
}

/**
 * The sample walk on a treadmill: the motion root's x and z channels held at frame 0's, so
 * it steps and turns on one spot while its planted feet slide back (an in-place clip).
 */
export function inPlaceWalk(): Motion {
  const { motion } = sample().sample;
  const root = motion.skeleton.joints[sample().analysis.motionRoot];
  const C = motion.data.length / motion.frameCount;
  const data = motion.data.slice();
  for (const axis of [0, 2] as ChannelId[]) {
    const col = root.channelStart + root.channels.indexOf(axis);
    for (let f = 1; f < motion.frameCount; f++) data[f * C + col] = data[col];
  }
  return { ...motion, data };
}

/**
 * `run()` with the given test hooks switched off, each switched back on afterwards even when
 * it throws: the edit as it was before the improvements those hooks guard.
 */
export function withHooksOff<T>(hooks: readonly ((on: boolean) => void)[], run: () => T): T {
  for (const set of hooks) set(false);
  try {
    return run();
  } finally {
    for (const set of hooks) set(true);
  }
}
