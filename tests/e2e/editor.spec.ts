/**
 * The editor in a real (headless, software-rendered) Chromium, one page for the whole
 * sequence: each page load costs ~1.5 s in SwiftShader, so the steps share it.
 */
import { expect, test, type Page } from '@playwright/test';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { encodeDocument } from '../../src/core/doc/encode';
import type { EditDocument } from '../../src/core/doc/types';
import {
  MOCAP,
  countColourInScreenshot,
  dragMouse,
  handleAt,
  hasMocap,
  messageText,
  openEditor,
  settle,
  state,
} from './helpers';

const BONE = 0xe8d5b7;
const FOOT = 0xff4fa3;
const EDITED_PATH = 0x3ddc97;
const OFF_STRIDE = 0xfff3bf; // COLORS.offStride

test.describe.serial('editor', () => {
  // Generous: the 2-core machine is often shared with other jobs.
  test.describe.configure({ timeout: 120_000 });
  let page: Page;

  test.beforeAll(async ({ browser }) => {
    page = await browser.newPage();
    await openEditor(page);
  });

  test.afterAll(async () => {
    await page.close();
  });

  test('opens the generated sample and WebGL really draws the skeleton', async () => {
    const s = await state(page);
    expect(s.clip).not.toBeNull();
    expect(s.clip!.frameCount).toBeGreaterThan(100);
    // The header shows name, frames, fps and duration.
    await expect(page.getByTestId('clip-name')).toHaveText(s.clip!.name);
    await expect(page.getByTestId('clip-meta')).toContainText(`${s.clip!.frameCount} frames`);
    await expect(page.getByTestId('clip-meta')).toContainText('fps');
    await expect(page.getByTestId('clip-meta')).toContainText(' s');
    const gl = await page.evaluate(() => window.__editor!.glInfo());
    expect(gl.webgl2).toBe(true);
    expect(gl.renderer.length).toBeGreaterThan(0);
    // Pixels of the edited-path colour in the whole-path view, then frame the character (F)
    // and count bone and foot pixels in a real screenshot.
    const pathPixels = await countColourInScreenshot(page, EDITED_PATH, 12);
    await page.getByTestId('viewport').hover({ position: { x: 5, y: 300 } });
    await page.keyboard.press('f');
    await settle(page);
    const bones = await countColourInScreenshot(page, BONE);
    const feet = await countColourInScreenshot(page, FOOT, 20);
    expect(bones, 'bone-coloured pixels').toBeGreaterThan(150);
    expect(feet, 'foot-coloured pixels').toBeGreaterThan(10);
    expect(pathPixels, 'edited-path pixels').toBeGreaterThan(200);
    // The same through the GL read-back of the hook.
    expect(await page.evaluate((c) => window.__editor!.countPixels(c, 10), BONE)).toBeGreaterThan(
      150,
    );
    // The timeline and metrics panels are filled in.
    await expect(page.getByTestId('metrics-table')).toBeVisible();
    await expect(page.getByTestId('frame-label')).toContainText('source');
    await page.evaluate(() => window.__editor!.frameAll());
    await settle(page);
  });

  test('dragging on empty space orbits the camera and leaves the edit alone', async () => {
    const before = await state(page);
    const camBefore = await page.evaluate(() => window.__editor!.camera());
    const box = (await page.getByTestId('viewport').boundingBox())!;
    await dragMouse(
      page,
      { x: box.x + 40, y: box.y + box.height - 40 },
      { x: box.x + 140, y: box.y + box.height - 60 },
    );
    await settle(page);
    const after = await state(page);
    const camAfter = await page.evaluate(() => window.__editor!.camera());
    expect(after.doc).toEqual(before.doc);
    expect(after.dragCount).toBe(before.dragCount);
    expect(Math.hypot(camAfter[0] - camBefore[0], camAfter[2] - camBefore[2])).toBeGreaterThan(
      1e-3,
    );
    await page.evaluate(() => window.__editor!.frameAll());
    await settle(page);
  });

  let dragged: Awaited<ReturnType<typeof state>>;

  test('dragging a handle reshapes the path, recomputes the motion and the metrics', async () => {
    const before = await state(page);
    const summaryBefore = await page.getByTestId('edit-summary').textContent();
    const k = 2;
    const h = await handleAt(page, k);
    // Hover highlights the handle.
    await page.mouse.move(h.x, h.y);
    await expect.poll(async () => (await state(page)).hover).toBe(k);
    await dragMouse(page, h, { x: h.x - 90, y: h.y + 60 }, 10);
    await settle(page);
    dragged = await state(page);
    expect(dragged.dragCount).toBe(before.dragCount + 1);
    expect(dragged.undoDepth).toBe(before.undoDepth + 1);
    expect(dragged.doc.moves).toHaveLength(1);
    expect(dragged.doc.moves[0].index).toBe(k);
    const moved = Math.hypot(
      dragged.handles[k][0] - before.handles[k][0],
      dragged.handles[k][1] - before.handles[k][1],
    );
    expect(moved).toBeGreaterThan(0.5);
    // Other handles stay.
    expect(dragged.handles[0]).toEqual(before.handles[0]);
    expect(dragged.result!.checksum).not.toBe(before.result!.checksum);
    expect(dragged.result!.rootSamples).not.toEqual(before.result!.rootSamples);
    expect(dragged.result!.segments.map((s) => s.lengthAfter)).not.toEqual(
      before.result!.segments.map((s) => s.lengthAfter),
    );
    await expect(page.getByTestId('edit-summary')).not.toHaveText(summaryBefore ?? '');
  });

  test('undo and redo (keyboard and buttons) step through the drag', async () => {
    await page.keyboard.press('Control+z');
    await settle(page);
    const undone = await state(page);
    expect(undone.doc.moves).toEqual([]);
    expect(undone.redoDepth).toBe(1);
    await page.keyboard.press('Control+Shift+z');
    await settle(page);
    const redone = await state(page);
    expect(redone.doc).toEqual(dragged.doc);
    expect(redone.result!.checksum).toBe(dragged.result!.checksum);
    await page.getByRole('button', { name: 'Undo' }).click();
    await settle(page);
    expect((await state(page)).doc.moves).toEqual([]);
    await page.keyboard.press('Control+y');
    await settle(page);
    expect((await state(page)).result!.checksum).toBe(dragged.result!.checksum);
  });

  test('Escape during a drag restores the handle and adds no undo step', async () => {
    const before = await state(page);
    const h = await handleAt(page, 1);
    await page.mouse.move(h.x, h.y);
    await page.mouse.down();
    await page.mouse.move(h.x + 80, h.y - 40, { steps: 6 });
    await expect.poll(async () => (await state(page)).dragging).toBe(1);
    // Mid-drag the document follows the pointer.
    expect((await state(page)).doc.moves.some((m) => m.index === 1)).toBe(true);
    await page.keyboard.press('Escape');
    await page.mouse.up();
    await settle(page);
    const after = await state(page);
    expect(after.dragging).toBeNull();
    expect(after.doc).toEqual(before.doc);
    expect(after.undoDepth).toBe(before.undoDepth);
    expect(after.dragCount).toBe(before.dragCount);
    expect(after.result!.checksum).toBe(before.result!.checksum);
  });

  test('playback: Space plays, arrows step, the label shows output and source frames', async () => {
    await page.keyboard.press('Home');
    await page.keyboard.press('ArrowRight');
    await page.keyboard.press('ArrowRight');
    await settle(page);
    expect((await state(page)).playhead).toBe(2);
    await page.keyboard.press('ArrowLeft');
    await settle(page);
    const s = await state(page);
    expect(s.playhead).toBe(1);
    await expect(page.getByTestId('frame-label')).toContainText(`frame 2 / ${s.result!.framesOut}`);
    await expect(page.getByTestId('frame-label')).toContainText(`source ${s.sourceFrame + 1}`);
    await page.keyboard.press('Space');
    await expect
      .poll(async () => (await state(page)).playhead, { timeout: 5000 })
      .toBeGreaterThan(5);
    await page.keyboard.press('Space');
    await settle(page);
    expect((await state(page)).playing).toBe(false);
  });

  test('help overlay lists shortcuts and colours; the compare ghost draws a second method', async () => {
    await page.keyboard.press('Shift+?');
    await expect(page.getByTestId('help')).toBeVisible();
    await expect(page.getByTestId('help')).toContainText('undo');
    await expect(page.getByTestId('help')).toContainText('deleted cycle');
    await page.keyboard.press('Escape');
    await expect(page.getByTestId('help')).toBeHidden();
    const ghost = await page.evaluate(() => window.__editor!.colors.ghost);
    expect(await countColourInScreenshot(page, ghost, 6)).toBe(0);
    await page.locator('.lil-gui select').nth(1).selectOption('paper');
    await settle(page);
    const s = await state(page);
    expect(s.prefs.compare).toBe('paper');
    expect(s.compare?.method).toBe('paper');
    // Translucent ghost: count pixels near the blend of ghost and background.
    await page.keyboard.press('f');
    await settle(page);
    const hook = await page.evaluate(() =>
      window.__editor!.countPixels(window.__editor!.colors.ghost, 90),
    );
    expect(hook).toBeGreaterThan(20);
    await page.locator('.lil-gui select').nth(1).selectOption('none');
    await settle(page);
    expect((await state(page)).compare).toBeNull();
    await page.evaluate(() => window.__editor!.frameAll());
    await settle(page);
  });

  test('Copy link opens in a new page with the identical edited motion', async ({ browser }) => {
    const s = await state(page);
    await page.getByRole('button', { name: 'Copy link' }).click();
    await expect(page.getByTestId('message-text')).toContainText('characters');
    const link = await page.evaluate(() => document.body.dataset.lastLink ?? '');
    expect(link).toContain('#e=');
    const other = await browser.newPage();
    await openEditor(other, link);
    const t = await state(other);
    expect(t.doc).toEqual(s.doc);
    expect(t.result!.framesOut).toBe(s.result!.framesOut);
    expect(t.result!.checksum).toBe(s.result!.checksum);
    expect(t.result!.rootSamples).toEqual(s.result!.rootSamples);
    await other.close();
  });

  test('Export BVH downloads the edited clip and it re-loads with the same frames', async () => {
    const s = await state(page);
    const [download] = await Promise.all([
      page.waitForEvent('download'),
      page.getByRole('button', { name: 'Export BVH' }).click(),
    ]);
    const file = await download.path();
    const text = readFileSync(file, 'utf8');
    expect(text.startsWith('HIERARCHY')).toBe(true);
    expect(text).toContain(`Frames: ${s.result!.framesOut}`);
    await page.getByTestId('file-input').setInputFiles({
      name: download.suggestedFilename(),
      mimeType: 'text/plain',
      buffer: Buffer.from(text),
    });
    await expect(page.getByTestId('clip-name')).toHaveText(download.suggestedFilename());
    await settle(page);
    const r = await state(page);
    expect(r.clip!.frameCount).toBe(s.result!.framesOut);
    expect(r.doc.moves).toEqual([]);
    // With no handle moved the default method is the identity: the channels come back
    // as exported (6 decimals).
    expect(Math.abs(r.result!.checksum - s.result!.checksum)).toBeLessThan(
      1e-6 * r.clip!.frameCount * 100,
    );
    // Report JSON and .glb exports download too.
    const [report] = await Promise.all([
      page.waitForEvent('download'),
      page.getByRole('button', { name: 'Report JSON' }).click(),
    ]);
    const json = JSON.parse(readFileSync(await report.path(), 'utf8'));
    expect(json.report.framesOut).toBe(r.result!.framesOut);
    const [glb] = await Promise.all([
      page.waitForEvent('download'),
      page.getByRole('button', { name: 'Export .glb' }).click(),
    ]);
    const bytes = readFileSync(await glb.path());
    expect(bytes.subarray(0, 4).toString('latin1')).toBe('glTF');
  });

  test('a shared clip opens through the file input with its name and frame count', async () => {
    test.skip(!hasMocap, `shared clips not found at ${MOCAP}`);
    await page.getByTestId('file-input').setInputFiles(path.join(MOCAP, 'cmu_16_11.bvh'));
    await expect(page.getByTestId('clip-name')).toHaveText('cmu_16_11.bvh');
    await expect(page.getByTestId('clip-meta')).toContainText('534 frames');
    await expect(page.getByTestId('clip-meta')).toContainText('120 fps');
    await settle(page);
    const s = await state(page);
    expect(s.clip!.frameCount).toBe(534);
    expect(s.result).not.toBeNull();
  });

  test('an in-place clip: a drag says why, and "walk it on a still floor" makes it travel', async () => {
    test.skip(!hasMocap, `shared clips not found at ${MOCAP}`);
    const walk = page.getByRole('button', { name: 'walk it on a still floor' });
    await expect(walk).toBeHidden(); // cmu_16_11 travels
    await page
      .getByTestId('file-input')
      .setInputFiles(path.join(MOCAP, 'mixamo_walking_inplace.bvh'));
    await expect(page.getByTestId('clip-name')).toHaveText('mixamo_walking_inplace.bvh');
    await settle(page);
    await expect(walk).toBeVisible();
    const h = await handleAt(page, 1);
    await dragMouse(page, h, { x: h.x + 60, y: h.y + 20 });
    await settle(page);
    expect((await state(page)).doc.moves).toEqual([]);
    await expect(page.getByTestId('message-text')).toContainText('no path to edit');
    await walk.click();
    // A 1.03 s seamless cycle, walked 8 times (about 8 s).
    await expect(page.getByTestId('clip-name')).toHaveText('mixamo_walking_inplace walked ×8.bvh');
    await settle(page);
    expect((await state(page)).clip!.frameCount).toBe(8 * 31);
    await expect(walk).toBeHidden();
    const h2 = await handleAt(page, 2);
    await dragMouse(page, h2, { x: h2.x - 40, y: h2.y + 30 });
    await settle(page);
    const s = await state(page);
    expect(s.doc.moves).toHaveLength(1);
    expect(s.result!.metrics.output.travelCm).toBeGreaterThan(1000);
    // Back to the clip the next tests expect.
    await page.getByTestId('file-input').setInputFiles(path.join(MOCAP, 'cmu_16_11.bvh'));
    await expect(page.getByTestId('clip-name')).toHaveText('cmu_16_11.bvh');
    await settle(page);
  });

  test('a link to a local file asks for that file and applies the edit when it is opened', async ({
    browser,
  }) => {
    test.skip(!hasMocap, `shared clips not found at ${MOCAP}`);
    const h = await handleAt(page, 2);
    await dragMouse(page, h, { x: h.x - 50, y: h.y + 40 });
    await settle(page);
    const s = await state(page);
    expect(s.doc.source.kind).toBe('file');
    expect(s.doc.moves).toHaveLength(1);
    await page.getByRole('button', { name: 'Copy link' }).click();
    await expect(page.getByTestId('message-text')).toContainText('local file');
    const link = await page.evaluate(() => document.body.dataset.lastLink ?? '');
    const other = await browser.newPage();
    await openEditor(other, link);
    await expect(other.getByTestId('message-text')).toContainText('cmu_16_11.bvh');
    expect((await state(other)).pendingFile?.name).toBe('cmu_16_11.bvh');
    await other.getByTestId('file-input').setInputFiles(path.join(MOCAP, 'cmu_16_11.bvh'));
    await expect(other.getByTestId('clip-name')).toHaveText('cmu_16_11.bvh');
    await settle(other);
    const t = await state(other);
    expect(t.doc).toEqual(s.doc);
    expect(t.result!.checksum).toBe(s.result!.checksum);
    await other.close();
  });

  test('a bad file shows the parser message with its line, and the current clip stays', async () => {
    const before = await state(page);
    const bad =
      'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n1 2 3\n1 2\n';
    await page.getByTestId('file-input').setInputFiles({
      name: '<img src=x>broken.bvh',
      mimeType: 'text/plain',
      buffer: Buffer.from(bad),
    });
    await expect(page.getByTestId('message')).toBeVisible();
    await expect(page.getByTestId('message-text')).toContainText('line 11');
    expect(await messageText(page)).toContain('values');
    // The file name is shown as text, never parsed as markup.
    expect(await messageText(page)).toContain('<img src=x>broken.bvh');
    expect(await page.getByTestId('message').locator('img').count()).toBe(0);
    await settle(page);
    const after = await state(page);
    expect(after.clip!.name).toBe(before.clip!.name);
    expect(after.doc).toEqual(before.doc);
    expect(after.undoDepth).toBe(before.undoDepth);
    await expect(page.getByTestId('clip-name')).toHaveText(before.clip!.name);
  });

  test('a reload restores the autosaved clip and edit', async () => {
    // Make an edit on the current clip, let the autosave write it, reload.
    const h = await handleAt(page, 1);
    await dragMouse(page, h, { x: h.x + 60, y: h.y + 30 });
    await settle(page);
    const before = await state(page);
    expect(before.doc.moves.length).toBeGreaterThan(0);
    await page.waitForTimeout(900); // autosave debounce
    await openEditor(page, '/');
    const after = await state(page);
    expect(after.clip!.name).toBe(before.clip!.name);
    expect(after.doc).toEqual(before.doc);
    expect(after.result!.checksum).toBe(before.result!.checksum);
  });
});

