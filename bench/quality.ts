/**
 * `npm run quality [-- --json]`: a fixed set of edits on the generated sample and on every walking
 * clip of ../shared/mocap, with all three methods, and the design §5 metrics in one table.
 * Checks the issue-4 targets for `footpath` and marks each row pass/FAIL.
 */
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { analyzeMotion } from '../src/core/analysis/analyze';
import type { Analysis } from '../src/core/analysis/types';
import { parseBvh } from '../src/core/bvh/parse';
import { writeBvh } from '../src/core/bvh/write';
import { METHODS, type EditDocument, type Method } from '../src/core/doc/types';
import { fitControls } from '../src/core/edit/fit';
import { applyEdit } from '../src/core/edit/pipeline';
import { withRootTravel } from '../src/core/edit/travel';
import { DEFAULT_ANALYSIS_PARAMS } from '../src/core/gait/types';
import { directionFidelity, rootTrack } from '../src/core/metrics/direction';
import { inSpeedBand } from '../src/core/metrics/metrics';
import type { Motion } from '../src/core/motion/types';
import { generateSampleWalk } from '../src/core/sample/walk';
import { MOCAP, hasMocap, round, table } from './lib';
import {
  QUALITY_EDITS as EDITS,
  endTravelRatios,
  largestVelocityStep,
  standTurnSpread,
} from './qualityEdits';

const WALKING_CLIPS = [
  'cmu_16_11.bvh',
  'cmu_131_01.bvh',
  'bandai2_walk_normal_001.bvh',
  'bandai2_walk-turn-left_normal_001.bvh',
  'bandai2_run_normal_001.bvh',
  'mixamo_Walk-In-Circle.bvh',
];

interface Row {
  clip: string;
  edit: string;
  method: Method;
  framesIn: number;
  framesOut: number;
  lengthChangePct: number;
  skateInCm: number;
  skateOutCm: number;
  skateP95Cm: number;
  skateCmPerM: number;
  speedRatio: [number, number] | null;
  pathMeanCm: number | null;
  poseMaxDeg: number;
  inputPoseMaxDeg: number;
  unreachable: number;
  /** Largest frame-to-frame change of the root's (x, z) velocity, over the input's (not a target). */
  rootJerkVsInput: number;
  /** Root travel over the source's before the first cycle and after the last (endTravelRatios). */
  endTravel: [number | null, number | null];
  /**
   * Moving frames, and those whose root moves more than 60° off the source's direction turned
   * by the edit's heading change (metrics/direction.ts; not a target).
   */
  movingFrames: number;
  offDirection: number;
  /** Largest turn the edit adds to the body within a stand, degrees (standTurnSpread; null without stands). */
  standTurnDeg: number | null;
  ms: number;
  /** Measured with the handle count fitControls picks (`--controls auto`), not 4. */
  auto: boolean;
  checks?: Record<string, boolean>;
}

/** `--clip NAME` / `--edit NAME`: measure only the matching clips / edits (substring match). */
function argValue(flag: string): string | null {
  const i = process.argv.indexOf(flag);
  return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : null;
}
const clipFilter = argValue('--clip');
const editFilter = argValue('--edit');

function loadClips(): { name: string; motion: Motion }[] {
  const all = [
    { name: 'sample', file: '' },
    ...WALKING_CLIPS.map((file) => ({ name: file.replace(/\.bvh$/, ''), file })),
  ];
  const wanted = all.filter((c) => clipFilter === null || c.name.includes(clipFilter));
  const clips: { name: string; motion: Motion }[] = [];
  if (wanted.some((c) => c.name === 'sample'))
    clips.push({ name: 'sample', motion: generateSampleWalk().motion });
  if (!hasMocap) {
    process.stderr.write(`note: ${MOCAP} not found; only the generated sample is measured\n`);
    return clips;
  }
  for (const c of wanted)
    if (c.file)
      clips.push({
        name: c.name,
        motion: parseBvh(readFileSync(resolve(MOCAP, c.file), 'utf8')).motion,
      });
  // The in-place Mixamo walk walked 6 times on a still floor (edit/travel.ts), written and
  // re-read as the editor's "walk it on a still floor" opens it.
  const walked = 'mixamo_walking_inplace walked ×6';
  if (clipFilter === null || walked.includes(clipFilter)) {
    const treadmill = parseBvh(
      readFileSync(resolve(MOCAP, 'mixamo_walking_inplace.bvh'), 'utf8'),
    ).motion;
    const { motion } = withRootTravel(analyzeMotion(treadmill), { loops: 6 });
    clips.push({ name: walked, motion: parseBvh(writeBvh(motion)).motion });
  }
  return clips;
}

