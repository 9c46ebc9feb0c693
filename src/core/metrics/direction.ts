/**
 * Root direction fidelity (informational: `npm run quality`, not a design §5 target). A walk
 * copied along a new path keeps the way its root moves relative to its body: at output frame
 * o, shown from source frame s = frameMap[o], the root's ground velocity should be the
 * source's at s turned by the edit's change of heading at o. A frame landed where the carried
 * path heads another way than its own source frame did — a stretch of the path that doubles
 * back, compressed under frames that do not turn with it, or a cycle laid across a cusp —
 * slides sideways or backwards there: the speed ratio, a chord over a whole cycle, does not
 * see it.
 */
import type { Motion } from '../motion/types';
import { poseFromMotion } from '../motion/pose';
import { jointChainPositions } from '../motion/fk';
import { RAD2DEG } from '../math/euler';

/** A source frame moves when its root's ground speed is at least this many leg lengths / s. */
export const MOVING_LEG_PER_S = 0.3;
/** A moving frame is off its direction beyond this angle (degrees). */
export const OFF_DIRECTION_DEG = 60;

export interface DirectionFidelity {
  /** Output frames (but the last) whose source frame moves. */
  readonly moving: number;
  /** Of those, the frames whose root moves more than OFF_DIRECTION_DEG off the source direction. */
  readonly off: number;
  /** Largest angle found (degrees, 0–180; 0 when nothing moves). */
  readonly maxDeg: number;
}

/** World (x, z) position and yaw-carrying rotation of one joint at every frame. */
export interface RootTrack {
  /** F×2, i = f*2: ground position. */
  readonly xz: Float64Array;
  /** F×4, i = f*4: world rotation, xyzw. */
  readonly rot: Float64Array;
}

/** The track of joint j of a motion (its chain's FK at every frame; for reports, not edits). */
export function rootTrack(motion: Motion, joint: number): RootTrack {
  const F = motion.frameCount;
  const pos = new Float64Array(F * 3);
  const rot = new Float64Array(F * 4);
  jointChainPositions(
    motion.skeleton,
    poseFromMotion(motion),
    Int32Array.of(joint),
    0,
    F,
    pos,
    rot,
  );
  const xz = new Float64Array(F * 2);
  for (let f = 0; f < F; f++) {
    xz[f * 2] = pos[f * 3];
    xz[f * 2 + 1] = pos[f * 3 + 2];
  }
  return { xz, rot };
}

/**
 * Compares the output root's ground velocity (frame o to o + 1) with the source's (s to s + 1)
 * turned by the heading change at o: the twist about +Y of rot_out(o)·conj(rot_src(s)), the
 * yaw the edit put on the root there (an EditResult's rootPath may stand in for the output's
 * xz). Frames whose source frame is the last, or moves slower than MOVING_LEG_PER_S, are not
 * counted; an output root that stands still where its source moved counts as off, at 90°.
 */
export function directionFidelity(
  source: RootTrack,
  output: RootTrack,
  frameMap: ArrayLike<number>,
  legLength: number,
  frameTime: number,
): DirectionFidelity {
  const F = source.xz.length / 2;
  const Fo = output.xz.length / 2;
  if (frameMap.length !== Fo)
    throw new RangeError(`frameMap has ${frameMap.length} frames, the output ${Fo}`);
  const minStep = MOVING_LEG_PER_S * legLength * frameTime;
  const { xz: sp, rot: sq } = source;
  const { xz: op, rot: oq } = output;
  let moving = 0,
    off = 0,
    maxDeg = 0;
  for (let o = 0; o + 1 < Fo; o++) {
    const s = frameMap[o];
    if (!(s >= 0 && s + 1 < F)) continue;
    const sx = sp[s * 2 + 2] - sp[s * 2],
      sz = sp[s * 2 + 3] - sp[s * 2 + 1];
    const sLen = Math.hypot(sx, sz);
    if (sLen < minStep) continue;
    moving++;
    // d = rot_out · conj(rot_src); its twist about Y is atan2(d.y, d.w) · 2.
    const ax = oq[o * 4],
      ay = oq[o * 4 + 1],
      az = oq[o * 4 + 2],
      aw = oq[o * 4 + 3];
    const bx = -sq[s * 4],
      by = -sq[s * 4 + 1],
      bz = -sq[s * 4 + 2],
      bw = sq[s * 4 + 3];
    const dy = aw * by + ay * bw + az * bx - ax * bz;
    const dw = aw * bw - ax * bx - ay * by - az * bz;
    const yaw = 2 * Math.atan2(dy, dw);
    const c = Math.cos(yaw),
      n = Math.sin(yaw);
    // R_y(yaw)·(x, z): x' = x cos + z sin, z' = −x sin + z cos.
    const ex = sx * c + sz * n,
      ez = -sx * n + sz * c;
    const vx = op[o * 2 + 2] - op[o * 2],
      vz = op[o * 2 + 3] - op[o * 2 + 1];
    // The angle by atan2 of cross and dot: exact near 0, where acos of the cosine is not.
    const deg =
      vx === 0 && vz === 0
        ? 90
        : Math.abs(Math.atan2(ex * vz - ez * vx, ex * vx + ez * vz)) * RAD2DEG;
    if (deg > OFF_DIRECTION_DEG) off++;
    if (deg > maxDeg) maxDeg = deg;
  }
  return { moving, off, maxDeg };
}
