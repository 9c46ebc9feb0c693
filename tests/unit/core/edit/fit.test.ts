import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { editBase } from '../../../../src/core/edit/base';
import { fitControls } from '../../../../src/core/edit/fit';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import { sample } from './fixtures';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');

describe('fitControls', () => {
  const { sample: walk, analysis } = sample();
  const offsetAt4Cm = editBase(analysis).maxSlowOffset * analysis.cmPerUnit;

  it('keeps the paper’s 4 handles for the sample, which walks along its spline', () => {
    const fit = fitControls(walk.motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 9 });
    expect(fit.controls).toBe(4);
    expect(fit.withinTolerance).toBe(true);
    expect(fit.analysis.params.controls).toBe(4);
    expect(fit.maxOffsetCm).toBeCloseTo(offsetAt4Cm, 9);
  });

  it('searches further under a tighter tolerance and never returns a worse fit than N = 4', () => {
    const fit = fitControls(walk.motion, DEFAULT_ANALYSIS_PARAMS, {
      tolerance: 0,
      maxControls: 8,
    });
    expect(fit.withinTolerance).toBe(false);
    expect(fit.controls).toBeGreaterThanOrEqual(4);
    expect(fit.controls).toBeLessThanOrEqual(8);
    expect(fit.maxOffsetCm).toBeLessThanOrEqual(offsetAt4Cm);
    expect(fit.analysis.path.controlFrames).toHaveLength(fit.controls);
  });
});

describe.skipIf(!existsSync(MOCAP))('fitControls on the walk in a circle (../shared/mocap)', () => {
  it('needs more than 4 handles to stay within a fifth of a leg of the spline', () => {
    const motion = parseBvh(
      readFileSync(path.join(MOCAP, 'mixamo_Walk-In-Circle.bvh'), 'utf8'),
    ).motion;
    const fit = fitControls(motion, DEFAULT_ANALYSIS_PARAMS);
    expect(fit.controls).toBeGreaterThan(4);
    expect(fit.withinTolerance).toBe(true);
    const leg = fit.analysis.legLength * fit.analysis.cmPerUnit;
    expect(fit.maxOffsetCm).toBeLessThanOrEqual(0.2 * leg + 1e-9);
    // One handle fewer does not fit (it is the smallest such N).
    const fewer = fitControls(motion, DEFAULT_ANALYSIS_PARAMS, { maxControls: fit.controls - 1 });
    expect(fewer.withinTolerance).toBe(false);
  });
});
