/**
 * The parts of the editor around the edit itself, with real pointers: the follow-the-character
 * camera, the progress bar while a big file parses in the worker, and New / Revert.
 */
import { expect, test, type Page } from '@playwright/test';
import { dragMouse, handleAt, openEditor, settle, state } from './helpers';

type View = {
  camera: number[];
  target: number[];
  legLength: number;
  prints: { edited: number; compare: number };
};

async function view(page: Page): Promise<View> {
  return page.evaluate(() => window.__editor!.debugScene());
}

/** Screen position (page px) of skeleton node 0, the root joint. */
async function rootOnScreen(page: Page): Promise<{ x: number; y: number }> {
  const p = await page.evaluate(() => window.__editor!.project('node', 0));
  expect(p, 'the root joint projects onto the screen').not.toBeNull();
  return p!;
}

/** Presses a shortcut with the pointer resting on an empty corner of the viewport. */
async function key(page: Page, name: string): Promise<void> {
  await page.getByTestId('viewport').hover({ position: { x: 5, y: 300 } });
  await page.keyboard.press(name);
  await settle(page);
}

/**
 * A long synthetic clip (legs swinging while the root walks along +x), written with 10
 * decimals so the text is big (~17 MB at 80000 frames of 15 values) and the worker parses
 * it in several progress steps (one per 4 MB of text, ≥ 16 ms apart), while the clip itself stays cheap to analyse.
 */
function bigClip(frames: number): string {
  const leg = (side: string, x: number) =>
    `  JOINT ${side}UpLeg\n  {\n    OFFSET ${x} -5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n` +
    `    JOINT ${side}Leg\n    {\n      OFFSET 0 -42 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n` +
    `      End Site\n      {\n        OFFSET 0 -42 0\n      }\n    }\n  }\n`;
  const head =
    'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n' +
    '  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n' +
    leg('Left', 9) +
    leg('Right', -9) +
    `}\nMOTION\nFrames: ${frames}\nFrame Time: 0.008333\n`;
  const rows: string[] = [];
  const v = (x: number) => x.toFixed(10);
  for (let f = 0; f < frames; f++) {
    const t = f * 0.008333;
    const s = Math.sin(t * 6);
    // Hips x y z, rotations z x y; each leg: hip z x y, knee z x y.
    const row = [t * 130, 90, 2 * Math.sin(t * 3), 0, 0, 0];
    row.push(0, 30 * s, 0, 0, Math.max(0, 20 * s), 0, 0, -30 * s, 0, 0, Math.max(0, -20 * s), 0);
    rows.push(row.map(v).join(' '));
  }
  return head + rows.join('\n') + '\n';
}

