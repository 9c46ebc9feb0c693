/**
 * `npm run random [-- --json] [--list] [--amp A] [--controls 4,6] [--seed S] [--edits N] [--clip NAME]`:
 * seeded random edits of the footpath method on the generated sample and every clip of
 * ../shared/mocap — what the fixed edits of `npm run quality` do not try: up to 4 handles moved
 * at once, by up to ±A of the path length each (default 0.1), N edits (default 25) per clip and
 * handle count. Per clip it counts the edits that keep every cycle's speed ratio in [0.9, 1.1]
 * (and, of all their cycles, those outside it),
 * that skate more than the input (+0.01 cm), that turn a joint faster between two frames than
 * the input ever does (and by more than 90°), that leave IK targets unreached, that turn the
 * body more than 90° within a stand (qualityEdits.standTurnSpread, on clips with one), whose
 * root path strays more than 5 cm (mean) from the edited curve (issue 4's path target), and
 * that the engine refuses with a typed error (a handle moved on in-place motion), and the ends
 * of the walk (the root's travel before the first cycle and after the last, as `npm run
 * quality`'s "ends ×src") that travel more than 10 % more or less than their source; it also
 * checks that every output is finite and re-parses. Not targets: a report of the edge cases.
 * `--list` prints every edit that misses one of those counts (clip, handles, moves, figures),
 * to trace.
 */
import { readFileSync, readdirSync } from 'node:fs';
import { resolve } from 'node:path';
import { analyzeMotion } from '../src/core/analysis/analyze';
import { parseBvh } from '../src/core/bvh/parse';
import { writeBvh } from '../src/core/bvh/write';
import type { HandleMove } from '../src/core/doc/types';
import { applyEdit } from '../src/core/edit/pipeline';
import { withRootTravel } from '../src/core/edit/travel';
import { DEFAULT_ANALYSIS_PARAMS } from '../src/core/gait/types';
import { inSpeedBand } from '../src/core/metrics/metrics';
import type { Motion } from '../src/core/motion/types';
import { generateSampleWalk } from '../src/core/sample/walk';
import { MOCAP, hasMocap, round, table } from './lib';
import { endTravelRatios, standTurnSpread } from './qualityEdits';

/** A body turned more than this (degrees) within a stand counts in the table. */
const STAND_TURN_DEG = 90;
/** Issue 4's path target: the output root path within 5 cm (mean) of the edited curve. */
const PATH_FIT_CM = 5;

function argValue(flag: string, fallback: string): string {
  const i = process.argv.indexOf(flag);
  return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}
const amp = Number(argValue('--amp', '0.1'));
const counts = argValue('--controls', '4,6').split(',').map(Number);
const editsPerCount = Number(argValue('--edits', '25'));
const clipFilter = argValue('--clip', '');
let seed = Number(argValue('--seed', '5'));
/** The same linear congruential generator as glibc's rand(): the runs repeat exactly. */
function random(): number {
  seed = (seed * 1103515245 + 12345) % 2147483648;
  return seed / 2147483648;
}

interface ClipTally {
  clip: string;
  edits: number;
  inBand: number;
  /** Output cycles (of every edit) and those whose speed ratio lies outside the band. */
  cycles: number;
  cyclesOff: number;
  withCycles: number;
  worstLnSum: number;
  skateAboveInput: number;
  stepAboveInput: number;
  stepAbove90: number;
  unreachable: number;
  /** Edits whose output root path lies more than PATH_FIT_CM (mean) from the edited curve. */
  fitOff: number;
  /** Edits of a clip with stands, and those turning the body over STAND_TURN_DEG in one. */
  withStands: number;
  standTurned: number;
  /** Ends measured (endTravelRatios not null), and those beyond ±10 % of their source. */
  ends: number;
  endsOff: number;
  /** Edits the engine refused with a typed error (in-place motion: no path to edit). */
  refused: number;
  failed: number;
}

function emptyTally(clip: string): ClipTally {
  return {
    clip,
    edits: 0,
    inBand: 0,
    cycles: 0,
    cyclesOff: 0,
    withCycles: 0,
    worstLnSum: 0,
    skateAboveInput: 0,
    stepAboveInput: 0,
    stepAbove90: 0,
    unreachable: 0,
    fitOff: 0,
    withStands: 0,
    standTurned: 0,
    ends: 0,
    endsOff: 0,
    refused: 0,
    failed: 0,
  };
}

