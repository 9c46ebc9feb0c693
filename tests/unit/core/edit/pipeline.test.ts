import { describe, expect, it, vi } from 'vitest';
import {
  applyEdit,
  editedControlPoints,
  offStrideWarning,
  rigidMove,
  setFurtherCounts,
  setStrideAims,
  setSummedStrides,
} from '../../../../src/core/edit/pipeline';
import { setUntouchedEnds } from '../../../../src/core/edit/plan';
import { setUnreachedCycles } from '../../../../src/core/edit/strides';
import { EditError } from '../../../../src/core/edit/errors';
import { buildCurve, sampleCurve } from '../../../../src/core/edit/curve';
import { editBase } from '../../../../src/core/edit/base';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { writeBvh } from '../../../../src/core/bvh/write';
import { channelLayout, poseFromMotion } from '../../../../src/core/motion/pose';
import { jointChainPositions } from '../../../../src/core/motion/fk';
import { yawOf } from '../../../../src/core/math/quat';
import type { Analysis } from '../../../../src/core/analysis/types';
import type { HandleMove, Method } from '../../../../src/core/doc/types';
import type { Motion } from '../../../../src/core/motion/types';
import { analyzeMotion } from '../../../../src/core/analysis/analyze';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import { boneLengthError, inSpeedBand } from '../../../../src/core/metrics/metrics';
import type { CycleSpeed } from '../../../../src/core/metrics/types';
import { endTravelRatios } from '../../../../bench/qualityEdits';
import {
  bend,
  editDoc,
  endPull,
  fullAssemblyEdit,
  inPlaceWalk,
  sample,
  translateAll,
  travelDirection,
  withHooksOff,
} from './fixtures';

const METHODS: Method[] = ['footpath', 'paper', 'naive'];

function rootWorld(analysis: Analysis, motion: Parameters<typeof poseFromMotion>[0]) {
  const pose = poseFromMotion(motion);
  const F = pose.frameCount;
  const pos = new Float64Array(F * 3),
    rot = new Float64Array(F * 4);
  jointChainPositions(motion.skeleton, pose, Int32Array.of(analysis.motionRoot), 0, F, pos, rot);
  return { pos, rot, F };
}

describe('applyEdit — identity and purity', () => {
  const { analysis } = sample();

  it.each(METHODS)(
    '%s into a reused outputData buffer: every value written, as into a fresh array',
    (method) => {
      const doc = editDoc(analysis, method, bend(analysis, 0.1));
      const fresh = applyEdit(analysis, doc);
      const asked: number[] = [];
      const reused = applyEdit(analysis, doc, {
        outputData: (length) => {
          asked.push(length);
          return new Float64Array(length + 64).fill(Number.NaN).subarray(0, length);
        },
      });
      expect(asked).toEqual([fresh.motion.data.length]);
      expect(reused.motion.data).toEqual(fresh.motion.data);
      expect(() =>
        applyEdit(analysis, doc, { outputData: (n) => new Float64Array(n - 1) }),
      ).toThrow(RangeError);
    },
  );

  it('a reused buffer is fully overwritten on a clip with a generic (2-rotation) joint too', () => {
    // One upper-body joint keeps two of its three rotations: not an Euler joint, so the
    // output takes the per-channel paths instead of whole rows.
    const motion = analysis.motion;
    const legs = new Set<number>();
    for (const foot of [analysis.feet!.left, analysis.feet!.right]) {
      for (const j of [foot.hip, foot.knee, foot.ankle, foot.toe]) legs.add(j);
    }
    const j = motion.skeleton.joints.findIndex(
      (joint, i) => i !== analysis.motionRoot && !legs.has(i) && joint.channels.length === 3,
    );
    const joint = motion.skeleton.joints[j]!;
    const lines = writeBvh(motion).split('\n');
    const at = lines.findIndex((l) => new RegExp(`JOINT\\s+${joint.name}$`).test(l.trim()));
    const ch = lines.findIndex((l, i) => i > at && l.trim().startsWith('CHANNELS'));
    const kept = lines[ch]!.trim().split(/\s+/).slice(2, 4);
    lines[ch] = lines[ch]!.replace(/CHANNELS 3 .*$/, `CHANNELS 2 ${kept.join(' ')}`);
    const first = lines.findIndex((l) => l.startsWith('Frame Time')) + 1;
    for (let i = first; i < lines.length; i++) {
      if (lines[i]!.trim() === '') continue;
      const values = lines[i]!.trim().split(/\s+/);
      values.splice(joint.channelStart + 2, 1);
      lines[i] = values.join(' ');
    }
    const generic = analyzeMotion(parseBvh(lines.join('\n')).motion);
    const N = generic.path.controlPoints.length >> 1;
    expect(generic.motion.skeleton.joints[j]!.channels).toHaveLength(2);
    expect(channelLayout(generic.motion.skeleton).euler[j]).toBe(0); // the generic path
    expect(N).toBeGreaterThanOrEqual(4);
    const doc = editDoc(generic, 'footpath', bend(generic, 0.1));
    const fresh = applyEdit(generic, doc);
    const reused = applyEdit(generic, doc, {
      outputData: (length) => new Float64Array(length).fill(Number.NaN),
    });
    expect(fresh.report.framesOut).toBeGreaterThan(0);
    expect(fresh.motion.data.some(Number.isNaN)).toBe(false);
    expect(reused.motion.data).toEqual(fresh.motion.data);
  });

  it.each(['footpath', 'naive'] as Method[])(
    '%s with no move returns the input exactly',
    (method) => {
      const before = analysis.motion.data.slice();
      const poseBefore = analysis.pose.lrot.slice();
      const pointsBefore = analysis.path.controlPoints.slice();
      const res = applyEdit(analysis, editDoc(analysis, method, []));
      expect(res.report.framesOut).toBe(analysis.motion.frameCount);
      expect(res.report.frameMap).toEqual(
        Array.from({ length: analysis.motion.frameCount }, (_, f) => f),
      );
      let worst = 0;
      for (let i = 0; i < before.length; i++)
        worst = Math.max(worst, Math.abs(res.motion.data[i] - before[i]));
      expect(worst).toBeLessThanOrEqual(1e-9);
      expect(res.motion.data).not.toBe(analysis.motion.data);
      // inputs untouched
      expect(analysis.motion.data).toEqual(before);
      expect(analysis.pose.lrot).toEqual(poseBefore);
      expect(analysis.path.controlPoints).toEqual(pointsBefore);
      // the written BVH re-parses to the input's values
      const again = parseBvh(writeBvh(res.motion)).motion;
      const original = parseBvh(writeBvh(analysis.motion)).motion;
      expect(again.data).toEqual(original.data);
      expect(
        res.report.segments.every((s) => s.cyclesDeleted === 0 && s.cyclesInserted === 0),
      ).toBe(true);
    },
  );

  it('editing twice gives the same result (no hidden state in the scratch buffers)', () => {
    const doc = editDoc(analysis, 'footpath', bend(analysis, 0.1));
    const a = applyEdit(analysis, doc);
    applyEdit(analysis, editDoc(analysis, 'paper', []));
    const b = applyEdit(analysis, doc);
    expect(b.motion.data).toEqual(a.motion.data);
  });

  it.each(METHODS)('%s preview across seams: the same motion as the full edit', (method) => {
    // Shortening by ≈1.3 λ deletes a cycle (footpath, paper); lengthening inserts one.
    const lambda = analysis.lambda!;
    let splices = 0;
    for (const d of [-1.3 * lambda, 1.3 * lambda]) {
      const doc = editDoc(analysis, method, endPull(analysis, d));
      // Another edit first, so the preview cannot find this one's pose left in the scratch.
      applyEdit(analysis, editDoc(analysis, 'footpath', bend(analysis, -0.1)));
      const preview = applyEdit(analysis, doc, { outputMetrics: false });
      const full = applyEdit(analysis, doc);
      expect(preview.motion.data).toEqual(full.motion.data);
      splices += full.report.splices.length;
    }
    if (method !== 'naive') expect(splices).toBeGreaterThan(0);
  });

  it.each(METHODS)(
    '%s preview (outputMetrics false): the same edit without the output metrics',
    (method) => {
      const doc = editDoc(analysis, method, bend(analysis, 0.1));
      applyEdit(analysis, editDoc(analysis, 'footpath', bend(analysis, -0.1)));
      const preview = applyEdit(analysis, doc, { outputMetrics: false });
      const full = applyEdit(analysis, doc);
      expect(full.report.metrics.output).not.toBeNull();
      expect(preview.report.metrics.output).toBeNull();
      expect(preview.motion.data).toEqual(full.motion.data);
      expect(preview.rootPath).toEqual(full.rootPath);
      expect(preview.editedCurve).toEqual(full.editedCurve);
      const { metrics: fullMetrics, ms: fullMs, ...fullRest } = full.report;
      const { metrics: previewMetrics, ms: previewMs, ...previewRest } = preview.report;
      expect(previewRest).toEqual(fullRest);
      expect(previewMetrics.input).toEqual(fullMetrics.input);
      expect(previewMs).toBeGreaterThan(0);
      expect(fullMs).toBeGreaterThan(0);
    },
  );
});

