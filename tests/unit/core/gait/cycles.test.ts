import { describe, expect, it } from 'vitest';
import { cycleStepLength, findCycles, onGround } from '../../../../src/core/gait/cycles';
import { contactEvents, eventFrames } from '../../../../src/core/gait/events';
import type { Contacts, Cycle, GaitEvent, Interval } from '../../../../src/core/gait/types';
import { DEFAULT_ANALYSIS_PARAMS } from '../../../../src/core/gait/types';
import { syntheticGait } from './synthetic';

const params = DEFAULT_ANALYSIS_PARAMS;

function contactsOf(left: Interval[], right: Interval[]): Contacts {
  return {
    left: { intervals: left, heel: left, toe: left },
    right: { intervals: right, heel: right, toe: right },
    groundY: 0,
  };
}

/** A root moving +z at 1 unit per frame, heading 0 (or a per-frame heading function). */
function straightRoot(F: number, heading: (f: number) => number = () => 0) {
  const rootXZ = new Float64Array(F * 2);
  const h = new Float64Array(F);
  for (let f = 0; f < F; f++) {
    rootXZ[f * 2 + 1] = f;
    h[f] = heading(f);
  }
  return { rootXZ, heading: h };
}

function cyclesOf(left: Interval[], right: Interval[], F: number, heading?: (f: number) => number) {
  const events = contactEvents(contactsOf(left, right), F);
  const root = straightRoot(F, heading);
  return findCycles(events, root.rootXZ, root.heading, 1 / 60, params);
}

describe('contactEvents', () => {
  it('turns contacts into lift-offs (first frame off) and touch-downs (first frame on)', () => {
    const events = contactEvents(
      contactsOf(
        [
          [0, 10],
          [30, 50],
        ],
        [[20, 40]],
      ),
      50,
    );
    expect(events).toEqual<GaitEvent[]>([
      { frame: 10, side: 'left', kind: 'liftOff' },
      { frame: 20, side: 'right', kind: 'touchDown' },
      { frame: 30, side: 'left', kind: 'touchDown' },
      { frame: 40, side: 'right', kind: 'liftOff' },
    ]);
    expect(eventFrames(events, 'left', 'touchDown')).toEqual([30]);
  });

  it('does not call the first motion frame a touch-down', () => {
    const events = contactEvents(contactsOf([[1, 10]], []), 50, 1);
    expect(events).toEqual([{ frame: 10, side: 'left', kind: 'liftOff' }]);
  });
});

