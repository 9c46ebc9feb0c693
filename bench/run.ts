/**
 * `npm run bench [-- --json] [-- --quick] [-- --edit-fresh-process]`: parse, FK, analysis and
 * edit-recompute throughput (the edit rows in a fresh child process with --edit-fresh-process), each
 * against a peer measured in the same run (three.js BVHLoader / AnimationMixer), plus stress
 * files generated in a temp folder. Prints a table, or one JSON object with --json.
 *
 * The script measures the core as the browser runs it: `npm run bench` first bundles it (vite
 * SSR build into bench/out/, one module scope like the app's bundle), then runs the build.
 * Run from source (`npx tsx bench/run.ts`), every cross-module call goes through the export
 * getter tsx's module transform adds; that costs ~13 % on the edit recompute (14.2 vs 16.4 ms).
 */
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import * as THREE from 'three';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';
import { analyzeMotion } from '../src/core/analysis/analyze';
import { parseBvh } from '../src/core/bvh/parse';
import { writeBvh } from '../src/core/bvh/write';
import { DEFAULT_ANALYSIS_PARAMS } from '../src/core/gait/types';
import { applyEdit, lastStageMs } from '../src/core/edit/pipeline';
import { OutputPool } from '../src/app/worker/outputPool';
import { forwardKinematics } from '../src/core/motion/fk';
import { poseFromMotion } from '../src/core/motion/pose';
import { sampleBvhText } from '../src/core/sample/walk';
import type { EditDocument } from '../src/core/doc/types';
import type { Motion } from '../src/core/motion/types';
import {
  MOCAP,
  hasMocap,
  median,
  minorPageFaults,
  percentile,
  round,
  sample,
  runSelf,
  table,
} from './lib';

const args = new Set(process.argv.slice(2));
const quick = args.has('--quick');

/** Child mode: parse one file in a fresh process and report peak RSS growth (bytes). */
if (process.argv[2] === '--child-parse') {
  const text = readFileSync(process.argv[3], 'utf8');
  globalThis.gc?.();
  const before = process.memoryUsage().rss;
  const t0 = performance.now();
  const { motion } = parseBvh(text);
  const ms = performance.now() - t0;
  const peak = process.resourceUsage().maxRSS * 1024;
  process.stdout.write(
    JSON.stringify({
      ms,
      peakExtra: Math.max(0, peak - before),
      channelBytes: motion.data.byteLength,
    }),
  );
  process.exit(0);
}

/** Text of a clip with its motion block tiled to `frames` frames (linear-scaling checks). */
function tiledClip(text: string, frames: number): string {
  const { motion } = parseBvh(text);
  const C = motion.skeleton.channelCount;
  const data = new Float64Array(frames * C);
  for (let f = 0; f < frames; f++)
    data.set(
      motion.data.subarray((f % motion.frameCount) * C, ((f % motion.frameCount) + 1) * C),
      f * C,
    );
  return writeBvh({ ...motion, frameCount: frames, data });
}

function threeParse(text: string) {
  return new BVHLoader().parse(text);
}

function mbps(bytes: number, ms: number) {
  return bytes / 1e6 / (ms / 1000);
}

interface Result {
  [key: string]: unknown;
}
const result: Result = {};
const rows: (string | number)[][] = [['measure', 'ours', 'peer', 'ratio', 'note']];

