/**
 * The edited Motion from the output pose (design §3: same hierarchy, channel orders, frame
 * time). Fast path: a frame whose pose is its source frame's copies the raw channel row, then
 * rewrites only the joints the edit changed there (the motion root, the IK'd leg joints) —
 * Euler conversion only where needed, so unchanged values are the input's bit for bit.
 */
import { DEG2RAD, RAD2DEG, quatToEulerNear } from '../math/euler';
import type { ChannelLayout } from '../motion/pose';
import type { Motion, Pose, Skeleton } from '../motion/types';

/** Which joints each output frame must write from the pose. */
export interface OutputFlags {
  /** F': 1 when the pose of the frame is its source frame's (every joint). */
  readonly raw: Uint8Array;
  /** F': 1 when a seam blend changed every joint's rotation at the frame. */
  readonly blended: Uint8Array;
  /** F': 1 when the motion root's local transform differs from the source frame's. */
  readonly rootChanged: Uint8Array;
  /** F'×2, i = o*2 + s: 1 when leg s (hip, knee, ankle) was changed by IK. */
  readonly legChanged: Uint8Array;
}

const _near = new Float64Array(3);

/**
 * Writes joint j of output frame o from the pose (rotation channels via quatToEuler nearest to
 * near[nearOffset..], which may be the joint's own slot of `angles`; position channels from
 * lpos) into data.
 */
function writeJoint(
  skeleton: Skeleton,
  layout: ChannelLayout,
  pose: Pose,
  o: number,
  j: number,
  data: Float64Array,
  row: number,
  near: Float64Array,
  nearOffset: number,
  angles: Float64Array,
): void {
  const J = pose.jointCount;
  const j3 = j * 3;
  quatToEulerNear(angles, pose.lrot, (o * J + j) * 4, layout.order[j], near, j3, nearOffset);
  const joint = skeleton.joints[j];
  if (layout.euler[j] === 1) {
    data[row + layout.rotCol[j3]] = angles[j3] * RAD2DEG;
    data[row + layout.rotCol[j3 + 1]] = angles[j3 + 1] * RAD2DEG;
    data[row + layout.rotCol[j3 + 2]] = angles[j3 + 2] * RAD2DEG;
  } else {
    // Generic joint: write each listed rotation axis (first occurrence) from its slot.
    const ord = layout.order[j];
    const seen = [false, false, false];
    for (let n = 0; n < joint.channels.length; n++) {
      const ch = joint.channels[n];
      if (ch < 3) continue;
      const col = row + joint.channelStart + n;
      if (seen[ch - 3]) {
        data[col] = 0;
        continue;
      }
      seen[ch - 3] = true;
      data[col] = angles[j3 + ord.indexOf('XYZ'[ch - 3])] * RAD2DEG;
    }
  }
  const p = (o * J + j) * 3;
  const cx = layout.posCol[j3],
    cy = layout.posCol[j3 + 1],
    cz = layout.posCol[j3 + 2];
  if (cx >= 0) data[row + cx] = pose.lpos[p];
  if (cy >= 0) data[row + cy] = pose.lpos[p + 1];
  if (cz >= 0) data[row + cz] = pose.lpos[p + 2];
}

/** The joint's angles of a raw row (radians, its layout order) into near[0..2]. */
function readNear(
  skeleton: Skeleton,
  layout: ChannelLayout,
  j: number,
  src: Float64Array,
  row: number,
): void {
  const j3 = j * 3;
  if (layout.euler[j] === 1) {
    _near[0] = src[row + layout.rotCol[j3]] * DEG2RAD;
    _near[1] = src[row + layout.rotCol[j3 + 1]] * DEG2RAD;
    _near[2] = src[row + layout.rotCol[j3 + 2]] * DEG2RAD;
    return;
  }
  const joint = skeleton.joints[j];
  const ord = layout.order[j];
  _near[0] = 0;
  _near[1] = 0;
  _near[2] = 0;
  for (let n = 0; n < joint.channels.length; n++) {
    const ch = joint.channels[n];
    if (ch < 3) continue;
    _near[ord.indexOf('XYZ'[ch - 3])] = src[row + joint.channelStart + n] * DEG2RAD;
  }
}

/** Largest per-frame change of a raw Euler channel for which the time warp lerps the channels. */
export const EULER_LERP_MAX_DEG = 3;
/** Beyond this middle angle (degrees) an Euler triple is near gimbal lock: no channel lerp. */
const EULER_LERP_GIMBAL_DEG = 80;

/** Timing of each output frame: raw channels of fa and fb blended with weight w. */
export interface OutputTiming {
  readonly fa: Int32Array;
  readonly fb: Int32Array;
  readonly w: Float64Array;
}

