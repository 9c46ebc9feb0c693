import { describe, expect, it } from 'vitest';
import { commandFor, type KeyInput } from '../../../../src/app/interaction/shortcuts';

const key = (k: string, mods: Partial<KeyInput> = {}): KeyInput => ({
  key: k,
  ctrlKey: false,
  metaKey: false,
  shiftKey: false,
  altKey: false,
  ...mods,
});

describe('commandFor', () => {
  it('maps undo and redo on Ctrl and Cmd, with Shift or Y for redo', () => {
    expect(commandFor(key('z', { ctrlKey: true }))).toBe('undo');
    expect(commandFor(key('z', { metaKey: true }))).toBe('undo');
    expect(commandFor(key('Z', { ctrlKey: true, shiftKey: true }))).toBe('redo');
    expect(commandFor(key('z', { metaKey: true, shiftKey: true }))).toBe('redo');
    expect(commandFor(key('y', { ctrlKey: true }))).toBe('redo');
    expect(commandFor(key('z'))).toBeNull();
    expect(commandFor(key('z', { ctrlKey: true, altKey: true }))).toBeNull();
  });

  it('maps playback, help, camera and Escape', () => {
    expect(commandFor(key(' '))).toBe('togglePlay');
    expect(commandFor(key('ArrowLeft'))).toBe('stepBack');
    expect(commandFor(key('ArrowRight'))).toBe('stepForward');
    expect(commandFor(key('Escape'))).toBe('cancel');
    expect(commandFor(key('?', { shiftKey: true }))).toBe('help');
    expect(commandFor(key('F'))).toBe('frame');
    expect(commandFor(key('c'))).toBe('follow');
    expect(commandFor(key('ArrowLeft', { ctrlKey: true }))).toBeNull();
    expect(commandFor(key('q'))).toBeNull();
  });
});
