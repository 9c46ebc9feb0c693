import { existsSync, readdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseBvh, writeBvh } from '../../../../src/core/bvh';
import type { Motion, Skeleton } from '../../../../src/core/motion/types';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');
const HAVE_MOCAP = existsSync(MOCAP);
if (!HAVE_MOCAP) console.warn(`skipping BVH round trips on real clips: ${MOCAP} is absent`);
const CLIP_FILES = HAVE_MOCAP ? readdirSync(MOCAP).filter((f) => f.endsWith('.bvh')) : [];

/** The skeleton without source line numbers (a written file has its own layout). */
function shape(skeleton: Skeleton) {
  return {
    joints: skeleton.joints.map(({ line: _line, ...rest }) => rest),
    endSites: skeleton.endSites.map(({ line: _line, ...rest }) => rest),
    order: skeleton.order,
    channelCount: skeleton.channelCount,
  };
}

/** Bit-exact comparison, -0 included. */
function countDifferent(a: ArrayLike<number>, b: ArrayLike<number>): number {
  expect(a.length).toBe(b.length);
  let n = 0;
  for (let i = 0; i < a.length; i++) if (!Object.is(a[i], b[i])) n++;
  return n;
}

function expectSameMotion(a: Motion, b: Motion): void {
  expect(shape(b.skeleton)).toEqual(shape(a.skeleton));
  expect(b.frameCount).toBe(a.frameCount);
  expect(b.frameTime).toBe(a.frameTime);
  expect(countDifferent(a.data, b.data)).toBe(0);
}

const TWO_JOINTS = [
  'HIERARCHY',
  'ROOT Hips',
  '{',
  '\tOFFSET 0 0.000322201 0',
  '\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation',
  '\tJOINT Leg',
  '\t{',
  '\t\tOFFSET 0 -10 0',
  '\t\tCHANNELS 3 Zrotation Xrotation Yrotation',
  '\t\tEnd Site',
  '\t\t{',
  '\t\t\tOFFSET 0 -10 0',
  '\t\t}',
  '\t}',
  '}',
  'MOTION',
  'Frames: 2',
  'Frame Time: .0083333',
  '0 90 -0.0000 0.5 1.25 -7.125 10 0 0',
  '1 90 0 0 0 0 20 0.123456 -0.000001',
  '',
].join('\n');

describe.skipIf(!HAVE_MOCAP)('writeBvh round trip on every shared clip', () => {
  for (const file of CLIP_FILES) {
    it(`${file}: parse(write(m)) equals m exactly at the default precision and at full`, () => {
      const m = parseBvh(readFileSync(path.join(MOCAP, file), 'utf8')).motion;
      const text = writeBvh(m);
      const back = parseBvh(text);
      expect(back.warnings).toEqual([]);
      expectSameMotion(m, back.motion);
      expect(writeBvh(back.motion)).toBe(text);
      expectSameMotion(m, parseBvh(writeBvh(m, { precision: 'full' })).motion);
    });
  }
});

