/**
 * `edit <clip> (--edits edit.json | --move I:DX,DZ ...) [--method] [--controls N|auto] --out out.bvh
 * [--report report.json]` (design §6). --move takes the 0-based handle index and a displacement
 * in clip units; several --move options may be given.
 */
import { createHash } from 'node:crypto';
import { basename } from 'node:path';
import { analyzeMotion } from '../core/analysis/analyze';
import { parseBvh } from '../core/bvh/parse';
import { writeBvh } from '../core/bvh/write';
import { walkedOf } from '../core/doc/document';
import { validateDocument } from '../core/doc/validate';
import { METHODS, type EditDocument, type HandleMove, type Method } from '../core/doc/types';
import { applyEdit } from '../core/edit/pipeline';
import { EditError } from '../core/edit/errors';
import { canWalk, withRootTravel } from '../core/edit/travel';
import { fitControls } from '../core/edit/fit';
import { DEFAULT_ANALYSIS_PARAMS } from '../core/gait/types';
import { integerArg, numberArg, parseArgs, single, UsageError } from './args';
import { ClipError, loadClip, type Io } from './main';

export function parseMove(text: string): HandleMove {
  const m = /^([^:]+):([^,]+),(.+)$/.exec(text);
  if (!m) throw new UsageError(`--move: "${text}" is not I:DX,DZ`);
  return {
    index: integerArg(m[1], '--move index', 0, 63),
    dx: numberArg(m[2], '--move DX'),
    dz: numberArg(m[3], '--move DZ'),
  };
}

export function runEdit(argv: readonly string[], io: Io): void {
  const args = parseArgs(argv, ['edits', 'move', 'method', 'controls', 'out', 'report'], []);
  if (args.positionals.length !== 1) throw new UsageError('edit needs exactly one clip');
  const out = single(args, 'out');
  if (!out) throw new UsageError('edit needs --out out.bvh');
  const editsPath = single(args, 'edits');
  const moveTexts = args.values.get('move') ?? [];
  if (editsPath && moveTexts.length > 0)
    throw new UsageError('give either --edits or --move, not both');
  if (!editsPath && moveTexts.length === 0)
    throw new UsageError('edit needs --edits edit.json or at least one --move');

  const clipPath = args.positionals[0];
  const clip = loadClip(io, clipPath);
  const sha256 = createHash('sha256').update(io.readText(clipPath)).digest('hex');

  let doc: EditDocument;
  if (editsPath) {
    let json: unknown;
    try {
      json = JSON.parse(io.readText(editsPath));
    } catch (error) {
      throw new ClipError(
        `${editsPath}: not valid JSON (${error instanceof Error ? error.message : String(error)})`,
      );
    }
    doc = validateDocument(json);
  } else {
    const moves = moveTexts.map(parseMove);
    const seen = new Set<number>();
    for (const move of moves) {
      if (seen.has(move.index)) throw new UsageError(`--move: handle ${move.index} given twice`);
      seen.add(move.index);
    }
    doc = {
      v: 1,
      source: { kind: 'file', name: basename(clipPath), sha256 },
      method: 'footpath',
      params: DEFAULT_ANALYSIS_PARAMS,
      moves,
    };
  }
  const method = single(args, 'method');
  if (method !== undefined) {
    if (!METHODS.includes(method as Method))
      throw new UsageError(`--method: "${method}" is not one of ${METHODS.join(', ')}`);
    doc = { ...doc, method: method as Method };
  }
  // An edit of the clip walked on a still floor (its source's `walked`, as the editor's links
  // carry it): walk the clip given so first — through BVH text, as the editor and `travel`
  // do, so all three give the same output.
  const loops = walkedOf(doc.source);
  let motion = clip.motion;
  if (loops > 0) {
    try {
      // Analysed with the default parameters, as the editor walks a clip.
      const walked = withRootTravel(analyzeMotion(motion), { loops }).motion;
      motion = parseBvh(writeBvh(walked)).motion;
    } catch (error) {
      if (!(error instanceof EditError)) throw error;
      throw new ClipError(
        `${basename(clipPath)}: the edit is of it walked ×${loops} on a still floor: ${error.message}`,
      );
    }
    io.out(`source: walked ×${loops} on a still floor, ${motion.frameCount} frames\n`);
  }
  const controls = single(args, 'controls');
  // --controls auto: the fewest handles whose spline the walk follows (edit/fit.ts).
  const fit = controls === 'auto' ? fitControls(motion, doc.params) : null;
  if (fit !== null) {
    doc = { ...doc, params: { ...doc.params, controls: fit.controls } };
    io.out(
      `controls: auto → ${fit.controls} (root within ${fit.maxOffsetCm.toFixed(0)} cm of the spline${fit.withinTolerance ? '' : ', the closest up to 16'})\n`,
    );
  } else if (controls !== undefined)
    doc = {
      ...doc,
      params: { ...doc.params, controls: integerArg(controls, '--controls', 4, 64) },
    };
  const N = doc.params.controls;
  for (const move of doc.moves) {
    if (move.index >= N)
      throw new UsageError(
        `--move: handle ${move.index} does not exist (there are ${N}: 0..${N - 1})`,
      );
  }

  const analysis = fit !== null ? fit.analysis : analyzeMotion(motion, doc.params);
  let result;
  try {
    result = applyEdit(analysis, doc);
  } catch (error) {
    // An edit the engine refuses (in-place motion, a handle it does not have) is bad input.
    if (error instanceof EditError) {
      const hint =
        error.kind === 'noTravel' && canWalk(analysis)
          ? ' (`footpath travel` walks it on a still floor first)'
          : '';
      throw new ClipError(`${basename(clipPath)}: ${error.message}${hint}`);
    }
    throw error;
  }
  io.writeText(out, writeBvh(result.motion));
  const reportPath = single(args, 'report');
  if (reportPath) io.writeText(reportPath, JSON.stringify(result.report, null, 1) + '\n');
  const r = result.report;
  io.out(
    `${basename(out)}: ${r.method}, ${r.framesIn} → ${r.framesOut} frames, skate ${r.metrics.input.skate.meanCm.toFixed(2)} → ${r.metrics.output.skate.meanCm.toFixed(2)} cm/frame, ${r.ms.toFixed(1)} ms\n`,
  );
}
