/**
 * Euler channel rows ↔ quaternion poses (design §3).
 *
 * A joint's local transform is T(t)·R: t is its OFFSET with each position channel REPLACING
 * that axis (real Bandai/Mixamo files repeat the OFFSET in child position channels; three.js
 * adds them instead and doubles those bones), R the product of its rotation channels in the
 * order listed (`Zrotation Xrotation Yrotation` → Rz·Rx·Ry), degrees in the file.
 */
import { DEG2RAD, RAD2DEG, eulerToQuat, orderFromAxes, quatToEuler } from '../math/euler';
import type { EulerOrder } from '../math/euler';
import { multiply } from '../math/quat';
import { MotionError, checkRange } from './errors';
import { XPOS, XROT, ZPOS, type Motion, type Pose, type Skeleton } from './types';

/**
 * Where each joint's channels sit in a frame row, precomputed once per skeleton.
 * Joints with exactly three distinct rotation channels take the fast path (`euler = 1`);
 * any other rotation layout (0–2 channels, a repeated axis, more than 3) the generic one.
 */
export interface ChannelLayout {
  readonly jointCount: number;
  readonly channelCount: number;
  /** J: parent index, −1 for a ROOT. */
  readonly parents: Int32Array;
  /** J×3, i = j*3 + axis: column of the X/Y/Zposition channel, −1 when the joint has none. */
  readonly posCol: Int32Array;
  /** J×3, i = j*3 + n: column of the n-th rotation channel (fast-path joints only). */
  readonly rotCol: Int32Array;
  /** J: 1 when the joint has exactly 3 distinct rotation channels. */
  readonly euler: Uint8Array;
  /**
   * J: the joint's Euler order. For generic joints the distinct axes in listed order followed
   * by the missing ones — used to write their channels back (lossy if the rotation has
   * components about axes without a channel).
   */
  readonly order: readonly EulerOrder[];
  /** J×3: the joint's OFFSET. */
  readonly offsets: Float64Array;
}

const layoutCache = new WeakMap<Skeleton, ChannelLayout>();

/** The channel layout of a skeleton (cached per Skeleton object). */
export function channelLayout(skeleton: Skeleton): ChannelLayout {
  const cached = layoutCache.get(skeleton);
  if (cached) return cached;
  const J = skeleton.joints.length;
  const parents = new Int32Array(J);
  const posCol = new Int32Array(J * 3).fill(-1); // J×3, i = j*3 + axis: data column or −1
  const rotCol = new Int32Array(J * 3).fill(-1); // J×3, i = j*3 + k: k-th rotation channel's column
  const euler = new Uint8Array(J);
  const order: EulerOrder[] = [];
  const offsets = new Float64Array(J * 3); // J×3, i = j*3
  for (let j = 0; j < J; j++) {
    const joint = skeleton.joints[j];
    parents[j] = joint.parent;
    offsets[j * 3] = joint.offset[0];
    offsets[j * 3 + 1] = joint.offset[1];
    offsets[j * 3 + 2] = joint.offset[2];
    const axes: number[] = [];
    const cols: number[] = [];
    joint.channels.forEach((ch, n) => {
      const col = joint.channelStart + n;
      if (ch <= ZPOS) posCol[j * 3 + (ch - XPOS)] = col;
      else {
        axes.push(ch - XROT);
        cols.push(col);
      }
    });
    const distinct = [...new Set(axes)];
    const direct = axes.length === 3 && distinct.length === 3;
    euler[j] = direct ? 1 : 0;
    if (direct) for (let n = 0; n < 3; n++) rotCol[j * 3 + n] = cols[n];
    for (const a of [0, 1, 2]) if (!distinct.includes(a)) distinct.push(a);
    order.push(orderFromAxes(distinct[0], distinct[1], distinct[2]) as EulerOrder);
  }
  const layout: ChannelLayout = {
    jointCount: J,
    channelCount: skeleton.channelCount,
    parents,
    posCol,
    rotCol,
    euler,
    order,
    offsets,
  };
  layoutCache.set(skeleton, layout);
  return layout;
}

const _axisQ = new Float64Array(4);