/**
 * Per source frame f, the joints a time-warped frame between f and f + 1 must convert from
 * its slerped quaternion rather than lerp its raw channels (not a 3-axis Euler joint, a
 * channel step above EULER_LERP_MAX_DEG, or near gimbal lock), ascending: joints[start[f] ..
 * start[f + 1]). A CSR list, not an F×J flag grid, so a warped frame visits its few such
 * joints instead of testing every joint. Depends on the source data alone: cached per array.
 */
export interface FarSteps {
  readonly start: Int32Array; // F + 1
  readonly joints: Int32Array;
}

const farStepCache = new WeakMap<Float64Array, FarSteps>();

export function farSteps(template: Motion, layout: ChannelLayout): FarSteps {
  const src = template.data;
  const cached = farStepCache.get(src);
  if (cached) return cached;
  const F = template.frameCount;
  const J = layout.jointCount;
  const C = layout.channelCount;
  const { euler, rotCol } = layout;
  const start = new Int32Array(F + 1);
  const joints: number[] = [];
  for (let f = 0; f < F; f++) {
    start[f] = joints.length;
    const arow = f * C,
      brow = Math.min(F - 1, f + 1) * C;
    for (let j = 0; j < J; j++) {
      let close = euler[j] === 1;
      if (close) {
        const c0 = rotCol[j * 3],
          c1 = rotCol[j * 3 + 1],
          c2 = rotCol[j * 3 + 2];
        close =
          Math.abs(src[brow + c0] - src[arow + c0]) <= EULER_LERP_MAX_DEG &&
          Math.abs(src[brow + c1] - src[arow + c1]) <= EULER_LERP_MAX_DEG &&
          Math.abs(src[brow + c2] - src[arow + c2]) <= EULER_LERP_MAX_DEG &&
          Math.abs(src[arow + c1]) <= EULER_LERP_GIMBAL_DEG;
      }
      if (!close) joints.push(j);
    }
  }
  start[F] = joints.length;
  const out = { start, joints: Int32Array.from(joints) };
  farStepCache.set(src, out);
  return out;
}

/** [start, end) pairs of the runs of consecutive channels in an ascending list. */
function channelRuns(list: ArrayLike<number>): Int32Array {
  const runs: number[] = [];
  for (let k = 0; k < list.length; k++) {
    if (k > 0 && list[k] === list[k - 1] + 1) runs[runs.length - 1]++;
    else runs.push(list[k], list[k] + 1);
  }
  return Int32Array.from(runs);
}

/**
 * True when every channel of every joint is rewritten by writeJoint: each joint has three
 * distinct rotation channels and no repeated position channel.
 */
function everyChannelWritten(skeleton: Skeleton, layout: ChannelLayout): boolean {
  for (let j = 0; j < layout.jointCount; j++) {
    if (layout.euler[j] !== 1) return false;
    let pos = 0;
    for (let a = 0; a < 3; a++) if (layout.posCol[j * 3 + a] >= 0) pos++;
    if (skeleton.joints[j].channels.length !== 3 + pos) return false;
  }
  return true;
}

/**
 * Builds the output Motion. `source[o]` is the source frame whose raw row a raw frame copies
 * and whose angles seed the Euler branch choice; after the first written frame of a joint the
 * previous output frame's angles are used instead, so curves stay continuous through heading
 * changes and seams.
 */
