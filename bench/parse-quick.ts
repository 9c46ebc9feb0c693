/**
 * `npx tsx bench/parse-quick.ts [file.bvh]`: a quick self-check of parseBvh / writeBvh throughput
 * on one clip (default ../shared/mocap/cmu_01_01.bvh). The full comparison against three.js is
 * `npm run bench` (bench/run.ts).
 */
import { existsSync, readFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseBvh } from '../src/core/bvh/parse';
import { writeBvh } from '../src/core/bvh/write';

const file =
  process.argv[2] ??
  resolve(dirname(fileURLToPath(import.meta.url)), '../../shared/mocap/cmu_01_01.bvh');
if (!existsSync(file)) {
  console.error(`no such file: ${file}`);
  process.exit(2);
}
const text = readFileSync(file, 'utf8');
const mb = text.length / 1e6;

/** Median milliseconds of `runs` timed calls after `warm` untimed ones. */
function median(fn: () => unknown, warm: number, runs: number): number {
  for (let i = 0; i < warm; i++) fn();
  const times: number[] = [];
  for (let i = 0; i < runs; i++) {
    const t0 = performance.now();
    fn();
    times.push(performance.now() - t0);
  }
  times.sort((a, b) => a - b);
  return times[times.length >> 1]!;
}

const t0 = performance.now();
const { motion } = parseBvh(text);
const coldMs = performance.now() - t0;
const parseMs = median(() => parseBvh(text), 20, 30);
// CPU time too: on a shared, loaded machine wall time mostly measures the other processes.
const cpu0 = process.cpuUsage();
for (let i = 0; i < 30; i++) parseBvh(text);
const cpu = process.cpuUsage(cpu0);
const parseCpuMs = (cpu.user + cpu.system) / 1000 / 30;
const writeMs = median(() => writeBvh(motion), 3, 7);
const fullMs = median(() => writeBvh(motion, { precision: 'full' }), 3, 7);
console.log(
  `${file}: ${mb.toFixed(2)} MB, ${motion.frameCount} frames × ${motion.skeleton.channelCount} channels`,
);
console.log(
  `parse  cold ${coldMs.toFixed(1)} ms; warm median ${parseMs.toFixed(2)} ms = ${(mb / (parseMs / 1000)).toFixed(0)} MB/s; CPU ${parseCpuMs.toFixed(2)} ms = ${(mb / (parseCpuMs / 1000)).toFixed(0)} MB/s`,
);
console.log(
  `write  6 decimals ${writeMs.toFixed(1)} ms = ${(mb / (writeMs / 1000)).toFixed(0)} MB/s; full ${fullMs.toFixed(1)} ms`,
);
