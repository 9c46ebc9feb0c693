/**
 * Every colour the editor draws with, in one place: the scene, the timeline strip and the
 * help legend all read from here, so the legend cannot drift from what is on screen.
 */
export const COLORS = {
  background: 0x1d2026,
  gridMajor: 0x6a7280,
  gridMinor: 0x4a505c,
  /** Unlit bone colour: the e2e test counts pixels of exactly this colour. */
  bone: 0xe8d5b7,
  joint: 0xf4f1ea,
  /** Ankle, toe and toe End Site of both legs. */
  foot: 0xff4fa3,
  ghost: 0xffd166,
  originalPath: 0x8d99ae,
  editedPath: 0x3ddc97,
  editedCurve: 0xb8f5d9,
  handle: 0x4dabf7,
  handleHover: 0xffffff,
  handleDrag: 0xff9f1c,
  originalFootprint: 0x8d99ae,
  editedFootprint: 0x3ddc97,
  deleted: 0xff5d73,
  inserted: 0xc77dff,
  cycleGeneral: 0x5c7cfa,
  cycleSpecial: 0xffa94d,
  /** Under an output cycle whose speed ratio leaves the ±10 % band (timeline). */
  offStride: 0xfff3bf,
  playhead: 0xffffff,
} as const;

export type ColorName = keyof typeof COLORS;

/** `#rrggbb` for CSS and the 2D canvas. */
export function cssColor(name: ColorName): string {
  return '#' + COLORS[name].toString(16).padStart(6, '0');
}

/** Legend rows for the help overlay: colour name and what it means. */
export const LEGEND: readonly (readonly [ColorName, string])[] = [
  ['bone', 'skeleton (bones)'],
  ['foot', 'feet (ankle, toe)'],
  ['ghost', 'compare ghost (second method)'],
  ['originalPath', 'original root path and footprints'],
  ['editedPath', 'edited root path and footprints'],
  ['editedCurve', 'target path: the original path carried through the edit'],
  [
    'handle',
    'path handle (drag it; white when under the cursor); thin line: the editing spline through the handles',
  ],
  ['deleted', 'deleted cycle (on the original path) / seam'],
  ['inserted', 'inserted cycle (on the edited path)'],
  ['cycleGeneral', 'general cycle (timeline)'],
  ['cycleSpecial', 'special cycle, a turn above the limit (timeline)'],
  ['offStride', 'underline: a cycle striding beyond ±10 % of its source (timeline)'],
];
