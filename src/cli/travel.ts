/**
 * `travel <clip> [--loops K] --out out.bvh`: an in-place clip (a treadmill or "in place"
 * export) walked on a still floor — the root moved so the planted feet stand still, over K
 * repeats of a seamless cycle — ready for `edit`.
 */
import { basename } from 'node:path';
import { analyzeMotion } from '../core/analysis/analyze';
import { writeBvh } from '../core/bvh/write';
import { EditError } from '../core/edit/errors';
import { MAX_LOOPS, withRootTravel, type TravelResult } from '../core/edit/travel';
import { integerArg, parseArgs, single, UsageError } from './args';
import { ClipError, loadClip, type Io } from './main';

export function runTravel(argv: readonly string[], io: Io): void {
  const args = parseArgs(argv, ['loops', 'out'], []);
  if (args.positionals.length !== 1) throw new UsageError('travel needs exactly one clip');
  const out = single(args, 'out');
  if (out === undefined) throw new UsageError('travel needs --out out.bvh');
  const loopsArg = single(args, 'loops');
  const loops = loopsArg === undefined ? 1 : integerArg(loopsArg, '--loops', 1, MAX_LOOPS);
  const clip = loadClip(io, args.positionals[0]);
  const analysis = analyzeMotion(clip.motion);
  let result: TravelResult;
  try {
    result = withRootTravel(analysis, { loops });
  } catch (error) {
    if (error instanceof EditError) throw new ClipError(`${basename(clip.path)}: ${error.message}`);
    throw error;
  }
  io.writeText(out, writeBvh(result.motion));
  const seconds = result.motion.frameCount * result.motion.frameTime;
  const metres = (result.travel * analysis.cmPerUnit) / 100;
  io.out(
    `${basename(out)}: ${loops} loop${loops === 1 ? '' : 's'}, ${result.motion.frameCount} frames, ` +
      `the root travels ${metres.toFixed(2)} m (${(metres / seconds).toFixed(2)} m/s)\n`,
  );
}
