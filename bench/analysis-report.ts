/**
 * `npx tsx bench/analysis-report.ts [--timeline clip] [--step n]`: the gait analysis of the
 * generated sample and of every shared clip — contacts per foot, cycles (general / special),
 * λ mean in cm, and for the sample the largest event error against its ground truth. Ends
 * with the time of the whole analysis of cmu_01_01 against one full FK pass.
 *
 * `--timeline clip` prints, for every `step`-th frame of that clip, heel and toe height above
 * their rest level and speed (leg lengths, leg lengths per second) with the detected
 * contacts: what the contact counts in tests/unit/core/analysis were checked against.
 * `--strip clip` prints the same compressed, 100 frames a line: per foot, the lower of heel
 * and toe as `_` on the floor and still, `,` on the floor and slow, `~` on the floor and
 * fast, `o` a little up and still, `-` a little up, `=` up, `^` high; under it the detected
 * contact (L / R).
 */
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { analyzeMotion } from '../src/core/analysis/analyze';
import type { Analysis } from '../src/core/analysis/types';
import { parseBvh } from '../src/core/bvh/parse';
import { restLevels } from '../src/core/gait/contacts';
import type { Interval } from '../src/core/gait/types';
import { forwardKinematics } from '../src/core/motion/fk';
import { poseFromMotion } from '../src/core/motion/pose';
import type { Motion } from '../src/core/motion/types';
import { generateSampleWalk } from '../src/core/sample/walk';
import { MOCAP, hasMocap, median, round, sample, table } from './lib';

const CLIPS = [
  'cmu_16_11',
  'cmu_131_01',
  'cmu_01_01',
  'cmu_141_16',
  'bandai2_walk_normal_001',
  'bandai2_walk-turn-left_normal_001',
  'bandai2_run_normal_001',
  'mixamo_Walk-In-Circle',
  'mixamo_walking_inplace',
  'truebones_elephant_idle1',
];

function load(name: string): Motion {
  return parseBvh(readFileSync(resolve(MOCAP, `${name}.bvh`), 'utf8')).motion;
}

function row(name: string, a: Analysis, extra: string): (string | number)[] {
  const general = a.cycles.filter((c) => c.general).length;
  return [
    name,
    a.motion.frameCount,
    a.contacts ? a.contacts.left.intervals.length : '-',
    a.contacts ? a.contacts.right.intervals.length : '-',
    `${general} / ${a.cycles.length - general}`,
    a.lambda === null ? '-' : round(a.lambda * a.cmPerUnit, 1),
    extra,
    a.warnings.map((w) => w.slice(0, 60)).join(' | '),
  ];
}

const rows: (string | number)[][] = [
  [
    'clip',
    'frames',
    'L contacts',
    'R contacts',
    'cycles G / S',
    'λ mean cm',
    'vs truth',
    'warnings',
  ],
];

const walk = generateSampleWalk();
const sampleAnalysis = analyzeMotion(walk.motion);
let worst = 0;
const truthEvents = walk.truth.events;
const sameShape =
  truthEvents.length === sampleAnalysis.events.length &&
  truthEvents.every(
    (t, i) => t.side === sampleAnalysis.events[i].side && t.kind === sampleAnalysis.events[i].kind,
  );
truthEvents.forEach((t, i) => {
  worst = Math.max(worst, Math.abs((sampleAnalysis.events[i]?.frame ?? Infinity) - t.frame));
});
const lambdaError =
  sampleAnalysis.lambda === null
    ? Infinity
    : Math.abs(sampleAnalysis.lambda - walk.truth.lambdaMean) / walk.truth.lambdaMean;
const hop = walk.truth.hop;
const hopCycles = hop
  ? sampleAnalysis.cycles.filter((c) => c.start < hop[1] && c.end > hop[0]).length
  : 0;
rows.push(
  row(
    'sample (generated)',
    sampleAnalysis,
    `${sameShape ? '' : 'EVENT MISMATCH '}max event error ${worst} frames, ` +
      `cycles ${sampleAnalysis.cycles.length}/${walk.truth.cycles.length}, ` +
      `λ error ${round(lambdaError * 100, 3)} %, hop cycles ${hopCycles}`,
  ),
);

const analyses = new Map<string, Analysis>();
if (hasMocap) {
  for (const name of CLIPS) {
    const a = analyzeMotion(load(name));
    analyses.set(name, a);
    rows.push(row(name, a, ''));
  }
}
console.log(table(rows));
if (!hasMocap) console.log(`(shared clips skipped: ${MOCAP} not found)`);

if (hasMocap) {
  const motion = load('cmu_01_01');
  const analysisMs = median(sample(() => analyzeMotion(motion), 3, 1000));
  // One full FK pass from the clip = Euler→quat conversion + FK of every joint (bench/run.ts).
  const fkMs = median(
    sample(
      () => forwardKinematics(motion.skeleton, poseFromMotion(motion), 0, motion.frameCount),
      3,
      1000,
    ),
  );
  const pose = poseFromMotion(motion);
  const fkOnlyMs = median(
    sample(() => forwardKinematics(motion.skeleton, pose, 0, motion.frameCount), 3, 1000),
  );
  console.log(
    `\ncmu_01_01 (${motion.frameCount} frames): whole analysis ${round(analysisMs)} ms; ` +
      `one full FK pass (Euler→quat + FK) ${round(fkMs)} ms, of which FK alone ` +
      `${round(fkOnlyMs)} ms; ratio ${round(analysisMs / fkMs)}`,
  );
}

