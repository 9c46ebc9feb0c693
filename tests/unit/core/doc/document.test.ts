import { describe, expect, it } from 'vitest';
import {
  defaultDocument,
  documentsEqual,
  sameSource,
  unwalked,
  walkedOf,
  withMethod,
  withMove,
  withParams,
} from '../../../../src/core/doc/document';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';

const SOURCE = { kind: 'sample', id: 'walk' } as const;

describe('document builders', () => {
  it('defaultDocument has no moves and the default params', () => {
    const doc = defaultDocument(SOURCE);
    expect(doc).toEqual({
      v: 1,
      source: SOURCE,
      method: 'footpath',
      params: DEFAULT_ANALYSIS_PARAMS,
      moves: [],
    });
  });

  it('withMove replaces one entry, keeps indices sorted, drops zero moves, never mutates', () => {
    const start = defaultDocument(SOURCE);
    const a = withMove(start, 2, 1, 2);
    const b = withMove(a, 0, 3, 4);
    const c = withMove(b, 2, 5, 6);
    expect(start.moves).toEqual([]);
    expect(a.moves).toEqual([{ index: 2, dx: 1, dz: 2 }]);
    expect(c.moves).toEqual([
      { index: 0, dx: 3, dz: 4 },
      { index: 2, dx: 5, dz: 6 },
    ]);
    expect(withMove(c, 0, 0, 0).moves).toEqual([{ index: 2, dx: 5, dz: 6 }]);
  });

  it('withParams drops moves only when the number of controls changes', () => {
    const moved = withMove(defaultDocument(SOURCE), 1, 1, 1);
    expect(withParams(moved, { tension: 0.5 }).moves).toHaveLength(1);
    expect(withParams(moved, { controls: 5 }).moves).toEqual([]);
    expect(withParams(moved, { controls: 5 }).params.controls).toBe(5);
    expect(moved.params.controls).toBe(DEFAULT_ANALYSIS_PARAMS.controls);
  });

  it('documentsEqual and sameSource compare by value', () => {
    const a = withMethod(defaultDocument(SOURCE), 'paper');
    const b = withMethod(defaultDocument({ kind: 'sample', id: 'walk' }), 'paper');
    expect(documentsEqual(a, b)).toBe(true);
    expect(documentsEqual(a, withMethod(b, 'naive'))).toBe(false);
    const sha = 'b'.repeat(64);
    expect(
      sameSource(
        { kind: 'file', name: 'x.bvh', sha256: sha },
        { kind: 'file', name: 'renamed.bvh', sha256: sha },
      ),
    ).toBe(true);
    expect(sameSource({ kind: 'url', url: 'https://a/x' }, { kind: 'sample', id: 'x' })).toBe(
      false,
    );
    // A walk on a still floor is another clip; unwalked gives the one its reader opens.
    const walked = { kind: 'file', name: 'x.bvh', sha256: sha, walked: 4 } as const;
    expect(sameSource(walked, { kind: 'file', name: 'x.bvh', sha256: sha })).toBe(false);
    expect(sameSource(walked, { ...walked, name: 'y.bvh' })).toBe(true);
    expect(sameSource(walked, { ...walked, walked: 2 })).toBe(false);
    expect(walkedOf(walked)).toBe(4);
    expect(walkedOf(SOURCE)).toBe(0);
    expect(unwalked(walked)).toEqual({ kind: 'file', name: 'x.bvh', sha256: sha });
    expect(unwalked({ kind: 'url', url: 'https://a/x', walked: 2 })).toEqual({
      kind: 'url',
      url: 'https://a/x',
    });
  });
});