/** The motion with every joint offset and end site scaled: the same layout, other bones. */
function scaledBones(motion: Motion, k: number): Motion {
  const sk = motion.skeleton;
  const scale = <T extends { offset: readonly number[] }>(n: T): T => ({
    ...n,
    offset: [n.offset[0] * k, n.offset[1] * k, n.offset[2] * k],
  });
  return {
    ...motion,
    skeleton: { ...sk, joints: sk.joints.map(scale), endSites: sk.endSites.map(scale) },
  };
}

describe('applyEdit — scratch shared by edits of different clips and lengths', () => {
  it("each result equals a fresh module's, whatever the edits before it", async () => {
    // The output pose scratch keeps the bone offsets from one edit to the next; another
    // clip's offsets, or a longer output than the last, must not leave stale values.
    const { analysis: a } = sample();
    const b = analyzeMotion(scaledBones(a.motion, 1.07));
    // Lengthening by a fraction of λ stretches time (every frame a warped one, ×1.02–1.04 on
    // the sample); the paper's shortening deletes a cycle.
    const along = (x: Analysis, f: number) => endPull(x, f * x.lambda!);
    const sequence: [Analysis, Method, ReturnType<typeof bend>][] = [
      [a, 'footpath', along(a, 0.3)],
      [a, 'footpath', along(a, 0.45)], // a longer output than the last
      [b, 'footpath', along(b, 0.3)], // another clip's bones
      [b, 'paper', along(b, -0.6)],
      [a, 'footpath', along(a, 0.45)],
    ];
    const results = sequence.map(([x, method, moves]) => applyEdit(x, editDoc(x, method, moves)));
    expect(results[1].report.framesOut).toBeGreaterThan(results[0].report.framesOut);
    expect(results[2].report.segments[0].timeScale).toBeGreaterThan(1.02);
    for (let i = 0; i < sequence.length; i++) {
      vi.resetModules();
      const fresh = await import('../../../../src/core/edit/pipeline');
      const [x, method, moves] = sequence[i];
      const expected = fresh.applyEdit(x, editDoc(x, method, moves));
      expect(results[i].motion.data).toEqual(expected.motion.data);
      expect(results[i].report.metrics).toEqual(expected.report.metrics);
    }
    expect(results[2].report.metrics.output.boneLengthMaxError).toBeLessThan(1e-9);
  });

  it.each(METHODS)(
    '%s: the lazy pose assembly gives the motion and report of the full one',
    (method) => {
      const { analysis } = sample();
      const lambda = analysis.lambda!;
      // Seams (a bend, a deleted cycle) and time-warped frames (0.3 λ longer).
      for (const f of [null, -0.6, 0.3]) {
        const moves = f === null ? bend(analysis, 0.15) : endPull(analysis, f * lambda);
        const doc = editDoc(analysis, method, moves);
        const lazy = applyEdit(analysis, doc);
        const full = fullAssemblyEdit(analysis, doc);
        expect(lazy.motion.data).toEqual(full.motion.data);
        expect({ ...lazy.report, ms: 0 }).toEqual({ ...full.report, ms: 0 });
      }
    },
  );

  it.each(METHODS)('%s: the output bone length error is that of the written motion', (method) => {
    const { analysis } = sample();
    const res = applyEdit(analysis, editDoc(analysis, method, bend(analysis, 0.15)));
    const full = boneLengthError(
      res.motion.skeleton,
      poseFromMotion(res.motion),
      analysis.motionRoot,
      analysis.legLength,
    );
    expect(res.report.metrics.output.boneLengthMaxError).toBeCloseTo(full, 12);
  });
});