test.describe('editor: steps the edit squeezes', () => {
  test.describe.configure({ timeout: 120_000 });

  test('an edit that squeezes steps names them and underlines them on the timeline', async ({
    page,
  }) => {
    await openEditor(page);
    const underlined = () =>
      page.evaluate((hex) => {
        const c = document.querySelector<HTMLCanvasElement>('.timeline-canvas')!;
        const data = c.getContext('2d')!.getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        for (let i = 0; i < data.length; i += 4) {
          if (
            data[i] === hex >> 16 &&
            data[i + 1] === ((hex >> 8) & 255) &&
            data[i + 2] === (hex & 255)
          )
            n++;
        }
        return n;
      }, OFF_STRIDE);
    expect(await underlined()).toBe(0);
    await expect(page.getByTestId('metrics')).not.toContainText('beyond ±10 %');
    // The end handle pulled back 1.7 times the last segment, past its neighbour: the path
    // doubles back and one cycle keeps 0.74 of its stride (at 1.8 the engine's second,
    // aimed landing now strides every cycle within the band). Set through a share link in
    // clip units (a screen drag's ground distance depends on the camera).
    const clean = await state(page);
    const [h2, h3] = [clean.handles[2], clean.handles[3]];
    const doc = {
      ...clean.doc,
      moves: [{ index: 3, dx: 1.7 * (h2[0] - h3[0]), dz: 1.7 * (h2[1] - h3[1]) }],
    } as unknown as EditDocument;
    await openEditor(page, `/#e=${encodeDocument(doc)}`);
    const s = await state(page);
    expect(s.doc.moves.map((m) => m.index)).toEqual([3]);
    await expect(page.getByTestId('metrics')).toContainText(/cycles? strides? beyond ±10 %/);
    const ratioCell = page
      .getByTestId('metrics-table')
      .locator('tr', { hasText: 'speed ratio' })
      .locator('td')
      .nth(2);
    await expect(ratioCell).toHaveClass('worse');
    expect(await underlined()).toBeGreaterThan(0);
    // New drops the edit, and with it the warning and the underline.
    await page.getByRole('button', { name: 'New' }).click();
    await settle(page);
    await expect(page.getByTestId('metrics')).not.toContainText('beyond ±10 %');
    await expect(ratioCell).not.toHaveClass('worse');
    expect(await underlined()).toBe(0);
  });
});
