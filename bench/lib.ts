/** Small timing helpers shared by the benchmarks. Node only. */
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

/** The repository root: the nearest folder up with a package.json (bench/ or its build, bench/out/). */
function repoRoot(): string {
  let dir = dirname(fileURLToPath(import.meta.url));
  while (!existsSync(resolve(dir, 'package.json')) && dirname(dir) !== dir) dir = dirname(dir);
  return dir;
}

export const REPO = repoRoot();

/**
 * Re-runs this very script in a child node process — the same loader flags (tsx when run
 * from source) and the same file (bench/run.ts, or its build bench/out/run.js) — with `args`,
 * after the node flags `nodeFlags`; returns its stdout.
 */
export function runSelf(nodeFlags: readonly string[], ...args: string[]): string {
  return execFileSync(
    process.execPath,
    [...nodeFlags, ...process.execArgv, process.argv[1], ...args],
    { cwd: REPO, encoding: 'utf8', maxBuffer: 1 << 20 },
  );
}
export const MOCAP = resolve(REPO, '../shared/mocap');
export const hasMocap = existsSync(MOCAP);

/** Runs fn until `minMs` have passed (at least `minRuns` times) and returns per-run ms samples. */
export function sample(fn: () => void, minRuns = 5, minMs = 300, maxRuns = 200): number[] {
  const times: number[] = [];
  const t0 = performance.now();
  while (times.length < minRuns || (performance.now() - t0 < minMs && times.length < maxRuns)) {
    const a = performance.now();
    fn();
    times.push(performance.now() - a);
  }
  return times;
}

/**
 * Minor page faults of this process so far. On this VM every first touch of fresh memory
 * faults (4 KiB a fault, ≈ 8 µs each): the count tells an edit that got fresh pages for its
 * output from one that reused freed memory.
 */
export function minorPageFaults(): number {
  return process.resourceUsage().minorPageFault;
}

export function median(xs: readonly number[]): number {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

export function percentile(xs: readonly number[], p: number): number {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.max(0, Math.ceil((p / 100) * s.length) - 1))];
}

export const round = (x: number, digits = 2) => Number(x.toFixed(digits));

/** Prints rows as an aligned text table. */
export function table(rows: readonly (readonly (string | number)[])[]): string {
  const widths: number[] = [];
  for (const row of rows)
    row.forEach((cell, i) => (widths[i] = Math.max(widths[i] ?? 0, String(cell).length)));
  return rows
    .map((row) => row.map((cell, i) => String(cell).padEnd(widths[i])).join('  '))
    .join('\n');
}
