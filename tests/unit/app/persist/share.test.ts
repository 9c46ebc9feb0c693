import { describe, expect, it } from 'vitest';
import { handlePositions } from '../../../../src/app/state/selectors';
import { bootstrap } from '../../../../src/app/persist/bootstrap';
import {
  AUTOSAVE_DOC_KEY,
  PREVIOUS_PREFIX,
  attachAutosave,
} from '../../../../src/app/persist/autosave';
import { openFile } from '../../../../src/app/persist/files';
import { createMemoryKeyValue } from '../../../../src/app/persist/kv';
import {
  checkClipUrl,
  fetchClip,
  nameFromUrl,
  openLaunchRequest,
  readLaunchRequest,
  shareUrl,
} from '../../../../src/app/persist/share';
import { defaultDocument, withMove } from '../../../../src/core/doc/document';
import { encodeDocument } from '../../../../src/core/doc/encode';
import { sha256Hex } from '../../../../src/core/doc/sha256';
import { fakeClipText } from '../state/fakes';
import { SAMPLE_ID, dragHandle, storeWithFakes } from './helpers';

const PAGE = 'https://footpath.example/app/index.html';

function fakeFetch(routes: Record<string, () => Response | Promise<Response>>): typeof fetch {
  return ((input: string | URL | Request, init?: RequestInit) => {
    const url = String(input);
    const route = routes[url];
    if (route === undefined) return Promise.reject(new TypeError('Failed to fetch'));
    if (init?.signal?.aborted) return Promise.reject(new DOMException('aborted', 'AbortError'));
    return Promise.resolve(route());
  }) as typeof fetch;
}

function blob(name: string, text: string) {
  const bytes = new TextEncoder().encode(text);
  return {
    name,
    size: bytes.length,
    arrayBuffer: () => Promise.resolve(bytes.buffer as ArrayBuffer),
  };
}

