/**
 * Browser benchmark (not a test assertion): drag a handle continuously on cmu_01_01
 * (2752 frames) and print the recompute time, the pointer-move → rendered-frame latency
 * (median, p95) and the main-thread long tasks (> 50 ms) seen meanwhile.
 * Run: npm run bench:browser
 */
import { test } from '@playwright/test';
import os from 'node:os';
import path from 'node:path';
import { MOCAP, handleAt, hasMocap, openEditor, settle, state } from './helpers';

function quantile(values: number[], q: number): number {
  if (values.length === 0) return NaN;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.floor(q * (sorted.length - 1) + 0.5))];
}

test('drag a handle on cmu_01_01: recompute and move→frame latency', async ({ page }) => {
  test.skip(!hasMocap, `shared clips not found at ${MOCAP}`);
  await openEditor(page, '/');
  await page.getByTestId('file-input').setInputFiles(path.join(MOCAP, 'cmu_01_01.bvh'));
  await page.waitForFunction(
    () => window.__editor!.getState().clip?.name === 'cmu_01_01.bvh',
    null,
    { timeout: 60_000 },
  );
  await settle(page);
  const loaded = await state(page);
  const timing = await page.evaluate(() => window.__editor!.getState().timing);
  await page.evaluate(() => {
    const w = window as unknown as { __longTasks: number[] };
    w.__longTasks = [];
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) w.__longTasks.push(e.duration);
    }).observe({ type: 'longtask' });
    window.__editor!.resetPerf();
  });
  const k = Math.min(2, loaded.handles.length - 1);
  const h = await handleAt(page, k);
  await page.mouse.move(h.x, h.y);
  await page.mouse.down();
  const moves = 150;
  const started = Date.now();
  for (let i = 1; i <= moves; i++) {
    const a = (i / moves) * Math.PI * 2;
    await page.mouse.move(h.x + Math.sin(a) * 80, h.y + (1 - Math.cos(a)) * 50);
    // ~60 Hz pointer, like a real hand.
    await page.waitForTimeout(16);
  }
  await page.mouse.up();
  await settle(page);
  const wall = Date.now() - started;
  const perf = await page.evaluate(() => window.__editor!.perf());
  const longTasks = await page.evaluate(
    () => (window as unknown as { __longTasks: number[] }).__longTasks,
  );
  const end = await state(page);
  const round = (x: number) => Math.round(x * 10) / 10;
  const report = {
    clip: loaded.clip!.name,
    frames: loaded.clip!.frameCount,
    load: {
      parseMs: round(timing.parseMs),
      analyzeMs: round(timing.analyzeMs),
      editMs: round(timing.editMs),
    },
    moves,
    wallMs: wall,
    recomputes: perf.recomputes.length,
    recomputeMs: {
      median: round(quantile(perf.recomputes, 0.5)),
      p95: round(quantile(perf.recomputes, 0.95)),
    },
    requestToResultMs: {
      median: round(quantile(perf.requestToResult, 0.5)),
      p95: round(quantile(perf.requestToResult, 0.95)),
    },
    moveToFrameMs: {
      samples: perf.latencies.length,
      median: round(quantile(perf.latencies, 0.5)),
      p95: round(quantile(perf.latencies, 0.95)),
      max: round(Math.max(...perf.latencies)),
    },
    longTasks: {
      count: longTasks.length,
      over50ms: longTasks.filter((d) => d > 50).length,
      maxMs: round(Math.max(0, ...longTasks)),
    },
    framesOut: end.result?.framesOut ?? null,
    renderedFrames: end.renderCount - loaded.renderCount,
    loadAverage: os.loadavg().map((x) => Math.round(x * 100) / 100),
    dragCount: end.dragCount,
  };
  console.log(`BENCH drag ${JSON.stringify(report, null, 1)}`);
});