function clips(): { name: string; motion: Motion }[] {
  const out = [{ name: 'sample', motion: generateSampleWalk().motion }];
  if (!hasMocap) {
    process.stderr.write(`note: ${MOCAP} not found; only the generated sample is edited\n`);
  } else {
    for (const file of readdirSync(MOCAP)
      .filter((f) => f.endsWith('.bvh'))
      .sort()) {
      const motion = parseBvh(readFileSync(resolve(MOCAP, file), 'utf8')).motion;
      out.push({ name: file.replace(/\.bvh$/, ''), motion });
    }
    // The in-place walk walked 6 times on a still floor (edit/travel.ts), as the editor opens it.
    const treadmill = out.find((c) => c.name === 'mixamo_walking_inplace');
    if (treadmill) {
      const { motion } = withRootTravel(analyzeMotion(treadmill.motion), { loops: 6 });
      out.push({
        name: 'mixamo_walking_inplace walked ×6',
        motion: parseBvh(writeBvh(motion)).motion,
      });
    }
  }
  return out.filter((c) => clipFilter === '' || c.name.includes(clipFilter));
}

const tallies: ClipTally[] = [];
const failures: string[] = [];
const listed: string[] = [];
const list = process.argv.includes('--list');
for (const { name, motion } of clips()) {
  const t = emptyTally(name);
  for (const controls of counts) {
    const analysis = analyzeMotion(motion, { ...DEFAULT_ANALYSIS_PARAMS, controls });
    const length = analysis.path.segmentLengths.reduce((a, b) => a + b, 0);
    for (let e = 0; e < editsPerCount; e++) {
      const moves: HandleMove[] = [];
      const used = new Set<number>();
      const k = 1 + Math.floor(random() * 4);
      for (let i = 0; i < k; i++) {
        const index = Math.floor(random() * controls);
        if (used.has(index)) continue;
        used.add(index);
        moves.push({
          index,
          dx: (random() * 2 - 1) * amp * length,
          dz: (random() * 2 - 1) * amp * length,
        });
      }
      t.edits++;
      try {
        const result = applyEdit(analysis, {
          v: 1,
          source: { kind: 'file', name, sha256: '0'.repeat(64) },
          method: 'footpath',
          params: analysis.params,
          moves,
        });
        if (!result.motion.data.every(Number.isFinite)) throw new Error('non-finite output');
        const back = parseBvh(writeBvh(result.motion)).motion;
        if (back.frameCount !== result.motion.frameCount) throw new Error('does not re-parse');
        const { input, output } = result.report.metrics;
        if (output.speedRatio) {
          const worst = Math.max(
            Math.abs(Math.log(output.speedRatio.min)),
            Math.abs(Math.log(output.speedRatio.max)),
          );
          t.withCycles++;
          t.worstLnSum += worst;
          if (inSpeedBand(output.speedRatio.min) && inSpeedBand(output.speedRatio.max)) t.inBand++;
        }
        for (const c of output.cycleSpeeds ?? []) {
          t.cycles++;
          if (!inSpeedBand(c.ratio)) t.cyclesOff++;
        }
        if (output.skate.meanCm > input.skate.meanCm + 0.01) t.skateAboveInput++;
        if (output.poseMaxDeltaDeg > input.poseMaxDeltaDeg + 1e-6) {
          t.stepAboveInput++;
          if (output.poseMaxDeltaDeg > 90) t.stepAbove90++;
        }
        if (output.reach.frames > 0) t.unreachable++;
        const fit = output.pathFidelity?.meanCm ?? 0;
        if (fit > PATH_FIT_CM) t.fitOff++;
        const standTurn = standTurnSpread(analysis, result.motion, result.report.frameMap);
        if (standTurn !== null) {
          t.withStands++;
          if (standTurn > STAND_TURN_DEG) t.standTurned++;
        }
        const missed: string[] = [];
        if (
          output.speedRatio &&
          !(inSpeedBand(output.speedRatio.min) && inSpeedBand(output.speedRatio.max))
        )
          missed.push(
            `cycles ${round(output.speedRatio.min, 3)}–${round(output.speedRatio.max, 3)} (${(output.cycleSpeeds ?? []).filter((c) => !inSpeedBand(c.ratio)).length} of ${output.cycleSpeeds?.length ?? 0} off)`,
          );
        if (output.skate.meanCm > input.skate.meanCm + 0.01)
          missed.push(
            `skate ${round(output.skate.meanCm, 3)} cm (input ${round(input.skate.meanCm, 3)})`,
          );
        if (output.poseMaxDeltaDeg > input.poseMaxDeltaDeg + 1e-6)
          missed.push(
            `joint step ${round(output.poseMaxDeltaDeg, 2)}° at ${output.poseMaxDeltaFrame} (input ${round(input.poseMaxDeltaDeg, 2)}°)`,
          );
        if (output.reach.frames > 0) missed.push(`IK unreached ${output.reach.frames}`);
        if (fit > PATH_FIT_CM) missed.push(`path fit ${round(fit, 2)} cm`);
        if (standTurn !== null && standTurn > STAND_TURN_DEG)
          missed.push(`stand turned ${round(standTurn, 1)}°`);
        if (list && missed.length > 0) {
          const shown = moves.map((m) => [m.index, round(m.dx, 2), round(m.dz, 2)]);
          listed.push(`${name} N=${controls} #${e} ${JSON.stringify(shown)}: ${missed.join('; ')}`);
        }
        for (const r of endTravelRatios(analysis, result.rootPath, result.report.frameMap)) {
          if (r === null) continue;
          t.ends++;
          if (Math.abs(r - 1) > 0.1) t.endsOff++;
        }
      } catch (error) {
        // An edit the engine refuses with a typed error is an answer, not a failure.
        if ((error as Error).name === 'EditError') {
          t.refused++;
          continue;
        }
        t.failed++;
        failures.push(`${name} N=${controls} ${JSON.stringify(moves)}: ${String(error)}`);
      }
    }
  }
  tallies.push(t);
}

