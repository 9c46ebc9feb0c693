/** Shared helpers for the e2e specs: wait for the editor, read the hook, count colours. */
import { expect, type Page } from '@playwright/test';
import { existsSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
/** The shared real clips (never copied into the repo). */
export const MOCAP = path.resolve(here, '../../../shared/mocap');
export const hasMocap = existsSync(MOCAP);

export type Snapshot = {
  clip: { name: string; frameCount: number; fps: number; duration: number } | null;
  doc: {
    method: string;
    moves: { index: number; dx: number; dz: number }[];
    source: { kind: string };
  };
  undoDepth: number;
  redoDepth: number;
  handles: [number, number][];
  result: {
    framesOut: number;
    checksum: number;
    rootSamples: [number, number][];
    metrics: { output: { travelCm: number } };
    segments: { lengthAfter: number }[];
  } | null;
  playhead: number;
  sourceFrame: number;
  playing: boolean;
  dragging: number | null;
  hover: number | null;
  prefs: { compare: string | null };
  compare: { method: string; framesOut: number } | null;
  pendingFile: { name: string; sha256: string } | null;
  dragCount: number;
  busy: boolean;
  status: { kind: string; text: string } | null;
  renderCount: number;
};

/**
 * Opens the page and waits until the editor hook is there and a clip is loaded and idle.
 * A page error (e.g. no WebGL context) fails at once with its message.
 */
export async function openEditor(page: Page, url = '/'): Promise<void> {
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  const failed = new Promise<never>((_, reject) => {
    page.on('pageerror', (e) => reject(new Error(`page error: ${e.message}`)));
  });
  failed.catch(() => {});
  await page.goto(url);
  await Promise.race([page.waitForFunction(() => window.__editor !== undefined), failed]);
  await Promise.race([
    page.waitForFunction(() => {
      const s = window.__editor!.getState();
      return s.clip !== null && !s.busy && s.loading === null;
    }),
    failed,
  ]);
  await settle(page);
}

export async function settle(page: Page): Promise<void> {
  await page.evaluate(() => window.__editor!.idle());
  // One more frame so the view has drawn the latest state.
  await page.evaluate(
    () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))),
  );
}

export async function state(page: Page): Promise<Snapshot> {
  return (await page.evaluate(() => window.__editor!.getState())) as unknown as Snapshot;
}

/** Screen position (page CSS px) of handle k. */
export async function handleAt(page: Page, k: number): Promise<{ x: number; y: number }> {
  const p = await page.evaluate((i) => window.__editor!.project('handle', i), k);
  expect(p, `handle ${k} is on screen`).not.toBeNull();
  return p!;
}

/** Drags with real pointer events from a to b in steps. */
export async function dragMouse(
  page: Page,
  a: { x: number; y: number },
  b: { x: number; y: number },
  steps = 8,
): Promise<void> {
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  await page.mouse.move(b.x, b.y, { steps });
  await page.mouse.up();
}

/**
 * Counts pixels of a colour in a real screenshot of the viewport, decoded in the page
 * (Image → 2D canvas → getImageData), within a per-channel tolerance.
 */
export async function countColourInScreenshot(
  page: Page,
  hex: number,
  tolerance = 12,
): Promise<number> {
  const box = await page.getByTestId('viewport').boundingBox();
  expect(box).not.toBeNull();
  const png = await page.screenshot({ clip: box! });
  return page.evaluate(
    async ({ b64, hex, tolerance }) => {
      const img = new Image();
      img.src = `data:image/png;base64,${b64}`;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const ctx = c.getContext('2d')!;
      ctx.drawImage(img, 0, 0);
      const data = ctx.getImageData(0, 0, c.width, c.height).data;
      const r = (hex >> 16) & 255,
        g = (hex >> 8) & 255,
        b = hex & 255;
      let n = 0;
      for (let i = 0; i < data.length; i += 4) {
        if (
          Math.abs(data[i] - r) <= tolerance &&
          Math.abs(data[i + 1] - g) <= tolerance &&
          Math.abs(data[i + 2] - b) <= tolerance
        )
          n++;
      }
      return n;
    },
    { b64: png.toString('base64'), hex, tolerance },
  );
}

export async function messageText(page: Page): Promise<string> {
  return (await page.getByTestId('message-text').textContent()) ?? '';
}
