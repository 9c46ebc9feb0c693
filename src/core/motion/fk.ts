/**
 * Forward kinematics, paper eq. (1): a joint's world transform is its parent's world
 * transform times its local T(lpos)·R(lrot):
 *   grot[j] = grot[parent]·lrot[j],  gpos[j] = gpos[parent] + grot[parent]·lpos[j].
 * parents[j] < j, so one forward loop per frame (orangeduck `quat.py fk`). Hot loops are
 * inlined; scratch is module-level; nothing is allocated per frame.
 */
import { transformPoint } from '../math/quat';
import { MotionError, checkRange } from './errors';
import { channelLayout, localFrame } from './pose';
import type { Motion, NodeRef, Pose, Skeleton, WorldTransforms } from './types';

/**
 * Eq. (1) for one joint: world transform of slot gi from its parent's world slot gp and its
 * local slot li — grot = grot[gp]·lrot, gpos = gpos[gp] + grot[gp]·lpos. Inlined rather than
 * quat.multiply + quat.transformPoint: the calls measured 2× slower over a whole clip.
 */
function compose(
  grot: Float64Array,
  gpos: Float64Array,
  gi: number,
  gp: number,
  lrot: Float64Array,
  lpos: Float64Array,
  li: number,
): void {
  const r = gi * 4,
    pr = gp * 4,
    lr = li * 4;
  const px = grot[pr],
    py = grot[pr + 1],
    pz = grot[pr + 2],
    pw = grot[pr + 3];
  const bx = lrot[lr],
    by = lrot[lr + 1],
    bz = lrot[lr + 2],
    bw = lrot[lr + 3];
  grot[r] = pw * bx + px * bw + py * bz - pz * by;
  grot[r + 1] = pw * by + py * bw + pz * bx - px * bz;
  grot[r + 2] = pw * bz + pz * bw + px * by - py * bx;
  grot[r + 3] = pw * bw - px * bx - py * by - pz * bz;
  const lp = li * 3,
    gq = gp * 3,
    g = gi * 3;
  const vx = lpos[lp],
    vy = lpos[lp + 1],
    vz = lpos[lp + 2];
  const tx = 2 * (py * vz - pz * vy);
  const ty = 2 * (pz * vx - px * vz);
  const tz = 2 * (px * vy - py * vx);
  gpos[g] = gpos[gq] + vx + pw * tx + (py * tz - pz * ty);
  gpos[g + 1] = gpos[gq + 1] + vy + pw * ty + (pz * tx - px * tz);
  gpos[g + 2] = gpos[gq + 2] + vz + pw * tz + (px * ty - py * tx);
}

/** A ROOT: world = local. */
function setRoot(
  grot: Float64Array,
  gpos: Float64Array,
  gi: number,
  lrot: Float64Array,
  lpos: Float64Array,
  li: number,
): void {
  grot[gi * 4] = lrot[li * 4];
  grot[gi * 4 + 1] = lrot[li * 4 + 1];
  grot[gi * 4 + 2] = lrot[li * 4 + 2];
  grot[gi * 4 + 3] = lrot[li * 4 + 3];
  gpos[gi * 3] = lpos[li * 3];
  gpos[gi * 3 + 1] = lpos[li * 3 + 1];
  gpos[gi * 3 + 2] = lpos[li * 3 + 2];
}

/** World transforms of all joints for one frame: local slots li0+j → global slots gi0+j. */
function fkFrame(
  parents: Int32Array,
  J: number,
  lrot: Float64Array,
  lpos: Float64Array,
  li0: number,
  grot: Float64Array,
  gpos: Float64Array,
  gi0: number,
): void {
  for (let j = 0; j < J; j++) {
    const p = parents[j];
    if (p < 0) setRoot(grot, gpos, gi0 + j, lrot, lpos, li0 + j);
    else compose(grot, gpos, gi0 + j, gi0 + p, lrot, lpos, li0 + j);
  }
}

/**
 * World transforms of the joints in `needed` only (ascending, closed under parents, from
 * ancestorClosure) for one frame: local slots li0+j → global slots j.
 */
function fkSubset(
  needed: Int32Array,
  parents: Int32Array,
  lrot: Float64Array,
  lpos: Float64Array,
  li0: number,
  grot: Float64Array,
  gpos: Float64Array,
): void {
  for (let n = 0; n < needed.length; n++) {
    const j = needed[n];
    const p = parents[j];
    if (p < 0) setRoot(grot, gpos, j, lrot, lpos, li0 + j);
    else compose(grot, gpos, j, p, lrot, lpos, li0 + j);
  }
}

/** The caller's `out` when it has exactly `size` values, else a new buffer when none was given. */
function outputBuffer(out: Float64Array | undefined, size: number): Float64Array {
  if (out === undefined) return new Float64Array(size);
  if (out.length !== size) {
    throw new MotionError('shapeMismatch', `out has ${out.length} values, need ${size}`);
  }
  return out;
}