const total = emptyTally('all');
for (const t of tallies) {
  for (const key of Object.keys(total) as (keyof ClipTally)[]) {
    if (key !== 'clip') total[key] += t[key];
  }
}

if (process.argv.includes('--json')) {
  process.stdout.write(
    JSON.stringify({
      amp,
      controls: counts,
      edits: editsPerCount,
      clips: tallies,
      total,
      failures,
      ...(list ? { listed } : {}),
    }) + '\n',
  );
} else {
  const header = [
    'clip',
    'edits',
    'cycles in band',
    'cycles off band',
    'mean worst |ln ratio|',
    'skate > input',
    'joint step > input (> 90°)',
    'IK unreached',
    `path fit > ${PATH_FIT_CM} cm`,
    `stand turned > ${STAND_TURN_DEG}°`,
    'ends off > 10 %',
    'refused',
    'failed',
  ];
  const line = (t: ClipTally) => [
    t.clip,
    t.edits,
    `${t.inBand}/${t.withCycles}`,
    `${t.cyclesOff}/${t.cycles}`,
    t.withCycles > 0 ? round(t.worstLnSum / t.withCycles, 4) : '-',
    t.skateAboveInput,
    `${t.stepAboveInput} (${t.stepAbove90})`,
    t.unreachable,
    t.fitOff,
    t.withStands > 0 ? `${t.standTurned}/${t.withStands}` : '-',
    `${t.endsOff}/${t.ends}`,
    t.refused,
    t.failed,
  ];
  process.stdout.write(
    `footpath, random edits: up to 4 handles by ±${amp} of the path, ${editsPerCount} edits per clip and handle count (${counts.join(', ')})\n\n`,
  );
  process.stdout.write(table([header, ...tallies.map(line), line(total)]) + '\n');
  for (const f of failures) process.stdout.write(`FAILED ${f}\n`);
  if (list) process.stdout.write(listed.map((l) => `\n${l}`).join('') + '\n');
}
if (total.failed > 0) process.exitCode = 1;