// ---- parse ----------------------------------------------------------------------------------
const sampleText = sampleBvhText();
const cmuPath = resolve(MOCAP, 'cmu_01_01.bvh');
const cmuText = hasMocap ? readFileSync(cmuPath, 'utf8') : null;
const parseText = cmuText ?? tiledClip(sampleText, 2752);
const parseName = cmuText ? 'cmu_01_01.bvh' : 'sample tiled to 2752 frames';
if (process.argv[2] === '--child-edit' || process.argv[2] === '--child-edit-clip') {
  const childResult: Result = {};
  const childRows: (string | number)[][] = [];
  editRecompute(childResult, childRows, process.argv[2] === '--child-edit-clip');
  process.stdout.write(JSON.stringify({ result: childResult, rows: childRows }));
  process.exit(0);
}
{
  const ours = median(sample(() => parseBvh(parseText), 5, 1500));
  const peer = median(sample(() => threeParse(parseText), 3, 1500, 20));
  const bytes = Buffer.byteLength(parseText);
  const oursMBps = mbps(bytes, ours);
  const threeMBps = mbps(bytes, peer);
  result.parse = {
    file: parseName,
    bytes,
    oursMs: round(ours),
    threeMs: round(peer),
    oursMBps: round(oursMBps, 1),
    threeMBps: round(threeMBps, 1),
    ratio: round(oursMBps / threeMBps, 1),
  };
  rows.push([
    `parse ${parseName} (MB/s)`,
    round(oursMBps, 1),
    round(threeMBps, 1),
    round(oursMBps / threeMBps, 1),
    'target ≥ 10×',
  ]);
}

// ---- parse scaling: ours to 100k frames, three.js until it gets too slow --------------------
{
  const base = cmuText ?? sampleText;
  const sizes = quick ? [10_000, 20_000] : [10_000, 20_000, 40_000, 100_000];
  const scaling: { frames: number; mb: number; oursMs: number; threeMs: number | null }[] = [];
  let threeTooSlow = false;
  for (const frames of sizes) {
    const text = tiledClip(base, frames);
    const oursMs = median(sample(() => parseBvh(text), 2, 500, 5));
    let threeMs: number | null = null;
    if (!threeTooSlow) {
      threeMs = median(sample(() => threeParse(text), 1, 0, 1));
      if (threeMs > 15_000) threeTooSlow = true;
    }
    scaling.push({
      frames,
      mb: round(Buffer.byteLength(text) / 1e6, 1),
      oursMs: round(oursMs),
      threeMs: threeMs === null ? null : round(threeMs),
    });
    rows.push([
      `parse ${frames} frames (ms)`,
      round(oursMs),
      threeMs === null ? 'skipped (too slow)' : round(threeMs),
      threeMs === null ? '-' : round(threeMs / oursMs, 1),
      `${round(Buffer.byteLength(text) / 1e6, 1)} MB; ours ${round(mbps(Buffer.byteLength(text), oursMs), 0)} MB/s`,
    ]);
  }
  result.parseScaling = scaling;
}