export function buildOutputMotion(
  template: Motion,
  layout: ChannelLayout,
  pose: Pose,
  source: Int32Array,
  flags: OutputFlags,
  legJoints: readonly (readonly number[])[],
  motionRoot: number,
  timing: OutputTiming,
  allocate?: (length: number) => Float64Array,
): Motion {
  const { skeleton } = template;
  const C = layout.channelCount;
  const J = layout.jointCount;
  const Fo = pose.frameCount;
  const src = template.data;
  const rowWritable = everyChannelWritten(skeleton, layout);
  let data: Float64Array; // F'×C, i = o*C + c, degrees for rotations
  if (allocate === undefined) data = new Float64Array(Fo * C);
  else {
    data = allocate(Fo * C);
    if (data.length !== Fo * C) {
      throw new RangeError(`outputData gave ${data.length} elements, ${Fo * C} wanted`);
    }
    // A channel no joint write covers (a repeated one: only a skeleton built in code can have
    // it, the parser refuses them) must read 0, as in a fresh array.
    if (!rowWritable) data.fill(0);
  }
  const angles = new Float64Array(J * 3); // J×3: last written angles (radians)
  const written = new Int32Array(J).fill(-2); // output frame each joint was last written at
  const chStart = new Int32Array(J),
    chEnd = new Int32Array(J);
  for (let j = 0; j < J; j++) {
    chStart[j] = skeleton.joints[j].channelStart;
    chEnd[j] = chStart[j] + skeleton.joints[j].channels.length;
  }
  const legSide = new Uint8Array(J); // 1 left leg joint, 2 right
  legJoints.forEach((list, s) => list.forEach((j) => (legSide[j] = s + 1)));
  const far = farSteps(template, layout);
  // The channels to lerp on a time-warped frame, as runs of consecutive channels: all of them,
  // or those outside the motion root and the leg joints when those are converted from the pose
  // there. A constant channel's lerp is its value bit for bit (a + w·0 = a, and a = −0 only
  // turns into +0 as a moving channel's −0 always did), so lerping it costs less than copying
  // its short runs apart.
  const owner = new Int32Array(C); // channel → joint
  for (let j = 0; j < J; j++) owner.fill(j, chStart[j], chEnd[j]);
  const all: number[] = [],
    rest: number[] = [];
  for (let c = 0; c < C; c++) {
    all.push(c);
    if (owner[c] !== motionRoot && legSide[owner[c]] === 0) rest.push(c);
  }
  const allRuns = channelRuns(all);
  const restRuns = channelRuns(rest);
  const writeOne = (o: number, j: number, row: number): void => {
    if (written[j] === o - 1) {
      // The previous frame's angles are the branch reference (read before being overwritten).
      writeJoint(skeleton, layout, pose, o, j, data, row, angles, j * 3, angles);
    } else {
      readNear(skeleton, layout, j, src, (o > 0 ? source[o - 1] : source[0]) * C);
      writeJoint(skeleton, layout, pose, o, j, data, row, _near, 0, angles);
    }
    written[j] = o;
  };
  for (let o = 0; o < Fo; o++) {
    const row = o * C;
    const srow = source[o] * C;
    if (flags.raw[o] === 1) {
      if (o === 0 || flags.raw[o - 1] !== 1 || source[o - 1] !== source[o] - 1) {
        // Copy the whole run of raw frames with consecutive sources at once.
        let e = o + 1;
        while (e < Fo && flags.raw[e] === 1 && source[e] === source[o] + (e - o)) e++;
        data.set(src.subarray(srow, srow + (e - o) * C), row);
      }
      if (flags.rootChanged[o] === 1) writeOne(o, motionRoot, row);
      for (let s = 0; s < legJoints.length; s++) {
        if (flags.legChanged[o * 2 + s] !== 1) continue;
        for (const j of legJoints[s]) writeOne(o, j, row);
      }
    } else if (flags.blended[o] === 1 || timing.fb[o] !== timing.fa[o] + 1) {
      for (let j = 0; j < J; j++) writeOne(o, j, row);
    } else {
      // A time-warped frame between adjacent source frames: unchanged joints whose channels
      // move little get the lerp of their raw channels (equal to the slerped pose to second
      // order: < 0.02° at 3° per frame), the others the Euler conversion of the slerped pose.
      const a = timing.fa[o];
      const arow = a * C,
        brow = timing.fb[o] * C;
      const w = timing.w[o];
      const rootOut = flags.rootChanged[o] === 1;
      const legL = flags.legChanged[o * 2] === 1,
        legR = flags.legChanged[o * 2 + 1] === 1;
      if (rowWritable) {
        // Every channel belongs to exactly one Euler joint's write: the channels lerped (all
        // but the root's and the legs' when those are converted anyway), then the joints that
        // need the conversion.
        const runs = rootOut && legL && legR ? restRuns : allRuns;
        for (let r = 0; r < runs.length; r += 2) {
          for (let c = runs[r], e = runs[r + 1]; c < e; c++) {
            data[row + c] = src[arow + c] + w * (src[brow + c] - src[arow + c]);
          }
        }
        // Each joint converted once: far-stepping ones unless the root or a leg write covers them.
        for (let k = far.start[a], e = far.start[a + 1]; k < e; k++) {
          const j = far.joints[k];
          const leg = legSide[j];
          if ((j === motionRoot && rootOut) || (leg === 1 && legL) || (leg === 2 && legR)) continue;
          writeOne(o, j, row);
        }
        if (rootOut) writeOne(o, motionRoot, row);
        for (let s = 0; s < legJoints.length; s++) {
          if (flags.legChanged[o * 2 + s] !== 1) continue;
          for (const j of legJoints[s]) writeOne(o, j, row);
        }
        continue;
      }
      // A generic layout: joint by joint, lerping the channels of those not converted.
      let next = far.start[a];
      const farEnd = far.start[a + 1];
      for (let j = 0; j < J; j++) {
        const leg = legSide[j];
        let isFar = false;
        if (next < farEnd && far.joints[next] === j) {
          isFar = true;
          next++;
        }
        if (isFar || (j === motionRoot && rootOut) || (leg === 1 && legL) || (leg === 2 && legR)) {
          writeOne(o, j, row);
          continue;
        }
        for (let c = chStart[j], e = chEnd[j]; c < e; c++) {
          data[row + c] = src[arow + c] + w * (src[brow + c] - src[arow + c]);
        }
      }
    }
  }
  return { skeleton, frameCount: Fo, frameTime: template.frameTime, data };
}