describe('applyEdit — placement', () => {
  const { analysis } = sample();
  const src = rootWorld(analysis, analysis.motion);

  it.each(['footpath', 'naive'] as Method[])(
    '%s: translating every handle moves every root by exactly that',
    (method) => {
      const res = applyEdit(analysis, editDoc(analysis, method, translateAll(analysis, 12.5, -30)));
      expect(res.report.framesOut).toBe(src.F);
      const out = rootWorld(analysis, res.motion);
      for (let f = 0; f < src.F; f++) {
        expect(out.pos[f * 3] - src.pos[f * 3]).toBeCloseTo(12.5, 7);
        expect(out.pos[f * 3 + 1]).toBeCloseTo(src.pos[f * 3 + 1], 7);
        expect(out.pos[f * 3 + 2] - src.pos[f * 3 + 2]).toBeCloseTo(-30, 7);
        expect(yawOf(out.rot, f * 4)).toBeCloseTo(yawOf(src.rot, f * 4), 7);
        expect(res.rootPath[f * 2]).toBeCloseTo(out.pos[f * 3], 7);
      }
    },
  );

  it('footpath: rotating every handle about a point rotates every root and its yaw', () => {
    const P = analysis.path.controlPoints;
    const N = P.length >> 1;
    const a = 0.6;
    const [cx, cz] = [100, -40];
    const c = Math.cos(a),
      s = Math.sin(a);
    // Rot(a)(x, z) = (x cos a + z sin a, −x sin a + z cos a) is the yaw by a about +Y.
    const moves = Array.from({ length: N }, (_, i) => {
      const x = P[i * 2] - cx,
        z = P[i * 2 + 1] - cz;
      return { index: i, dx: cx + c * x + s * z - P[i * 2], dz: cz - s * x + c * z - P[i * 2 + 1] };
    });
    const res = applyEdit(analysis, editDoc(analysis, 'footpath', moves));
    expect(res.report.framesOut).toBe(src.F);
    const out = rootWorld(analysis, res.motion);
    for (let f = 0; f < src.F; f += 7) {
      const x = src.pos[f * 3] - cx,
        z = src.pos[f * 3 + 2] - cz;
      expect(out.pos[f * 3]).toBeCloseTo(cx + c * x + s * z, 5);
      expect(out.pos[f * 3 + 2]).toBeCloseTo(cz - s * x + c * z, 5);
      const dyaw = yawOf(out.rot, f * 4) - yawOf(src.rot, f * 4);
      expect(Math.cos(dyaw)).toBeCloseTo(c, 6);
      expect(Math.sin(dyaw)).toBeCloseTo(s, 6);
    }
  });

  it('naive keeps every frame and only moves the root (arc-length placement)', () => {
    const res = applyEdit(analysis, editDoc(analysis, 'naive', bend(analysis, 0.15)));
    expect(res.report.framesOut).toBe(src.F);
    expect(res.report.splices).toHaveLength(0);
    const base = editBase(analysis);
    const C = analysis.motion.skeleton.channelCount;
    const rootCols = new Set<number>();
    const j = analysis.motion.skeleton.joints[analysis.motionRoot];
    for (let n = 0; n < j.channels.length; n++) rootCols.add(j.channelStart + n);
    for (let f = 0; f < src.F; f += 11) {
      for (let c = 0; c < C; c++) {
        if (!rootCols.has(c))
          expect(res.motion.data[f * C + c]).toBe(analysis.motion.data[f * C + c]);
      }
    }
    // each frame sits at its source arc fraction of its segment on the edited curve: the root
    // path's distance along each segment grows with the source's
    for (let k = 0; k < base.segStart.length; k++) {
      for (let f = base.segStart[k] + 1; f < base.segEnd[k]; f++)
        expect(base.phi[f]).toBeGreaterThanOrEqual(base.phi[f - 1]);
    }
  });
});

describe('applyEdit — cycles, retiming, seams, plants (footpath)', () => {
  const { analysis, sample: walk } = sample();
  const lambda = analysis.lambda ?? 0;
  const [ux, uz] = travelDirection(analysis);
  const lastSeg = analysis.path.segmentLengths.length - 1;
  const N = analysis.path.controlPoints.length >> 1;

  /** Pulls the end handle back (d < 0) or out along the travel direction. */
  const pullEnd = (d: number) => [{ index: N - 1, dx: ux * d, dz: uz * d }];

  it('has cycles and λ to work with', () => {
    expect(lambda).toBeGreaterThan(0);
    expect(analysis.cycles.filter((c) => c.general).length).toBeGreaterThan(4);
  });

  it('a small shortening (≈0.2 λ) deletes nothing and retimes instead', () => {
    const res = applyEdit(analysis, editDoc(analysis, 'footpath', pullEnd(-0.2 * lambda)));
    const seg = res.report.segments[lastSeg];
    expect(seg.lengthAfter).toBeLessThan(seg.lengthBefore);
    expect(seg.detected).toContain('length');
    expect(seg.cyclesDeleted).toBe(0);
    // the 0.2 λ is spread over the whole path (one global mapping): within the warp's dead band
    expect(seg.timeScale).toBeLessThanOrEqual(1);
    expect(res.report.framesOut).toBeLessThanOrEqual(res.report.framesIn);
    expect(seg.speedRatio).toBeLessThan(1);
    expect(Math.abs(seg.speedRatio - 1)).toBeLessThan(0.25);
    // the paper deletes a whole cycle for the same edit (eq. 2's ceiling)
    const paper = applyEdit(analysis, editDoc(analysis, 'paper', pullEnd(-0.2 * lambda)));
    expect(paper.report.segments[lastSeg].cyclesDeleted).toBe(1);
  });

  it('a shortening by ≈1.3 λ deletes one cycle at a matched pose, away from the hop', () => {
    const res = applyEdit(analysis, editDoc(analysis, 'footpath', pullEnd(-1.3 * lambda)));
    const seg = res.report.segments[lastSeg];
    expect(seg.cyclesDeleted).toBe(1);
    expect(res.report.splices).toHaveLength(1);
    const sp = res.report.splices[0];
    expect(sp.kind).toBe('deleted');
    const hop = walk.truth.hop;
    if (hop) expect(sp.sourceEnd <= hop[0] || sp.sourceStart >= hop[1]).toBe(true);
    expect(Math.abs(seg.speedRatio - 1)).toBeLessThan(0.15);
    // seams and the time warp stay within the input's own largest per-frame rotation change
    const m = res.report.metrics;
    expect(m.output.poseMaxDeltaDeg).toBeLessThanOrEqual(m.input.poseMaxDeltaDeg + 1e-6);
  });

  it('a lengthening inserts general cycles (repeats E..F)', () => {
    const res = applyEdit(analysis, editDoc(analysis, 'footpath', pullEnd(1.4 * lambda)));
    const seg = res.report.segments[lastSeg];
    expect(seg.lengthAfter).toBeGreaterThan(seg.lengthBefore);
    expect(seg.cyclesInserted).toBeGreaterThanOrEqual(1);
    expect(res.report.framesOut).toBeGreaterThan(res.report.framesIn);
    expect(res.report.splices.every((s) => s.kind === 'inserted')).toBe(true);
    expect(Math.abs(seg.speedRatio - 1)).toBeLessThan(0.15);
  });

  it('special cycles are never cut', () => {
    const special: Analysis = {
      ...analysis,
      cycles: analysis.cycles.map((c) => ({ ...c, general: false })),
    };
    const res = applyEdit(special, editDoc(special, 'footpath', pullEnd(-1.3 * lambda)));
    expect(res.report.splices).toHaveLength(0);
    expect(res.report.segments.every((s) => s.cyclesDeleted === 0)).toBe(true);
    expect(res.report.warnings.some((w) => w.includes('usable general cycle'))).toBe(true);
  });

  it('a bend keeps the feet planted: skate at the input level and ≤ 1/5 of naive', () => {
    const moves = bend(analysis, 0.15);
    const fp = applyEdit(analysis, editDoc(analysis, 'footpath', moves)).report.metrics;
    const naive = applyEdit(analysis, editDoc(analysis, 'naive', moves)).report.metrics;
    expect(fp.output.skate.meanCm).toBeLessThanOrEqual(fp.input.skate.meanCm + 0.05);
    expect(fp.output.skate.meanCm).toBeLessThanOrEqual(naive.output.skate.meanCm / 5);
    expect(fp.output.skate.p95Cm).toBeLessThan(0.5 + fp.input.skate.p95Cm);
    expect(fp.output.reach.frames).toBe(0);
    expect(fp.output.boneLengthMaxError).toBeLessThan(1e-9);
  });

  it('a planted foot stays put (within 0.5 cm per contact) after a bend', () => {
    const res = applyEdit(analysis, editDoc(analysis, 'footpath', bend(analysis, 0.15)));
    const pose = poseFromMotion(res.motion);
    const feet = analysis.feet;
    expect(feet).not.toBeNull();
    if (!feet || !analysis.contacts) return;
    const toes = Int32Array.of(feet.left.toe, feet.right.toe);
    const F = pose.frameCount;
    const pos = new Float64Array(F * 6);
    jointChainPositions(res.motion.skeleton, pose, toes, 0, F, pos);
    const map = res.report.frameMap;
    const cm = analysis.cmPerUnit;
    let checked = 0;
    [analysis.contacts.left, analysis.contacts.right].forEach((foot, s) => {
      // the flat-foot part of each contact: heel and toe both down, where the toe does not roll
      for (const [a, b] of foot.toe) {
        // each appearance of the contact in the output (an inserted cycle repeats it)
        let o = 0;
        while (o < F) {
          if (!(map[o] >= a + 2 && map[o] < b - 2)) {
            o++;
            continue;
          }
          const start = o;
          while (
            o < F &&
            map[o] >= a + 2 &&
            map[o] < b - 2 &&
            (o === start || map[o] >= map[o - 1])
          )
            o++;
          if (o - start < 3) continue;
          const x0 = pos[(start * 2 + s) * 3],
            z0 = pos[(start * 2 + s) * 3 + 2];
          for (let g = start; g < o; g++) {
            const d = Math.hypot(pos[(g * 2 + s) * 3] - x0, pos[(g * 2 + s) * 3 + 2] - z0) * cm;
            expect(d).toBeLessThan(0.5);
          }
          checked++;
        }
      }
    });
    expect(checked).toBeGreaterThan(5);
  });
});