// ---- peak memory (fresh child processes) and stress files ---------------------------------
{
  const dir = mkdtempSync(join(tmpdir(), 'footpath-bench-'));
  try {
    const files: { name: string; text: string }[] = [
      { name: '100k-frames', text: tiledClip(cmuText ?? sampleText, 100_000) },
      { name: '60-joints-x-20k-frames', text: wideClip(60, 20_000) },
      { name: '10000-deep-chain', text: deepChain(10_000, 10) },
    ];
    const stress: Result[] = [];
    for (const file of files) {
      const path = join(dir, file.name + '.bvh');
      writeFileSync(path, file.text);
      let row: Result;
      try {
        const out = runSelf(['--expose-gc'], '--child-parse', path);
        const r = JSON.parse(out) as { ms: number; peakExtra: number; channelBytes: number };
        row = {
          file: file.name,
          mb: round(file.text.length / 1e6, 1),
          ms: round(r.ms),
          peakExtraMB: round(r.peakExtra / 1e6, 1),
          channelMB: round(r.channelBytes / 1e6, 1),
          peakOverChannels: round(r.peakExtra / r.channelBytes, 2),
        };
      } catch (error) {
        row = {
          file: file.name,
          error:
            String((error as { stderr?: string }).stderr ?? error)
              .split('\n')
              .find((l) => l.trim()) ?? 'failed',
        };
      }
      stress.push(row);
      rows.push([
        `stress ${file.name}`,
        row.ms !== undefined ? `${row.ms} ms` : String(row.error),
        '-',
        '-',
        row.peakOverChannels !== undefined
          ? `peak extra ${row.peakExtraMB} MB = ${row.peakOverChannels}× channel data (target ≤ 3×)`
          : '',
      ]);
    }
    result.stress = stress;
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

function wideClip(joints: number, frames: number): string {
  const lines = [
    'HIERARCHY',
    'ROOT J0',
    '{',
    '\tOFFSET 0 0 0',
    '\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation',
  ];
  for (let j = 1; j < joints; j++)
    lines.push(`JOINT J${j}`, '{', '\tOFFSET 0 1 0', '\tCHANNELS 3 Zrotation Xrotation Yrotation');
  lines.push('End Site', '{', '\tOFFSET 0 1 0', '}');
  for (let j = 1; j < joints; j++) lines.push('}');
  lines.push('}', 'MOTION', `Frames: ${frames}`, 'Frame Time: 0.008333');
  const C = 6 + 3 * (joints - 1);
  for (let f = 0; f < frames; f++) {
    const row: string[] = [];
    for (let c = 0; c < C; c++) row.push((((f * 7 + c * 13) % 3600) / 10 - 180).toFixed(4));
    lines.push(row.join(' '));
  }
  return lines.join('\n') + '\n';
}

function deepChain(depth: number, frames: number): string {
  return wideClip(depth, frames);
}

// ---- FK ---------------------------------------------------------------------------------------
const fkMotion: Motion = parseBvh(parseText).motion;
const fkPose = poseFromMotion(fkMotion);
{
  const J = fkMotion.skeleton.joints.length;
  const F = fkMotion.frameCount;
  const fkMs = median(sample(() => forwardKinematics(fkMotion.skeleton, fkPose, 0, F), 5, 1000));
  const poseMs = median(sample(() => poseFromMotion(fkMotion), 5, 1000));
  const perSec = (J * F) / (fkMs / 1000);
  result.fk = {
    file: parseName,
    joints: J,
    frames: F,
    ms: round(fkMs),
    jointTransformsPerSec: Math.round(perSec),
    eulerToQuatMs: round(poseMs),
  };
  rows.push([
    'FK full pass (joint transforms/s)',
    `${round(perSec / 1e6, 1)} M/s`,
    '-',
    '-',
    `${round(fkMs)} ms for ${F}×${J}; Euler→quat ${round(poseMs)} ms`,
  ]);
}

// ---- analysis -----------------------------------------------------------------------------------
{
  const fkMs = median(
    sample(
      () => forwardKinematics(fkMotion.skeleton, poseFromMotion(fkMotion), 0, fkMotion.frameCount),
      5,
      1000,
    ),
  );
  const analysisMs = median(sample(() => analyzeMotion(fkMotion), 5, 1000));
  result.analysis = {
    file: parseName,
    ms: round(analysisMs),
    fullFkMs: round(fkMs),
    ratioToFullFk: round(analysisMs / fkMs, 2),
  };
  rows.push([
    'analysis (ms)',
    round(analysisMs),
    `${round(fkMs)} (Euler→quat + full FK)`,
    round(analysisMs / fkMs, 2),
    'whole analysis vs one full FK pass',
  ]);
}

// ---- edit recompute vs three.js AnimationMixer evaluation ----------------------------------------
/** Fresh processes that repeat the clip's edit-recompute row (see below). */
const EDIT_PROCESSES = 3;
function bendDocument(motion: Motion): EditDocument {
  const analysis = analyzeMotion(motion);
  const pts = analysis.path.controlPoints;
  const N = analysis.path.controlFrames.length;
  const length = analysis.path.segmentLengths.reduce((a, b) => a + b, 0);
  const moves = [];
  for (let i = 1; i < N - 1; i++) {
    const dx = pts[(i + 1) * 2] - pts[(i - 1) * 2];
    const dz = pts[(i + 1) * 2 + 1] - pts[(i - 1) * 2 + 1];
    const norm = Math.hypot(dx, dz) || 1;
    moves.push({ index: i, dx: (-dz / norm) * 0.15 * length, dz: (dx / norm) * 0.15 * length });
  }
  return {
    v: 1,
    source: { kind: 'file', name: 'bench', sha256: '0'.repeat(64) },
    method: 'footpath',
    params: DEFAULT_ANALYSIS_PARAMS,
    moves,
  };
}

function threeEvaluateAllFrames(text: string): () => void {
  const { skeleton, clip } = threeParse(text);
  const root = skeleton.bones[0];
  const mixer = new THREE.AnimationMixer(root);
  mixer.clipAction(clip).play();
  const frames = clip.tracks[0].times.length;
  const dt = clip.duration / Math.max(1, frames - 1);
  return () => {
    for (let f = 0; f < frames; f++) {
      mixer.setTime(f * dt);
      root.updateMatrixWorld(true);
    }
  };
}

/**
 * Interleaved timing: runs each function once per round, in turn, until every one has
 * `minRuns` samples and `minMs` have passed (or `maxRounds`), so all of them see the same
 * phases of this VM (it swings between a quiet and a ≈ 1.5× slower phase within seconds).
 * Returns each one's times and its minor page faults per call.
 */
function interleaved(
  fns: readonly (() => void)[],
  minRuns: number,
  minMs: number,
  maxRounds: number,
): { times: number[]; faults: number }[] {
  const out = fns.map(() => ({ times: [] as number[], faults: 0 }));
  const t0 = performance.now();
  for (let round = 0; round < maxRounds; round++) {
    if (round >= minRuns && performance.now() - t0 >= minMs) break;
    fns.forEach((fn, i) => {
      const f0 = minorPageFaults();
      const a = performance.now();
      fn();
      out[i].times.push(performance.now() - a);
      out[i].faults += minorPageFaults() - f0;
    });
  }
  for (const o of out) o.faults = Math.round(o.faults / Math.max(1, o.times.length));
  return out;
}

/**
 * The edit-recompute rows (ours vs one three.js evaluation of every frame, same process):
 * the edit into fresh memory, the edit into a recycled output buffer (as the editor's worker
 * runs it, src/app/worker/outputPool.ts) and the three.js peer, interleaved. With
 * --edit-fresh-process they run in a fresh child process, away from the heap the parse
 * benchmarks leave behind.
 */
function editRecompute(out: Result, outRows: (string | number)[][], clipOnly = false): void {
  const inputs: [string, string][] = [[parseName, parseText]];
  if (!clipOnly) {
    inputs.push(['100k frames', tiledClip(cmuText ?? sampleText, quick ? 20_000 : 100_000)]);
  }
  for (const [name, text] of inputs) {
    const motion = parseBvh(text).motion;
    const analysis = analyzeMotion(motion);
    const doc = bendDocument(motion);
    const pool = new OutputPool();
    const long = name !== parseName;
    const stages = new Map<string, number[]>(); // each stage's ms, recycled runs
    const [fresh, recycledRun, peerRun] = interleaved(
      [
        () => applyEdit(analysis, doc),
        () => {
          const r = applyEdit(analysis, doc, { outputData: (n) => pool.take(n) });
          pool.give(r.motion.data.buffer as ArrayBuffer);
          for (const [stage, ms] of Object.entries(lastStageMs)) {
            if (!stages.has(stage)) stages.set(stage, []);
            stages.get(stage)!.push(ms);
          }
        },
        threeEvaluateAllFrames(text),
      ],
      5,
      long ? 6000 : 4000,
      long ? 20 : 100,
    );
    const times = fresh.times;
    const ours = median(times);
    const peer = median(peerRun.times);
    // The fastest rounds: this VM's throughput swings up to 2× within one run (a plain array
    // sum took 5.2–10.9 ms round to round), so the median alone does not say whether a quiet
    // phase would meet the target.
    const fastest = Math.min(...times);
    const peerFastest = Math.min(...peerRun.times);
    out[long ? 'recomputeLong' : 'recompute'] = {
      file: name,
      frames: motion.frameCount,
      medianMs: round(ours),
      p95Ms: round(percentile(times, 95)),
      fastestMs: round(fastest),
      threeMixerMs: round(peer),
      threeMixerFastestMs: round(peerFastest),
      ratioToThree: round(ours / peer, 3),
      pageFaultsPerEdit: fresh.faults,
    };
    outRows.push([
      `edit recompute ${name} (ms)`,
      `${round(ours)} (p95 ${round(percentile(times, 95))})`,
      `${round(peer)} (three mixer, all frames)`,
      round(ours / peer, 3),
      `${long ? 'linear scaling' : 'target ≤ 10 ms median'}; fastest ${round(fastest)} (mixer ${round(peerFastest)}); ${fresh.faults} page faults an edit`,
    ]);
    const recycled = recycledRun.times;
    // Where the time goes: each stage's median (the last editOnce of each applyEdit; the bench
    // edit lands in band, so there is one).
    const stageMs: Record<string, number> = {};
    for (const [stage, ms] of stages) stageMs[stage] = round(median(ms));
    out[long ? 'recomputeLongRecycled' : 'recomputeRecycled'] = {
      medianMs: round(median(recycled)),
      p95Ms: round(percentile(recycled, 95)),
      ratioToThree: round(median(recycled) / peer, 3),
      pageFaultsPerEdit: recycledRun.faults,
      stageMedianMs: stageMs,
    };
    outRows.push([
      `edit recompute ${name}, recycled output buffer (ms)`,
      `${round(median(recycled))} (p95 ${round(percentile(recycled, 95))})`,
      `${round(peer)} (three mixer, all frames)`,
      round(median(recycled) / peer, 3),
      `${long ? 'linear scaling' : "as the editor's worker runs it"}; ${recycledRun.faults} page faults an edit`,
    ]);
    outRows.push([
      '  its stages, median (ms)',
      Object.entries(stageMs)
        .map(([stage, ms]) => `${stage} ${ms}`)
        .join(' · '),
      '-',
      '-',
      'applyEdit stage by stage (pipeline.lastStageMs)',
    ]);
  }
}

{
  let child: { result: Result; rows: (string | number)[][] } | null = null;
  if (args.has('--edit-fresh-process')) {
    const outText = runSelf([], '--child-edit', ...(quick ? ['--quick'] : []));
    child = JSON.parse(outText) as { result: Result; rows: (string | number)[][] };
  }
  if (child) {
    Object.assign(result, child.result);
    for (const row of child.rows)
      rows.push([row[0], row[1], row[2], row[3], `${row[4]}; fresh process`]);
  } else editRecompute(result, rows);
  // This VM swings between a quiet and a slow phase, and a process's fresh output buffers may
  // or may not get recycled memory (page faults): the same row in fresh processes shows both.
  const processes = quick ? 0 : EDIT_PROCESSES;
  const medians: number[] = [];
  const recycledMedians: number[] = [];
  for (let i = 0; i < processes; i++) {
    const outText = runSelf([], '--child-edit-clip');
    const child = (JSON.parse(outText) as { result: Result }).result;
    medians.push((child.recompute as { medianMs: number }).medianMs);
    recycledMedians.push((child.recomputeRecycled as { medianMs: number }).medianMs);
  }
  if (medians.length > 0) {
    result.recomputeProcesses = {
      medianMs: medians,
      medianOfMedians: round(median(medians)),
      recycledMedianMs: recycledMedians,
      recycledMedianOfMedians: round(median(recycledMedians)),
    };
    rows.push([
      `edit recompute ${parseName}, ${medians.length} fresh processes (ms)`,
      medians.join(' / '),
      '-',
      '-',
      `median ${round(median(medians))}; target ≤ 10 ms median`,
    ]);
    rows.push([
      `  same processes, recycled output buffer (ms)`,
      recycledMedians.join(' / '),
      '-',
      '-',
      `median ${round(median(recycledMedians))}`,
    ]);
  }
}

if (args.has('--json')) {
  process.stdout.write(JSON.stringify(result) + '\n');
} else {
  process.stdout.write(table(rows) + '\n');
}
