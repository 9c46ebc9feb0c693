import { describe, expect, it } from 'vitest';
import { main, type Io } from '../../../src/cli/main';
import { parseBvh } from '../../../src/core/bvh/parse';
import { sampleBvhText } from '../../../src/core/sample/walk';
import { writeBvh } from '../../../src/core/bvh/write';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../src/core/gait/types';
import { inPlaceWalk } from '../core/edit/fixtures';

/** An in-memory file system and captured stdout/stderr. */
function fakeIo(files: Record<string, string>) {
  const out: string[] = [];
  const err: string[] = [];
  const io: Io = {
    out: (t) => out.push(t),
    err: (t) => err.push(t),
    readText: (p) => {
      if (!(p in files)) throw Object.assign(new Error('ENOENT'), { code: 'ENOENT' });
      return files[p];
    },
    writeText: (p, t) => {
      files[p] = t;
    },
  };
  return { io, out, err, files };
}

const sample = sampleBvhText();

describe('cli', () => {
  it('info --json reports the sample clip in the design §6 shape', async () => {
    const { io, out } = fakeIo({ 'walk.bvh': sample });
    expect(await main(['info', 'walk.bvh', '--json'], io)).toBe(0);
    const info = JSON.parse(out.join(''));
    expect(info.frames).toBe(740);
    expect(info.motionRoot).toBe('Hips');
    expect(info.jointNames[0]).toBe('Hips');
    expect(info.feet.left.ankle).toBe('LeftFoot');
    expect(info.controls.map((c: { frame: number }) => c.frame)).toHaveLength(4);
    expect(info.segments).toHaveLength(3);
    expect(info.cycles.length).toBeGreaterThan(3);
    expect(info.lambdaMean).toBeGreaterThan(0);
    expect(info.contacts.left.length).toBeGreaterThan(3);
    // The sample walks along its 4-point spline: auto keeps 4, with the same offset.
    expect(info.splineFit.autoControls).toBe(4);
    expect(info.splineFit.maxOffsetCm).toBe(info.splineFit.autoMaxOffsetCm);
    expect(info.splineFit.maxOffsetCm).toBeLessThan(0.2 * info.legLength * info.cmPerUnit);
  });

  it('a bad file exits 2 with one stderr line naming the file, line and reason', async () => {
    const lines = sample.split('\n');
    const firstFrame = lines.findIndex((l) => l.startsWith('Frame Time')) + 1;
    lines[firstFrame] = lines[firstFrame].replace(/\S+$/, '1,5');
    const broken = lines.join('\n');
    const { io, err } = fakeIo({ 'bad.bvh': broken });
    expect(await main(['info', 'bad.bvh'], io)).toBe(2);
    const text = err.join('');
    expect(text.trim().split('\n')).toHaveLength(1);
    expect(text).toMatch(/bad\.bvh: .*line \d+/);
    expect(text).not.toMatch(/at .*\.ts:\d+/);
  });

  it('a missing file and unknown options exit 2', async () => {
    const { io, err } = fakeIo({});
    expect(await main(['info', 'nope.bvh'], io)).toBe(2);
    expect(err.join('')).toMatch(/nope\.bvh: cannot read file/);
    expect(await main(['info', 'nope.bvh', '--bogus'], io)).toBe(2);
    expect(await main(['frobnicate'], io)).toBe(2);
  });

  it('edit of an in-place clip exits 2 with one line: no path to edit, nothing written', async () => {
    const { io, err, files } = fakeIo({ 'treadmill.bvh': writeBvh(inPlaceWalk()) });
    expect(await main(['edit', 'treadmill.bvh', '--move', '1:30,0', '--out', 'out.bvh'], io)).toBe(
      2,
    );
    expect(err.join('').trim()).toMatch(
      /^footpath: treadmill\.bvh: handle 1: .*in place.*no path to edit \(`footpath travel` walks it on a still floor first\)$/,
    );
    expect('out.bvh' in files).toBe(false);
  });

  it('travel walks an in-place clip on a still floor; a clip that travels exits 2', async () => {
    const { io, out, err, files } = fakeIo({
      'treadmill.bvh': writeBvh(inPlaceWalk()),
      'walk.bvh': sample,
    });
    expect(await main(['travel', 'treadmill.bvh', '--out', 'walked.bvh'], io)).toBe(0);
    expect(out.join('')).toMatch(/^walked\.bvh: 1 loop, 740 frames, the root travels 1\d\.\d\d m/);
    expect(parseBvh(files['walked.bvh']).motion.frameCount).toBe(740);
    expect(await main(['travel', 'walk.bvh', '--out', 'x.bvh'], io)).toBe(2);
    expect(err.join('')).toMatch(/walk\.bvh: the clip travels already/);
    expect(await main(['travel', 'treadmill.bvh', '--loops', '0', '--out', 'x.bvh'], io)).toBe(2);
    expect('x.bvh' in files).toBe(false);
  });

  it('edit --edits of a walked clip (source.walked, as editor links carry it) walks the clip given first', async () => {
    const treadmill = writeBvh(inPlaceWalk());
    const doc = (walked: number) =>
      JSON.stringify({
        v: 1,
        source: { kind: 'file', name: 'treadmill.bvh', sha256: '0'.repeat(64), walked },
        method: 'footpath',
        params: DEFAULT_ANALYSIS_PARAMS,
        moves: [{ index: 2, dx: 40, dz: -30 }],
      });
    const { io, out, err, files } = fakeIo({
      'treadmill.bvh': treadmill,
      'e1.json': doc(1),
      'e2.json': doc(2),
    });
    const args = (edits: string) => [
      'edit',
      'treadmill.bvh',
      '--edits',
      edits,
      '--out',
      'out.bvh',
      '--report',
      'r.json',
    ];
    expect(await main(args('e1.json'), io)).toBe(0);
    expect(out.join('')).toMatch(/^source: walked ×1 on a still floor, 740 frames\n/);
    const report = JSON.parse(files['r.json']);
    expect(report.framesIn).toBe(740);
    expect(report.controls[2].after[0] - report.controls[2].before[0]).toBeCloseTo(40, 9);
    // The same edit of the walk done by hand, `travel` then `edit --move`.
    expect(await main(['travel', 'treadmill.bvh', '--out', 'walked.bvh'], io)).toBe(0);
    const byHand = ['edit', 'walked.bvh', '--move', '2:40,-30', '--out', 'hand.bvh'];
    expect(await main(byHand, io)).toBe(0);
    expect(files['out.bvh']).toBe(files['hand.bvh']);
    // Twice: not a seamless cycle, so it cannot be walked twice; exit 2, nothing written.
    delete files['out.bvh'];
    expect(await main(args('e2.json'), io)).toBe(2);
    expect(err.join('')).toMatch(/treadmill\.bvh: the edit is of it walked ×2 on a still floor: /);
    expect('out.bvh' in files).toBe(false);
  });

  it('positions --csv writes one row per frame with x/y/z per node in file order', async () => {
    const { io, out } = fakeIo({ 'walk.bvh': sample });
    expect(await main(['positions', 'walk.bvh', '--frames', '10:13', '--csv'], io)).toBe(0);
    const lines = out.join('').trim().split('\n');
    expect(lines).toHaveLength(4);
    const motion = parseBvh(sample).motion;
    const nodes = motion.skeleton.order.length;
    expect(lines[0].split(',')).toHaveLength(1 + nodes * 3);
    expect(lines[0].startsWith('frame,Hips.x,Hips.y,Hips.z')).toBe(true);
    expect(lines[1].split(',')[0]).toBe('10');
  });

  it('positions --json of frame 0 puts the root at its channel position', async () => {
    const { io, out } = fakeIo({ 'walk.bvh': sample });
    expect(await main(['positions', 'walk.bvh', '--frames', '0:1', '--json'], io)).toBe(0);
    const json = JSON.parse(out.join(''));
    const motion = parseBvh(sample).motion;
    expect(json.names).toHaveLength(motion.skeleton.order.length);
    const [x, y, z] = json.frames[0].positions[0];
    expect(x).toBeCloseTo(motion.data[0], 5);
    expect(y).toBeCloseTo(motion.data[1], 5);
    expect(z).toBeCloseTo(motion.data[2], 5);
  });

  it('edit --move writes a BVH with the same hierarchy and a report', async () => {
    const { io, files } = fakeIo({ 'walk.bvh': sample });
    const code = await main(
      [
        'edit',
        'walk.bvh',
        '--move',
        '1:0,-40',
        '--move',
        '2:0,-30',
        '--out',
        'out.bvh',
        '--report',
        'r.json',
      ],
      io,
    );
    expect(code).toBe(0);
    const input = parseBvh(sample).motion;
    const output = parseBvh(files['out.bvh']).motion;
    expect(output.skeleton.joints.map((j) => j.name)).toEqual(
      input.skeleton.joints.map((j) => j.name),
    );
    expect(output.skeleton.joints.map((j) => j.channels)).toEqual(
      input.skeleton.joints.map((j) => j.channels),
    );
    expect(output.frameTime).toBe(input.frameTime);
    const report = JSON.parse(files['r.json']);
    expect(report.method).toBe('footpath');
    expect(report.framesIn).toBe(740);
    expect(report.framesOut).toBe(output.frameCount);
    expect(report.frameMap).toHaveLength(output.frameCount);
    expect(report.controls[1].after[1]).toBeCloseTo(report.controls[1].before[1] - 40, 6);
    expect(report.segments).toHaveLength(3);
    expect(report.metrics.output.skate.meanCm).toBeGreaterThanOrEqual(0);
  });

  it('edit --controls auto picks the handle count and says which', async () => {
    const { io, files, out } = fakeIo({ 'walk.bvh': sample });
    const code = await main(
      [
        'edit',
        'walk.bvh',
        '--controls',
        'auto',
        '--move',
        '3:0,-40',
        '--out',
        'o.bvh',
        '--report',
        'r.json',
      ],
      io,
    );
    expect(code).toBe(0);
    // The sample follows its 4-point spline (paper experiment): auto keeps 4.
    expect(out.join('')).toMatch(/controls: auto → 4 \(root within \d+ cm of the spline\)/);
    expect(JSON.parse(files['r.json']).controls).toHaveLength(4);
    expect(
      await main(
        ['edit', 'walk.bvh', '--controls', 'many', '--move', '1:1,1', '--out', 'o.bvh'],
        io,
      ),
    ).toBe(2);
  });

  it('edit rejects a handle that does not exist and a malformed --move', async () => {
    const { io, err } = fakeIo({ 'walk.bvh': sample });
    expect(await main(['edit', 'walk.bvh', '--move', '7:1,1', '--out', 'o.bvh'], io)).toBe(2);
    expect(err.join('')).toMatch(/handle 7 does not exist/);
    expect(await main(['edit', 'walk.bvh', '--move', '1:1;1', '--out', 'o.bvh'], io)).toBe(2);
    expect(await main(['edit', 'walk.bvh', '--move', '1:nan,1', '--out', 'o.bvh'], io)).toBe(2);
  });
});