describe('findCycles (paper §3.2)', () => {
  it('finds every stride of a walk: left lift → left land → right lift → right land', () => {
    const g = syntheticGait({ strides: 6 });
    const events = contactEvents(contactsOf(g.left, g.right), g.frameCount);
    const heading = new Float64Array(g.frameCount);
    const cycles = findCycles(events, g.rootXZ, heading, g.frameTime, params);
    const leftLifts = g.left.map(([, e]) => e).filter((e) => e < g.frameCount);
    // every left lift whose right landing is inside the clip opens a cycle
    const complete = leftLifts.filter((a) => g.right.some(([s]) => s > a + 30));
    expect(cycles.length).toBe(complete.length);
    for (const c of cycles) {
      const [left, right] = c.halves;
      expect(left.start).toBe(c.start);
      expect(left.landing).toBeLessThanOrEqual(right.start); // double support in a walk
      expect(right.landing).toBe(c.end);
      expect(g.left.some(([s]) => s === left.landing)).toBe(true);
      expect(g.right.some(([s]) => s === c.end)).toBe(true);
      const dz = g.rootXZ[c.end * 2 + 1] - g.rootXZ[c.start * 2 + 1];
      expect(c.lambda).toBeCloseTo(Math.abs(dz), 9);
      const halfDz = g.rootXZ[left.landing * 2 + 1] - g.rootXZ[left.start * 2 + 1];
      expect(left.lambda).toBeCloseTo(Math.abs(halfDz), 9); // λ/2 of the left half-cycle
      expect((left.lambda ?? 0) + (right.lambda ?? 0)).toBeGreaterThan(0.8 * c.lambda);
      expect(c.general).toBe(true);
    }
    for (let i = 1; i < cycles.length; i++) {
      expect(cycles[i].start).toBeGreaterThanOrEqual(cycles[i - 1].end);
    }
  });

  it('accepts a run (the right foot lifts before the left lands: flight)', () => {
    // L off 10, R on 14, R off 24, L on 28, L off 38, R on 42, R off 52, L on 56 ...
    const left: Interval[] = [
      [0, 10],
      [28, 38],
      [56, 66],
      [84, 94],
    ];
    const right: Interval[] = [
      [14, 24],
      [42, 52],
      [70, 80],
      [98, 108],
    ];
    const cycles = cyclesOf(left, right, 110);
    // one cycle per left stride; consecutive run cycles overlap by the flight phase
    expect(cycles.map((c) => [c.start, c.end])).toEqual([
      [10, 42],
      [38, 70],
      [66, 98],
    ]);
    expect(cycles[0].halves[1].start).toBe(24);
    expect(cycles[0].halves[0].landing).toBe(28);
  });

  it('does not count a hop on the right foot as a cycle', () => {
    // a walking cycle [20, 90), then the left foot stays up (off 100 .. on 200) while the
    // right foot hops (off 150, on 170): the right swing lies inside the left one
    const left: Interval[] = [
      [0, 20],
      [50, 100],
      [200, 240],
    ];
    const right: Interval[] = [
      [0, 60],
      [90, 150],
      [170, 220],
    ];
    const cycles = cyclesOf(left, right, 240);
    expect(cycles.map((c) => [c.start, c.end])).toEqual([[20, 90]]);
  });

  it('does not count two-foot jumps as cycles', () => {
    // both feet take off together (20/21) and land together (60/61), twice, then walk on
    const left: Interval[] = [
      [0, 20],
      [60, 100],
      [140, 200],
    ];
    const right: Interval[] = [
      [0, 21],
      [61, 101],
      [141, 200],
    ];
    expect(cyclesOf(left, right, 200)).toEqual([]);
  });

  it('knows which foot is on the ground from the events alone', () => {
    const events = contactEvents(
      contactsOf(
        [
          [0, 10],
          [30, 50],
        ],
        [[20, 40]],
      ),
      50,
    );
    expect(onGround(events, 'left', 5)).toBe(true);
    expect(onGround(events, 'left', 10)).toBe(false);
    expect(onGround(events, 'left', 30)).toBe(true);
    expect(onGround(events, 'right', 5)).toBe(false);
    expect(onGround(events, 'right', 39)).toBe(true);
    expect(onGround(events, 'right', 45)).toBe(false);
  });

  it('answers onGround as a scan of the events would, before, on and after every event', () => {
    const events = contactEvents(
      contactsOf(
        [
          [5, 12],
          [30, 50],
          [70, 80],
        ],
        [
          [0, 20],
          [40, 60],
        ],
      ),
      90,
    );
    for (const side of ['left', 'right'] as const) {
      const own = events.filter((e) => e.side === side);
      for (let f = -1; f <= 91; f++) {
        const before = own.filter((e) => e.frame <= f);
        const expected =
          before.length > 0
            ? before[before.length - 1].kind === 'touchDown'
            : own.length > 0 && own[0].kind === 'liftOff';
        expect(onGround(events, side, f)).toBe(expected);
      }
    }
  });

  it('finds every cycle of a long walk (thousands of events) in one pass', () => {
    const strides = 3000;
    const P = 60;
    const F = strides * P;
    const left: Interval[] = [];
    const right: Interval[] = [];
    for (let s = 0; s < strides; s++) {
      left.push([s * P, s * P + 36]);
      right.push([s * P + 30, Math.min(F, s * P + 66)]);
    }
    const cycles = cyclesOf(left, right, F);
    expect(cycles.length).toBe(strides - 1);
    cycles.forEach((c, i) => {
      expect(c.start).toBe(i * P + 36); // left lift-off
      expect(c.end).toBe((i + 1) * P + 30); // right touch-down
    });
  });

  it('does not count a left hop inside the right swing', () => {
    // L off 20, L on 40, R off 50, L off 60 and on 70 (hop) while R is up, R on 90
    const cycles = cyclesOf(
      [
        [0, 20],
        [40, 60],
        [70, 120],
      ],
      [
        [0, 50],
        [90, 120],
      ],
      120,
    );
    expect(cycles).toEqual([]);
  });

  it('rejects a span longer than a cycle can be (step, long stand, step)', () => {
    const cycles = cyclesOf(
      [
        [0, 20],
        [40, 600],
      ],
      [
        [0, 500],
        [520, 600],
      ],
      600,
    );
    expect(cycles).toEqual([]);
  });

  it('calls a cycle special when the heading turns more than 60° in a half-cycle', () => {
    const left: Interval[] = [
      [0, 20],
      [50, 80],
      [110, 140],
    ];
    const right: Interval[] = [
      [0, 60],
      [90, 120],
    ];
    const straight = cyclesOf(left, right, 140);
    expect(straight[0].general).toBe(true);
    // 90° turn between the left lift (20) and the left landing (50)
    const turning = cyclesOf(left, right, 140, (f) => (f < 35 ? 0 : Math.PI / 2));
    expect(turning[0].general).toBe(false);
    expect(turning[0].turnDeg).toBeCloseTo(90, 9);
    expect(turning[0].halves[0].turnDeg).toBeCloseTo(90, 9);
    const events = contactEvents(contactsOf(left, right), 140);
    const root = straightRoot(140, (f) => (f < 35 ? 0 : Math.PI / 2));
    const loose = findCycles(events, root.rootXZ, root.heading, 1 / 60, { turnLimitDeg: 95 });
    expect(loose[0].general).toBe(true);
  });

  it('finds nothing in a clip without events', () => {
    expect(cyclesOf([[0, 100]], [[0, 100]], 100)).toEqual([]);
  });
});

