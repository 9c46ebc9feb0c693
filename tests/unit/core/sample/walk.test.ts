import { describe, expect, it } from 'vitest';
import {
  DEFAULT_SAMPLE_OPTIONS,
  SAMPLE_ID,
  generateSampleWalk,
  sampleBvhText,
} from '../../../../src/core/sample/walk';
import { SampleError, type SampleWalk } from '../../../../src/core/sample/types';
import { HEEL_POINT } from '../../../../src/core/sample/skeleton';
import { poseFromMotion } from '../../../../src/core/motion/pose';
import { endSitePositions, forwardKinematics } from '../../../../src/core/motion/fk';
import { rotateVec3 } from '../../../../src/core/math/quat';
import { parseBvh } from '../../../../src/core/bvh/parse';
import type { Interval, Side } from '../../../../src/core/gait/types';
import { CHANNEL_NAMES } from '../../../../src/core/motion/types';

/** Foot points from FK, per frame and side: heel point (sole), ball (toe joint), toe tip. */
interface FootTracks {
  heel: Float64Array; // F×2×3, i = (f*2 + s)*3
  ball: Float64Array;
  tip: Float64Array;
  root: Float64Array; // F×3
}

function footTracks(walk: SampleWalk): FootTracks {
  const { motion, feet } = walk;
  const F = motion.frameCount;
  const J = motion.skeleton.joints.length;
  const E = motion.skeleton.endSites.length;
  const world = forwardKinematics(motion.skeleton, poseFromMotion(motion), 0, F);
  const ends = endSitePositions(motion.skeleton, world);
  const heel = new Float64Array(F * 6);
  const ball = new Float64Array(F * 6);
  const tip = new Float64Array(F * 6);
  const root = new Float64Array(F * 3);
  const v = new Float64Array(3);
  for (let f = 0; f < F; f++) {
    for (let k = 0; k < 3; k++) root[f * 3 + k] = world.gpos[f * J * 3 + k];
    (['left', 'right'] as const).forEach((side, s) => {
      const fj = feet[side];
      const i = (f * 2 + s) * 3;
      rotateVec3(v, 0, world.grot, (f * J + fj.ankle) * 4, HEEL_POINT, 0);
      for (let k = 0; k < 3; k++) {
        heel[i + k] = world.gpos[(f * J + fj.ankle) * 3 + k] + v[k];
        ball[i + k] = world.gpos[(f * J + fj.toe) * 3 + k];
        tip[i + k] = ends[(f * E + fj.toeEnd) * 3 + k];
      }
    });
  }
  return { heel, ball, tip, root };
}

const inside = (intervals: readonly Interval[], f: number): boolean =>
  intervals.some(([s, e]) => f >= s && f < e);
const SIDES: readonly Side[] = ['left', 'right'];
/** Ball (toe joint) height above the ground with the foot flat; toe tip height. */
const BALL_Y = 2;
const TIP_Y = 1;

