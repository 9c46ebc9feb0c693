/** Preferences in localStorage: validated field by field on read, defaults for anything off. */

import { METHODS } from '../../core/doc/types';
import type { Method } from '../../core/doc/types';
import { DEFAULT_PREFERENCES, MAX_SPEED, MIN_SPEED } from './types';
import type { Preferences } from './types';

/** The part of the Web Storage API used here (localStorage, or a Map-backed fake). */
export interface KeyValueStorage {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
}

export const PREFS_KEY = 'footpath.prefs.v1';

function bool(value: unknown, fallback: boolean): boolean {
  return typeof value === 'boolean' ? value : fallback;
}

/** Read preferences; a missing, corrupt or partly wrong entry falls back to the defaults. */
export function parsePreferences(text: string | null): Preferences {
  if (text === null) return DEFAULT_PREFERENCES;
  let raw: unknown;
  try {
    raw = JSON.parse(text);
  } catch {
    return DEFAULT_PREFERENCES;
  }
  if (typeof raw !== 'object' || raw === null || Array.isArray(raw)) return DEFAULT_PREFERENCES;
  const r = raw as Record<string, unknown>;
  const d = DEFAULT_PREFERENCES;
  const compare =
    r.compare === null || (typeof r.compare === 'string' && METHODS.includes(r.compare as Method))
      ? (r.compare as Method | null)
      : d.compare;
  const speed =
    typeof r.speed === 'number' &&
    Number.isFinite(r.speed) &&
    r.speed >= MIN_SPEED &&
    r.speed <= MAX_SPEED
      ? r.speed
      : d.speed;
  const p =
    typeof r.panels === 'object' && r.panels !== null ? (r.panels as Record<string, unknown>) : {};
  return {
    compare,
    compareView:
      r.compareView === 'split' || r.compareView === 'ghost' ? r.compareView : d.compareView,
    followCamera: bool(r.followCamera, d.followCamera),
    speed,
    loop: bool(r.loop, d.loop),
    panels: {
      params: bool(p.params, d.panels.params),
      metrics: bool(p.metrics, d.panels.metrics),
      timeline: bool(p.timeline, d.panels.timeline),
      help: bool(p.help, d.panels.help),
    },
  };
}

export function loadPreferences(storage: KeyValueStorage | null): Preferences {
  if (storage === null) return DEFAULT_PREFERENCES;
  try {
    return parsePreferences(storage.getItem(PREFS_KEY));
  } catch {
    return DEFAULT_PREFERENCES;
  }
}

/** Best effort: a full or blocked storage only loses the preferences, never the edit. */
export function savePreferences(storage: KeyValueStorage | null, prefs: Preferences): void {
  if (storage === null) return;
  try {
    storage.setItem(PREFS_KEY, JSON.stringify(prefs));
  } catch {
    // Quota or privacy mode: preferences are a convenience.
  }
}