/**
 * Local rotation and translation of every joint at frame f of `data` (F×C rows), written to
 * lrot at joint slot `lrotBase` (lrot[(lrotBase + j)*4]) and lpos likewise. No allocation.
 */
export function localFrame(
  skeleton: Skeleton,
  layout: ChannelLayout,
  data: Float64Array,
  f: number,
  lrot: Float64Array,
  lpos: Float64Array,
  base: number,
): void {
  const J = layout.jointCount;
  const row = f * layout.channelCount;
  const { posCol, rotCol, euler, order, offsets } = layout;
  for (let j = 0; j < J; j++) {
    const r = (base + j) * 4;
    const p = (base + j) * 3;
    const j3 = j * 3;
    if (euler[j] === 1) {
      eulerToQuat(
        lrot,
        r,
        data[row + rotCol[j3]] * DEG2RAD,
        data[row + rotCol[j3 + 1]] * DEG2RAD,
        data[row + rotCol[j3 + 2]] * DEG2RAD,
        order[j],
      );
    } else {
      genericRotation(skeleton, j, data, row, lrot, r);
    }
    const cx = posCol[j3],
      cy = posCol[j3 + 1],
      cz = posCol[j3 + 2];
    lpos[p] = cx >= 0 ? data[row + cx] : offsets[j3];
    lpos[p + 1] = cy >= 0 ? data[row + cy] : offsets[j3 + 1];
    lpos[p + 2] = cz >= 0 ? data[row + cz] : offsets[j3 + 2];
  }
}

/** Product of a joint's rotation channels in listed order, whatever their number. */
function genericRotation(
  skeleton: Skeleton,
  j: number,
  data: Float64Array,
  row: number,
  lrot: Float64Array,
  r: number,
): void {
  const joint = skeleton.joints[j];
  lrot[r] = 0;
  lrot[r + 1] = 0;
  lrot[r + 2] = 0;
  lrot[r + 3] = 1;
  for (let n = 0; n < joint.channels.length; n++) {
    const ch = joint.channels[n];
    if (ch < XROT) continue;
    const h = 0.5 * data[row + joint.channelStart + n] * DEG2RAD;
    _axisQ[0] = 0;
    _axisQ[1] = 0;
    _axisQ[2] = 0;
    _axisQ[ch - XROT] = Math.sin(h);
    _axisQ[3] = Math.cos(h);
    multiply(lrot, r, lrot, r, _axisQ, 0);
  }
}

/**
 * The quaternion pose of frames [start, end) of a motion (default: all): lrot F×J×4,
 * lpos F×J×3 with F = end − start (pose frame 0 is motion frame `start`).
 */
export function poseFromMotion(motion: Motion, start = 0, end = motion.frameCount): Pose {
  checkRange(start, end, motion.frameCount);
  const { skeleton } = motion;
  const layout = channelLayout(skeleton);
  const J = layout.jointCount;
  const F = end - start;
  const lrot = new Float64Array(F * J * 4); // F×J×4, i = (f*J + j)*4, xyzw
  const lpos = new Float64Array(F * J * 3); // F×J×3, i = (f*J + j)*3
  for (let f = 0; f < F; f++)
    localFrame(skeleton, layout, motion.data, start + f, lrot, lpos, f * J);
  return { frameCount: F, jointCount: J, lrot, lpos };
}

export interface MotionFromPoseOptions {
  /**
   * Output frame → template frame whose raw channels it derives from (length = pose frames).
   * Used for copying unchanged joints and as the Euler reference (see `reference`).
   * Default: the identity map (output frame f ↔ template frame f, while f < template frames).
   */
  readonly sourceFrames?: Int32Array;
  /**
   * J flags: 0 = the joint is unchanged, so its raw channel values are copied from the source
   * frame exactly (identity edits reproduce the input bit for bit); non-zero = write from the
   * pose. Default: every joint is written from the pose.
   */
  readonly changedJoints?: Uint8Array;
  /**
   * Which angles quatToEuler stays nearest to for the rotations it writes:
   * 'track' (default) — the source frame's angles shifted by the difference between the
   *   previous output frame and ITS source frame, when the two source frames are consecutive;
   *   otherwise (a seam, or no source) the previous output frame's angles. An unedited rotation
   *   therefore reproduces the input's own angles, wraps included (real files jump from 179°
   *   to −179°), while an edited one stays continuous with the previous output frame.
   * 'previous' — always the previous output frame (smoothest curves; does not reproduce the
   *   input's wraps).
   * 'source' — always the source frame's own angles (follows the input's branch choices; an
   *   edit that turns a joint by more than 180° makes the curve jump by 360°).
   * The first output frame uses its source frame's angles in every mode (principal angles
   * when it has none).
   */
  readonly reference?: 'track' | 'previous' | 'source';
  /** Seconds per frame of the result; default the template's. */
  readonly frameTime?: number;
}