const rows: Row[] = [];
const identity: { clip: string; maxAbsDiff: number; reparsedMaxAbsDiff: number }[] = [];
/** Per clip, the edit report's warning that the root strays far from the handle spline. */
const poorFit: { clip: string; warning: string }[] = [];
const clipMotions = new Map<string, Motion>();

for (const { name, motion } of loadClips()) {
  clipMotions.set(name, motion);
  const analysis = analyzeMotion(motion);
  if (analysis.cycles.length === 0) {
    process.stderr.write(
      `note: ${name}: no cycles found, skipped (${analysis.warnings.join('; ')})\n`,
    );
    continue;
  }
  const base: Omit<EditDocument, 'moves' | 'method'> = {
    v: 1,
    source: { kind: 'file', name, sha256: '0'.repeat(64) },
    params: DEFAULT_ANALYSIS_PARAMS,
  };

  // Identity: nothing moved → same motion in memory, and the written BVH re-parses to the input.
  {
    const out = applyEdit(analysis, { ...base, method: 'footpath', moves: [] }).motion;
    let maxAbsDiff = out.frameCount === motion.frameCount ? 0 : Infinity;
    for (let i = 0; i < motion.data.length && maxAbsDiff < Infinity; i++)
      maxAbsDiff = Math.max(maxAbsDiff, Math.abs(out.data[i] - motion.data[i]));
    const reparsed = parseBvh(writeBvh(out)).motion;
    let reparsedMaxAbsDiff = 0;
    for (let i = 0; i < motion.data.length; i++)
      reparsedMaxAbsDiff = Math.max(
        reparsedMaxAbsDiff,
        Math.abs(reparsed.data[i] - motion.data[i]),
      );
    identity.push({ clip: name, maxAbsDiff, reparsedMaxAbsDiff });
    const fit = applyEdit(analysis, {
      ...base,
      method: 'footpath',
      moves: [],
    }).report.warnings.find((w) => w.includes('handle spline passes'));
    if (fit) poorFit.push({ clip: name, warning: fit });
  }

  measureEdits(name, analysis, base, false);
}

// The clips the fit warning names, again with the handle count `--controls auto` picks.
for (const { clip, motion } of poorFit.map((p) => ({
  clip: p.clip,
  motion: clipMotions.get(p.clip)!,
}))) {
  const fit = fitControls(motion, DEFAULT_ANALYSIS_PARAMS);
  const base: Omit<EditDocument, 'moves' | 'method'> = {
    v: 1,
    source: { kind: 'file', name: clip, sha256: '0'.repeat(64) },
    params: fit.analysis.params,
  };
  measureEdits(`${clip} N=${fit.controls}`, fit.analysis, base, true);
}