function checkPose(skeleton: Skeleton, pose: Pose, start: number, end: number): void {
  const J = skeleton.joints.length;
  if (pose.jointCount !== J) {
    throw new MotionError('shapeMismatch', `pose has ${pose.jointCount} joints, skeleton ${J}`);
  }
  checkRange(start, end, pose.frameCount);
}

/**
 * Paper eq. (1): world rotation and position of every joint for pose frames [start, end).
 * `out`, when given, must have been made for the same joint count and frame count; its
 * buffers are overwritten and returned in a new WorldTransforms for [start, end).
 */
export function forwardKinematics(
  skeleton: Skeleton,
  pose: Pose,
  start: number,
  end: number,
  out?: WorldTransforms,
): WorldTransforms {
  checkPose(skeleton, pose, start, end);
  const { parents } = channelLayout(skeleton);
  const J = pose.jointCount;
  const F = end - start;
  let gpos: Float64Array, grot: Float64Array;
  if (out !== undefined) {
    if (out.jointCount !== J || out.gpos.length !== F * J * 3 || out.grot.length !== F * J * 4) {
      throw new MotionError('shapeMismatch', `out buffers do not fit ${F} frames × ${J} joints`);
    }
    gpos = out.gpos;
    grot = out.grot;
  } else {
    gpos = new Float64Array(F * J * 3); // F×J×3, i = ((f-start)*J + j)*3
    grot = new Float64Array(F * J * 4); // F×J×4, i = ((f-start)*J + j)*4, xyzw
  }
  for (let f = 0; f < F; f++) {
    fkFrame(parents, J, pose.lrot, pose.lpos, (start + f) * J, grot, gpos, f * J);
  }
  return { start, end, jointCount: J, gpos, grot };
}

/**
 * World positions of every End Site for the frames of `world`: (end−start)×E×3,
 * i = ((f−start)*E + e)*3 — its parent's world transform applied to its OFFSET.
 */
export function endSitePositions(
  skeleton: Skeleton,
  world: WorldTransforms,
  out?: Float64Array,
): Float64Array {
  const E = skeleton.endSites.length;
  const J = world.jointCount;
  const F = world.end - world.start;
  const res = outputBuffer(out, F * E * 3); // F×E×3, i = (f*E + e)*3
  const { gpos, grot } = world;
  for (let f = 0; f < F; f++) {
    for (let e = 0; e < E; e++) {
      const site = skeleton.endSites[e];
      const g = f * J + site.parent;
      transformPoint(res, (f * E + e) * 3, grot, g * 4, gpos, g * 3, site.offset, 0);
    }
  }
  return res;
}

// One-frame scratch, grown on demand (never returned). Read into locals before hot loops.
interface Scratch {
  lrot: Float64Array;
  lpos: Float64Array;
  grot: Float64Array;
  gpos: Float64Array;
}
const _scratch: Scratch = {
  lrot: new Float64Array(0),
  lpos: new Float64Array(0),
  grot: new Float64Array(0),
  gpos: new Float64Array(0),
};
function ensureScratch(J: number): Scratch {
  if (_scratch.grot.length < J * 4) {
    _scratch.lrot = new Float64Array(J * 4); // J×4, i = j*4, xyzw
    _scratch.lpos = new Float64Array(J * 3); // J×3, i = j*3
    _scratch.grot = new Float64Array(J * 4); // J×4, i = j*4, xyzw
    _scratch.gpos = new Float64Array(J * 3); // J×3, i = j*3
  }
  return _scratch;
}

/**
 * World positions of every joint and End Site, in file order (`skeleton.order`), for motion
 * frames [start, end): (end−start)×K×3, i = ((f−start)*K + k)*3, K = joints + End Sites.
 * Converts one frame at a time (no whole-clip Pose). The `positions` CLI prints this.
 */
export function worldPositions(motion: Motion, start: number, end: number): Float64Array {
  checkRange(start, end, motion.frameCount);
  const { skeleton } = motion;
  const layout = channelLayout(skeleton);
  const J = layout.jointCount;
  const order = skeleton.order;
  const K = order.length;
  const F = end - start;
  const { lrot: sLrot, lpos: sLpos, grot: sGrot, gpos: sGpos } = ensureScratch(J);
  const out = new Float64Array(F * K * 3); // F×K×3, i = (f*K + k)*3, nodes in file order
  const kinds = new Uint8Array(K); // 0 joint, 1 End Site
  const index = new Int32Array(K);
  for (let k = 0; k < K; k++) {
    kinds[k] = order[k].kind === 'joint' ? 0 : 1;
    index[k] = order[k].index;
  }
  for (let f = 0; f < F; f++) {
    localFrame(skeleton, layout, motion.data, start + f, sLrot, sLpos, 0);
    fkFrame(layout.parents, J, sLrot, sLpos, 0, sGrot, sGpos, 0);
    for (let k = 0; k < K; k++) {
      const o = (f * K + k) * 3;
      const i = index[k];
      if (kinds[k] === 0) {
        out[o] = sGpos[i * 3];
        out[o + 1] = sGpos[i * 3 + 1];
        out[o + 2] = sGpos[i * 3 + 2];
      } else {
        const site = skeleton.endSites[i];
        const g = site.parent;
        transformPoint(out, o, sGrot, g * 4, sGpos, g * 3, site.offset, 0);
      }
    }
  }
  return out;
}

