/** `positions <clip> [--frames A:B] [--json|--csv]`: world positions of every joint and End Site. */
import { worldPositions } from '../core/motion/fk';
import { integerArg, parseArgs, single, UsageError } from './args';
import { loadClip, type Io } from './main';

export function runPositions(argv: readonly string[], io: Io): void {
  const args = parseArgs(argv, ['frames'], ['json', 'csv']);
  if (args.positionals.length !== 1) throw new UsageError('positions needs exactly one clip');
  if (args.flags.has('json') && args.flags.has('csv'))
    throw new UsageError('choose one of --json and --csv');
  const { motion } = loadClip(io, args.positionals[0]);
  const F = motion.frameCount;
  let start = 0;
  let end = F;
  const range = single(args, 'frames');
  if (range !== undefined) {
    const m = /^(\d*):(\d*)$/.exec(range);
    if (!m) throw new UsageError(`--frames: "${range}" is not A:B`);
    start = m[1] ? integerArg(m[1], '--frames start', 0, F) : 0;
    end = m[2] ? integerArg(m[2], '--frames end', 0, F) : F;
    if (end < start) throw new UsageError(`--frames: end ${end} is before start ${start}`);
  }
  const { skeleton } = motion;
  const names = skeleton.order.map((n) =>
    n.kind === 'joint' ? skeleton.joints[n.index].name : skeleton.endSites[n.index].name,
  );
  const K = names.length;
  // (end-start)×K×3, i = ((f-start)*K + k)*3, nodes in file order
  const positions = worldPositions(motion, start, end);
  const fmt = (x: number) => String(Number(x.toFixed(6)));
  if (args.flags.has('json')) {
    const frames = [];
    for (let f = start; f < end; f++) {
      const row: number[][] = [];
      for (let k = 0; k < K; k++) {
        const i = ((f - start) * K + k) * 3;
        row.push([
          Number(fmt(positions[i])),
          Number(fmt(positions[i + 1])),
          Number(fmt(positions[i + 2])),
        ]);
      }
      frames.push({ frame: f, positions: row });
    }
    io.out(JSON.stringify({ names, frames }) + '\n');
    return;
  }
  // CSV (default): one row per frame, x/y/z columns per node.
  const csvName = (name: string) =>
    /[",\n\r]/.test(name) ? `"${name.replace(/"/g, '""')}"` : name;
  const header = ['frame'];
  for (const name of names)
    header.push(csvName(`${name}.x`), csvName(`${name}.y`), csvName(`${name}.z`));
  const out: string[] = [header.join(',')];
  for (let f = start; f < end; f++) {
    const cells = [String(f)];
    const base = (f - start) * K * 3;
    for (let i = 0; i < K * 3; i++) cells.push(fmt(positions[base + i]));
    out.push(cells.join(','));
  }
  io.out(out.join('\n') + '\n');
}