describe('generateSampleWalk: the paper experiment (defaults)', () => {
  const walk = generateSampleWalk();
  const { motion, truth } = walk;
  const F = motion.frameCount;
  const tracks = footTracks(walk);
  const y = (a: Float64Array, f: number, s: number): number => a[(f * 2 + s) * 3 + 1];
  const slip = (a: Float64Array, f: number, s: number): number => {
    const i = (f * 2 + s) * 3,
      p = ((f - 1) * 2 + s) * 3;
    return Math.hypot(a[i] - a[p], a[i + 2] - a[p + 2]);
  };

  it('is 740 frames at 60 fps on a 25-joint CMU-like skeleton in centimetres', () => {
    expect(F).toBe(740);
    expect(motion.frameTime).toBeCloseTo(1 / 60, 12);
    expect(motion.data.length).toBe(F * motion.skeleton.channelCount);
    expect(motion.skeleton.joints).toHaveLength(25);
    expect(motion.skeleton.endSites).toHaveLength(5);
    expect(motion.skeleton.channelCount).toBe(6 + 24 * 3);
    const root = motion.skeleton.joints[0];
    expect(root.name).toBe('Hips');
    expect(root.channels.map((c) => CHANNEL_NAMES[c])).toEqual([
      'Xposition',
      'Yposition',
      'Zposition',
      'Zrotation',
      'Yrotation',
      'Xrotation',
    ]);
    for (const name of ['LHipJoint', 'LeftUpLeg', 'LeftToeBase', 'Spine1', 'Neck1', 'RightHand'])
      expect(motion.skeleton.joints.some((j) => j.name === name)).toBe(true);
    expect(truth.cmPerUnit).toBe(1);
    expect(SAMPLE_ID).toBe('paper-walk');
    expect(motion.data.every((x) => Number.isFinite(x))).toBe(true);
  });

  it('is about 175 cm tall with the hip joints about 90 cm above the ground', () => {
    const J = motion.skeleton.joints.length;
    const world = forwardKinematics(motion.skeleton, poseFromMotion(motion, F - 1, F), 0, 1);
    const ends = endSitePositions(motion.skeleton, world);
    const head = ends[2 * 3 + 1];
    expect(head).toBeGreaterThan(165);
    expect(head).toBeLessThan(180);
    const hipY = world.gpos[walk.feet.left.hip * 3 + 1];
    expect(hipY).toBeGreaterThan(83);
    expect(hipY).toBeLessThan(92);
    expect(J).toBe(25);
  });

  it('is deterministic: two calls give identical channels and ground truth', () => {
    const again = generateSampleWalk();
    let differ = 0;
    for (let i = 0; i < motion.data.length; i++)
      if (again.motion.data[i] !== motion.data[i]) differ++;
    expect(differ).toBe(0);
    expect(again.truth.contacts).toEqual(truth.contacts);
    expect(again.truth.cycles).toEqual(truth.cycles);
    const opts = { frames: 740, hop: true };
    generateSampleWalk(opts);
    expect(opts).toEqual({ frames: 740, hop: true });
  });

  it('keeps every bone length constant', () => {
    const J = motion.skeleton.joints.length;
    const world = forwardKinematics(motion.skeleton, poseFromMotion(motion), 0, F);
    let worst = 0;
    for (let j = 1; j < J; j++) {
      const joint = motion.skeleton.joints[j];
      const rest = Math.hypot(...joint.offset);
      for (let f = 0; f < F; f++) {
        const a = (f * J + j) * 3,
          b = (f * J + joint.parent) * 3;
        const len = Math.hypot(
          world.gpos[a] - world.gpos[b],
          world.gpos[a + 1] - world.gpos[b + 1],
          world.gpos[a + 2] - world.gpos[b + 2],
        );
        worst = Math.max(worst, Math.abs(len - rest));
      }
    }
    expect(worst).toBeLessThan(1e-9);
  });

  it('starts with a left lift-off, then walks L lift, L land, R lift, R land', () => {
    const ev = truth.events;
    expect(ev[0]).toEqual({ frame: 5, side: 'left', kind: 'liftOff' });
    const walking = ev.filter((e) => e.frame < 640);
    const pattern = ['left liftOff', 'left touchDown', 'right liftOff', 'right touchDown'];
    walking.forEach((e, i) => expect(`${e.side} ${e.kind}`).toBe(pattern[i % 4]));
    for (let i = 1; i < ev.length; i++) expect(ev[i].frame).toBeGreaterThanOrEqual(ev[i - 1].frame);
    // events are exactly the contact interval ends
    for (const side of SIDES) {
      for (const [s, e] of truth.contacts[side].intervals) {
        if (s > 0) expect(ev).toContainEqual({ frame: s, side, kind: 'touchDown' });
        if (e < F) expect(ev).toContainEqual({ frame: e, side, kind: 'liftOff' });
      }
    }
  });

  it('has the hop on the right leg only, with the left foot held up', () => {
    expect(truth.hop).toEqual([660, 710]);
    const [h0, h1] = truth.hop as Interval;
    for (let f = h0; f < h1; f++) {
      expect(inside(truth.contacts.left.intervals, f)).toBe(false);
      expect(y(tracks.ball, f, 0)).toBeGreaterThan(10);
      expect(y(tracks.heel, f, 0)).toBeGreaterThan(10);
    }
    const inHop = truth.events.filter((e) => e.frame >= h0 && e.frame < h1);
    expect(inHop.every((e) => e.side === 'right')).toBe(true);
    expect(inHop.filter((e) => e.kind === 'liftOff').length).toBeGreaterThanOrEqual(1);
    expect(inHop.filter((e) => e.kind === 'touchDown').length).toBeGreaterThanOrEqual(1);
    // both feet are off the ground at some frame (a real flight)
    let flight = 0;
    for (let f = h0; f < h1; f++)
      if (!inside(truth.contacts.right.intervals, f) && y(tracks.ball, f, 1) > BALL_Y + 1) flight++;
    expect(flight).toBeGreaterThan(10);
    // after the hop the left foot takes one more step and the clip ends standing on both feet
    const leftLands = truth.events.filter(
      (e) => e.side === 'left' && e.kind === 'touchDown' && e.frame >= h1,
    );
    expect(leftLands).toHaveLength(1);
    expect(inside(truth.contacts.left.intervals, F - 1)).toBe(true);
    expect(inside(truth.contacts.right.intervals, F - 1)).toBe(true);
  });

  it('plants feet where the ground truth says: on the ground and still (FK)', () => {
    let worstSlip = 0,
      worstHeight = 0,
      checked = 0;
    SIDES.forEach((side, s) => {
      const c = truth.contacts[side];
      for (let f = 0; f < F; f++) {
        const heelOn = inside(c.heel, f),
          toeOn = inside(c.toe, f);
        expect(inside(c.intervals, f)).toBe(heelOn || toeOn);
        if (heelOn) {
          worstHeight = Math.max(worstHeight, Math.abs(y(tracks.heel, f, s)));
          if (f > 0 && inside(c.heel, f - 1))
            worstSlip = Math.max(worstSlip, slip(tracks.heel, f, s));
          checked++;
        }
        if (toeOn) {
          worstHeight = Math.max(worstHeight, Math.abs(y(tracks.ball, f, s) - BALL_Y));
          worstHeight = Math.max(worstHeight, Math.abs(y(tracks.tip, f, s) - TIP_Y));
          if (f > 0 && inside(c.toe, f - 1)) {
            worstSlip = Math.max(worstSlip, slip(tracks.ball, f, s), slip(tracks.tip, f, s));
          }
          checked++;
        }
      }
    });
    expect(checked).toBeGreaterThan(700);
    expect(worstSlip).toBeLessThan(0.2);
    expect(worstHeight).toBeLessThan(0.05);
  });

  it('lifts the feet clearly off the ground between contacts', () => {
    SIDES.forEach((side, s) => {
      const c = truth.contacts[side].intervals;
      const lowest = (f: number): number =>
        Math.min(y(tracks.heel, f, s), y(tracks.ball, f, s) - BALL_Y, y(tracks.tip, f, s) - TIP_Y);
      for (let f = 0; f < F; f++) {
        if (inside(c, f)) continue;
        // every swing frame, including the first one off and the last one before landing
        expect(lowest(f)).toBeGreaterThan(0.3);
      }
      // mid-swing clearance
      for (let k = 0; k + 1 < c.length; k++) {
        const mid = Math.round((c[k][1] + c[k + 1][0]) / 2);
        expect(lowest(mid)).toBeGreaterThan(2);
      }
    });
  });

  it('starts each contact on the first grounded frame and ends it on the first frame off', () => {
    SIDES.forEach((side, s) => {
      const c = truth.contacts[side];
      for (const [start, end] of c.intervals) {
        if (start > 0) {
          const heelFirst = inside(c.heel, start);
          const grounded = heelFirst ? y(tracks.heel, start, s) : y(tracks.ball, start, s) - BALL_Y;
          expect(Math.abs(grounded)).toBeLessThan(0.05);
          const before = heelFirst
            ? y(tracks.heel, start - 1, s)
            : y(tracks.ball, start - 1, s) - BALL_Y;
          expect(before).toBeGreaterThan(0.3);
        }
        if (end < F) {
          expect(Math.abs(y(tracks.ball, end - 1, s) - BALL_Y)).toBeLessThan(0.05);
          expect(y(tracks.ball, end, s) - BALL_Y).toBeGreaterThan(0.3);
          expect(y(tracks.tip, end, s) - TIP_Y).toBeGreaterThan(0.3);
        }
      }
    });
  });

  it('has heel strike → flat → heel rise → toe off in every walking stance', () => {
    SIDES.forEach((side, s) => {
      const c = truth.contacts[side];
      for (const [start, end] of c.intervals) {
        if (start === 0 || end === F || start >= 640) continue;
        const heel = c.heel.find(([a]) => a === start);
        const toe = c.toe.find(([, b]) => b === end);
        expect(heel).toBeDefined();
        expect(toe).toBeDefined();
        const [, heelOff] = heel as Interval;
        const [flat] = toe as Interval;
        expect(flat).toBeGreaterThan(start); // the ball comes down after the heel
        expect(heelOff).toBeGreaterThan(flat); // a flat-foot phase
        expect(heelOff).toBeLessThan(end); // the heel rises before the toe leaves
        // heel strike: toes up at touch-down; toe off: heel high at the last contact frame
        expect(y(tracks.tip, start, s) - TIP_Y).toBeGreaterThan(3);
        expect(y(tracks.heel, end - 1, s)).toBeGreaterThan(8);
      }
    });
  });

  it('gives 10 motion cycles (paper §3.2) with λ consistent with the step length', () => {
    const { cycles } = truth;
    expect(cycles).toHaveLength(10);
    const leftLift = truth.events.filter((e) => e.side === 'left' && e.kind === 'liftOff');
    const rightLand = truth.events.filter((e) => e.side === 'right' && e.kind === 'touchDown');
    const stepFrames = 32;
    for (const c of cycles) {
      expect(leftLift.map((e) => e.frame)).toContain(c.start);
      expect(rightLand.map((e) => e.frame)).toContain(c.end);
      const [l, r] = c.halves;
      expect(l.side).toBe('left');
      expect(r.side).toBe('right');
      expect(l.start).toBe(c.start);
      expect(l.start).toBeLessThan(l.landing);
      expect(l.landing).toBeLessThanOrEqual(r.start);
      expect(r.start).toBeLessThan(r.landing);
      expect(r.landing).toBe(c.end);
      expect(c.general).toBe(true);
      // λ is the root's (x, z) distance between the cycle's ends, measured by FK
      const a = c.start * 3,
        b = c.end * 3;
      const fk = Math.hypot(
        tracks.root[b] - tracks.root[a],
        tracks.root[b + 2] - tracks.root[a + 2],
      );
      expect(c.lambda).toBeCloseTo(fk, 9);
      const expected = ((c.end - c.start) * truth.stepLength) / stepFrames;
      expect(Math.abs(c.lambda - expected) / expected).toBeLessThan(0.02);
    }
    for (let k = 1; k < cycles.length; k++)
      expect(cycles[k].start).toBeGreaterThanOrEqual(cycles[k - 1].end);
    expect(truth.lambdaMean).toBeGreaterThan(125);
    expect(truth.lambdaMean).toBeLessThan(140);
  });

  it('turns gently left along the path', () => {
    const turn = (truth.heading[F - 1] - truth.heading[0]) * (180 / Math.PI);
    expect(turn).toBeCloseTo(DEFAULT_SAMPLE_OPTIONS.turnDeg, 6);
    for (let f = 1; f < F; f++) {
      expect(Math.abs(truth.heading[f] - truth.heading[f - 1])).toBeLessThan(0.3 * (Math.PI / 180));
    }
  });

  it('moves the pelvis like a walk: vertical bob, lateral sway and yaw each step', () => {
    // over one walking stride, the root height varies by 2–6 cm
    let lo = Infinity,
      hi = -Infinity;
    for (let f = 100; f < 164; f++) {
      lo = Math.min(lo, tracks.root[f * 3 + 1]);
      hi = Math.max(hi, tracks.root[f * 3 + 1]);
    }
    expect(hi - lo).toBeGreaterThan(2);
    expect(hi - lo).toBeLessThan(6);
    // yaw channel of the root oscillates about the heading
    const C = motion.skeleton.channelCount;
    const yawDeg = (f: number): number =>
      motion.data[f * C + 4] - truth.heading[f] * (180 / Math.PI);
    let ymin = Infinity,
      ymax = -Infinity;
    for (let f = 100; f < 164; f++) {
      ymin = Math.min(ymin, yawDeg(f));
      ymax = Math.max(ymax, yawDeg(f));
    }
    expect(ymax - ymin).toBeGreaterThan(5);
  });

  it('writes a real BVH that parses back to the same clip (1e-6)', () => {
    const text = sampleBvhText();
    expect(walk.text).toBe(text);
    expect(text.startsWith('HIERARCHY')).toBe(true);
    const { motion: back } = parseBvh(text);
    expect(back.frameCount).toBe(F);
    expect(back.frameTime).toBeCloseTo(motion.frameTime, 9);
    expect(back.skeleton.joints.map((j) => j.name)).toEqual(
      motion.skeleton.joints.map((j) => j.name),
    );
    back.skeleton.joints.forEach((j, k) => {
      const src = motion.skeleton.joints[k];
      expect(j.parent).toBe(src.parent);
      expect(j.channels).toEqual(src.channels);
      expect(j.channelStart).toBe(src.channelStart);
      expect(j.line).toBe(src.line);
      for (let a = 0; a < 3; a++) expect(j.offset[a]).toBeCloseTo(src.offset[a], 9);
    });
    expect(back.skeleton.endSites.map((e) => e.parent)).toEqual(
      motion.skeleton.endSites.map((e) => e.parent),
    );
    expect(back.skeleton.order).toEqual(motion.skeleton.order);
    let worst = 0;
    for (let i = 0; i < motion.data.length; i++)
      worst = Math.max(worst, Math.abs(back.data[i] - motion.data[i]));
    expect(worst).toBeLessThan(1e-6);
  });
});