function measureEdits(
  name: string,
  analysis: Analysis,
  base: Omit<EditDocument, 'moves' | 'method'>,
  auto: boolean,
): void {
  const sourceTrack = rootTrack(analysis.motion, analysis.motionRoot);
  for (const edit of EDITS) {
    if (editFilter !== null && !edit.name.includes(editFilter)) continue;
    const moves = edit.moves(analysis);
    const byMethod = new Map<Method, Row>();
    for (const method of METHODS) {
      const result = applyEdit(analysis, { ...base, method, moves });
      const { report } = result;
      const m = report.metrics;
      const direction = directionFidelity(
        sourceTrack,
        rootTrack(result.motion, analysis.motionRoot),
        report.frameMap,
        analysis.legLength,
        analysis.motion.frameTime,
      );
      const before = report.segments.reduce((s, x) => s + x.lengthBefore, 0);
      const after = report.segments.reduce((s, x) => s + x.lengthAfter, 0);
      const row: Row = {
        clip: name,
        auto,
        edit: edit.name,
        method,
        framesIn: report.framesIn,
        framesOut: report.framesOut,
        lengthChangePct: round(((after - before) / before) * 100, 1),
        skateInCm: round(m.input.skate.meanCm, 3),
        skateOutCm: round(m.output.skate.meanCm, 3),
        skateP95Cm: round(m.output.skate.p95Cm, 3),
        skateCmPerM: round(m.output.skate.cmPerMetre, 2),
        speedRatio: m.output.speedRatio
          ? [round(m.output.speedRatio.min, 3), round(m.output.speedRatio.max, 3)]
          : null,
        pathMeanCm: m.output.pathFidelity ? round(m.output.pathFidelity.meanCm, 2) : null,
        poseMaxDeg: round(m.output.poseMaxDeltaDeg, 2),
        inputPoseMaxDeg: round(m.input.poseMaxDeltaDeg, 2),
        unreachable: m.output.reach.frames,
        rootJerkVsInput: round(
          largestVelocityStep(result.rootPath) /
            Math.max(1e-12, largestVelocityStep(analysis.path.points)),
          2,
        ),
        endTravel: endTravelRatios(analysis, result.rootPath, report.frameMap).map((x) =>
          x === null ? null : round(x, 2),
        ) as [number | null, number | null],
        movingFrames: direction.moving,
        offDirection: direction.off,
        standTurnDeg: ((x) => (x === null ? null : round(x, 1)))(
          standTurnSpread(analysis, result.motion, report.frameMap),
        ),
        ms: round(report.ms, 1),
      };
      byMethod.set(method, row);
      rows.push(row);
    }
    const fp = byMethod.get('footpath')!;
    const naive = byMethod.get('naive')!;
    fp.checks = {
      skateBelowInput: fp.skateOutCm <= fp.skateInCm + 1e-9,
      skateFifthOfNaive: fp.skateOutCm <= naive.skateOutCm / 5 + 1e-9,
      speedRatioIn10pct:
        fp.speedRatio === null || (inSpeedBand(fp.speedRatio[0]) && inSpeedBand(fp.speedRatio[1])),
      seamsWithinInput: fp.poseMaxDeg <= fp.inputPoseMaxDeg + 1e-6,
      pathWithin5cm: fp.pathMeanCm === null || fp.pathMeanCm <= 5,
    };
  }
}

if (process.argv.includes('--json')) {
  process.stdout.write(JSON.stringify({ rows, identity, poorFit }) + '\n');
} else {
  const header = [
    'clip',
    'edit',
    'method',
    'frames',
    'len Δ%',
    'skate in→out cm',
    'p95',
    'cm/m',
    'speed ratio',
    'path cm',
    'max Δrot° (in)',
    'IK miss',
    'root Δv ×in',
    'ends ×src',
    'off-dir',
    'stand turn°',
    'ms',
    'targets',
  ];
  const body = rows.map((r) => [
    r.clip,
    r.edit,
    r.method,
    `${r.framesIn}→${r.framesOut}`,
    r.lengthChangePct,
    `${r.skateInCm}→${r.skateOutCm}`,
    r.skateP95Cm,
    r.skateCmPerM,
    r.speedRatio ? `${r.speedRatio[0]}–${r.speedRatio[1]}` : '-',
    r.pathMeanCm ?? '-',
    `${r.poseMaxDeg} (${r.inputPoseMaxDeg})`,
    r.unreachable,
    r.rootJerkVsInput,
    r.endTravel.map((x) => x ?? '-').join('/'),
    `${r.offDirection}/${r.movingFrames}`,
    r.standTurnDeg ?? '-',
    r.ms,
    r.checks
      ? Object.values(r.checks).every(Boolean)
        ? 'pass'
        : 'FAIL: ' +
          Object.entries(r.checks)
            .filter(([, ok]) => !ok)
            .map(([k]) => k)
            .join(',')
      : '',
  ]);
  process.stdout.write(table([header, ...body]) + '\n\nidentity (no handle moved, footpath):\n');
  process.stdout.write(
    table([
      ['clip', 'max |Δ| in memory', 'max |Δ| after write→parse'],
      ...identity.map((i) => [i.clip, i.maxAbsDiff, i.reparsedMaxAbsDiff]),
    ]) + '\n',
  );
  for (const p of poorFit) process.stdout.write(`\nnote: ${p.clip}: ${p.warning}`);
  if (poorFit.length > 0) process.stdout.write('\n');
  const meeting = (auto: boolean) => {
    const checked = rows.filter((r) => r.checks && r.auto === auto);
    const ok = checked.filter((r) => Object.values(r.checks!).every(Boolean)).length;
    return `${ok} of ${checked.length}`;
  };
  process.stdout.write(`\nfootpath rows meeting every target: ${meeting(false)} (4 handles)\n`);
  if (rows.some((r) => r.auto))
    process.stdout.write(
      `flagged clips again with --controls auto (rows "clip N=…"): ${meeting(true)}\n`,
    );
}