const _near = new Float64Array(3);
const _srcNow = new Float64Array(3);
const _srcPrev = new Float64Array(3);

/**
 * A new Motion with the template's skeleton whose channel rows encode `pose`: rotation
 * channels via quatToEuler in each joint's own order (nearest to the reference angles, see
 * `MotionFromPoseOptions.reference`), position channels from lpos (axes without a position
 * channel keep the OFFSET, so a change of lpos on those axes is dropped). Joints flagged
 * unchanged copy the source frame's raw values. Neither input is modified.
 */
export function motionFromPose(
  template: Motion,
  pose: Pose,
  options: MotionFromPoseOptions = {},
): Motion {
  const { skeleton } = template;
  const layout = channelLayout(skeleton);
  const J = layout.jointCount;
  const C = layout.channelCount;
  const F = pose.frameCount;
  if (pose.jointCount !== J || pose.lrot.length !== F * J * 4 || pose.lpos.length !== F * J * 3) {
    throw new MotionError(
      'shapeMismatch',
      `pose has ${pose.jointCount} joints × ${pose.frameCount} frames, skeleton has ${J} joints`,
    );
  }
  const { sourceFrames, changedJoints } = options;
  const mode = options.reference ?? 'track';
  if (sourceFrames !== undefined && sourceFrames.length !== F) {
    throw new MotionError(
      'shapeMismatch',
      `sourceFrames has ${sourceFrames.length} entries, pose has ${F} frames`,
    );
  }
  if (changedJoints !== undefined && changedJoints.length !== J) {
    throw new MotionError(
      'shapeMismatch',
      `changedJoints has ${changedJoints.length} entries, skeleton has ${J} joints`,
    );
  }
  const src = template.data;
  const TF = template.frameCount;
  // Source frame of every output frame, −1 where there is none (identity map beyond the template).
  const source = new Int32Array(F); // F, output frame → template frame or −1
  for (let f = 0; f < F; f++) {
    const s = sourceFrames !== undefined ? sourceFrames[f] : f < TF ? f : -1;
    if (sourceFrames !== undefined && (!Number.isInteger(s) || s < 0 || s >= TF)) {
      throw new MotionError('frameOutOfRange', `source frame ${s} is outside [0, ${TF})`, {
        frame: f,
      });
    }
    if (s < 0 && changedJoints !== undefined) {
      throw new MotionError(
        'frameOutOfRange',
        `no source frame to copy unchanged joints from (template has ${TF} frames)`,
        { frame: f },
      );
    }
    source[f] = s;
  }

  const data = new Float64Array(F * C); // F×C, i = f*C + c, degrees for rotations
  const prev = new Float64Array(J * 3); // J×3 radians: last written angles of each joint
  const { posCol, rotCol, euler, order } = layout;
  const { lrot, lpos } = pose;

  for (let f = 0; f < F; f++) {
    const s = source[f];
    const sp = f > 0 ? source[f - 1] : -1;
    const row = f * C;
    const srow = s * C;
    for (let j = 0; j < J; j++) {
      const joint = skeleton.joints[j];
      const j3 = j * 3;
      if (changedJoints !== undefined && changedJoints[j] === 0) {
        const c0 = joint.channelStart;
        const c1 = c0 + joint.channels.length;
        for (let c = c0; c < c1; c++) data[row + c] = src[srow + c];
        continue;
      }
      // Reference angles for this joint (radians, its layout order).
      let ref: Float64Array | undefined;
      let refOffset = 0;
      if (f === 0 || mode === 'source') {
        if (s >= 0) {
          readJointAngles(skeleton, layout, j, src, srow, _near, 0);
          ref = _near;
        } else if (f > 0) {
          ref = prev;
          refOffset = j3;
        }
      } else if (mode === 'track' && s >= 0 && sp >= 0 && s === sp + 1) {
        readJointAngles(skeleton, layout, j, src, srow, _srcNow, 0);
        readJointAngles(skeleton, layout, j, src, sp * C, _srcPrev, 0);
        for (let a = 0; a < 3; a++) _near[a] = _srcNow[a] + (prev[j3 + a] - _srcPrev[a]);
        ref = _near;
      } else {
        ref = prev;
        refOffset = j3;
      }
      quatToEuler(prev, lrot, (f * J + j) * 4, order[j], ref, j3, refOffset);
      if (euler[j] === 1) {
        data[row + rotCol[j3]] = prev[j3] * RAD2DEG;
        data[row + rotCol[j3 + 1]] = prev[j3 + 1] * RAD2DEG;
        data[row + rotCol[j3 + 2]] = prev[j3 + 2] * RAD2DEG;
      } else if (joint.channels.length > 0) {
        writeGenericAngles(skeleton, layout, j, prev, j3, data, row);
      }
      const p = (f * J + j) * 3;
      const cx = posCol[j3],
        cy = posCol[j3 + 1],
        cz = posCol[j3 + 2];
      if (cx >= 0) data[row + cx] = lpos[p];
      if (cy >= 0) data[row + cy] = lpos[p + 1];
      if (cz >= 0) data[row + cz] = lpos[p + 2];
    }
  }
  return {
    skeleton,
    frameCount: F,
    frameTime: options.frameTime ?? template.frameTime,
    data,
  };
}

