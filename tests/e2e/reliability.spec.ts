/**
 * Bad input from outside (issue 6): a damaged link, a ?src= that 404s, a corrupt autosave.
 * Each shows a message in the page and leaves the user with working state.
 */
import { expect, test } from '@playwright/test';
import { messageText, openEditor, settle, state } from './helpers';

test.describe.serial('bad input from outside', () => {
  test.describe.configure({ timeout: 120_000 });
  test('a damaged link, a 404 ?src= and a non-http ?src= each explain themselves and open the sample', async ({
    page,
  }) => {
    await openEditor(page, '/#e=this-is-not-a-valid-edit');
    let s = await state(page);
    expect(s.clip).not.toBeNull();
    expect(s.doc.source.kind).toBe('sample');
    await expect(page.getByTestId('message')).toBeVisible();
    expect((await messageText(page)).toLowerCase()).toContain('link');

    // The preview server answers every path with the page, so the 404 comes from a route.
    await page.route(
      (url) => url.pathname === '/no-such-clip.bvh',
      (route) => route.fulfill({ status: 404, body: 'not here' }),
    );
    await openEditor(page, '/?src=/no-such-clip.bvh');
    s = await state(page);
    expect(s.clip).not.toBeNull();
    await expect(page.getByTestId('message')).toBeVisible();
    expect(await messageText(page)).toContain('404');

    await openEditor(page, '/?src=javascript:alert(1)');
    s = await state(page);
    expect(s.clip).not.toBeNull();
    expect(await messageText(page)).toContain('http');
  });

  test('a corrupt autosave is set aside with a message and the app starts clean', async ({
    page,
  }) => {
    await openEditor(page, '/');
    // Damage the saved document in IndexedDB, then reload.
    await page.evaluate(
      () =>
        new Promise<void>((resolve, reject) => {
          const req = indexedDB.open('footpath', 1);
          req.onupgradeneeded = () => req.result.createObjectStore('kv');
          req.onsuccess = () => {
            const tx = req.result.transaction('kv', 'readwrite');
            tx.objectStore('kv').put(
              '{"v": 1, "source": {"kind": "sample", "id": "x"}, "__proto__": {}}',
              'autosave.doc',
            );
            tx.objectStore('kv').put(
              { name: 'x.bvh', source: 'not json', text: 'HIERARCHY' },
              'autosave.clip',
            );
            tx.oncomplete = () => {
              req.result.close();
              resolve();
            };
            tx.onerror = () => reject(tx.error);
          };
          req.onerror = () => reject(req.error);
        }),
    );
    await openEditor(page, '/');
    await settle(page);
    const s = await state(page);
    expect(s.clip).not.toBeNull();
    expect(s.doc.moves).toEqual([]);
    await expect(page.getByTestId('message')).toBeVisible();
    expect((await messageText(page)).toLowerCase()).toContain('autosave');
    // The damaged records are kept under another key, not deleted.
    const keys = await page.evaluate(
      () =>
        new Promise<string[]>((resolve, reject) => {
          const req = indexedDB.open('footpath', 1);
          req.onsuccess = () => {
            const get = req.result.transaction('kv').objectStore('kv').getAllKeys();
            get.onsuccess = () => {
              req.result.close();
              resolve(get.result.map(String));
            };
            get.onerror = () => reject(get.error);
          };
          req.onerror = () => reject(req.error);
        }),
    );
    expect(keys.some((k) => k.startsWith('autosave.corrupt.'))).toBe(true);
  });
});
