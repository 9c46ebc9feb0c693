import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { BvhError, parseBvh, DEFAULT_PARSE_LIMITS } from '../../../../src/core/bvh';
import { CHANNEL_NAMES, type Motion } from '../../../../src/core/motion/types';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');
const HAVE_MOCAP = existsSync(MOCAP);
if (!HAVE_MOCAP) console.warn(`skipping BVH tests on real clips: ${MOCAP} is absent`);

/** The mocap README table: joints (+End Sites), channels, frames, frame time as written. */
const CLIPS: Record<
  string,
  { joints: number; endSites: number; channels: number; frames: number; frameTime: number }
> = {
  'cmu_16_11.bvh': { joints: 31, endSites: 7, channels: 96, frames: 534, frameTime: 0.008333 },
  'cmu_131_01.bvh': { joints: 31, endSites: 7, channels: 96, frames: 994, frameTime: 0.0083333 },
  'cmu_01_01.bvh': { joints: 31, endSites: 7, channels: 96, frames: 2752, frameTime: 0.0083333 },
  'cmu_141_16.bvh': { joints: 31, endSites: 7, channels: 96, frames: 299, frameTime: 0.008333 },
  'bandai2_walk_normal_001.bvh': {
    joints: 22,
    endSites: 5,
    channels: 132,
    frames: 273,
    frameTime: 0.0333333,
  },
  'bandai2_walk-turn-left_normal_001.bvh': {
    joints: 22,
    endSites: 5,
    channels: 132,
    frames: 102,
    frameTime: 0.0333333,
  },
  'bandai2_run_normal_001.bvh': {
    joints: 22,
    endSites: 5,
    channels: 132,
    frames: 68,
    frameTime: 0.0333333,
  },
  'mixamo_Walk-In-Circle.bvh': {
    joints: 65,
    endSites: 13,
    channels: 198,
    frames: 753,
    frameTime: 0.016667,
  },
  'mixamo_walking_inplace.bvh': {
    joints: 65,
    endSites: 13,
    channels: 294,
    frames: 31,
    frameTime: 0.033333,
  },
  'truebones_elephant_idle1.bvh': {
    joints: 40,
    endSites: 11,
    channels: 240,
    frames: 201,
    frameTime: 0.033333,
  },
};

const readClip = (file: string) => readFileSync(path.join(MOCAP, file), 'utf8');

/** Independent slow reader of the MOTION rows: split lines and blanks, Number() each token. */
function naiveRows(text: string): number[] {
  const lines = text.split(/\r\n|\n|\r/);
  const motion = lines.findIndex((l) => l.trim().toUpperCase() === 'MOTION');
  return lines
    .slice(motion + 3)
    .flatMap((l) => l.trim().split(/[ \t]+/))
    .filter((t) => t.length > 0)
    .map(Number);
}

function channelOrder(motion: Motion, j: number): string {
  return motion.skeleton.joints[j]!.channels.map((id) => CHANNEL_NAMES[id]![0]).join('');
}

function errorOf(fn: () => unknown): BvhError {
  try {
    fn();
  } catch (e) {
    if (e instanceof BvhError) return e;
    throw e;
  }
  throw new Error('expected a BvhError');
}

function expectSkeletonInvariants(motion: Motion): void {
  const { joints, endSites, order, channelCount } = motion.skeleton;
  let start = 0;
  joints.forEach((j, i) => {
    expect(j.parent).toBeLessThan(i);
    expect(j.channelStart).toBe(start);
    start += j.channels.length;
  });
  expect(channelCount).toBe(start);
  expect(order.length).toBe(joints.length + endSites.length);
  expect(order.filter((n) => n.kind === 'joint').map((n) => n.index)).toEqual(
    joints.map((_, i) => i),
  );
  expect(motion.data.length).toBe(motion.frameCount * channelCount);
  expect(motion.data.buffer.byteLength).toBe(motion.data.length * 8);
}

