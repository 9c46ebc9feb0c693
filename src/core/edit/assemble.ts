/**
 * The output pose (design §2.5): each output frame's local rotations and translations from
 * its source frames (slerp of a time warp, seam blends), assembled lazily — only the joints
 * an edit rewrites, with bounds the metrics use for the rest.
 */
import type { LazyRotations } from '../metrics/types';
import type { Pose } from '../motion/types';
import { angleBetween, slerp } from '../math/quat';
import type { EditBase } from './base';
import { farSteps } from './output';
import type { Timeline } from './timeline';

/**
 * Below this |dot| of two consecutive frames' quaternions (≈ 4.6° of rotation) the time warp
 * interpolates with slerp; above it with the normalised lerp, which differs from slerp by
 * < 1e-6 rad there and costs no trigonometry.
 */
const NLERP_DOT = 0.9992;

let _poseRot = new Float64Array(0);
let _posePos = new Float64Array(0);
/**
 * The EditBase whose fixed translations (see translationSlots) _posePos holds at frames
 * [0, _fixedFrames): those slots are the same in every edit of the clip, so a drag's edits
 * write them once. Nothing after assemblePose writes a local translation but the motion
 * root's, which is never fixed.
 */
let _fixedOwner = -1;
let _fixedFrames = 0;
let _slotsId = 0;

interface TranslationSlots {
  /** Unique per EditBase (the scratch stamp names its owner without holding it). */
  readonly id: number;
  /** lpos components (j*3 + axis) not the same at every source frame: the time warp lerps these. */
  readonly moving: Int32Array;
  /** J: 1 when all three of joint j's components are the same bits at every source frame. */
  readonly fixed: Uint8Array;
  /** The components of the joints not fixed (the motion root's always), ascending. */
  readonly perFrame: Int32Array;
  /** The components of the fixed joints, ascending. */
  readonly fixedSlots: Int32Array;
}

const slotsCache = new WeakMap<EditBase, TranslationSlots>();

/**
 * How the output pose's local translations follow from the source's, cached per EditBase.
 * A joint is fixed (its bone offset, typically) when every frame holds the same bits as
 * frame 0 (Object.is: a −0 somewhere keeps it per-frame); the motion root never is, since
 * the placement rewrites it.
 */
export function translationSlots(base: EditBase): TranslationSlots {
  const cached = slotsCache.get(base);
  if (cached) return cached;
  const lpos = base.analysis.pose.lpos;
  const F = base.analysis.pose.frameCount;
  const J = base.joints;
  const J3 = J * 3;
  const moving: number[] = [];
  const sameBits = new Uint8Array(J3);
  for (let i = 0; i < J3; i++) {
    let same = true;
    for (let f = 1; f < F; f++) {
      const v = lpos[f * J3 + i];
      if (v !== lpos[i]) {
        moving.push(i);
        same = false;
        break;
      }
      if (same && !Object.is(v, lpos[i])) same = false;
    }
    sameBits[i] = same ? 1 : 0;
  }
  const fixed = new Uint8Array(J);
  const perFrame: number[] = [];
  const fixedSlots: number[] = [];
  for (let j = 0; j < J; j++) {
    fixed[j] =
      j !== base.motionRoot && sameBits[j * 3] & sameBits[j * 3 + 1] & sameBits[j * 3 + 2] ? 1 : 0;
    for (let a = 0; a < 3; a++) (fixed[j] ? fixedSlots : perFrame).push(j * 3 + a);
  }
  const out = {
    id: _slotsId++,
    moving: Int32Array.from(moving),
    fixed,
    perFrame: Int32Array.from(perFrame),
    fixedSlots: Int32Array.from(fixedSlots),
  };
  slotsCache.set(base, out);
  return out;
}

interface LazySlots {
  /** Ascending: the joints every output frame assembles — the motion root and its ancestors,
   * the legs from the root down to the toes (the placement, FK, IK and feet read these). */
  readonly eager: Int32Array;
  /** Ascending: the others, assembled only where the output converts them (seams, jumps,
   * far-stepping channels) or the pose continuity metric asks (LazyRotations.ensure). */
  readonly lazy: Int32Array;
  readonly isLazy: Uint8Array;
}