describe('cycleStepLength (λ for eq. 2)', () => {
  const cycle = (lambda: number, general = true): Cycle => ({
    start: 0,
    end: 10,
    lambda,
    general,
    turnDeg: 0,
    halves: [
      { side: 'left', start: 0, landing: 5, turnDeg: 0 },
      { side: 'right', start: 5, landing: 10, turnDeg: 0 },
    ],
  });

  it('is the mean λ of the general cycles only', () => {
    const s = cycleStepLength([cycle(100), cycle(110), cycle(10, false)], params, 1);
    expect(s.lambda).toBeCloseTo(105, 12);
    expect(s.warnings).toEqual([]);
  });

  it('uses the fixed λ when given', () => {
    expect(cycleStepLength([cycle(100)], { lambda: 42 }, 1).lambda).toBe(42);
    const bad = cycleStepLength([cycle(100)], { lambda: -1 }, 1);
    expect(bad.lambda).toBe(100);
    expect(bad.warnings.length).toBe(1);
  });

  it('says "no travel" instead of dividing by λ ≈ 0 (walking in place)', () => {
    const s = cycleStepLength([cycle(0.3), cycle(0.2)], params, 5);
    expect(s.lambda).toBeNull();
    expect(s.warnings.join(' ')).toMatch(/no travel: .*path cannot be edited/);
    expect(s.inPlace).toBe(true);
    // A fixed λ is used, but the motion still stays in place.
    const fixed = cycleStepLength([cycle(0.3), cycle(0.2)], { lambda: 40 }, 5);
    expect(fixed.lambda).toBe(40);
    expect(fixed.inPlace).toBe(true);
    expect(fixed.warnings.join(' ')).toMatch(/no travel/);
    expect(cycleStepLength([cycle(100)], { lambda: 40 }, 5).inPlace).toBeUndefined();
  });

  it('is null without general cycles', () => {
    expect(cycleStepLength([], params, 1)).toEqual({ lambda: null, warnings: [] });
    expect(cycleStepLength([cycle(90, false)], params, 1).lambda).toBeNull();
  });
});