describe.skipIf(!HAVE_MOCAP)('parseBvh on every shared clip', () => {
  for (const [file, expected] of Object.entries(CLIPS)) {
    it(`reads ${file} as the README table says, values equal to Number() of each token`, () => {
      const text = readClip(file);
      const { motion, warnings } = parseBvh(text);
      const { skeleton } = motion;
      expect({
        joints: skeleton.joints.length,
        endSites: skeleton.endSites.length,
        channels: skeleton.channelCount,
        frames: motion.frameCount,
        frameTime: motion.frameTime,
      }).toEqual(expected);
      expect(warnings).toEqual([]);
      expectSkeletonInvariants(motion);
      const rows = naiveRows(text);
      expect(rows.length).toBe(motion.data.length);
      let mismatches = 0;
      for (let i = 0; i < rows.length; i++) if (!Object.is(rows[i], motion.data[i])) mismatches++;
      expect(mismatches).toBe(0);
    });
  }

  it('keeps each joint its own rotation order (cmu_131_01: 18 ZYX + 12 ZXY besides the root)', () => {
    const { motion } = parseBvh(readClip('cmu_131_01.bvh'));
    const orders = motion.skeleton.joints.slice(1).map((_, i) => channelOrder(motion, i + 1));
    expect(orders.filter((o) => o === 'ZYX').length).toBe(18);
    expect(orders.filter((o) => o === 'ZXY').length).toBe(12);
    expect(channelOrder(motion, 0)).toBe('XYZZYX');
  });

  it('counts 33 six-channel and 32 three-channel joints in mixamo_walking_inplace', () => {
    const { motion } = parseBvh(readClip('mixamo_walking_inplace.bvh'));
    const counts = motion.skeleton.joints.map((j) => j.channels.length);
    expect(counts.filter((n) => n === 6).length).toBe(33);
    expect(counts.filter((n) => n === 3).length).toBe(32);
  });

  it('keeps Mixamo names with the colon, and names End Sites after their joint', () => {
    const { motion } = parseBvh(readClip('mixamo_Walk-In-Circle.bvh'));
    expect(motion.skeleton.joints[0]!.name).toBe('mixamorig7:Hips');
    expect(motion.skeleton.joints[0]!.offset).toEqual([0, 99.793892, 0]);
    const head = motion.skeleton.joints.findIndex((j) => j.name === 'mixamorig7:HeadTop_End');
    expect(head).toBeGreaterThan(0);
    const end = motion.skeleton.endSites.find((e) => e.parent === head)!;
    expect(end.name).toBe('mixamorig7:HeadTop_End_End');
  });

  it('stores OFFSETs and position channels as read: no position-replaces-offset in the parser', () => {
    // Bandai: every joint has 6 channels; Hips's OFFSET and its position channels are separate.
    const { motion } = parseBvh(readClip('bandai2_walk_normal_001.bvh'));
    const hips = motion.skeleton.joints[1]!;
    expect(hips.name).toBe('Hips');
    expect(hips.offset).toEqual([-0.726466, 93.3139, -2.00062]);
    const spine = motion.skeleton.joints[2]!;
    expect(spine.offset).toEqual([15.7357, 0, 0]);
    // Spine's position channels repeat its OFFSET in the file; they are kept as values.
    const C = motion.skeleton.channelCount;
    const x = motion.data[5 * C + spine.channelStart]!;
    expect(Math.abs(x - 15.7357)).toBeLessThan(0.01);
  });

  it('records the line of each JOINT and End Site (cmu_01_01: ROOT on line 2)', () => {
    const text = readClip('cmu_01_01.bvh');
    const { motion } = parseBvh(text);
    const lines = text.split('\n');
    expect(motion.skeleton.joints[0]!.line).toBe(2);
    for (const j of motion.skeleton.joints) expect(lines[j.line - 1]).toContain(j.name);
    for (const e of motion.skeleton.endSites) expect(lines[e.line - 1]).toContain('End Site');
  });

  it('reads a clip with lone-CR line breaks the same as the original', () => {
    const text = readClip('cmu_16_11.bvh');
    const a = parseBvh(text).motion;
    const b = parseBvh(text.replace(/\r\n/g, '\r')).motion;
    expect(b.data).toEqual(a.data);
    expect(b.skeleton).toEqual(a.skeleton);
  });

  it('reports progress up to 1, in increasing steps', () => {
    const text = readClip('cmu_01_01.bvh');
    const rows = text.slice(text.indexOf('Frame Time'));
    const body = rows.slice(rows.indexOf('\n') + 1);
    const big = text.replace('Frames: 2752', 'Frames: 11008') + body + body + body; // ≈ 8 MB
    const seen: number[] = [];
    const { motion } = parseBvh(big, { onProgress: (f) => seen.push(f) });
    expect(motion.frameCount).toBe(11008);
    expect(seen.length).toBeGreaterThanOrEqual(2);
    expect(seen[seen.length - 1]).toBe(1);
    for (let i = 1; i < seen.length; i++) expect(seen[i]).toBeGreaterThan(seen[i - 1]!);
  });
});