test.describe('around the edit', () => {
  test.describe.configure({ timeout: 120_000 });

  test('Follow keeps the character in view: the camera target travels with the root', async ({
    page,
  }) => {
    await openEditor(page);
    const s = await state(page);
    expect(s.prefs).toMatchObject({ followCamera: false });
    const [first, , last] = s.result!.rootSamples;
    const travel = Math.hypot(last[0] - first[0], last[1] - first[1]);
    expect(travel, 'the sample walks somewhere').toBeGreaterThan(0.5);

    // Follow off: jumping to the last frame moves the character on screen, not the camera.
    await key(page, 'Home');
    const offStart = { view: await view(page), root: await rootOnScreen(page) };
    await key(page, 'End');
    const offEnd = { view: await view(page), root: await rootOnScreen(page) };
    expect(offEnd.view.target).toEqual(offStart.view.target);
    const offShift = Math.hypot(offEnd.root.x - offStart.root.x, offEnd.root.y - offStart.root.y);
    expect(offShift, 'without follow the character walks across the screen').toBeGreaterThan(40);

    // Follow on (the overlay button): the target moves by the root's ground travel.
    await key(page, 'Home');
    await page.getByRole('button', { name: 'Follow' }).click();
    await expect(page.getByRole('button', { name: 'Follow' })).toHaveClass(/\bon\b/);
    expect((await state(page)).prefs).toMatchObject({ followCamera: true });
    await settle(page);
    const onStart = { view: await view(page), root: await rootOnScreen(page) };
    await key(page, 'End');
    const onEnd = { view: await view(page), root: await rootOnScreen(page) };
    const moved = [0, 1, 2].map((i) => onEnd.view.target[i] - onStart.view.target[i]);
    expect(Math.abs(moved[1]), 'the target stays at ground height').toBeLessThan(1e-6);
    // The root joint's ground travel vs the result's root path: the same walk.
    expect(Math.hypot(moved[0], moved[2])).toBeGreaterThan(travel * 0.8);
    expect(Math.hypot(moved[0], moved[2])).toBeLessThan(travel * 1.2);
    // The camera keeps its offset from the target, so the character stays where it was.
    const offset = (v: View) => [0, 1, 2].map((i) => v.camera[i] - v.target[i]);
    offset(onEnd.view).forEach((c, i) => expect(c).toBeCloseTo(offset(onStart.view)[i], 6));
    const onShift = Math.hypot(onEnd.root.x - onStart.root.x, onEnd.root.y - onStart.root.y);
    expect(onShift, 'with follow the character stays in place on screen').toBeLessThan(
      offShift / 4,
    );

    // The C shortcut turns it off again: the camera stops travelling.
    await key(page, 'c');
    await expect(page.getByRole('button', { name: 'Follow' })).not.toHaveClass(/\bon\b/);
    const again = await view(page);
    await key(page, 'Home');
    expect((await view(page)).target).toEqual(again.target);
  });

  test('a big file parses in the worker behind a progress bar that fills to 100 %', async ({
    page,
  }) => {
    await openEditor(page);
    const text = bigClip(80_000);
    expect(text.length).toBeGreaterThan(12 * 1024 * 1024);
    await page.evaluate(() => {
      const w = window as unknown as {
        __progress: { hidden: boolean; fraction: number; label: string }[];
        __frames: number;
      };
      w.__progress = [];
      w.__frames = 0;
      const bar = document.querySelector<HTMLElement>('[data-testid="progress"]')!;
      const record = () => {
        const entry = {
          hidden: bar.hidden === true,
          fraction: Number(bar.dataset.fraction ?? 'NaN'),
          label: bar.textContent ?? '',
        };
        const prev = w.__progress[w.__progress.length - 1];
        if (!prev || prev.hidden !== entry.hidden || prev.label !== entry.label)
          w.__progress.push(entry);
      };
      new MutationObserver(record).observe(bar, {
        attributes: true,
        childList: true,
        subtree: true,
        characterData: true,
      });
      // The page keeps drawing frames while the worker parses.
      const tick = () => {
        if (!bar.hidden) w.__frames++;
        requestAnimationFrame(tick);
      };
      requestAnimationFrame(tick);
    });
    await page.getByTestId('file-input').setInputFiles({
      name: 'long-walk.bvh',
      mimeType: 'text/plain',
      buffer: Buffer.from(text),
    });
    await expect(page.getByTestId('progress')).toBeVisible();
    await expect(page.getByTestId('clip-name')).toHaveText('long-walk.bvh', { timeout: 90_000 });
    await expect(page.getByTestId('progress')).toBeHidden();
    await settle(page);
    const log = await page.evaluate(
      () =>
        (
          window as unknown as {
            __progress: { hidden: boolean; fraction: number; label: string }[];
          }
        ).__progress,
    );
    const shown = log.filter((e) => !e.hidden);
    expect(shown.length, 'several progress steps were shown').toBeGreaterThanOrEqual(3);
    for (const e of shown) expect(e.label).toContain('long-walk.bvh');
    const fractions = shown.map((e) => e.fraction);
    for (let i = 1; i < fractions.length; i++)
      expect(fractions[i]).toBeGreaterThanOrEqual(fractions[i - 1]!);
    expect(
      fractions.some((f) => f > 0 && f < 1),
      'a partial step',
    ).toBe(true);
    expect(fractions[fractions.length - 1]).toBe(1);
    expect(shown[shown.length - 1]!.label).toContain('100 %');
    expect(log[log.length - 1]!.hidden, 'the bar goes away once the clip is open').toBe(true);
    const frames = await page.evaluate(() => (window as unknown as { __frames: number }).__frames);
    expect(frames, 'animation frames while the bar was up').toBeGreaterThanOrEqual(3);
    const s = await state(page);
    expect(s.clip!.frameCount).toBe(80_000);
    expect(await page.evaluate(() => window.__editor!.getState().loading)).toBeNull();
  });

  test('New drops the edit; Revert returns to the opened clip, or to the link it came from', async ({
    page,
  }) => {
    await openEditor(page);
    const opened = await state(page);
    expect(opened.doc.moves).toEqual([]);
    const unedited = opened.result!.checksum;

    // A plain opened clip: Revert is its unedited state, as one undo step.
    let h = await handleAt(page, 2);
    await dragMouse(page, h, { x: h.x - 70, y: h.y + 50 });
    await settle(page);
    const edited = await state(page);
    expect(edited.doc.moves).toHaveLength(1);
    expect(edited.result!.checksum).not.toBe(unedited);
    await page.getByRole('button', { name: 'Revert' }).click();
    await settle(page);
    let s = await state(page);
    expect(s.doc).toEqual(opened.doc);
    expect(s.result!.checksum).toBe(unedited);
    expect(s.undoDepth).toBe(edited.undoDepth + 1);
    await page.getByRole('button', { name: 'Undo' }).click();
    await settle(page);
    expect((await state(page)).doc).toEqual(edited.doc);

    // Open that edit as a link: the link's edit is what Revert returns to, New drops it.
    await page.getByRole('button', { name: 'Copy link' }).click();
    const link = await page.evaluate(() => document.body.dataset.lastLink ?? '');
    expect(link).toContain('#e=');
    await openEditor(page, link);
    const linked = await state(page);
    expect(linked.doc).toEqual(edited.doc);
    expect(linked.result!.checksum).toBe(edited.result!.checksum);
    h = await handleAt(page, 1);
    await dragMouse(page, h, { x: h.x + 60, y: h.y - 40 });
    await settle(page);
    const more = await state(page);
    expect(more.doc.moves).toHaveLength(2);

    await page.getByRole('button', { name: 'New' }).click();
    await settle(page);
    s = await state(page);
    expect(s.doc.moves).toEqual([]);
    expect(s.doc.method).toBe('footpath');
    expect(s.result!.checksum).toBe(unedited);
    expect(s.undoDepth).toBe(more.undoDepth + 1);

    await page.getByRole('button', { name: 'Revert' }).click();
    await settle(page);
    s = await state(page);
    expect(s.doc).toEqual(linked.doc);
    expect(s.result!.checksum).toBe(linked.result!.checksum);
    expect(s.undoDepth).toBe(more.undoDepth + 2);

    // Both are undo steps: back through New to the two-handle edit.
    await key(page, 'Control+z');
    expect((await state(page)).doc.moves).toEqual([]);
    await key(page, 'Control+z');
    s = await state(page);
    expect(s.doc).toEqual(more.doc);
    expect(s.result!.checksum).toBe(more.result!.checksum);
  });

  test('fit handles sets N to the fewest that follow the walk, as one undo step', async ({
    page,
  }) => {
    await openEditor(page);
    const n = page.getByRole('textbox', { name: 'handles N' });
    await n.fill('9');
    await n.press('Enter');
    await settle(page);
    expect((await state(page)).handles).toHaveLength(9);
    const depth = (await state(page)).undoDepth;
    await page.locator('.lil-gui button', { hasText: 'fit handles to the walk' }).click();
    await settle(page);
    const s = await state(page);
    // The sample follows its 4-point spline (the paper's experiment).
    expect(s.handles).toHaveLength(4);
    expect(s.undoDepth).toBe(depth + 1);
    await expect(page.getByTestId('message-text')).toContainText(
      '4 handles: the walk stays within',
    );
  });

  test('on software GL a drag draws at half resolution, full again only after it', async ({
    page,
  }) => {
    await openEditor(page);
    const gl = await page.evaluate(() => window.__editor!.glInfo());
    test.skip(!/swiftshader|llvmpipe|software/i.test(gl.renderer), `hardware GL: ${gl.renderer}`);
    const width = () => page.evaluate(() => document.querySelector('canvas')!.width);
    const full = await width();
    const h = await handleAt(page, 1);
    await page.mouse.move(h.x, h.y);
    await page.mouse.down();
    await page.mouse.move(h.x + 40, h.y - 20, { steps: 4 });
    expect(await width()).toBe(Math.floor(full / 2));
    await page.mouse.up();
    await settle(page);
    // Not at pointer-up: the reallocation would block the drag's final result.
    expect(await width()).toBe(Math.floor(full / 2));
    await expect.poll(width, { timeout: 3000 }).toBe(full);
    expect((await state(page)).undoDepth).toBe(1);
  });

  test('split compare: the edit on the left, the compare method on the right, handles drag in either half', async ({
    page,
  }) => {
    await openEditor(page);
    await page.locator('.lil-gui select').nth(1).selectOption('naive');
    await page.locator('.lil-gui select').nth(2).selectOption('split');
    await settle(page);
    await expect(page.getByTestId('split-labels')).toBeVisible();
    await expect(page.getByTestId('split-labels')).toContainText('footpath');
    await expect(page.getByTestId('split-labels')).toContainText('naive (compare)');
    expect((await state(page)).compare?.method).toBe('naive');
    await key(page, 'f');
    const count = (hex: 'bone' | 'ghost', tolerance: number, half: 'left' | 'right') =>
      page.evaluate(
        ([h, t, side]) =>
          window.__editor!.countPixels(window.__editor!.colors[h], t, side as 'left' | 'right'),
        [hex, tolerance, half] as const,
      );
    // The opaque skeleton (exact bone colour) only on the left; the translucent ghost on the right.
    expect(await count('bone', 10, 'left')).toBeGreaterThan(20);
    expect(await count('bone', 10, 'right')).toBe(0);
    expect(await count('ghost', 90, 'right')).toBeGreaterThan(20);
    // The compare method's footprints, in the right half only.
    const prints = (await view(page)).prints;
    expect(prints.compare).toBeGreaterThan(4);
    expect(prints.edited).toBeGreaterThan(4);

    // The same camera in both halves: a handle sits half a viewport to the right there too.
    await page.evaluate(() => window.__editor!.frameAll());
    await settle(page);
    const box = (await page.getByTestId('viewport').boundingBox())!;
    const left = await handleAt(page, 2);
    const right = { x: left.x + Math.floor(box.width / 2), y: left.y };
    await dragMouse(page, right, { x: right.x + 30, y: right.y - 40 });
    await settle(page);
    const s = await state(page);
    expect(s.doc.moves.map((m) => m.index)).toEqual([2]);
    expect(s.undoDepth).toBeGreaterThanOrEqual(1);
    expect(s.compare?.method).toBe('naive');

    // Back to the ghost: one full-width view, no labels.
    await page.locator('.lil-gui select').nth(2).selectOption('ghost');
    await settle(page);
    await expect(page.getByTestId('split-labels')).toBeHidden();
    expect((await view(page)).prints.compare).toBe(0);
  });
});