describe('applyEdit — methods, report and edge cases', () => {
  const { analysis } = sample();

  it.each(METHODS)('%s reports every segment, control and metric', (method) => {
    const res = applyEdit(analysis, editDoc(analysis, method, bend(analysis, 0.1)));
    const r = res.report;
    expect(r.method).toBe(method);
    expect(r.segments).toHaveLength(analysis.path.segmentLengths.length);
    expect(r.controls).toHaveLength(analysis.path.controlPoints.length >> 1);
    expect(r.controls[1].after[0]).not.toBe(r.controls[1].before[0]);
    expect(r.frameMap).toHaveLength(r.framesOut);
    expect(res.rootPath.length).toBe(r.framesOut * 2);
    expect(res.editedCurve.length).toBeGreaterThan(2 * 50);
    expect(res.motion.frameCount).toBe(r.framesOut);
    expect(res.motion.frameTime).toBe(analysis.motion.frameTime);
    expect(r.metrics.output.frames).toBe(r.framesOut);
    expect(r.ms).toBeGreaterThan(0);
    for (const v of res.motion.data) expect(Number.isFinite(v)).toBe(true);
  });

  it('paper puts the root on the edited curve and deletes by eq. (2) in shrunken segments', () => {
    const N = analysis.path.controlPoints.length >> 1;
    const [ux, uz] = travelDirection(analysis);
    const d = -(analysis.lambda ?? 0) * 0.5;
    const res = applyEdit(
      analysis,
      editDoc(analysis, 'paper', [{ index: N - 1, dx: ux * d, dz: uz * d }]),
    );
    const seg = res.report.segments[N - 2];
    expect(seg.detected).toContain('length');
    expect(seg.cyclesDeleted).toBe(1); // ⌈0.5⌉
    expect(res.report.framesOut).toBeLessThan(res.report.framesIn);
    // every root lies on (near) the dense edited spline (editedCurve is the carried fine path)
    const curve = sampleCurve(
      buildCurve(
        editedControlPoints(
          analysis,
          editDoc(analysis, 'paper', [{ index: N - 1, dx: ux * d, dz: uz * d }]),
        ),
        analysis.params.tension,
      ),
    );
    for (let o = 0; o < res.report.framesOut; o += 13) {
      const px = res.rootPath[o * 2],
        pz = res.rootPath[o * 2 + 1];
      let best = Infinity;
      for (let m = 0; m + 1 < curve.length / 2; m++) {
        const ax = curve[m * 2],
          az = curve[m * 2 + 1];
        const bx = curve[m * 2 + 2] - ax,
          bz = curve[m * 2 + 3] - az;
        const t = Math.min(
          1,
          Math.max(0, ((px - ax) * bx + (pz - az) * bz) / (bx * bx + bz * bz || 1)),
        );
        best = Math.min(best, Math.hypot(px - ax - t * bx, pz - az - t * bz));
      }
      expect(best).toBeLessThan(0.5);
    }
  });

  it('rejects handles outside [0, N), repeated handles and another N', () => {
    const N = analysis.path.controlPoints.length >> 1;
    const bad = (moves: { index: number; dx: number; dz: number }[]) => () =>
      applyEdit(analysis, editDoc(analysis, 'footpath', moves));
    expect(bad([{ index: N, dx: 1, dz: 0 }])).toThrow(EditError);
    expect(bad([{ index: -1, dx: 1, dz: 0 }])).toThrow(/outside/);
    expect(
      bad([
        { index: 0, dx: 1, dz: 0 },
        { index: 0, dx: 2, dz: 0 },
      ]),
    ).toThrow(/more than one/);
    expect(bad([{ index: 0, dx: Number.NaN, dz: 0 }])).toThrow(EditError);
    const other = {
      ...editDoc(analysis, 'footpath', []),
      params: { ...analysis.params, controls: 6 },
    };
    try {
      applyEdit(analysis, other);
      expect.unreachable();
    } catch (e) {
      expect(e).toBeInstanceOf(EditError);
      expect((e as EditError).kind).toBe('controlsMismatch');
    }
    const P = editedControlPoints(
      analysis,
      editDoc(analysis, 'footpath', [{ index: 1, dx: 3, dz: -4 }]),
    );
    expect(P[2]).toBe(analysis.path.controlPoints[2] + 3);
    expect(P[3]).toBe(analysis.path.controlPoints[3] - 4);
    expect(P).not.toBe(analysis.path.controlPoints);
  });

  it('refuses a moved handle on an in-place clip (no path to edit), not a zero move', () => {
    const still = analyzeMotion(inPlaceWalk());
    expect(still.inPlace).toBe(true);
    expect(analysis.inPlace).toBe(false);
    expect(still.warnings.some((w) => w.startsWith('no travel'))).toBe(true);
    for (const method of METHODS) {
      const same = applyEdit(still, editDoc(still, method, [{ index: 1, dx: 0, dz: 0 }]));
      // paper re-places every root by uniform u: never the identity
      if (method !== 'paper')
        expect(Array.from(same.motion.data)).toEqual(Array.from(still.motion.data));
      try {
        applyEdit(
          still,
          editDoc(still, method, [
            { index: 0, dx: 0, dz: 0 },
            { index: 2, dx: 3, dz: 0 },
          ]),
        );
        expect.unreachable();
      } catch (e) {
        expect(e).toBeInstanceOf(EditError);
        expect((e as EditError).kind).toBe('noTravel');
        expect((e as EditError).handle).toBe(2);
        expect((e as Error).message).toMatch(/^handle 2: .*no path to edit/);
      }
    }
  });

  it('an in-place clip may be moved and turned whole: every frame placed rigidly', () => {
    const still = analyzeMotion(inPlaceWalk());
    const P = still.path.controlPoints;
    const N = P.length >> 1;
    const turn = 0.7,
      c = Math.cos(turn),
      s = Math.sin(turn);
    const moves: HandleMove[] = [];
    for (let i = 0; i < N; i++) {
      const x = P[i * 2],
        z = P[i * 2 + 1];
      moves.push({ index: i, dx: c * x - s * z + 40 - x, dz: s * x + c * z - 25 - z });
    }
    const src = rootWorld(still, still.motion);
    for (const method of ['footpath', 'naive'] as const) {
      const res = applyEdit(still, editDoc(still, method, moves));
      expect(res.report.framesOut).toBe(src.F);
      const out = rootWorld(still, res.motion);
      let worst = 0;
      for (let f = 0; f < src.F; f++) {
        const x = src.pos[f * 3],
          z = src.pos[f * 3 + 2];
        worst = Math.max(
          worst,
          Math.hypot(
            out.pos[f * 3] - (c * x - s * z + 40),
            out.pos[f * 3 + 2] - (s * x + c * z - 25),
          ),
        );
      }
      expect(worst).toBeLessThan(1e-6);
    }
  });

  it('rigidMove: a turn and a shift of every handle, not one handle, a stretch or a mirror', () => {
    const P = Float64Array.of(0, 0, 10, 0, 10, 5, 3, 8);
    const map = (f: (x: number, z: number) => [number, number]) => {
      const out = new Float64Array(P.length);
      for (let i = 0; i < P.length; i += 2) [out[i], out[i + 1]] = f(P[i], P[i + 1]);
      return out;
    };
    const c = Math.cos(2),
      s = Math.sin(2);
    expect(rigidMove(P, P.slice())).toBe(true);
    expect(
      rigidMove(
        P,
        map((x, z) => [x + 3, z - 7]),
      ),
    ).toBe(true);
    expect(
      rigidMove(
        P,
        map((x, z) => [c * x - s * z + 1, s * x + c * z + 2]),
      ),
    ).toBe(true);
    const one = P.slice();
    one[5] += 0.01;
    expect(rigidMove(P, one)).toBe(false);
    expect(
      rigidMove(
        P,
        map((x, z) => [1.01 * x, 1.01 * z]),
      ),
    ).toBe(false);
    expect(
      rigidMove(
        P,
        map((x, z) => [x, -z]),
      ),
    ).toBe(false);
    expect(rigidMove(Float64Array.of(1, 2), Float64Array.of(9, 9))).toBe(true);
    // A turn typed with three decimals: rigid within a tolerance, not exactly.
    const typed = map((x, z) => [c * x - s * z + 1, s * x + c * z + 2]).map(
      (v) => Math.round(v * 1000) / 1000,
    );
    expect(rigidMove(P, typed)).toBe(false);
    expect(rigidMove(P, typed, 0.002)).toBe(true);
    expect(rigidMove(P, one, 0.002)).toBe(false);
  });

  it("endTravelRatios (quality's ends column): 1 for the input, 2 for a path twice as long", () => {
    const res = applyEdit(analysis, editDoc(analysis, 'footpath', []));
    const [head, tail] = endTravelRatios(analysis, res.rootPath, res.report.frameMap);
    expect(head).toBeNull(); // the sample's first cycle starts at frame 5
    expect(tail).toBeCloseTo(1, 12);
    const doubled = res.rootPath.map((v) => 2 * v);
    expect(endTravelRatios(analysis, doubled, res.report.frameMap)[1]).toBeCloseTo(2, 12);
  });

  it('without feet the plants are skipped with a warning', () => {
    const noFeet: Analysis = { ...analysis, feet: null };
    const res = applyEdit(noFeet, editDoc(noFeet, 'footpath', bend(noFeet, 0.1)));
    expect(res.report.warnings.some((w) => w.includes('no feet'))).toBe(true);
    expect(res.report.framesOut).toBeGreaterThan(0);
  });

  it('without cycles nothing is deleted or inserted, only retimed', () => {
    const noCycles: Analysis = { ...analysis, cycles: [], lambda: null };
    const N = analysis.path.controlPoints.length >> 1;
    const [ux, uz] = travelDirection(analysis);
    const res = applyEdit(
      noCycles,
      editDoc(noCycles, 'footpath', [{ index: N - 1, dx: -ux * 60, dz: -uz * 60 }]),
    );
    expect(res.report.splices).toHaveLength(0);
    expect(res.report.warnings.some((w) => w.includes('λ unknown'))).toBe(true);
    // time is never compressed (it would raise every per-frame rotation change): the stride
    // shortens instead, so the frames stay and the speed ratio drops below 1
    expect(res.report.framesOut).toBe(res.report.framesIn);
    expect(res.report.segments.some((s) => s.speedRatio < 1)).toBe(true);
    const paper = applyEdit(
      noCycles,
      editDoc(noCycles, 'paper', [{ index: N - 1, dx: -ux * 60, dz: -uz * 60 }]),
    );
    expect(paper.report.framesOut).toBe(paper.report.framesIn);
  });
});

