/**
 * Browser benchmark (not a test assertion): drag a handle continuously on cmu_01_01
 * (2752 frames) and print, as median / p95:
 *   recompute        — applyEdit in the worker (engine-side time);
 *   requestToResult  — first dragTo after the last send → result in the store (queue, round
 *                      trip, edit, transfer);
 *   applyMain        — main-thread time of the frames that applied a result (view update +
 *                      draw calls);
 *   moveToFrame      — the pointer event's timeStamp → the animation frame after the render
 *                      that drew the first result computed from a document containing that
 *                      move (see LatencyProbe);
 * the main-thread long tasks (PerformanceObserver 'longtask': count, max) during the drag up to
 * its final result, and those in the 1.5 s after it (the full-resolution restore on a CPU
 * rasteriser, Viewer.setInteractive),
 * how many of the worker's edits wrote into a recycled output buffer (and how many into fresh
 * memory, a page fault per 4 KiB on this VM),
 * and a floor: pointer move → the same two frames for a trivial DOM change on an idle page
 * (what the headless compositor alone costs on this machine).
 * Run: npm run bench:browser. With INSTANT_ENGINE=1 the worker replays one edit's result for
 * every request (src/app/worker/replayCore.ts): the same drag with an engine that takes no
 * time, i.e. the floor the page, the worker round trip and the compositor set.
 */
import { test, type Page } from '@playwright/test';
import os from 'node:os';
import path from 'node:path';
import { MOCAP, handleAt, hasMocap, openEditor, settle, state } from './helpers';

function quantile(values: number[], q: number): number {
  if (values.length === 0) return NaN;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.floor(q * (sorted.length - 1) + 0.5))];
}

/** Pointer move → rAF → rAF (the frame after the one that drew it) for a 1-char DOM change. */
async function frameFloor(page: Page, moves: number): Promise<number[]> {
  await page.evaluate(() => {
    const w = window as unknown as { __floor: number[] };
    w.__floor = [];
    const label = document.querySelector('.brand')!;
    window.addEventListener('pointermove', (e) => {
      if (!(e.target as Element).closest('header')) return;
      const at = e.timeStamp;
      label.setAttribute('data-n', String(at));
      (label as HTMLElement).style.letterSpacing = `${(w.__floor.length % 2) * 0.01}em`;
      requestAnimationFrame(() =>
        requestAnimationFrame(() => w.__floor.push(performance.now() - at)),
      );
    });
  });
  const box = (await page.getByTestId('header').boundingBox())!;
  for (let i = 0; i < moves; i++) {
    await page.mouse.move(box.x + 200 + (i % 40) * 5, box.y + box.height / 2);
    await page.waitForTimeout(16);
  }
  await page.waitForTimeout(300);
  return page.evaluate(() => (window as unknown as { __floor: number[] }).__floor);
}

