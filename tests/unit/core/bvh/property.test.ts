/**
 * Property-based tests (issue 6): random valid skeletons and motions round-trip exactly through
 * write(full) → parse; random mutations of valid files only ever give a valid Motion or a
 * BvhError, quickly, with finite numbers.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import {
  BvhError,
  MAX_FRAME_TIME,
  MIN_FRAME_TIME,
  parseBvh,
  writeBvh,
} from '../../../../src/core/bvh';
import type { ChannelId, EndSite, Joint, Motion, NodeRef } from '../../../../src/core/motion/types';

interface Step {
  pop: number;
  end: boolean;
  name: string;
  channels: number[];
  offset: [number, number, number];
}

const finite = fc.double({ noNaN: true, noDefaultInfinity: true });
const smallish = fc.oneof(
  finite,
  fc.double({ min: -1000, max: 1000, noNaN: true }),
  fc.integer({ min: -360, max: 360 }),
);

/** Names the parser keeps exactly: no line break, no blanks around (anything else goes). */
const nameArb = fc
  .oneof(
    fc.constantFrom(
      '__proto__',
      'constructor',
      'prototype',
      'mixamorig7:Hips',
      'Left Up Leg',
      '{',
      '}',
      'End Site',
      'ROOT x',
      'a\tb',
      'Bíceps 日本',
      'x_End',
      '',
    ),
    fc.string({ unit: 'grapheme', maxLength: 10 }),
  )
  .filter((s) => !/[\r\n]/.test(s) && s === s.replace(/^[ \t]+|[ \t]+$/g, ''));

const stepArb: fc.Arbitrary<Step> = fc.record({
  pop: fc.nat({ max: 3 }),
  end: fc.boolean(),
  name: nameArb,
  channels: fc.shuffledSubarray([0, 1, 2, 3, 4, 5]),
  offset: fc.tuple(smallish, smallish, smallish),
});

/** Builds a skeleton in file (preorder) order from steps; pops close blocks before each node. */
function buildSkeleton(steps: Step[]) {
  const joints: Joint[] = [];
  const endSites: EndSite[] = [];
  const order: NodeRef[] = [];
  const open: number[] = [];
  let C = 0;
  steps.forEach((s, i) => {
    for (let k = 0; k < s.pop && open.length > 0; k++) open.pop();
    const parent = open.length > 0 ? open[open.length - 1]! : -1;
    if (s.end && parent >= 0) {
      order.push({ kind: 'end', index: endSites.length });
      endSites.push({ parent, offset: s.offset, name: joints[parent]!.name + '_End', line: 0 });
      return;
    }
    const channels = (i === 0 && s.channels.length === 0 ? [3] : s.channels) as ChannelId[];
    order.push({ kind: 'joint', index: joints.length });
    joints.push({ name: s.name, parent, offset: s.offset, channels, channelStart: C, line: 0 });
    C += channels.length;
    open.push(joints.length - 1);
  });
  return { joints, endSites, order, channelCount: C };
}

const motionArb: fc.Arbitrary<Motion> = fc
  .array(stepArb, { minLength: 1, maxLength: 12 })
  .map(buildSkeleton)
  .chain((skeleton) =>
    fc.nat({ max: 4 }).chain((frameCount) =>
      fc.record({
        skeleton: fc.constant(skeleton),
        frameCount: fc.constant(frameCount),
        frameTime: fc.double({ min: MIN_FRAME_TIME, max: MAX_FRAME_TIME, noNaN: true }),
        data: fc
          .array(smallish, {
            minLength: frameCount * skeleton.channelCount,
            maxLength: frameCount * skeleton.channelCount,
          })
          .map((a) => Float64Array.from(a)),
      }),
    ),
  );

function withoutLines(m: Motion) {
  return {
    joints: m.skeleton.joints.map(({ line: _l, ...rest }) => rest),
    endSites: m.skeleton.endSites.map(({ line: _l, ...rest }) => rest),
    order: m.skeleton.order,
    channelCount: m.skeleton.channelCount,
    frameCount: m.frameCount,
    frameTime: m.frameTime,
  };
}

function sameBits(a: Float64Array, b: Float64Array): boolean {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (!Object.is(a[i], b[i])) return false;
  return true;
}

describe('BVH round trip (property)', () => {
  it('write(full) → parse gives back the same motion, bit for bit', () => {
    fc.assert(
      fc.property(motionArb, (m) => {
        const text = writeBvh(m, { precision: 'full' });
        const back = parseBvh(text).motion;
        // Offsets compared with Object.is too (-0 must survive).
        expect(withoutLines(back)).toEqual(withoutLines(m));
        back.skeleton.joints.forEach((j, i) =>
          j.offset.forEach((x, k) =>
            expect(Object.is(x, m.skeleton.joints[i]!.offset[k])).toBe(true),
          ),
        );
        expect(sameBits(back.data, m.data)).toBe(true);
        expect(writeBvh(back, { precision: 'full' })).toBe(text);
      }),
      { numRuns: 250 },
    );
  });

  it('write(default 6 decimals) → parse is within 0.5e-6 (plus half an ulp) of every value', () => {
    fc.assert(
      fc.property(motionArb, (m) => {
        const back = parseBvh(writeBvh(m)).motion;
        expect(withoutLines(back)).toEqual(withoutLines(m));
        for (let i = 0; i < m.data.length; i++) {
          const x = m.data[i]!;
          expect(Math.abs(back.data[i]! - x)).toBeLessThanOrEqual(5e-7 + Math.abs(x) * 2 ** -52);
        }
      }),
      { numRuns: 150 },
    );
  });
});

