/**
 * Table test over the hand-made corpus in tests/fixtures/bvh (issue 6: one file per rule).
 * expected.json says, for each file, accept (with what data) or reject (kind, line, reason).
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { BvhError, parseBvh, type ParseOptions } from '../../../../src/core/bvh';
import { CHANNEL_NAMES } from '../../../../src/core/motion/types';

interface Accept {
  joints: number;
  endSites: number;
  channels: number;
  frames: number;
  frameTime: number;
  names: string[];
  row0?: number[];
  row1?: number[] | null;
  parents?: number[];
  endSiteNames?: string[];
  channelLists?: string[][];
  warnings: string[];
}
interface Reject {
  kind: string;
  line: number;
  reason: string;
  valueIndex?: number;
}
interface Case {
  file: string;
  rule: string;
  options?: ParseOptions;
  accept?: Accept;
  reject?: Reject;
}

const DIR = path.resolve(__dirname, '../../../fixtures/bvh');
const table = JSON.parse(readFileSync(path.join(DIR, 'expected.json'), 'utf8')) as {
  cases: Case[];
};

/** How the app and the CLI read a dropped file without a BOM sniff: as UTF-8. */
const read = (file: string) => readFileSync(path.join(DIR, file), 'utf8');

function expectSameValues(actual: Float64Array, expected: number[]): void {
  expect(actual.length).toBe(expected.length);
  // Object.is: -0 must stay -0.
  expected.forEach((v, i) =>
    expect(Object.is(actual[i], v), `value ${i}: ${actual[i]} vs ${v}`).toBe(true),
  );
}

describe('BVH corpus', () => {
  it('has at least 40 files, each in the table once', () => {
    expect(table.cases.length).toBeGreaterThanOrEqual(40);
    expect(new Set(table.cases.map((c) => c.file)).size).toBe(table.cases.length);
  });

  for (const c of table.cases.filter((x) => x.accept)) {
    it(`accepts ${c.file} (${c.rule})`, () => {
      const a = c.accept!;
      const { motion, warnings } = parseBvh(read(c.file), c.options);
      const { skeleton } = motion;
      expect(skeleton.joints.length).toBe(a.joints);
      expect(skeleton.endSites.length).toBe(a.endSites);
      expect(skeleton.channelCount).toBe(a.channels);
      expect(motion.frameCount).toBe(a.frames);
      expect(motion.frameTime).toBe(a.frameTime);
      expect(motion.data.length).toBe(a.frames * a.channels);
      expect(skeleton.joints.map((j) => j.name)).toEqual(a.names);
      if (a.parents) expect(skeleton.joints.map((j) => j.parent)).toEqual(a.parents);
      if (a.endSiteNames) expect(skeleton.endSites.map((e) => e.name)).toEqual(a.endSiteNames);
      if (a.channelLists) {
        expect(skeleton.joints.map((j) => j.channels.map((id) => CHANNEL_NAMES[id]))).toEqual(
          a.channelLists,
        );
      }
      if (a.row0) expectSameValues(motion.data.subarray(0, a.channels), a.row0);
      if (a.row1) expectSameValues(motion.data.subarray(a.channels, 2 * a.channels), a.row1);
      expect(warnings.length).toBe(a.warnings.length);
      a.warnings.forEach((w, i) => expect(warnings[i]!.message).toContain(w));
      for (const v of motion.data) expect(Number.isFinite(v)).toBe(true);
    });
  }

  for (const c of table.cases.filter((x) => x.reject)) {
    it(`rejects ${c.file} (${c.rule})`, () => {
      const r = c.reject!;
      let error: unknown;
      try {
        parseBvh(read(c.file), c.options);
      } catch (e) {
        error = e;
      }
      expect(error).toBeInstanceOf(BvhError);
      const e = error as BvhError;
      expect({ kind: e.kind, line: e.line }).toEqual({ kind: r.kind, line: r.line });
      expect(e.reason).toContain(r.reason);
      expect(e.message).toBe(`line ${r.line}: ${e.reason}`);
      if (r.valueIndex !== undefined) expect(e.valueIndex).toBe(r.valueIndex);
      expect(e.excerpt.length).toBeLessThanOrEqual(60);
    });
  }
});