test('drag a handle on cmu_01_01: recompute and move→frame latency', async ({ page }) => {
  test.skip(!hasMocap, `shared clips not found at ${MOCAP}`);
  const instant = process.env.INSTANT_ENGINE === '1';
  await openEditor(page, instant ? '/?bench=instant-engine' : '/');
  await page.getByTestId('file-input').setInputFiles(path.join(MOCAP, 'cmu_01_01.bvh'));
  await page.waitForFunction(
    () => window.__editor!.getState().clip?.name === 'cmu_01_01.bvh',
    null,
    { timeout: 60_000 },
  );
  await settle(page);
  const floor = await frameFloor(page, 60);
  await settle(page);
  const loaded = await state(page);
  const timing = await page.evaluate(() => window.__editor!.getState().timing);
  await page.evaluate(() => {
    const w = window as unknown as { __longTasks: [number, number][] };
    w.__longTasks = [];
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) w.__longTasks.push([e.startTime, e.duration]);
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
  const upAt = await page.evaluate(() => performance.now());
  await page.mouse.up();
  await settle(page);
  const wall = Date.now() - started;
  const settledAt = await page.evaluate(() => performance.now());
  await page.waitForTimeout(1500);
  const perf = await page.evaluate(() => window.__editor!.perf());
  // Edits that wrote into a recycled output buffer vs fresh memory (src/app/worker/outputPool.ts).
  let outputBuffers: { reused: number; fresh: number } | null = null;
  for (const worker of page.workers()) {
    const counts = await worker.evaluate(() => {
      const pool = (self as unknown as { __footpathPool?: { reused: number; fresh: number } })
        .__footpathPool;
      return pool ? { reused: pool.reused, fresh: pool.fresh } : null;
    });
    if (counts) outputBuffers = counts;
  }
  const tasks = await page.evaluate(
    () => (window as unknown as { __longTasks: [number, number][] }).__longTasks,
  );
  const longTasks = tasks.filter(([at]) => at < settledAt).map(([, d]) => d);
  const afterTasks = tasks.filter(([at]) => at >= settledAt).map(([, d]) => d);
  const end = await state(page);
  const round = (x: number) => Math.round(x * 10) / 10;
  const stats = (values: number[]) => ({
    n: values.length,
    median: round(quantile(values, 0.5)),
    p95: round(quantile(values, 0.95)),
    max: round(Math.max(0, ...values)),
  });
  const report = {
    clip: loaded.clip!.name,
    instantEngine: instant,
    frames: loaded.clip!.frameCount,
    load: {
      parseMs: round(timing.parseMs),
      analyzeMs: round(timing.analyzeMs),
      editMs: round(timing.editMs),
    },
    moves,
    wallMs: wall,
    recomputeMs: stats(perf.recomputes),
    /** Drag previews (no output metrics) and full results among them. */
    previewRecomputeMs: stats(perf.recomputes.filter((_, i) => perf.previews[i])),
    fullRecomputeMs: stats(perf.recomputes.filter((_, i) => !perf.previews[i])),
    requestToResultMs: stats(perf.requestToResult),
    applyMainMs: stats(perf.applyMs),
    moveToFrameMs: stats(perf.latencies),
    /** Per move: where the move→frame time went (see LatencyStages). */
    stagesMs: Object.fromEntries(
      Object.entries(perf.stages).map(([k, v]) => [k, stats(v)]),
    ) as Record<keyof typeof perf.stages, ReturnType<typeof stats>>,
    longTasks: {
      count: longTasks.length,
      over50ms: longTasks.filter((d) => d > 50).length,
      maxMs: round(Math.max(0, ...longTasks)),
    },
    longTasksAfterDrag: { count: afterTasks.length, maxMs: round(Math.max(0, ...afterTasks)) },
    /** Every long task: [start, ms after pointer-up (negative: during the drag); duration]. */
    longTaskTimes: tasks.map(([at, d]) => [round(at - upAt), round(d)]),
    settledMsAfterUp: round(settledAt - upAt),
    /** Since the page loaded: the clip's first edits, the drag's and the drag end's. */
    outputBuffers,
    floorMoveToFrameMs: stats(floor),
    framesOut: end.result?.framesOut ?? null,
    renderedFrames: end.renderCount - loaded.renderCount,
    loadAverage: os.loadavg().map((x) => Math.round(x * 100) / 100),
  };
  const line = (name: string, v: { median: number; p95: number }) => `${name} ${v.median}/${v.p95}`;
  console.log(
    `BENCH summary${instant ? ' [instant engine: one result replayed]' : ''} (median/p95 ms): ${[
      line('recompute', report.recomputeMs),
      `(previews ${report.previewRecomputeMs.n}: ${report.previewRecomputeMs.median}/${report.previewRecomputeMs.p95}, full ${report.fullRecomputeMs.n}: ${report.fullRecomputeMs.median}/${report.fullRecomputeMs.p95})`,
      line('request→result', report.requestToResultMs),
      line('applyMain', report.applyMainMs),
      line('move→frame', report.moveToFrameMs),
      `(${Object.entries(report.stagesMs)
        .map(([k, v]) => line(k, v))
        .join(', ')})`,
      line('floor', report.floorMoveToFrameMs),
    ].join(
      ' · ',
    )} · output buffers reused ${outputBuffers?.reused ?? '?'}, fresh ${outputBuffers?.fresh ?? '?'} · long tasks ${report.longTasks.count} (max ${report.longTasks.maxMs} ms; after the drag ${report.longTasksAfterDrag.count}, max ${report.longTasksAfterDrag.maxMs}) · load ${report.loadAverage[0]}`,
  );
  console.log(`BENCH drag ${JSON.stringify(report, null, 1)}`);
});
