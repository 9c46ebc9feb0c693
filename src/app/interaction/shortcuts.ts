/**
 * Keyboard shortcuts as data: a key event maps to a command name, so the mapping is
 * unit-tested in node and the help overlay lists exactly what the handler does.
 */

export type Command =
  | 'togglePlay'
  | 'stepBack'
  | 'stepForward'
  | 'undo'
  | 'redo'
  | 'cancel'
  | 'help'
  | 'frame'
  | 'follow'
  | 'home'
  | 'end';

/** The parts of a KeyboardEvent the mapping reads. */
export interface KeyInput {
  readonly key: string;
  readonly ctrlKey: boolean;
  readonly metaKey: boolean;
  readonly shiftKey: boolean;
  readonly altKey: boolean;
}

/** Command for a key press, or null. Ctrl and Cmd are the same (macOS and others). */
export function commandFor(e: KeyInput): Command | null {
  const mod = e.ctrlKey || e.metaKey;
  const key = e.key.length === 1 ? e.key.toLowerCase() : e.key;
  if (mod && !e.altKey) {
    if (key === 'z') return e.shiftKey ? 'redo' : 'undo';
    if (key === 'y' && !e.shiftKey) return 'redo';
    return null;
  }
  if (e.altKey) return null;
  switch (key) {
    case ' ':
      return 'togglePlay';
    case 'ArrowLeft':
      return 'stepBack';
    case 'ArrowRight':
      return 'stepForward';
    case 'Home':
      return 'home';
    case 'End':
      return 'end';
    case 'Escape':
      return 'cancel';
    case '?':
      return 'help';
    case 'f':
      return 'frame';
    case 'c':
      return 'follow';
    default:
      return null;
  }
}

/** Rows of the help overlay: keys and what they do. */
export const SHORTCUT_HELP: readonly (readonly [string, string])[] = [
  ['Space', 'play / pause'],
  ['← / →', 'previous / next frame'],
  ['Home / End', 'first / last frame'],
  ['drag a handle', 'reshape the path (Esc cancels the drag)'],
  ['drag empty space', 'orbit (right button or Shift: pan; wheel: zoom)'],
  ['Ctrl/⌘ + Z', 'undo'],
  ['Shift + Ctrl/⌘ + Z, Ctrl + Y', 'redo'],
  ['F', 'frame the character'],
  ['C', 'follow the character'],
  ['?', 'this help'],
  ['drop a .bvh file', 'open it'],
];
