import { describe, expect, it } from 'vitest';
import type { SpliceCandidate } from '../../../../src/core/edit/base';
import { editBase } from '../../../../src/core/edit/base';
import {
  buildTimeline,
  chooseCycleCount,
  pickSplices,
  spliceCycles,
} from '../../../../src/core/edit/timeline';
import { sampleAnalysis } from './fixtures';

function candidate(start: number, end: number, cycles: number, cost: number): SpliceCandidate {
  return { segment: 0, cycle: 0, cycles, start, end, cost, travel: (end - start) * 2 };
}

describe('cycle count (design §2.4)', () => {
  it('minimises |L′ − (L − kλ)| instead of eq. (2)’s ceiling', () => {
    expect(chooseCycleCount(531, 510, 100)).toBe(0); // the paper deletes one here
    expect(chooseCycleCount(531, 400, 100)).toBe(1);
    expect(chooseCycleCount(531, 300, 100)).toBe(2);
    expect(chooseCycleCount(531, 640, 100)).toBe(-1); // lengthened: insert one
    expect(chooseCycleCount(531, 760, 100)).toBe(-2);
    expect(chooseCycleCount(531, 400, 0)).toBe(0); // no λ
    for (const Ln of [100, 250, 400, 531, 700, 900]) {
      const k = chooseCycleCount(531, Ln, 100);
      for (let other = -5; other <= 5; other++) {
        expect(Math.abs(Ln - (531 - k * 100))).toBeLessThanOrEqual(
          Math.abs(Ln - (531 - other * 100)),
        );
      }
    }
  });
});

describe('pickSplices', () => {
  it('deletes adjacent cycles as one span rather than two clashing runs', () => {
    const cands = [candidate(10, 40, 1, 0.1), candidate(40, 70, 1, 0.2), candidate(10, 70, 2, 0.5)];
    const two = pickSplices(cands, 2, 4);
    expect(two).toHaveLength(1);
    expect(two[0]).toMatchObject({ kind: 'deleted', start: 10, end: 70, cycles: 2 });
    const one = pickSplices(cands, 1, 4);
    expect(one).toHaveLength(1);
    expect(one[0]).toMatchObject({ start: 10, end: 40 }); // the cheapest single
  });

  it('returns fewer cycles when the segment holds fewer', () => {
    const got = pickSplices([candidate(10, 40, 1, 0.1)], 3, 4);
    expect(spliceCycles(got).deleted).toBe(1);
    expect(pickSplices([], 2, 4)).toEqual([]);
  });

  it('inserts by repeating single cycles round-robin', () => {
    const cands = [
      candidate(10, 40, 1, 0.1),
      candidate(60, 90, 1, 0.2),
      candidate(10, 90, 2, 0.05),
    ];
    const got = pickSplices(cands, -3, 4);
    expect(got.every((s) => s.kind === 'inserted' && s.cycles === 1)).toBe(true);
    expect(spliceCycles(got).inserted).toBe(3);
    expect(got.find((s) => s.start === 10)?.copies).toBe(2);
    expect(got.find((s) => s.start === 60)?.copies).toBe(1);
  });
});

describe('buildTimeline', () => {
  const analysis = sampleAnalysis();
  const base = editBase(analysis);
  const S = base.segStart.length;
  const sizes = Array.from({ length: S }, (_, k) => base.segEnd[k] - base.segStart[k]);

  it('without splices or warp every output frame is its source frame', () => {
    const tl = buildTimeline(
      base,
      sizes.map((outFrames) => ({ splices: [], outFrames })),
    );
    expect(tl.count).toBe(base.frames);
    for (let o = 0; o < tl.count; o++) {
      expect(tl.fa[o]).toBe(o);
      expect(tl.w[o]).toBe(0);
      expect(tl.phi[o]).toBe(base.phi[o]); // bit-identical arc fractions
      expect(tl.jump[o]).toBe(0);
    }
    expect(tl.seams).toHaveLength(0);
  });

  it('a deletion removes [E, F), joins E−1 to F and removes the travel', () => {
    const k = 1;
    const cand = base.candidates[k][0];
    const splices = [
      {
        kind: 'deleted' as const,
        start: cand.start,
        end: cand.end,
        copies: 1,
        travel: cand.travel,
        cycles: 1,
      },
    ];
    const plans = sizes.map((n, i) => ({
      splices: i === k ? splices : [],
      outFrames: i === k ? n - (cand.end - cand.start) : n,
    }));
    const tl = buildTimeline(base, plans);
    expect(tl.count).toBe(base.frames - (cand.end - cand.start));
    expect(tl.seams).toHaveLength(1);
    const seam = tl.seams[0];
    expect(tl.fa[seam.output - 1]).toBe(cand.start - 1);
    expect(tl.fa[seam.output]).toBe(cand.end);
    expect(tl.jump[seam.output]).toBe(1);
    expect(tl.keptTravel[k]).toBeCloseTo(base.segTravel[k] - cand.travel, 9);
    // the arc fraction keeps increasing through the seam, by one frame's travel
    expect(tl.phi[seam.output]).toBeGreaterThan(tl.phi[seam.output - 1]);
    for (let o = tl.segOut[k] + 1; o < tl.segOut[k] + tl.segCount[k]; o++) {
      expect(tl.phi[o]).toBeGreaterThanOrEqual(tl.phi[o - 1]);
    }
  });

  it('an insertion repeats [E, F) and adds its travel', () => {
    const k = 1;
    const cand = base.candidates[k][0];
    const n = cand.end - cand.start;
    const splices = [
      {
        kind: 'inserted' as const,
        start: cand.start,
        end: cand.end,
        copies: 2,
        travel: cand.travel,
        cycles: 1,
      },
    ];
    const plans = sizes.map((m, i) => ({
      splices: i === k ? splices : [],
      outFrames: i === k ? m + 2 * n : m,
    }));
    const tl = buildTimeline(base, plans);
    expect(tl.count).toBe(base.frames + 2 * n);
    expect(tl.seams).toHaveLength(2);
    for (const seam of tl.seams) {
      expect(tl.fa[seam.output - 1]).toBe(cand.end - 1);
      expect(tl.fa[seam.output]).toBe(cand.start);
    }
    expect(tl.keptTravel[k]).toBeCloseTo(base.segTravel[k] + 2 * cand.travel, 9);
    const last = tl.segOut[k] + tl.segCount[k] - 1;
    expect(tl.phi[last]).toBeLessThan(1);
    expect(tl.fa[last + 1]).toBe(base.segStart[k + 1]);
  });

  it('a time warp resamples the segment with blend weights, ends on its control frames', () => {
    const k = 0;
    const plans = sizes.map((n, i) => ({
      splices: [],
      outFrames: i === k ? Math.round(n * 1.1) : n,
    }));
    const tl = buildTimeline(base, plans);
    expect(tl.count).toBe(base.frames + plans[0].outFrames - sizes[0]);
    expect(tl.fa[0]).toBe(0);
    expect(tl.w[0]).toBe(0);
    expect(tl.fa[plans[0].outFrames]).toBe(base.segStart[1]);
    expect(tl.w[plans[0].outFrames]).toBe(0);
    let fractional = 0;
    for (let o = 0; o < plans[0].outFrames; o++) {
      if (tl.w[o] > 0) {
        fractional++;
        expect(tl.fb[o]).toBe(tl.fa[o] + 1);
      }
    }
    expect(fractional).toBeGreaterThan(0);
    // last frame of the clip is the last source frame
    expect(tl.fa[tl.count - 1]).toBe(base.frames - 1);
  });
});