/**
 * The joints needed to place `joints`: the union of their ancestors (and themselves),
 * ascending, so a forward loop over it visits every parent first.
 */
export function ancestorClosure(skeleton: Skeleton, joints: ArrayLike<number>): Int32Array {
  const J = skeleton.joints.length;
  const need = new Uint8Array(J);
  for (let n = 0; n < joints.length; n++) {
    let j = joints[n];
    if (!Number.isInteger(j) || j < 0 || j >= J) {
      throw new MotionError('shapeMismatch', `joint index ${j} is not in [0, ${J})`);
    }
    while (j >= 0 && need[j] === 0) {
      need[j] = 1;
      j = skeleton.joints[j].parent;
    }
  }
  let count = 0;
  for (let j = 0; j < J; j++) count += need[j];
  const list = new Int32Array(count);
  for (let j = 0, n = 0; j < J; j++) if (need[j] === 1) list[n++] = j;
  return list;
}

/**
 * Fast path: world positions (and, with `outRot`, rotations) of the requested joints only,
 * for pose frames [start, end), computing just their ancestors (e.g. root + legs for the
 * feet). out: (end−start)×N×3, i = ((f−start)*N + n)*3 for joints[n]; outRot likewise ×4.
 */
export function jointChainPositions(
  skeleton: Skeleton,
  pose: Pose,
  joints: Int32Array,
  start: number,
  end: number,
  out?: Float64Array,
  outRot?: Float64Array,
): Float64Array {
  checkPose(skeleton, pose, start, end);
  const N = joints.length;
  const F = end - start;
  const res = outputBuffer(out, F * N * 3); // F×N×3, i = (f*N + n)*3
  if (outRot !== undefined && outRot.length !== F * N * 4) {
    throw new MotionError('shapeMismatch', `outRot has ${outRot.length} values, need ${F * N * 4}`);
  }
  const needed = ancestorClosure(skeleton, joints);
  const { parents } = channelLayout(skeleton);
  const J = pose.jointCount;
  const { grot: sGrot, gpos: sGpos } = ensureScratch(J);
  const { lrot, lpos } = pose;
  for (let f = 0; f < F; f++) {
    fkSubset(needed, parents, lrot, lpos, (start + f) * J, sGrot, sGpos);
    for (let n = 0; n < N; n++) {
      const j = joints[n];
      const o = (f * N + n) * 3;
      res[o] = sGpos[j * 3];
      res[o + 1] = sGpos[j * 3 + 1];
      res[o + 2] = sGpos[j * 3 + 2];
      if (outRot !== undefined) {
        const r = (f * N + n) * 4;
        outRot[r] = sGrot[j * 4];
        outRot[r + 1] = sGrot[j * 4 + 1];
        outRot[r + 2] = sGrot[j * 4 + 2];
        outRot[r + 3] = sGrot[j * 4 + 3];
      }
    }
  }
  return res;
}

/**
 * World positions of the given nodes (joints or End Sites) for pose frames [start, end),
 * computing only their ancestors: (end−start)×N×3, i = ((f−start)*N + n)*3. For the feet
 * (ankle, toe, toe End Site) at every frame.
 */
export function nodePositions(
  skeleton: Skeleton,
  pose: Pose,
  nodes: readonly NodeRef[],
  start: number,
  end: number,
  out?: Float64Array,
): Float64Array {
  checkPose(skeleton, pose, start, end);
  const N = nodes.length;
  const F = end - start;
  const res = outputBuffer(out, F * N * 3); // F×N×3, i = (f*N + n)*3
  const E = skeleton.endSites.length;
  const owner = new Int32Array(N);
  const isEnd = new Uint8Array(N);
  for (let n = 0; n < N; n++) {
    const node = nodes[n];
    if (node.kind === 'end') {
      if (!(node.index >= 0 && node.index < E)) {
        throw new MotionError('shapeMismatch', `End Site index ${node.index} is not in [0, ${E})`);
      }
      isEnd[n] = 1;
      owner[n] = skeleton.endSites[node.index].parent;
    } else owner[n] = node.index;
  }
  const needed = ancestorClosure(skeleton, owner);
  const { parents } = channelLayout(skeleton);
  const J = pose.jointCount;
  const { grot: sGrot, gpos: sGpos } = ensureScratch(J);
  const { lrot, lpos } = pose;
  for (let f = 0; f < F; f++) {
    fkSubset(needed, parents, lrot, lpos, (start + f) * J, sGrot, sGpos);
    for (let n = 0; n < N; n++) {
      const o = (f * N + n) * 3;
      const j = owner[n];
      if (isEnd[n] === 1) {
        const site = skeleton.endSites[nodes[n].index];
        transformPoint(res, o, sGrot, j * 4, sGpos, j * 3, site.offset, 0);
      } else {
        res[o] = sGpos[j * 3];
        res[o + 1] = sGpos[j * 3 + 1];
        res[o + 2] = sGpos[j * 3 + 2];
      }
    }
  }
  return res;
}