describe('share links', () => {
  it('shareUrl → readLaunchRequest gives back the document; ?src= is dropped', () => {
    const doc = withMove(defaultDocument({ kind: 'sample', id: SAMPLE_ID }), 1, 12.5, -3);
    const url = shareUrl(doc, `${PAGE}?src=https%3A%2F%2Fx.org%2Fa.bvh#old`);
    expect(url.startsWith(`${PAGE}#e=`)).toBe(true);
    const request = readLaunchRequest(url);
    expect(request).toEqual({ kind: 'link', doc });
  });

  it('a damaged link, a non-http src and a bad URL are reported, not thrown', () => {
    const bad = readLaunchRequest(`${PAGE}#e=AAAA`);
    expect(bad.kind).toBe('badLink');
    const js = readLaunchRequest(`${PAGE}?src=javascript:alert(1)`);
    expect(js).toMatchObject({ kind: 'badSrc' });
    expect(js.kind === 'badSrc' && js.reason).toContain('only http: and https:');
    expect(readLaunchRequest(`${PAGE}?src=https://x.org/walk.bvh`)).toEqual({
      kind: 'src',
      url: 'https://x.org/walk.bvh',
    });
    expect(readLaunchRequest(PAGE)).toEqual({ kind: 'none' });
    expect(() => checkClipUrl('https://user:pw@x.org/a')).toThrow('user name');
    expect(nameFromUrl('https://x.org/mocap/walk%2001.bvh?x=1')).toBe('walk 01.bvh');
  });

  it('a sample link opens the sample with the edit, reproducing the same result', async () => {
    const a = storeWithFakes();
    await a.store.getState().loadSample();
    await dragHandle(a.store, 2, 70, 9);
    const link = shareUrl(a.store.getState().doc, PAGE);
    const b = storeWithFakes();
    expect(await openLaunchRequest(b.store, readLaunchRequest(link), { sampleId: SAMPLE_ID })).toBe(
      true,
    );
    expect(b.store.getState().doc).toEqual(a.store.getState().doc);
    expect(Array.from(b.store.getState().session.result!.motion.data)).toEqual(
      Array.from(a.store.getState().session.result!.motion.data),
    );
    expect(b.store.getState().baseline).toEqual(a.store.getState().doc);
  });

  it('a bad link loads the sample and says why', async () => {
    const { store } = storeWithFakes();
    expect(
      await openLaunchRequest(store, readLaunchRequest(`${PAGE}#e=@@`), { sampleId: SAMPLE_ID }),
    ).toBe(false);
    expect(store.getState().session.clip!.source).toEqual({ kind: 'sample', id: SAMPLE_ID });
    expect(store.getState().session.status!.kind).toBe('error');
    expect(store.getState().session.status!.text).toMatch(
      /^This link could not be opened \(.*base64url/,
    );
  });

  it('a link for an unknown sample id falls back with a message', async () => {
    const { store } = storeWithFakes();
    const link = shareUrl(defaultDocument({ kind: 'sample', id: 'other' }), PAGE);
    expect(await openLaunchRequest(store, readLaunchRequest(link), { sampleId: SAMPLE_ID })).toBe(
      false,
    );
    expect(store.getState().session.status!.text).toContain('"other"');
  });

  it('a url link fetches the clip and applies the edit', async () => {
    const url = 'https://x.org/walk.bvh';
    const doc = withMove(defaultDocument({ kind: 'url', url }), 1, 4, 4);
    const { store } = storeWithFakes();
    const fetch = fakeFetch({ [url]: () => new Response(fakeClipText(90)) });
    const ok = await openLaunchRequest(store, readLaunchRequest(shareUrl(doc, PAGE)), {
      sampleId: SAMPLE_ID,
      fetch,
    });
    expect(ok).toBe(true);
    expect(store.getState().session.clip).toMatchObject({
      name: 'walk.bvh',
      frameCount: 90,
      source: { kind: 'url', url },
    });
    expect(store.getState().doc).toEqual(doc);
  });

  it('?src= failures (404, too big, timeout, network, bad clip) show a message over the sample', async () => {
    const base = 'https://x.org/';
    const fetch = fakeFetch({
      [`${base}missing.bvh`]: () => new Response('nope', { status: 404, statusText: 'Not Found' }),
      [`${base}huge.bvh`]: () => new Response('x'.repeat(2000)),
      [`${base}declared.bvh`]: () => new Response('x', { headers: { 'content-length': '999999' } }),
      [`${base}slow.bvh`]: () => new Promise<Response>(() => {}),
      [`${base}broken.bvh`]: () => new Response('HIERARCHY'),
    });
    const cases: [string, string][] = [
      ['missing.bvh', 'the server answered 404 Not Found'],
      ['huge.bvh', 'more than the 1000 bytes allowed'],
      ['declared.bvh', '999999 bytes'],
      ['slow.bvh', 'no answer within 0.05 s'],
      ['gone.bvh', 'network error (Failed to fetch)'],
      ['broken.bvh', 'line 3: 8 values, expected 9'],
    ];
    for (const [file, message] of cases) {
      const { store } = storeWithFakes();
      const ok = await openLaunchRequest(
        store,
        { kind: 'src', url: `${base}${file}` },
        {
          sampleId: SAMPLE_ID,
          fetch,
          maxBytes: 1000,
          timeoutMs: 50,
        },
      );
      expect(ok).toBe(false);
      expect(store.getState().session.clip!.source.kind).toBe('sample');
      expect(store.getState().session.status!.kind).toBe('error');
      expect(store.getState().session.status!.text).toContain(message);
    }
  });

  it('fetchClip refuses non-http URLs before fetching', async () => {
    let called = false;
    const fetch = (() => {
      called = true;
      return Promise.resolve(new Response(''));
    }) as typeof globalThis.fetch;
    await expect(fetchClip('file:///etc/passwd', { fetch })).rejects.toThrow(
      'only http: and https:',
    );
    expect(called).toBe(false);
  });

  it('a file link asks for the file and applies the edit to the file with that content', async () => {
    const text = fakeClipText(75);
    const sha256 = sha256Hex(new TextEncoder().encode(text));
    const doc = withMove(defaultDocument({ kind: 'file', name: 'take3.bvh', sha256 }), 2, 6, 6);
    const { store } = storeWithFakes();
    await openLaunchRequest(store, readLaunchRequest(shareUrl(doc, PAGE)), { sampleId: SAMPLE_ID });
    expect(store.getState().session.status!.text).toBe(
      'This link edits take3.bvh; open that file to see the edit.',
    );
    expect(store.getState().session.clip!.source.kind).toBe('sample');
    // Another file first: no edit applied.
    expect(await openFile(store, blob('other.bvh', fakeClipText(60)))).toBe(true);
    expect(store.getState().doc.moves).toEqual([]);
    // The right content, renamed.
    expect(await openFile(store, blob('take3-copy.bvh', text))).toBe(true);
    expect(store.getState().doc.moves).toEqual(doc.moves);
    expect(store.getState().session.clip!.source).toEqual({
      kind: 'file',
      name: 'take3-copy.bvh',
      sha256,
    });
  });

  it('openFile refuses an oversize file and keeps the work', async () => {
    const { store } = storeWithFakes();
    await store.getState().loadSample();
    const clip = store.getState().session.clip;
    expect(await openFile(store, blob('big.bvh', 'x'.repeat(50)), 10)).toBe(false);
    expect(store.getState().session.clip).toBe(clip);
    expect(store.getState().session.status!.text).toContain('more than the 10 bytes allowed');
  });
});

describe('bootstrap', () => {
  it('no link: restores the autosave; none: opens the sample', async () => {
    const kv = createMemoryKeyValue();
    const first = storeWithFakes();
    const boot1 = await bootstrap(first.store, { href: PAGE, kv, sampleId: SAMPLE_ID });
    expect(boot1.restored).toBe('none');
    expect(first.store.getState().session.clip!.source.kind).toBe('sample');
    await dragHandle(first.store, 1, 44, 4);
    await boot1.autosave!.flush();
    boot1.autosave!.detach();

    const second = storeWithFakes();
    const boot2 = await bootstrap(second.store, { href: PAGE, kv, sampleId: SAMPLE_ID });
    expect(boot2.restored).toBe('restored');
    expect(second.store.getState().doc).toEqual(first.store.getState().doc);
    boot2.autosave!.detach();
  });

  it('a corrupt autosave: sample opens and the notice stays visible', async () => {
    const kv = createMemoryKeyValue([[AUTOSAVE_DOC_KEY, '{"v":7}']]);
    const { store } = storeWithFakes();
    const boot = await bootstrap(store, { href: PAGE, kv, sampleId: SAMPLE_ID, now: () => 5 });
    expect(boot.restored).toBe('corrupt');
    expect(store.getState().session.clip!.source.kind).toBe('sample');
    expect(store.getState().session.status!.text).toContain('version 7 is not supported');
    expect(kv.map.get('autosave.corrupt.5.doc')).toBe('{"v":7}');
    boot.autosave!.detach();
  });

  it('a link keeps the previous autosave aside instead of overwriting it', async () => {
    const kv = createMemoryKeyValue();
    const first = storeWithFakes();
    await first.store.getState().loadClipText(fakeClipText(50), 'mine.bvh', {
      kind: 'file',
      name: 'mine.bvh',
      sha256: 'a'.repeat(64),
    });
    const autosave = attachAutosave(first.store, kv);
    await autosave.flush();
    autosave.detach();
    const savedDoc = kv.map.get(AUTOSAVE_DOC_KEY);

    const link = shareUrl(
      withMove(defaultDocument({ kind: 'sample', id: SAMPLE_ID }), 1, 2, 2),
      PAGE,
    );
    const second = storeWithFakes();
    const boot = await bootstrap(second.store, {
      href: link,
      kv,
      sampleId: SAMPLE_ID,
      now: () => 9,
    });
    expect(boot.request.kind).toBe('link');
    expect(second.store.getState().doc.moves).toHaveLength(1);
    expect(kv.map.get(`${PREVIOUS_PREFIX}9.doc`)).toBe(savedDoc);
    boot.autosave!.detach();
  });

  it('a file link for the autosaved clip opens it from the autosave', async () => {
    const kv = createMemoryKeyValue();
    const text = fakeClipText(64);
    const source = {
      kind: 'file',
      name: 'mine.bvh',
      sha256: sha256Hex(new TextEncoder().encode(text)),
    } as const;
    const first = storeWithFakes();
    await first.store.getState().loadClipText(text, 'mine.bvh', source);
    const autosave = attachAutosave(first.store, kv);
    await autosave.flush();
    autosave.detach();
    const doc = withMove(defaultDocument(source), 3, 1, 1);
    const second = storeWithFakes();
    const boot = await bootstrap(second.store, {
      href: `${PAGE}#e=${encodeDocument(doc)}`,
      kv,
      sampleId: SAMPLE_ID,
    });
    expect(second.store.getState().session.clip!.name).toBe('mine.bvh');
    expect(second.store.getState().doc).toEqual(doc);
    expect(second.store.getState().session.pendingFile).toBeNull();
    boot.autosave!.detach();
  });

  it('openHref with a link for the open clip edits it in place as an undo step', async () => {
    const { store, core } = storeWithFakes();
    const boot = await bootstrap(store, { href: PAGE, kv: null, sampleId: SAMPLE_ID });
    const clip = store.getState().session.clip;
    const parses = core.calls.parse;
    const doc = withMove(defaultDocument({ kind: 'sample', id: SAMPLE_ID }), 2, 8, 8);
    expect(await boot.openHref(shareUrl(doc, PAGE))).toBe(true);
    expect(store.getState().session.clip).toBe(clip);
    expect(core.calls.parse).toBe(parses);
    expect(store.getState().doc).toEqual(doc);
    expect(store.getState().history.past).toHaveLength(1);
    // The same link again changes nothing.
    expect(await boot.openHref(shareUrl(doc, PAGE))).toBe(true);
    expect(store.getState().history.past).toHaveLength(1);
    expect(store.getState().baseline).toEqual(doc);
  });

  it('openHref with a link equal to the current edit makes it the Revert point, no undo step', async () => {
    const { store } = storeWithFakes();
    const boot = await bootstrap(store, { href: PAGE, kv: null, sampleId: SAMPLE_ID });
    const x = handlePositions(store.getState())![4]!;
    store.getState().beginDrag(2);
    store.getState().dragTo(x + 8, 8);
    store.getState().endDrag();
    await store.getState().idle();
    const edited = store.getState().doc;
    const depth = store.getState().history.past.length;
    expect(store.getState().baseline.moves).toEqual([]);
    expect(await boot.openHref(shareUrl(edited, PAGE))).toBe(true);
    expect(store.getState().doc).toEqual(edited);
    expect(store.getState().history.past).toHaveLength(depth);
    expect(store.getState().baseline).toEqual(edited);
    store.getState().newDocument();
    store.getState().revert();
    await store.getState().idle();
    expect(store.getState().doc).toEqual(edited);
  });
});