const lazyCache = new WeakMap<EditBase, LazySlots>();

function lazySlots(base: EditBase): LazySlots {
  const cached = lazyCache.get(base);
  if (cached) return cached;
  const joints = base.skeleton.joints;
  const J = base.joints;
  const isLazy = new Uint8Array(J).fill(1);
  const upFrom = (j: number): void => {
    for (let k = j; k >= 0; k = joints[k].parent) isLazy[k] = 0;
  };
  upFrom(base.motionRoot);
  for (const leg of base.legs ?? []) {
    upFrom(leg.ankle);
    // The foot: every joint below the ankle.
    for (let j = 0; j < J; j++) {
      let k = joints[j].parent;
      while (k >= 0 && k !== leg.ankle) k = joints[k].parent;
      if (k === leg.ankle) isLazy[j] = 0;
    }
  }
  const eager: number[] = [];
  const lazy: number[] = [];
  for (let j = 0; j < J; j++) (isLazy[j] ? lazy : eager).push(j);
  const out = { eager: Int32Array.from(eager), lazy: Int32Array.from(lazy), isLazy };
  lazyCache.set(base, out);
  return out;
}

const stepCache = new WeakMap<EditBase, Float64Array>();

/**
 * F: the largest rotation (radians) of any lazy joint from source frame a to a + 1, cached
 * per EditBase — built on the first full edit only (F × lazy joints angles, ≈ 50 ms for a
 * 100k-frame clip), never for a drag preview.
 */
function lazyStep(base: EditBase, lazy: Int32Array): Float64Array {
  const cached = stepCache.get(base);
  if (cached) return cached;
  const F = base.frames;
  const J = base.joints;
  const srcRot = base.analysis.pose.lrot;
  const step = new Float64Array(F);
  for (let a = 0; a + 1 < F; a++) {
    let m = 0;
    for (const j of lazy) {
      const d = angleBetween(srcRot, (a * J + j) * 4, srcRot, ((a + 1) * J + j) * 4);
      if (!(d <= m)) m = d; // NaN propagates: no bound
    }
    step[a] = m;
  }
  stepCache.set(base, step);
  return step;
}

/**
 * lrot[ro..] = the time warp's blend at w of srcRot[ra..] and srcRot[rb..] (xyzw): the
 * normalised lerp in the first's hemisphere, slerp where they differ by more than ≈ 4.6°.
 */
function blendRotation(
  lrot: Float64Array,
  ro: number,
  srcRot: Float64Array,
  ra: number,
  rb: number,
  w: number,
): void {
  const ax = srcRot[ra],
    ay = srcRot[ra + 1],
    az = srcRot[ra + 2],
    aw = srcRot[ra + 3];
  let bx = srcRot[rb],
    by = srcRot[rb + 1],
    bz = srcRot[rb + 2],
    bw = srcRot[rb + 3];
  let d = ax * bx + ay * by + az * bz + aw * bw;
  if (d < 0) {
    d = -d;
    bx = -bx;
    by = -by;
    bz = -bz;
    bw = -bw;
  }
  if (d < NLERP_DOT) {
    slerp(lrot, ro, srcRot, ra, srcRot, rb, w);
    return;
  }
  const x = ax + w * (bx - ax),
    y = ay + w * (by - ay),
    z = az + w * (bz - az),
    v = aw + w * (bw - aw);
  const inv = 1 / Math.sqrt(x * x + y * y + z * z + v * v);
  lrot[ro] = x * inv;
  lrot[ro + 1] = y * inv;
  lrot[ro + 2] = z * inv;
  lrot[ro + 3] = v * inv;
}

// F': 1 where the output pose holds every joint (assemblePose; grow-only scratch).
let _full = new Uint8Array(0);