const timelineAt = process.argv.indexOf('--timeline');
if (timelineAt > 0) {
  const name = process.argv[timelineAt + 1];
  const stepAt = process.argv.indexOf('--step');
  const step = stepAt > 0 ? Math.max(1, Number(process.argv[stepAt + 1])) : 1;
  const a = name === 'sample' ? sampleAnalysis : (analyses.get(name) ?? analyzeMotion(load(name)));
  printTimeline(name, a, step);
}

const stripAt = process.argv.indexOf('--strip');
if (stripAt > 0) {
  const name = process.argv[stripAt + 1];
  const stepAt = process.argv.indexOf('--step');
  const step = stepAt > 0 ? Math.max(1, Number(process.argv[stepAt + 1])) : 1;
  const a = name === 'sample' ? sampleAnalysis : (analyses.get(name) ?? analyzeMotion(load(name)));
  printStrip(name, a, step);
}

function printStrip(name: string, a: Analysis, step: number): void {
  if (!a.contacts) return;
  const P = a.footPositions;
  const F = a.motion.frameCount;
  const dt = a.motion.frameTime;
  const leg = a.legLength;
  const levels = restLevels(P, F, a.firstFrame ?? 0, Infinity);
  const on = (iv: readonly Interval[], f: number) => iv.some(([s, e]) => f >= s && f < e);
  const symbol = (f: number, k0: number): string => {
    const heel = (P[(f * 4 + k0) * 3 + 1] - levels[k0]) / leg;
    const toe = (P[(f * 4 + k0 + 1) * 3 + 1] - levels[k0 + 1]) / leg;
    const k = heel < toe ? k0 : k0 + 1;
    const h = Math.min(heel, toe);
    const a0 = Math.max(0, f - 1);
    const b0 = Math.min(F - 1, f + 1);
    const i = (a0 * 4 + k) * 3;
    const j = (b0 * 4 + k) * 3;
    const v =
      Math.hypot(P[j] - P[i], P[j + 1] - P[i + 1], P[j + 2] - P[i + 2]) / ((b0 - a0) * dt) / leg;
    if (h < 0.03) return v < 0.3 ? '_' : v < 1 ? ',' : '~';
    if (h < 0.08) return v < 0.3 ? 'o' : '-';
    return h < 0.15 ? '=' : '^';
  };
  console.log(`\n${name}: ${F} frames, 1 character = ${step} frame(s)`);
  for (let s = 0; s < F; s += 100 * step) {
    const lines = ['', '', '', '', ''];
    for (let f = s; f < Math.min(F, s + 100 * step); f += step) {
      lines[0] += (f / step) % 10 === 0 ? '|' : ' ';
      lines[1] += symbol(f, 0);
      lines[2] += on(a.contacts.left.intervals, f) ? 'L' : ' ';
      lines[3] += symbol(f, 2);
      lines[4] += on(a.contacts.right.intervals, f) ? 'R' : ' ';
    }
    console.log(
      `${String(s).padStart(5)} ${lines[0]}\n${lines
        .slice(1)
        .map((l) => `      ${l}`)
        .join('\n')}`,
    );
  }
}

/** Heel/toe height (leg lengths above rest level) and 3-D speed (leg/s) per frame. */
function printTimeline(name: string, a: Analysis, step: number): void {
  if (!a.contacts) {
    console.log(`${name}: no feet, no timeline`);
    return;
  }
  const P = a.footPositions;
  const F = a.motion.frameCount;
  const dt = a.motion.frameTime;
  const leg = a.legLength;
  const levels = restLevels(P, F, a.firstFrame ?? 0, Infinity);
  const on = (iv: readonly Interval[], f: number) => iv.some(([s, e]) => f >= s && f < e);
  console.log(`\n${name}: frame | L heel h v | L toe h v | R heel h v | R toe h v | contacts`);
  for (let f = 0; f < F; f += step) {
    const cells = [0, 1, 2, 3].map((k) => {
      const i = (f * 4 + k) * 3;
      const j = (Math.min(F - 1, f + 1) * 4 + k) * 3;
      const v = Math.hypot(P[j] - P[i], P[j + 1] - P[i + 1], P[j + 2] - P[i + 2]) / dt / leg;
      return `${((P[i + 1] - levels[k]) / leg).toFixed(3).padStart(6)} ${v.toFixed(2).padStart(5)}`;
    });
    const l = on(a.contacts.left.intervals, f) ? 'L' : '.';
    const r = on(a.contacts.right.intervals, f) ? 'R' : '.';
    console.log(`${String(f).padStart(5)} | ${cells.join(' | ')} | ${l}${r}`);
  }
}