describe('applyEdit — tiny clips', () => {
  const { analysis } = sample();
  const m = analysis.motion;

  it.each([0, 1, 2, 5])(
    '%i frames: every method returns a finite clip of the right length',
    (F) => {
      const motion = { ...m, frameCount: F, data: m.data.slice(0, F * m.skeleton.channelCount) };
      const a = analyzeMotion(motion);
      // A few frames travel less than half a leg: in place, so the handles move together.
      expect(a.inPlace).toBe(true);
      for (const method of METHODS) {
        const moves = F > 0 ? translateAll(a, 1, 2) : [];
        const res = applyEdit(a, editDoc(a, method, moves));
        expect(res.motion.frameCount).toBe(res.report.framesOut);
        expect(res.report.framesIn).toBe(F);
        if (F <= 1) expect(res.report.framesOut).toBe(F);
        for (const v of res.motion.data) expect(Number.isFinite(v)).toBe(true);
        for (const v of res.rootPath) expect(Number.isFinite(v)).toBe(true);
        if (F === 1) {
          // one frame, one handle: the move translates the root
          const src = rootWorld(a, motion);
          expect(res.rootPath[0]).toBeCloseTo(src.pos[0] + 1, 9);
          expect(res.rootPath[1]).toBeCloseTo(src.pos[2] + 2, 9);
        }
      }
    },
  );
});