let _lazyAssembly = true;
/**
 * Test hook: false assembles every joint at every frame and measures the pose continuity over
 * all of them — the reference the lazy assembly must reproduce bit for bit.
 */
export function setLazyAssembly(on: boolean): void {
  _lazyAssembly = on;
}

/** lazyRotations, or undefined where the test hook assembles every joint. */
export function lazyRotationsIfLazy(
  base: EditBase,
  lazy: LazyPose,
  tl: Timeline,
  blended: Uint8Array,
): LazyRotations | undefined {
  return _lazyAssembly ? lazyRotations(base, lazy, tl, blended) : undefined;
}

/** What assemblePose left out, and how to fill it in (valid until the next assemblePose). */
export interface LazyPose {
  readonly slots: LazySlots;
  /** F': 1 where every joint is assembled. */
  readonly full: Uint8Array;
  /** Assembles the lazy joints of output frame o (if not yet). */
  ensure(o: number): void;
}

/** Output pose buffers with every frame copied (w = 0) or slerped from its source frames. */
export function assemblePose(
  base: EditBase,
  tl: Timeline,
): { pose: Pose; raw: Uint8Array; lazy: LazyPose } {
  const J = base.joints;
  const Fo = tl.count;
  const srcRot = base.analysis.pose.lrot;
  const srcPos = base.analysis.pose.lpos;
  // The output pose is scratch reused across edits: it never leaves applyEdit (the result
  // holds only the Motion), and allocating 6 MB per drag update costs more than the edit.
  if (_poseRot.length < Fo * J * 4) {
    _poseRot = new Float64Array(Fo * J * 4 + ((Fo * J * 4) >> 2));
    _posePos = new Float64Array(Fo * J * 3 + ((Fo * J * 3) >> 2));
    _fixedOwner = -1;
  }
  const lrot = _poseRot.subarray(0, Fo * J * 4); // F'×J×4, i = (o*J + j)*4, xyzw
  const lpos = _posePos.subarray(0, Fo * J * 3); // F'×J×3, i = (o*J + j)*3
  const raw = new Uint8Array(Fo);
  const { id, moving, perFrame, fixedSlots } = translationSlots(base);
  const { fa, fb, w: weights } = tl;
  const J4 = J * 4,
    J3 = J * 3;
  // The fixed joints' translations: the same values in every edit of this clip.
  if (_fixedOwner !== id) _fixedFrames = 0;
  for (let o = _fixedFrames; o < Fo; o++) {
    for (let k = 0; k < fixedSlots.length; k++)
      lpos[o * J3 + fixedSlots[k]] = srcPos[fixedSlots[k]];
  }
  if (Fo > _fixedFrames) _fixedFrames = Fo;
  _fixedOwner = id;
  // Frames that need every joint: seam windows (blended; the rate limit also reads the frame
  // before) and warped frames between non-adjacent source frames (converted whole).
  const slots = lazySlots(base);
  const { eager, lazy: lazyJoints, isLazy } = slots;
  const far = farSteps(base.analysis.motion, base.layout);
  if (_full.length < Fo) _full = new Uint8Array(Fo + (Fo >> 2));
  const full = _full.subarray(0, Fo);
  full.fill(_lazyAssembly ? 0 : 1);
  const half = base.blendHalf;
  for (const seam of tl.seams) {
    full.fill(1, Math.max(0, seam.output - half - 1), Math.min(Fo, seam.output + half + 1));
  }
  for (let o = 0; o < Fo; o++) if (weights[o] !== 0 && fb[o] !== fa[o] + 1) full[o] = 1;
  for (let o = 0; o < Fo; o++) {
    const a = fa[o];
    const w = weights[o];
    const ro = o * J4,
      po = o * J3;
    if (w === 0) {
      // Copy the whole run of consecutive source frames at once.
      let e = o + 1;
      while (e < Fo && weights[e] === 0 && fa[e] === a + (e - o)) e++;
      lrot.set(srcRot.subarray(a * J4, (a + e - o) * J4), ro);
      lpos.set(srcPos.subarray(a * J3, (a + e - o) * J3), po);
      raw.fill(1, o, e);
      full.fill(1, o, e);
      o = e - 1;
      continue;
    }
    const ra = a * J4,
      rb = fb[o] * J4;
    if (full[o] === 1) {
      for (let q = 0; q < J4; q += 4) blendRotation(lrot, ro + q, srcRot, ra + q, rb + q, w);
    } else {
      for (let k = 0; k < eager.length; k++) {
        const q = eager[k] * 4;
        blendRotation(lrot, ro + q, srcRot, ra + q, rb + q, w);
      }
      // Lazy joints the output converts here (the far-stepping ones).
      for (let k = far.start[a], e = far.start[a + 1]; k < e; k++) {
        const q = far.joints[k] * 4;
        if (isLazy[far.joints[k]] === 1) blendRotation(lrot, ro + q, srcRot, ra + q, rb + q, w);
      }
    }
    const pa = a * J3,
      pb = fb[o] * J3;
    // Translations constant over the clip are copied (the fixed joints' are already there),
    // the rest lerped (loops, not set(subarray): no view allocated per frame).
    for (let k = 0; k < perFrame.length; k++) lpos[po + perFrame[k]] = srcPos[pa + perFrame[k]];
    for (let k = 0; k < moving.length; k++) {
      const i = moving[k];
      lpos[po + i] = srcPos[pa + i] + w * (srcPos[pb + i] - srcPos[pa + i]);
    }
  }
  const ensure = (o: number): void => {
    if (full[o] === 1) return;
    const ro = o * J4,
      ra = fa[o] * J4,
      rb = fb[o] * J4;
    for (let k = 0; k < lazyJoints.length; k++) {
      const q = lazyJoints[k] * 4;
      blendRotation(lrot, ro + q, srcRot, ra + q, rb + q, weights[o]);
    }
    full[o] = 1;
  };
  return {
    pose: { frameCount: Fo, jointCount: J, lrot, lpos },
    raw,
    lazy: { slots, full, ensure },
  };
}

