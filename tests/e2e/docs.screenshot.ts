/**
 * The README's screenshot (`npm run docs:screenshot`, not part of the e2e suite): the sample
 * walk with two handles dragged into a bend, the paper method as the ghost, the playhead
 * mid-clip; written to docs/screenshot.png.
 */
import { test } from '@playwright/test';
import { dragMouse, handleAt, openEditor, settle } from './helpers';

test.use({ viewport: { width: 1280, height: 760 } });

test('README screenshot', async ({ page }) => {
  await openEditor(page, '/');
  for (const [k, dx, dy] of [
    [1, 0, -60],
    [2, 40, 50],
  ] as const) {
    const h = await handleAt(page, k);
    await dragMouse(page, h, { x: h.x + dx, y: h.y + dy });
    await settle(page);
  }
  await page.locator('.lil-gui select').nth(1).selectOption('paper');
  await settle(page);
  await page.evaluate(() => window.__editor!.frameAll());
  const at = await page.evaluate(() => window.__editor!.project('node', 0));
  if (at !== null) {
    await page.mouse.move(at.x, at.y + 40);
    for (let i = 0; i < 6; i++) {
      await page.mouse.wheel(0, -300);
      await page.waitForTimeout(30);
    }
  }
  for (let i = 0; i < 240; i++) await page.keyboard.press('ArrowRight');
  await settle(page);
  // The view draws at full resolution again 800 ms after a drag (Viewer.setInteractive).
  await page.waitForTimeout(1200);
  await page.screenshot({ path: 'docs/screenshot.png' });
});