describe('applyEdit — handles closer than a step', () => {
  it('warns where the handles lie closer together than a step, and not at the default 4 or 25', () => {
    const { sample: walk } = sample();
    const warned = (controls: number) => {
      const analysis = analyzeMotion(walk.motion, { ...DEFAULT_ANALYSIS_PARAMS, controls });
      const step = 0.5 * analysis.lambda!;
      const lengths = analysis.path.segmentLengths;
      const mean = lengths.reduce((a, b) => a + b, 0) / lengths.length;
      const w = applyEdit(analysis, editDoc(analysis, 'footpath', [])).report.warnings.find((x) =>
        x.includes('closer than a step'),
      );
      return { w, dense: mean < step };
    };
    // The sample walks 1582 units with λ = 130.5: 26 handles put one every 63 units.
    for (const controls of [4, 25])
      expect(warned(controls)).toEqual({ w: undefined, dense: false });
    const dense = warned(26);
    expect(dense.dense).toBe(true);
    expect(dense.w).toMatch(
      /^26 handles put one every \d+ cm of path, closer than a step \(\d+ cm\)/,
    );
  });
});

describe('applyEdit — cycles striding beyond the band', () => {
  const cycle = (ratio: number, outputStart: number, outputEnd: number): CycleSpeed => ({
    sourceStart: outputStart,
    sourceEnd: outputEnd,
    outputStart,
    outputEnd,
    ratio,
  });

  it('names the cycles outside [0.9, 1.1], worst first, with their output times', () => {
    expect(
      offStrideWarning([cycle(1, 0, 60), cycle(0.9, 60, 120), cycle(1.1, 120, 180)], 0.01),
    ).toBe(null);
    // |ln 1.2| = 0.18 > |ln 0.85| = 0.16: the stretched cycle is the worse one.
    expect(
      offStrideWarning([cycle(1, 0, 60), cycle(0.85, 60, 120), cycle(1.2, 120, 180)], 0.01),
    ).toBe(
      '2 cycles stride beyond ±10 % of their source: ×1.20 at 1.20–1.80 s, ×0.85 at 0.60–1.20 s',
    );
    // Rounded away from 1: 0.8996 is outside the band and must not read as its edge 0.90.
    expect(offStrideWarning([cycle(0.8996, 30, 90)], 1 / 30)).toBe(
      '1 cycle strides beyond ±10 % of its source: ×0.89 at 1.00–3.00 s',
    );
    const many = [0.5, 0.6, 0.7, 0.8, 1.3].map((r, i) => cycle(r, i * 10, i * 10 + 10));
    expect(offStrideWarning(many, 0.1)).toBe(
      '5 cycles stride beyond ±10 % of their source: ×0.50 at 0.00–1.00 s, ×0.60 at 1.00–2.00 s, ' +
        '×0.70 at 2.00–3.00 s, 2 more',
    );
  });

  it('warns on an edit that squeezes the last steps into a hairpin, and not on a mild one', () => {
    const { analysis } = sample();
    const p = analysis.path.controlPoints;
    const N = p.length >> 1;
    // The end handle pulled back one and a half segments along the last one: the path doubles
    // back on itself and the last cycles have less room than their stride.
    const back = (k: number) => [
      {
        index: N - 1,
        dx: k * (p[(N - 2) * 2] - p[(N - 1) * 2]),
        dz: k * (p[(N - 2) * 2 + 1] - p[(N - 1) * 2 + 1]),
      },
    ];
    // The second landing (setStrideAims) now strides this hairpin's cycles within the band:
    // it is left out here, so the edit squeezes its last steps as the warning is about.
    for (const [k, expectOff] of [
      [0.3, false],
      [1.5, true],
    ] as const) {
      let report;
      try {
        setStrideAims(false);
        report = applyEdit(analysis, editDoc(analysis, 'footpath', back(k))).report;
      } finally {
        setStrideAims(true);
      }
      const cycles = report.metrics.output.cycleSpeeds ?? [];
      const off = cycles.filter((c) => !inSpeedBand(c.ratio));
      expect(off.length > 0).toBe(expectOff);
      const w = report.warnings.find((x) => x.includes('beyond ±10 %'));
      if (!expectOff) expect(w).toBeUndefined();
      else
        expect(w).toMatch(
          new RegExp(
            `^${off.length} cycles? strides? beyond ±10 % of (its|their) source: ×0\\.\\d\\d at `,
          ),
        );
    }
  });

  it('a preview of an edit whose cycles leave the band writes the full edit’s motion, without metrics', () => {
    // The cycle counts either side are tried there by the full edit's metrics (applyEdit).
    const { analysis } = sample();
    const p = analysis.path.controlPoints;
    const N = p.length >> 1;
    const moves = [
      {
        index: N - 1,
        dx: 1.5 * (p[(N - 2) * 2] - p[(N - 1) * 2]),
        dz: 1.5 * (p[(N - 2) * 2 + 1] - p[(N - 1) * 2 + 1]),
      },
    ];
    const doc = editDoc(analysis, 'footpath', moves);
    // Without the second landing, which strides this hairpin within the band.
    try {
      setStrideAims(false);
      const full = applyEdit(analysis, doc);
      expect(full.report.metrics.output.cycleSpeeds!.some((c) => !inSpeedBand(c.ratio))).toBe(true);
      const preview = applyEdit(analysis, doc, { outputMetrics: false });
      expect(preview.report.metrics.output).toBeNull();
      expect(Array.from(preview.motion.data)).toEqual(Array.from(full.motion.data));
      expect(preview.report.warnings).toEqual(full.report.warnings);
    } finally {
      setStrideAims(true);
    }
  });

  it('a preview of an edit the second landing brings into the band writes the full edit’s motion', () => {
    const { analysis } = sample();
    const doc = editDoc(analysis, 'footpath', [
      { index: 2, dx: -155.44, dz: 152.16 },
      { index: 3, dx: -211.26, dz: -461.35 },
      { index: 1, dx: 318.53, dz: 233.73 },
    ]);
    const full = applyEdit(analysis, doc);
    const preview = applyEdit(analysis, doc, { outputMetrics: false });
    expect(Array.from(preview.motion.data)).toEqual(Array.from(full.motion.data));
  });
});