/**
 * LazyRotations for the metrics: per output frame f ≥ 1, a bound on any lazy joint's
 * rotation change from f − 1 to f. Both frames on the source timeline, forward, not blended
 * and no jump: each lazy joint moves along the arcs between the source frames they span (an
 * nlerp or slerp stays on its arc), so by at most the sum of those frames' `lazyStep`s;
 * elsewhere Infinity.
 */
export function lazyRotations(
  base: EditBase,
  lazy: LazyPose,
  tl: Timeline,
  blended: Uint8Array,
): LazyRotations {
  const Fo = tl.count;
  if (_bound.length < Fo) _bound = new Float64Array(Fo + (Fo >> 2));
  const bound = _bound.subarray(0, Fo);
  const { fa, fb, w, jump } = tl;
  const step = lazyStep(base, lazy.slots.lazy);
  if (Fo > 0) bound[0] = Infinity;
  // Source position of frame f − 1 (NaN: between non-adjacent source frames).
  let p0 = Fo > 0 ? (w[0] === 0 ? fa[0] : fb[0] === fa[0] + 1 ? fa[0] + w[0] : NaN) : 0;
  for (let f = 1; f < Fo; f++) {
    const p1 = w[f] === 0 ? fa[f] : fb[f] === fa[f] + 1 ? fa[f] + w[f] : NaN;
    const prev = p0;
    p0 = p1;
    if (
      blended[f] === 1 ||
      blended[f - 1] === 1 ||
      jump[f] === 1 ||
      !(p1 >= prev && p1 - prev <= 4)
    ) {
      bound[f] = Infinity;
      continue;
    }
    let b = 0;
    for (let a = Math.floor(prev), e = Math.ceil(p1); a < e; a++) b += step[a];
    bound[f] = b;
  }
  return { eager: lazy.slots.eager, lazy: lazy.slots.lazy, bound, ensure: lazy.ensure };
}

let _bound = new Float64Array(0);