/** One joint's angles in its `layout.order` (radians) into out[at..at+2] (default j*3). */
function readJointAngles(
  skeleton: Skeleton,
  layout: ChannelLayout,
  j: number,
  data: Float64Array,
  row: number,
  out: Float64Array,
  at = j * 3,
): void {
  const j3 = j * 3;
  if (layout.euler[j] === 1) {
    out[at] = data[row + layout.rotCol[j3]] * DEG2RAD;
    out[at + 1] = data[row + layout.rotCol[j3 + 1]] * DEG2RAD;
    out[at + 2] = data[row + layout.rotCol[j3 + 2]] * DEG2RAD;
    return;
  }
  // Generic joint: the angle of the first channel of each axis, placed at that axis's slot
  // in the completed order; axes without a channel read 0. Round-trips any rotation about
  // the joint's own channels (with a repeated axis only as an approximation).
  const joint = skeleton.joints[j];
  const ord = layout.order[j];
  out[at] = 0;
  out[at + 1] = 0;
  out[at + 2] = 0;
  const seen = [false, false, false];
  for (let n = 0; n < joint.channels.length; n++) {
    const ch = joint.channels[n];
    if (ch < XROT || seen[ch - XROT]) continue;
    seen[ch - XROT] = true;
    out[at + ord.indexOf('XYZ'[ch - XROT])] = data[row + joint.channelStart + n] * DEG2RAD;
  }
}

/** Writes angles (its layout.order, radians) to a generic joint's rotation channels. */
function writeGenericAngles(
  skeleton: Skeleton,
  layout: ChannelLayout,
  j: number,
  angles: Float64Array,
  at: number,
  data: Float64Array,
  row: number,
): void {
  const joint = skeleton.joints[j];
  const ord = layout.order[j];
  const seen = [false, false, false];
  for (let n = 0; n < joint.channels.length; n++) {
    const ch = joint.channels[n];
    if (ch < XROT) continue;
    const col = row + joint.channelStart + n;
    if (seen[ch - XROT]) {
      data[col] = 0; // a repeated axis: the whole angle went to its first channel
      continue;
    }
    seen[ch - XROT] = true;
    data[col] = angles[at + ord.indexOf('XYZ'[ch - XROT])] * RAD2DEG;
  }
}