// ------------------------------------------------------------------------------------------------
// Mutation fuzzing

const FIXTURES = path.resolve(__dirname, '../../../fixtures/bvh');
const SEEDS = ['ok_basic.bvh', 'ok_two_roots.bvh', 'ok_one_line_blocks.bvh', 'ok_crlf.bvh'].map(
  (f) => readFileSync(path.join(FIXTURES, f), 'utf8'),
);

const INJECT = fc.oneof(
  fc.constantFrom(
    '\u0000',
    '\r',
    '\n',
    '\r\n',
    '{',
    '}',
    ' ',
    '\t',
    '-',
    '.',
    'e',
    ',',
    '#',
    'nan',
    '1e999',
    '\ufeff',
    '\ufffd',
    '\ud800',
    'JOINT x\n{',
    'End Site',
    'CHANNELS 6',
    'OFFSET',
    'MOTION',
    'Frames: 99999999',
    '9'.repeat(40),
  ),
  fc.string({ unit: 'binary', maxLength: 4 }),
);

type Mutation = (text: string) => string;

const mutationArb: fc.Arbitrary<Mutation> = fc.oneof(
  fc
    .double({ min: 0, max: 1, noNaN: true })
    .map((u) => (t: string) => t.slice(0, Math.floor(u * t.length))),
  fc
    .nat()
    .map((i) => (t: string) => t.slice(0, i % (t.length + 1)) + t.slice((i % (t.length + 1)) + 1)),
  fc.nat().map((i) => (t: string) => {
    const lines = t.split('\n');
    lines.splice(i % lines.length, 1);
    return lines.join('\n');
  }),
  fc.nat().map((i) => (t: string) => {
    const lines = t.split('\n');
    const k = i % lines.length;
    lines.splice(k, 0, lines[k]!);
    return lines.join('\n');
  }),
  fc.tuple(fc.nat(), fc.nat()).map(([i, j]) => (t: string) => {
    const tokens = t.split(/([ \t\r\n]+)/);
    const a = (2 * i) % tokens.length;
    const b = (2 * j) % tokens.length;
    [tokens[a], tokens[b]] = [tokens[b]!, tokens[a]!];
    return tokens.join('');
  }),
  fc.tuple(fc.nat(), INJECT).map(([i, s]) => (t: string) => {
    const k = i % (t.length + 1);
    return t.slice(0, k) + s + t.slice(k);
  }),
  fc.tuple(fc.nat(), INJECT).map(([i, s]) => (t: string) => {
    const k = i % (t.length + 1);
    return t.slice(0, k) + s + t.slice(k + 1);
  }),
);

/** Valid inputs to mutate: the seed fixtures and random written motions. */
const seedArb = fc.oneof(
  fc.constantFrom(...SEEDS),
  motionArb.map((m) => writeBvh(m)),
);

/** Per-case time budget: these inputs are < 2 KB; a linear parser takes well under a millisecond. */
const BUDGET_MS = 500;

function checkOutcome(text: string): void {
  const t0 = performance.now();
  let result: ReturnType<typeof parseBvh> | undefined;
  let error: unknown;
  try {
    result = parseBvh(text);
  } catch (e) {
    error = e;
  }
  expect(performance.now() - t0).toBeLessThan(BUDGET_MS);
  if (error !== undefined) {
    expect(error).toBeInstanceOf(BvhError);
    const e = error as BvhError;
    const lines = text.split(/\r\n|\r|\n/).length;
    expect(e.line).toBeGreaterThanOrEqual(1);
    expect(e.line).toBeLessThanOrEqual(lines);
    expect(e.message).toBe(`line ${e.line}: ${e.reason}`);
    expect(e.excerpt.length).toBeLessThanOrEqual(60);
    return;
  }
  const { motion, warnings } = result!;
  const { joints, endSites, channelCount } = motion.skeleton;
  expect(joints.length).toBeGreaterThan(0);
  let start = 0;
  joints.forEach((j, i) => {
    expect(j.parent).toBeLessThan(i);
    expect(j.channelStart).toBe(start);
    start += j.channels.length;
    for (const x of j.offset) expect(Number.isFinite(x)).toBe(true);
  });
  for (const e of endSites) for (const x of e.offset) expect(Number.isFinite(x)).toBe(true);
  expect(channelCount).toBe(start);
  expect(motion.data.length).toBe(motion.frameCount * channelCount);
  for (const x of motion.data) expect(Number.isFinite(x)).toBe(true);
  expect(motion.frameTime).toBeGreaterThanOrEqual(MIN_FRAME_TIME);
  expect(motion.frameTime).toBeLessThanOrEqual(MAX_FRAME_TIME);
  for (const w of warnings) expect(w.message.startsWith(`line ${w.line}: `)).toBe(true);
  // Whatever was accepted can be written and read back the same.
  const again = parseBvh(writeBvh(motion, { precision: 'full' })).motion;
  expect(sameBits(again.data, motion.data)).toBe(true);
}

describe('BVH mutation fuzzing (property)', () => {
  it('mutated valid files give a valid Motion or a BvhError, fast, never a non-finite number', () => {
    fc.assert(
      fc.property(
        seedArb,
        fc.array(mutationArb, { minLength: 1, maxLength: 3 }),
        (seed, mutations) => {
          checkOutcome(mutations.reduce((t, m) => m(t), seed));
        },
      ),
      { numRuns: 1500 },
    );
  });

  it('random bytes decoded as text give a BvhError', () => {
    fc.assert(
      fc.property(fc.string({ unit: 'binary', maxLength: 200 }), (s) => checkOutcome(s)),
      { numRuns: 300 },
    );
  });
});