describe('applyEdit — the walk before and after the edit stays put (footpath)', () => {
  // Six handles: a Cardinal segment k depends on the handles k − 1 … k + 2, so moving the
  // last one changes the spline from segment 3 on, and moving handle 1 changes it up to
  // segment 2: the other segments carry the source path unchanged.
  const { sample: walk } = sample();
  const analysis = analyzeMotion(walk.motion, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
  const N = 6;
  const p = analysis.path.controlPoints;
  const length = analysis.path.segmentLengths.reduce((a, b) => a + b, 0);
  const source = applyEdit(analysis, editDoc(analysis, 'footpath', [])).rootPath;
  const cf = analysis.path.controlFrames;

  /** Unit chord from handle i to handle j. */
  const chord = (i: number, j: number): [number, number] => {
    const dx = p[j * 2] - p[i * 2],
      dz = p[j * 2 + 1] - p[i * 2 + 1];
    const n = Math.hypot(dx, dz);
    return [dx / n, dz / n];
  };

  /**
   * Largest root move (clip units) of the output frames showing source frames [from, to),
   * which must follow each other as in the source; their count and the speed ratios.
   */
  const moveOf = (moves: HandleMove[], from: number, to: number, anchored: boolean) => {
    setUntouchedEnds(anchored);
    try {
      const r = applyEdit(analysis, editDoc(analysis, 'footpath', moves));
      const map = r.report.frameMap;
      let move = 0,
        frames = 0,
        offset = NaN;
      for (let o = 0; o < map.length; o++) {
        const s = map[o];
        if (s < from || s >= to) continue;
        if (Number.isNaN(offset)) offset = o - s;
        expect(o - s).toBe(offset);
        move = Math.max(
          move,
          Math.hypot(r.rootPath[o * 2] - source[s * 2], r.rootPath[o * 2 + 1] - source[s * 2 + 1]),
        );
        frames++;
      }
      return { move, frames, ratio: r.report.metrics.output.speedRatio! };
    } finally {
      setUntouchedEnds(true);
    }
  };

  const endPullBy = (fraction: number): HandleMove[] => {
    const [ux, uz] = chord(N - 2, N - 1);
    return [{ index: N - 1, dx: ux * fraction * length, dz: uz * fraction * length }];
  };
  const sideways = (fraction: number): HandleMove[] => {
    const [ux, uz] = chord(0, 2);
    return [{ index: 1, dx: -uz * fraction * length, dz: ux * fraction * length }];
  };

  const expectUntouched = (moves: HandleMove[], from: number, to: number) => {
    const local = moveOf(moves, from, to, true);
    expect(local.frames).toBeGreaterThan(100);
    expect(local.move).toBeLessThan(1e-9 * length);
    expect(local.ratio.min).toBeGreaterThanOrEqual(0.95);
    expect(local.ratio.max).toBeLessThanOrEqual(1.05);
    // Sharing the length change over the whole clip moves those frames by centimetres.
    expect(moveOf(moves, from, to, false).move * analysis.cmPerUnit).toBeGreaterThan(1);
  };

  it('the end handle out by 5 %: the first segment stays exactly where it was', () => {
    expectUntouched(endPullBy(0.05), 0, cf[1]);
  });

  it('the end handle back by 10 % (a cycle deleted after the prefix): the same', () => {
    expectUntouched(endPullBy(-0.1), 0, cf[1]);
  });

  it('the end handle back by 5 %: the time warp is held off the untouched start', () => {
    const moves = endPullBy(-0.05);
    const local = moveOf(moves, 0, cf[1], true); // the frame map there is the identity
    expect(local.frames).toBeGreaterThan(100);
    expect(local.move).toBeLessThan(1e-9 * length);
    const warped = applyEdit(analysis, editDoc(analysis, 'footpath', moves));
    expect(warped.report.segments[0].timeScale).toBeGreaterThan(1.02);
    // Shared over the whole clip, the warp resamples the first segment too.
    setUntouchedEnds(false);
    try {
      const shared = applyEdit(analysis, editDoc(analysis, 'footpath', moves)).report.frameMap;
      expect(shared.slice(0, cf[1]).some((s, o) => s !== o)).toBe(true);
    } finally {
      setUntouchedEnds(true);
    }
  });

  it('handle 1 sideways: the last segment stays exactly where it was', () => {
    expectUntouched(sideways(-0.05), cf[4], analysis.motion.frameCount);
    // With a cycle inserted before it, the suffix follows it unchanged, later by one cycle.
    expectUntouched(sideways(0.1), cf[4], analysis.motion.frameCount);
  });
});

describe('a cycle no chord reaches', () => {
  it('sample, 6 handles, three pulled 3–5 m: the other cycles keep their stride, the walk reaches the end', () => {
    // The carried path bends so that one cycle reaches no chord of its λ at the ratio the
    // others could keep. Laying every cycle at a ratio all of them reach put all 18 at
    // 0.82–0.86 and left the walk 255 cm short of the path's end.
    const clip = sample().sample.motion;
    const analysis = analyzeMotion(clip, { ...DEFAULT_ANALYSIS_PARAMS, controls: 6 });
    const doc = editDoc(analysis, 'footpath', [
      { index: 3, dx: -126.05, dz: -421.4 },
      { index: 5, dx: 157.5, dz: 447.88 },
      { index: 1, dx: 359.36, dz: -279.42 },
    ]);
    const off = (r: ReturnType<typeof applyEdit>) =>
      r.report.metrics.output!.cycleSpeeds!.filter((c) => !inSpeedBand(c.ratio)).length;
    const stops = (r: ReturnType<typeof applyEdit>) =>
      r.report.warnings.some((w) => w.includes("before the path's end"));
    // (Comparing cycle counts over all their cycles, setSummedStrides, finds the same
    // answer by another count: left out here.)
    const every = withHooksOff([setUnreachedCycles, setSummedStrides], () =>
      applyEdit(analysis, doc),
    );
    expect(off(every)).toBe(every.report.metrics.output.cycleSpeeds!.length);
    expect(stops(every)).toBe(true);
    const kept = applyEdit(analysis, doc);
    expect(off(kept)).toBe(1);
    expect(stops(kept)).toBe(false);
    const { input, output } = kept.report.metrics;
    expect(output.skate.meanCm).toBeLessThanOrEqual(input.skate.meanCm);
    expect(output.poseMaxDeltaDeg).toBeLessThanOrEqual(input.poseMaxDeltaDeg + 1e-6);
    expect(output.pathFidelity!.meanCm).toBeLessThan(5);
    expect(output.reach.frames).toBe(0);
  });
});

describe('another cycle count, compared over all its cycles', () => {
  it('sample, 12 handles, three pulled 2.4–3 m: most cycles keep their stride rather than all squeezed', () => {
    // Judged by its worst cycle alone, one more inserted cycle (all 16 at 0.66–0.81) beat
    // the residual's count (12 at 0.99–1.00, three at 0.64–0.75): 0.66 is nearer 1 than 0.64.
    const clip = sample().sample.motion;
    const analysis = analyzeMotion(clip, { ...DEFAULT_ANALYSIS_PARAMS, controls: 12 });
    const doc = editDoc(analysis, 'footpath', [
      { index: 4, dx: -111.63, dz: -213.39 },
      { index: 7, dx: 5.87, dz: -1.55 },
      { index: 6, dx: 151.73, dz: 228.4 },
      { index: 11, dx: 224.72, dz: -194.83 },
    ]);
    const ratios = (r: ReturnType<typeof applyEdit>) =>
      r.report.metrics.output!.cycleSpeeds!.map((c) => c.ratio);
    const byWorst = withHooksOff([setSummedStrides], () => applyEdit(analysis, doc));
    expect(ratios(byWorst).every((r) => !inSpeedBand(r))).toBe(true);
    const kept = applyEdit(analysis, doc);
    const off = ratios(kept).filter((r) => !inSpeedBand(r));
    expect(off.length).toBeLessThanOrEqual(3);
    expect(ratios(kept).length - off.length).toBeGreaterThanOrEqual(12);
    // Its worst cycle is at most the band's width further off.
    const worst = (rs: number[]) => Math.max(...rs.map((r) => Math.abs(Math.log(r))));
    expect(worst(ratios(kept))).toBeLessThan(worst(ratios(byWorst)) + Math.log(1.1));
    const { input, output } = kept.report.metrics;
    expect(output.skate.meanCm).toBeLessThanOrEqual(input.skate.meanCm);
    expect(output.poseMaxDeltaDeg).toBeLessThanOrEqual(input.poseMaxDeltaDeg + 1e-6);
    expect(output.pathFidelity!.meanCm).toBeLessThan(5);
  });
});

describe('cycle counts further from the residual’s', () => {
  it('sample, 12 handles, four pulled 0.5–2.4 m: the count two away strides every cycle in band', () => {
    const clip = sample().sample.motion;
    const analysis = analyzeMotion(clip, { ...DEFAULT_ANALYSIS_PARAMS, controls: 12 });
    const doc = editDoc(analysis, 'footpath', [
      { index: 8, dx: -15.42, dz: -234.94 },
      { index: 0, dx: 53.73, dz: -12.3 },
      { index: 7, dx: -19.94, dz: -52.93 },
      { index: 3, dx: -78.46, dz: -200.72 },
    ]);
    const inBand = (r: ReturnType<typeof applyEdit>) =>
      r.report.metrics.output!.cycleSpeeds!.every((c) => inSpeedBand(c.ratio));
    const nextOnly = withHooksOff([setFurtherCounts], () => applyEdit(analysis, doc));
    expect(inBand(nextOnly)).toBe(false);
    const kept = applyEdit(analysis, doc);
    expect(inBand(kept)).toBe(true);
    const { input, output } = kept.report.metrics;
    expect(output.skate.meanCm).toBeLessThanOrEqual(input.skate.meanCm);
    expect(output.poseMaxDeltaDeg).toBeLessThanOrEqual(input.poseMaxDeltaDeg + 1e-6);
    expect(output.pathFidelity!.meanCm).toBeLessThan(5);
    expect(output.reach.frames).toBe(0);
    // A drag preview chooses the same count.
    const preview = applyEdit(analysis, doc, { outputMetrics: false });
    expect(Array.from(preview.motion.data)).toEqual(Array.from(kept.motion.data));
  });
});

describe('the second landing, aimed where placement moved a cycle off its laid chord', () => {
  it('sample, handles 1–3 pulled 3–5 m: the last cycle strides within the band', () => {
    // The layout laid the last cycle at 0.96 of its λ on the root as landed; the root-pop
    // smoothing near the clip's end took it to 0.88. Aimed at λ × laid / placed: 0.99.
    const { analysis } = sample();
    const doc = editDoc(analysis, 'footpath', [
      { index: 2, dx: -155.44, dz: 152.16 },
      { index: 3, dx: -211.26, dz: -461.35 },
      { index: 1, dx: 318.53, dz: 233.73 },
    ]);
    const first = withHooksOff(
      [setStrideAims],
      () => applyEdit(analysis, doc).report.metrics.output,
    );
    expect(first.speedRatio!.min).toBeLessThan(0.9);
    const { input, output } = applyEdit(analysis, doc).report.metrics;
    expect(output.cycleSpeeds!.every((c) => inSpeedBand(c.ratio))).toBe(true);
    expect(output.skate.meanCm).toBeLessThanOrEqual(input.skate.meanCm);
    expect(output.poseMaxDeltaDeg).toBeLessThanOrEqual(input.poseMaxDeltaDeg + 1e-6);
    expect(output.pathFidelity!.meanCm).toBeLessThan(5);
    expect(output.reach.frames).toBe(0);
  });

  it('leaves an edit whose cycles are in band as placed bit for bit alone', () => {
    const { analysis } = sample();
    const doc = editDoc(analysis, 'footpath', bend(analysis, 0.1));
    const aimed = applyEdit(analysis, doc);
    expect(aimed.report.metrics.output.cycleSpeeds!.every((c) => inSpeedBand(c.ratio))).toBe(true);
    const plain = withHooksOff([setStrideAims], () => applyEdit(analysis, doc));
    expect(Array.from(aimed.motion.data)).toEqual(Array.from(plain.motion.data));
  });
});
