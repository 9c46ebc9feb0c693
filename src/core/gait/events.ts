/**
 * Lift-off and touch-down events from contact intervals (paper §3.2: "begins to lift",
 * "begins to land"). For a contact [s, e): touch-down at s (first frame on the ground) unless
 * the clip's motion starts there, lift-off at e (first frame off) unless the clip ends there.
 */
import type { Contacts, GaitEvent, Interval, Side } from './types';

/**
 * Events of both feet, sorted by frame (left before right on the same frame).
 * @param firstFrame first motion frame: a contact starting there is not a touch-down.
 */
export function contactEvents(contacts: Contacts, frameCount: number, firstFrame = 0): GaitEvent[] {
  const out: GaitEvent[] = [];
  const push = (side: Side, intervals: readonly Interval[]): void => {
    for (const [s, e] of intervals) {
      if (s > firstFrame) out.push({ frame: s, side, kind: 'touchDown' });
      if (e < frameCount) out.push({ frame: e, side, kind: 'liftOff' });
    }
  };
  push('left', contacts.left.intervals);
  push('right', contacts.right.intervals);
  return out.sort(
    (a, b) => a.frame - b.frame || (a.side === b.side ? 0 : a.side === 'left' ? -1 : 1),
  );
}

/** Frames of one side's events of one kind, ascending. */
export function eventFrames(
  events: readonly GaitEvent[],
  side: Side,
  kind: GaitEvent['kind'],
): number[] {
  const out: number[] = [];
  for (const e of events) if (e.side === side && e.kind === kind) out.push(e.frame);
  return out;
}