/** A chain of `depth` joints, one rotation channel each, and `frames` rows. */
function chain(depth: number, frames = 1): string {
  const out: string[] = ['HIERARCHY'];
  for (let i = 0; i < depth; i++) {
    out.push(`${i === 0 ? 'ROOT' : 'JOINT'} j${i}`, '{', 'OFFSET 0 1 0', 'CHANNELS 1 Zrotation');
  }
  out.push('End Site', '{', 'OFFSET 0 1 0', '}');
  for (let i = 0; i < depth; i++) out.push('}');
  out.push('MOTION', `Frames: ${frames}`, 'Frame Time: 0.01');
  const row = new Array<string>(depth).fill('1.5').join(' ');
  for (let f = 0; f < frames; f++) out.push(row);
  return out.join('\n');
}

const SMALL = [
  'HIERARCHY',
  'ROOT Hips',
  '{',
  '  OFFSET 0 0 0',
  '  CHANNELS 3 Xposition Yposition Zposition',
  '  End Site',
  '  {',
  '    OFFSET 0 1 0',
  '  }',
  '}',
  'MOTION',
].join('\n');

describe('parseBvh limits and sizes', () => {
  it('reads a 10,000-deep chain with the default limits (no recursion)', () => {
    const { motion } = parseBvh(chain(10_000, 2));
    expect(motion.skeleton.joints.length).toBe(10_000);
    expect(motion.skeleton.joints[9999]!.parent).toBe(9998);
    expect(motion.skeleton.endSites[0]!.parent).toBe(9999);
    expect(motion.data.length).toBe(20_000);
  });

  it('refuses a chain deeper than maxDepth with a limit error on the offending line', () => {
    const e = errorOf(() => parseBvh(chain(30), { limits: { maxDepth: 20 } }));
    expect(e.kind).toBe('limit');
    // Joint 21 opens on line 2 + 20*4.
    expect(e.line).toBe(82);
    expect(DEFAULT_PARSE_LIMITS.maxDepth).toBeGreaterThanOrEqual(10_000);
  });

  it('does not allocate a lying Frames: count: it reports where the data ends', () => {
    const text = `${SMALL}\nFrames: 1000000000\nFrame Time: 0.01\n1 2 3\n4 5 6\n`;
    const e = errorOf(() => parseBvh(text));
    expect(e.kind).toBe('frames');
    expect(e.line).toBe(16);
    expect(e.reason).toContain('the data ends after 2 frames (last row on line 15)');
  });

  it('grows past the declared count by doubling and returns an exact-size buffer', () => {
    const rows = Array.from({ length: 1000 }, (_, f) => `${f} ${f + 0.5} -${f}`).join('\n');
    const { motion, warnings } = parseBvh(`${SMALL}\nFrames: 3\nFrame Time: 0.01\n${rows}`);
    expect(motion.frameCount).toBe(1000);
    expect(motion.data.buffer.byteLength).toBe(3000 * 8);
    expect(motion.data[999 * 3 + 1]).toBe(999.5);
    expect(warnings.map((w) => w.message)).toEqual([
      'line 17: 997 more frame rows than the declared Frames: 3; kept',
    ]);
  });

  it('applies maxValues while the rows grow, and up front when the text is that big', () => {
    const rows = Array.from({ length: 50 }, () => '1 2 3').join('\n');
    const limits = { maxValues: 100 };
    const grown = errorOf(() =>
      parseBvh(`${SMALL}\nFrames: 3\nFrame Time: 0.01\n${rows}`, { limits }),
    );
    expect(grown.kind).toBe('limit');
    // 33 rows = 99 values fit; the 34th row (line 14 + 33) does not.
    expect(grown.line).toBe(14 + 33);
    const declared = errorOf(() =>
      parseBvh(`${SMALL}\nFrames: 50\nFrame Time: 0.01\n${rows}`, { limits }),
    );
    expect(declared.kind).toBe('limit');
    expect(declared.line).toBe(12);
  });

  it('reads Frames: 0 as a skeleton with no data, and one frame without NaN', () => {
    const zero = parseBvh(`${SMALL}\nFrames: 0\nFrame Time: 0.01\n`).motion;
    expect(zero.frameCount).toBe(0);
    expect(zero.data.length).toBe(0);
    const one = parseBvh(`${SMALL}\nFrames: 1\nFrame Time: 0.01\n1 2 3`).motion;
    expect(Array.from(one.data)).toEqual([1, 2, 3]);
  });

  it('parses the first row with a number longer than the fast path exactly', () => {
    const long = '0.12345678901234567890123 123456789012345678901234567890 -1.7976931348623157e308';
    const { motion } = parseBvh(`${SMALL}\nFrames: 1\nFrame Time: 0.01\n${long}\n`);
    expect(Array.from(motion.data)).toEqual(long.split(' ').map(Number));
  });

  it('throws only BvhError, with the location in the message and a short excerpt', () => {
    const longLine = '1 2 ' + 'x'.repeat(500);
    const e = errorOf(() => parseBvh(`${SMALL}\nFrames: 1\nFrame Time: 0.01\n${longLine}\n`));
    expect(e.kind).toBe('number');
    expect(e.line).toBe(14);
    expect(e.valueIndex).toBe(2);
    expect(e.column).toBe(5);
    expect(e.message.startsWith('line 14: value 3 of 3:')).toBe(true);
    expect(e.excerpt.length).toBeLessThanOrEqual(60);
    expect(e.excerpt).toContain('xxx');
    expect(e).toBeInstanceOf(Error);
    expect(e.name).toBe('BvhError');
  });

  it('escapes control and bidi characters in messages and excerpts', () => {
    const e = errorOf(() => parseBvh(`HIERARCHY\nROOT a\u001b[31m\u202e\nOFFSET 0 0 0\n`));
    expect(e.kind).toBe('structure');
    expect(e.message.includes('\u001b') || e.message.includes('\u202e')).toBe(false);
    expect(e.message).toContain('\\u001b');
    const row = errorOf(() => parseBvh(`${SMALL}\nFrames: 1\nFrame Time: 1\n1 2 \u009b31m\n`));
    expect(row.kind).toBe('number');
    expect(row.excerpt).toBe('1 2 \ufffd31m');
    expect(row.reason).toContain('\\u009b');
  });

  it('keeps spaces inside a name but not around it', () => {
    const text = `HIERARCHY\nROOT \t Left Hip  Joint \t\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1\n5\n`;
    expect(parseBvh(text).motion.skeleton.joints[0]!.name).toBe('Left Hip  Joint');
  });
});