describe('writeBvh', () => {
  it('writes the exact layout: tabs, LF, names, channel orders, frame time, final newline', () => {
    const m = parseBvh(TWO_JOINTS).motion;
    const text = writeBvh(m);
    expect(text).not.toContain('\r');
    expect(text.endsWith(' -0.000001\n')).toBe(true);
    expect(text.split('\n').slice(0, 18)).toEqual([
      'HIERARCHY',
      'ROOT Hips',
      '{',
      '\tOFFSET 0 0.000322201 0',
      '\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation',
      '\tJOINT Leg',
      '\t{',
      '\t\tOFFSET 0 -10 0',
      '\t\tCHANNELS 3 Zrotation Xrotation Yrotation',
      '\t\tEnd Site',
      '\t\t{',
      '\t\t\tOFFSET 0 -10 0',
      '\t\t}',
      '\t}',
      '}',
      'MOTION',
      'Frames: 2',
      'Frame Time: 0.0083333',
    ]);
    // -0 keeps its sign; values keep their shortest form.
    expect(text.split('\n')[18]).toBe('0 90 -0 0.5 1.25 -7.125 10 0 0');
    expect(text.split('\n')[19]).toBe('1 90 0 0 0 0 20 0.123456 -0.000001');
  });

  it('rounds to `precision` decimals, keeping OFFSETs and frame time exact', () => {
    const m = parseBvh(TWO_JOINTS).motion;
    const text = writeBvh(m, { precision: 2 });
    const back = parseBvh(text).motion;
    expect(back.skeleton.joints[0]!.offset[1]).toBe(0.000322201);
    expect(back.frameTime).toBe(0.0083333);
    for (let i = 0; i < m.data.length; i++) {
      expect(Math.abs(back.data[i]! - m.data[i]!)).toBeLessThanOrEqual(0.005 + 1e-12);
    }
    expect(text.split('\n')[18]).toBe('0 90 -0 0.5 1.25 -7.13 10 0 0');
    // -0.000001 rounds to -0 (toFixed keeps the sign); 0.123456 to 0.12.
    expect(text.split('\n')[19]).toBe('1 90 0 0 0 0 20 0.12 -0');
  });

  it('prints big, tiny and boundary values exactly in full precision, rounded at precision 0', () => {
    const values = [
      999999999.999999,
      1e9 + 0.5,
      123456789.123456,
      -2147.483648,
      4294967.296001,
      1e15 / 1e6,
      2 ** 53 / 1e6,
      1e21,
      -1.7976931348623157e308,
      5e-324,
      1e-7,
      0.1 + 0.2,
      1 / 3,
      -0,
      0,
    ];
    const base = parseBvh(TWO_JOINTS).motion;
    const frames = Math.ceil(values.length / 9);
    const data = new Float64Array(frames * 9);
    data.set(values);
    const m: Motion = { ...base, frameCount: frames, data };
    expect(countDifferent(parseBvh(writeBvh(m, { precision: 'full' })).motion.data, data)).toBe(0);
    const whole = parseBvh(writeBvh(m, { precision: 0 })).motion.data;
    values.forEach((x, i) =>
      expect(Math.abs(whole[i]! - x)).toBeLessThanOrEqual(0.5 + Math.abs(x) * 2 ** -52),
    );
    const row = writeBvh(m, { precision: 0 }).split('\n')[18]!;
    expect(row.split(' ')[0]).toBe('1000000000');
    expect(row.split(' ')[3]).toBe('-2147');
  });

  it('writes several ROOTs, several End Sites per joint and joints in file order', () => {
    const text = [
      'HIERARCHY',
      'ROOT A',
      '{',
      'OFFSET 0 0 0',
      'CHANNELS 1 Xrotation',
      'JOINT B',
      '{',
      'OFFSET 1 0 0',
      'CHANNELS 1 Yrotation',
      'End Site',
      '{',
      'OFFSET 1 0 0',
      '}',
      'End Site',
      '{',
      'OFFSET 0 1 0',
      '}',
      '}',
      'JOINT C',
      '{',
      'OFFSET 0 0 1',
      'CHANNELS 0',
      '}',
      '}',
      'ROOT D',
      '{',
      'OFFSET 5 5 5',
      'CHANNELS 2 Zposition Zrotation',
      '}',
      'MOTION',
      'Frames: 1',
      'Frame Time: 0.5',
      '1 2 3 4',
    ].join('\n');
    const m = parseBvh(text).motion;
    expect(m.skeleton.joints.map((j) => j.parent)).toEqual([-1, 0, 0, -1]);
    const written = writeBvh(m);
    expect(written).toContain('\nROOT D\n');
    expect(written).toContain('\t\tCHANNELS 0\n');
    expectSameMotion(m, parseBvh(written).motion);
  });

  it('reads each joint’s columns through channelStart, whatever the stored column order', () => {
    const m = parseBvh(TWO_JOINTS).motion;
    const [hips, leg] = m.skeleton.joints;
    // Same motion with Leg's 3 columns stored before Hips's 6.
    const data = new Float64Array(m.data.length);
    for (let f = 0; f < m.frameCount; f++) {
      for (let k = 0; k < 3; k++) data[f * 9 + k] = m.data[f * 9 + 6 + k]!;
      for (let k = 0; k < 6; k++) data[f * 9 + 3 + k] = m.data[f * 9 + k]!;
    }
    const permuted: Motion = {
      ...m,
      data,
      skeleton: {
        ...m.skeleton,
        joints: [
          { ...hips!, channelStart: 3 },
          { ...leg!, channelStart: 0 },
        ],
      },
    };
    expect(countDifferent(parseBvh(writeBvh(permuted)).motion.data, m.data)).toBe(0);
  });

  it('does not change its input', () => {
    const m = parseBvh(TWO_JOINTS).motion;
    const data = m.data.slice();
    const skeleton = structuredClone(m.skeleton);
    writeBvh(m);
    writeBvh(m, { precision: 'full' });
    expect(countDifferent(m.data, data)).toBe(0);
    expect(m.skeleton).toEqual(skeleton);
  });

  it('refuses what it cannot write faithfully, with a RangeError', () => {
    const m = parseBvh(TWO_JOINTS).motion;
    const nan = m.data.slice();
    nan[4] = NaN;
    expect(() => writeBvh({ ...m, data: nan })).toThrow(/frame 0, channel 4: NaN/);
    expect(() => writeBvh({ ...m, data: m.data.subarray(1) })).toThrow(RangeError);
    expect(() => writeBvh({ ...m, frameTime: 0 })).toThrow(/frameTime/);
    expect(() => writeBvh(m, { precision: 21 })).toThrow(/precision/);
    const named = (name: string): Motion => ({
      ...m,
      skeleton: {
        ...m.skeleton,
        joints: [{ ...m.skeleton.joints[0]!, name }, m.skeleton.joints[1]!],
      },
    });
    expect(() => writeBvh(named('a\nROOT b'))).toThrow(/line break/);
    expect(() => writeBvh(named(' padded'))).toThrow(RangeError);
    expect(parseBvh(writeBvh(named('__proto__ : a/b [c]'))).motion.skeleton.joints[0]!.name).toBe(
      '__proto__ : a/b [c]',
    );
  });

  it('writes a 10,000-deep chain in linear size (indentation capped) and reads it back', () => {
    const depth = 10_000;
    const lines = ['HIERARCHY'];
    for (let i = 0; i < depth; i++) {
      lines.push(`${i ? 'JOINT' : 'ROOT'} j${i}`, '{', 'OFFSET 0 1 0', 'CHANNELS 1 Zrotation');
    }
    for (let i = 0; i < depth; i++) lines.push('}');
    lines.push('MOTION', 'Frames: 1', 'Frame Time: 0.01', new Array(depth).fill('2').join(' '));
    const m = parseBvh(lines.join('\n')).motion;
    const text = writeBvh(m);
    expect(text.length).toBeLessThan(6_000_000);
    expectSameMotion(m, parseBvh(text).motion);
  });
});