describe('generateSampleWalk: options', () => {
  it('walks to the end without a hop when hop is false', () => {
    const walk = generateSampleWalk({ hop: false, frames: 400 });
    expect(walk.truth.hop).toBeNull();
    expect(walk.motion.frameCount).toBe(400);
    const { cycles, events } = walk.truth;
    expect(cycles.length).toBe(6);
    expect(events[0]).toEqual({ frame: 5, side: 'left', kind: 'liftOff' });
    for (const c of cycles) expect(c.end - c.start).toBe(58);
  });

  it('scales the gait with fps and the step length', () => {
    const walk = generateSampleWalk({ fps: 30, frames: 370, stepLength: 60 });
    expect(walk.motion.frameTime).toBeCloseTo(1 / 30, 12);
    expect(walk.truth.hop).not.toBeNull();
    const tracks = footTracks(walk);
    // contacts still hold: planted toes still and on the ground
    SIDES.forEach((side, s) => {
      for (const [a, b] of walk.truth.contacts[side].toe) {
        for (let f = a + 1; f < b; f++) {
          const i = (f * 2 + s) * 3,
            p = ((f - 1) * 2 + s) * 3;
          expect(
            Math.hypot(tracks.ball[i] - tracks.ball[p], tracks.ball[i + 2] - tracks.ball[p + 2]),
          ).toBeLessThan(0.2);
          expect(Math.abs(tracks.ball[i + 1] - BALL_Y)).toBeLessThan(0.05);
        }
      }
    });
    const c = walk.truth.cycles[0];
    const expected = ((c.end - c.start) * 60) / 16;
    expect(Math.abs(c.lambda - expected) / expected).toBeLessThan(0.02);
  });

  it('starts at headingDeg; at 75° the path crosses slope dz/dx = 0 like the paper clip', () => {
    const walk = generateSampleWalk({ headingDeg: 75 });
    const h = walk.truth.heading;
    expect(h[0] * (180 / Math.PI)).toBeCloseTo(75, 9);
    const crossings: number[] = [];
    for (let f = 1; f < h.length; f++)
      if ((h[f - 1] - Math.PI / 2) * (h[f] - Math.PI / 2) <= 0) crossings.push(f);
    expect(crossings).toHaveLength(1);
    expect(crossings[0]).toBeGreaterThan(250);
    expect(crossings[0]).toBeLessThan(330);
    // the root near gimbal lock (Yrotation ≈ 90°) still plants the feet exactly
    const tracks = footTracks(walk);
    let worst = 0;
    SIDES.forEach((side, s) => {
      for (const [a, b] of walk.truth.contacts[side].toe) {
        for (let f = a + 1; f < b; f++) {
          const i = (f * 2 + s) * 3,
            p = ((f - 1) * 2 + s) * 3;
          worst = Math.max(
            worst,
            Math.hypot(tracks.ball[i] - tracks.ball[p], tracks.ball[i + 2] - tracks.ball[p + 2]),
          );
        }
      }
    });
    expect(worst).toBeLessThan(0.2);
  });

  it('turns by turnDeg (right turns too)', () => {
    const walk = generateSampleWalk({ turnDeg: -30 });
    const h = walk.truth.heading;
    expect((h[h.length - 1] - h[0]) * (180 / Math.PI)).toBeCloseTo(-30, 6);
  });

  it('rejects bad options with a typed error naming the option', () => {
    const bad: [Partial<typeof DEFAULT_SAMPLE_OPTIONS>, string][] = [
      [{ frames: 10 }, 'frames'],
      [{ frames: 740.5 }, 'frames'],
      [{ fps: 0 }, 'fps'],
      [{ stepLength: Number.NaN }, 'stepLength'],
      [{ turnDeg: 400 }, 'turnDeg'],
    ];
    for (const [options, option] of bad) {
      let error: unknown;
      try {
        generateSampleWalk(options);
      } catch (e) {
        error = e;
      }
      expect(error).toBeInstanceOf(SampleError);
      expect((error as SampleError).kind).toBe('invalidOption');
      expect((error as SampleError).option).toBe(option);
    }
  });
});
