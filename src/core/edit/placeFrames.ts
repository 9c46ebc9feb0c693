/**
 * Each output frame's root on the edited path (design §2.1–2.2, 2.5): footpath and naive
 * placement (path-relative, with the edit's turn, the turn limit, the landing's shift, seam
 * blends, pop smoothing and a turn on the spot's chord), and the paper's §3.3 placement.
 */

import type { Pose } from '../motion/types';
import { len2 } from '../math/vec';
import { smoothstep } from '../math/smoothstep';
import { angleBetween, fromYaw, multiply, conjugate, rotateVec3, slerp } from '../math/quat';
import { holdOverStands, type EditBase } from './base';
import { pointAtFraction, type EditCurve } from './curve';
import type { OutputFlags } from './output';
import { paperFrames, paperParameter, paperStep, type PaperDeletion } from './paper';
import { angleDiff, placeDelta, referenceTransform } from './placement';
import { blendSeamJoints, seamWeight, smoothVelocitySteps } from './seams';
import { identityTimeline, type Timeline } from './timeline';
import { assemblePose, type LazyPose } from './assemble';
import { TANGENT_SNAP, lastEditTurns, turnedHeading } from './carried';

const _p2 = new Float64Array(2);
const _q = new Float64Array(4);
const _ref = new Float64Array(3);
const _v = new Float64Array(3);

export interface Placed {
  readonly tl: Timeline;
  readonly pose: Pose;
  /** The lazy joints assemblePose left out. */
  readonly lazy: LazyPose;
  readonly xf: Float64Array;
  readonly rootWorld: Float64Array; // F'×3
  readonly flags: OutputFlags;
}

/** Joints blended at seams: every joint except the motion root and its ancestors. */
export function seamJoints(base: EditBase): Int32Array {
  const skip = new Uint8Array(base.joints);
  for (let j = base.motionRoot; j >= 0; j = base.skeleton.joints[j].parent) skip[j] = 1;
  const list: number[] = [];
  for (let j = 0; j < base.joints; j++) if (!skip[j]) list.push(j);
  return Int32Array.from(list);
}

/** Writes the motion root's local transform at output frame o from its world transform. */
function setRootLocal(
  base: EditBase,
  pose: Pose,
  o: number,
  src: number,
  wp: Float64Array,
  wpo: number,
  wq: Float64Array,
  wqo: number,
): void {
  const J = base.joints;
  const m = base.motionRoot;
  const r = (o * J + m) * 4;
  const p = (o * J + m) * 3;
  if (base.rootParent < 0) {
    pose.lpos[p] = wp[wpo];
    pose.lpos[p + 1] = wp[wpo + 1];
    pose.lpos[p + 2] = wp[wpo + 2];
    pose.lrot[r] = wq[wqo];
    pose.lrot[r + 1] = wq[wqo + 1];
    pose.lrot[r + 2] = wq[wqo + 2];
    pose.lrot[r + 3] = wq[wqo + 3];
    return;
  }
  conjugate(_q, 0, base.parentRot, src * 4);
  multiply(pose.lrot, r, _q, 0, wq, wqo);
  _v[0] = wp[wpo] - base.parentPos[src * 3];
  _v[1] = wp[wpo + 1] - base.parentPos[src * 3 + 1];
  _v[2] = wp[wpo + 2] - base.parentPos[src * 3 + 2];
  rotateVec3(pose.lpos, p, _q, 0, _v, 0);
}

interface PlaceScratch {
  readonly xf: Float64Array;
  readonly refNew: Float64Array;
  readonly rootWorld: Float64Array;
  readonly rootRotW: Float64Array;
  readonly rel: Float64Array;
  readonly relRot: Float64Array;
  /** F'×2: cos, sin of the edited-curve heading refNew[o*3 + 2] (set with the slow shift). */
  readonly headCS: Float64Array;
  readonly composite: Uint8Array;
  readonly blended: Uint8Array;
  readonly rootChanged: Uint8Array;
  readonly legChanged: Uint8Array;
}

// Grow-only buffers of placeFootpath (capacity in output frames).
let _placeCap = 0;
let _place: PlaceScratch | null = null;

/** placeFootpath's per-frame buffers for Fo frames: views of module scratch, flags zeroed. */
function placeScratch(Fo: number): PlaceScratch {
  if (_place === null || _placeCap < Fo) {
    const n = Math.max(Fo, 1) + (Fo >> 2);
    _placeCap = n;
    _place = {
      xf: new Float64Array(n * 3),
      refNew: new Float64Array(n * 3),
      rootWorld: new Float64Array(n * 3),
      rootRotW: new Float64Array(n * 4),
      rel: new Float64Array(n * 3),
      relRot: new Float64Array(n * 4),
      headCS: new Float64Array(n * 2),
      composite: new Uint8Array(n),
      blended: new Uint8Array(n),
      rootChanged: new Uint8Array(n),
      legChanged: new Uint8Array(n * 2),
    };
  }
  const p = _place;
  const view = {
    xf: p.xf.subarray(0, Fo * 3),
    refNew: p.refNew.subarray(0, Fo * 3),
    rootWorld: p.rootWorld.subarray(0, Fo * 3),
    rootRotW: p.rootRotW.subarray(0, Fo * 4),
    rel: p.rel.subarray(0, Fo * 3),
    relRot: p.relRot.subarray(0, Fo * 4),
    headCS: p.headCS.subarray(0, Fo * 2),
    composite: p.composite.subarray(0, Fo),
    blended: p.blended.subarray(0, Fo),
    rootChanged: p.rootChanged.subarray(0, Fo),
    legChanged: p.legChanged.subarray(0, Fo * 2),
  };
  view.composite.fill(0);
  view.blended.fill(0);
  view.rootChanged.fill(0);
  view.legChanged.fill(0);
  return view;
}

const NO_STANDS = new Int32Array(0);

/**
 * `kept` (stands, [start, end) pairs, ascending) with the stands of `all` that start or end
 * the clip added: there the turn the walk brings in (or out) is held to the clip's end.
 */
function withEndStands(kept: Int32Array, all: Int32Array, F: number): Int32Array {
  const out: number[] = [];
  for (let r = 0; r < all.length; r += 2) {
    let isKept = false;
    for (let k = 0; k < kept.length; k += 2) if (kept[k] === all[r]) isKept = true;
    if (isKept || all[r] === 0 || all[r + 1] >= F) out.push(all[r], all[r + 1]);
  }
  return out.length === kept.length ? kept : Int32Array.from(out);
}

/**
 * Which standing bodies face as their own stand frames say (headingLanding): none (0), those
 * of the stands the edit leaves standing (1), or those and the stands that start or end the
 * clip, stretched or not (2: withEndStands).
 */
export type StandBodies = 0 | 1 | 2;

let _bodyTurn = new Float64Array(0);

/** F' zeroed scratch: the yaw each frame's body turns by about its root (turnBodies). */
function bodyTurnScratch(Fo: number): Float64Array {
  if (_bodyTurn.length < Fo) _bodyTurn = new Float64Array(Fo + (Fo >> 2));
  const v = _bodyTurn.subarray(0, Fo);
  v.fill(0);
  return v;
}

/** Seam half-widths over which a stand's body turn eases in before it and out after it. */
const BODY_TURN_EASE = 2;

/**
 * Eases each run of body turns in over the `width` frames before it and out over those
 * after it (smoothstep; not across a seam nor into another run), so the walk turns into the
 * stand's heading instead of the body snapping round at its first frame.
 */
function easeBodyTurns(turn: Float64Array, Fo: number, jump: Uint8Array, width: number): void {
  let o = 0;
  while (o < Fo) {
    if (turn[o] === 0) {
      o++;
      continue;
    }
    const start = o;
    while (o + 1 < Fo && turn[o + 1] !== 0) o++;
    const end = o;
    for (let k = 1; k <= width; k++) {
      const p = start - k;
      if (p < 0 || turn[p] !== 0 || jump[p + 1] === 1) break;
      turn[p] = turn[start] * smoothstep(1 - k / (width + 1));
    }
    let k = 1;
    for (; k <= width; k++) {
      const p = end + k;
      if (p >= Fo || turn[p] !== 0 || jump[p] === 1) break;
      turn[p] = turn[end] * smoothstep(1 - k / (width + 1));
    }
    o = end + k;
  }
}

/**
 * Turns each output frame's body by `turn[o]` (yaw) about its placed root: the root rotation
 * turns, and the placement transform becomes that turn about the root after it, so the
 * plants move the feet with the body.
 */
function turnBodies(
  turn: Float64Array,
  Fo: number,
  xf: Float64Array,
  rootWorld: Float64Array,
  rootRotW: Float64Array,
  rootChanged: Uint8Array,
): void {
  for (let o = 0; o < Fo; o++) {
    const d = turn[o];
    if (d === 0) continue;
    const c = Math.cos(d),
      s = Math.sin(d);
    const px = rootWorld[o * 3],
      pz = rootWorld[o * 3 + 2];
    // x ↦ R(d)·(xf(x) − P) + P, with R(θ)·(x, z) = (c·x + s·z, −s·x + c·z) as in placement.
    const tx = xf[o * 3 + 1] - px,
      tz = xf[o * 3 + 2] - pz;
    xf[o * 3] += d;
    xf[o * 3 + 1] = c * tx + s * tz + px;
    xf[o * 3 + 2] = -s * tx + c * tz + pz;
    fromYaw(_q, 0, d);
    multiply(rootRotW, o * 4, _q, 0, rootRotW, o * 4);
    rootChanged[o] = 1;
  }
}

/**
 * Where a frame's body takes its heading from (a fractional source frame): its landing
 * `land`, except at one of the stands `kept` ([start, end) pairs: those the edit leaves
 * standing, and with StandBodies 2 the clip's end stands; see placeFootpath). A frame
 * of the stand keeps its own frame's, as if it stood where it lands: the body turns there by
 * its own yaw, and the slide heading, held linearly over the stand (180° across a turn on
 * the spot), says nothing of where a standing body faces. In cmu_131_01's turn on the spot
 * frames landing 30 source frames off turned the standing body 58° early. A frame from
 * outside whose landing falls in the stand takes the stand's edge on its own side.
 */
function headingLanding(kept: Int32Array, own: number, land: number): number {
  for (let r = 0; r < kept.length; r += 2) {
    if (own >= kept[r] && own <= kept[r + 1] - 1) return own;
  }
  for (let r = 0; r < kept.length; r += 2) {
    const s0 = kept[r],
      s1 = kept[r + 1] - 1;
    if (land >= s0 && land <= s1) return own < s0 ? s0 : s1;
  }
  return land;
}

/**
 * Footpath / naive placement (design §2.1–2.2, 2.5): each output frame's root from its source
 * frame's path-relative coordinates on the edited spline (delta form when the output frame is
 * exactly a source frame), then slerp blending across every seam (footpath only).
 * `landingCS` is the carried path's heading (cos, sin per source frame, carriedFinePath),
 * which a frame sliding across a bridge faces where it lands.
 */
export function placeFootpath(
  base: EditBase,
  edited: EditCurve,
  tl: Timeline,
  moved: Float64Array,
  blend: boolean,
  shift: Float64Array | null = null,
  smoothPops = false,
  turn: Float64Array | null = null,
  land: Float64Array | null = null,
  turnRoom: Float64Array | null = null,
  standBodies: StandBodies = 0,
  landingCS: Float64Array | null = null,
): Placed {
  const Fo = tl.count;
  const J = base.joints;
  const { pose, raw, lazy } = assemblePose(base, tl);
  // Module scratch: none of these leaves applyEdit (rootPath is copied out of rootWorld).
  const sc = placeScratch(Fo);
  const xf = sc.xf; // F'×3: angle, tx, tz
  const refNew = sc.refNew; // F'×3: x, z, heading on the edited curve
  const rootWorld = sc.rootWorld; // F'×3
  const rootRotW = sc.rootRotW; // F'×4, xyzw
  const composite = sc.composite; // F'
  const rel = sc.rel; // F'×3
  const relRot = sc.relRot; // F'×4
  const headCS = sc.headCS; // F'×2: cos, sin of refNew's heading
  const flags: OutputFlags = {
    raw,
    blended: sc.blended,
    rootChanged: sc.rootChanged,
    legChanged: sc.legChanged,
  };
  const S = base.segStart.length;
  const { ref } = base;
  // The edit's turns, and the slide heading held over the stands it leaves standing (editTurns).
  const turns = turn !== null ? lastEditTurns() : null;
  const slide = turns !== null ? turns.slide : base.slideHeading;
  const slideBridged = turns !== null ? turns.slideBridged : base.slideBridged;
  const kept = turns !== null ? turns.standsKept : NO_STANDS;
  // The stands whose bodies face as their own frames say: those kept (1), or those and the
  // stands that start or end the clip (2), a stretched one holding the turn the walk brings
  // into it (or out of it) as a kept one does. A stretched stand between two walks joins
  // two turns that can differ by half a turn, so it turns with the path.
  const bodyStands = standBodies === 2 ? withEndStands(kept, base.stands, base.frames) : kept;
  const bodyTurn =
    standBodies > 0 && bodyStands.length > 0 && land !== null ? bodyTurnScratch(Fo) : null;
  let bodyTurnOf = turn;
  if (bodyTurn !== null && turn !== null && bodyStands.length !== kept.length) {
    bodyTurnOf = turn.slice(0, base.frames);
    holdOverStands(bodyTurnOf, bodyStands, new Uint8Array(base.frames));
  }
  // Single-frame clips or no segments: the path is one point; handle 0 translates everything.
  const shiftX = S === 0 && moved.length >= 2 ? moved[0] - base.curve.points[0] : 0;
  const shiftZ = S === 0 && moved.length >= 2 ? moved[1] - base.curve.points[1] : 0;
  const limitTurn = blend && S > 0;
  const maxTurn = base.maxTurnStep;
  // Seam windows share the turn room with the root's seam blend: half each.
  const { share: seamShare, rootHalf } = seamWindows(base, tl, turnRoom);
  let prevTurn = 0;
  let lag = 0; // how far the limited heading trails the tangent's
  for (let o = 0; o < Fo; o++) {
    const a = tl.fa[o],
      b = tl.fb[o],
      w = tl.w[o];
    let cx: number, cz: number, h: number;
    let bodyHeading = NaN; // where the body faces instead of the placed heading (bodyTurn)
    if (w === 0) {
      cx = ref[a * 3];
      cz = ref[a * 3 + 1];
      h = ref[a * 3 + 2];
    } else if (b === a + 1) {
      cx = ref[a * 3] + w * (ref[b * 3] - ref[a * 3]);
      cz = ref[a * 3 + 1] + w * (ref[b * 3 + 1] - ref[a * 3 + 1]);
      h = ref[a * 3 + 2] + w * angleDiff(ref[b * 3 + 2], ref[a * 3 + 2]);
    } else {
      const n = tl.nearest[o];
      cx = ref[n * 3];
      cz = ref[n * 3 + 1];
      h = ref[n * 3 + 2];
    }
    if (S > 0) {
      pointAtFraction(refNew, o * 3, edited, tl.seg[o], tl.phi[o], headCS, o * 2);
      if (turn !== null && base.frames > 1) {
        // The frame's own reference heading h turned by the edit where it lands (editTurns,
        // cusps bridged) and, landing away from its own place, by the original path's turn
        // between the two (base.slideHeading); the edited tangent's exact value where that
        // lies on the tangent's line.
        const own = w === 0 ? a : b === a + 1 ? a + w : tl.nearest[o];
        const L = land !== null ? land[o] : own;
        const F = base.frames;
        const sliding = L !== own;
        const e =
          lerpAngle(turn, F, L) + (sliding ? lerpAngle(slide, F, L) - lerpAngle(slide, F, own) : 0);
        if (bodyTurn !== null) {
          // Across a stand the body faces by the heading its stand frames give (headingLanding);
          // the root stays where the landing puts it.
          const Lb = headingLanding(bodyStands, own, L);
          bodyHeading =
            Lb === L && bodyTurnOf === turn
              ? NaN
              : h +
                lerpAngle(bodyTurnOf!, F, Lb) +
                (Lb !== own ? lerpAngle(slide, F, Lb) - lerpAngle(slide, F, own) : 0);
        }
        // Off any bridge the turned heading is the edited tangent's line to the error of the
        // interpolation (large where the spline turns fast between frames): take the tangent's
        // exact value on the side of it the interpolation gives.
        const bridged =
          (turns !== null && near(turns.bridged, F, L)) ||
          (sliding && (near(slideBridged, F, L) || near(slideBridged, F, own)));
        const c = headCS[o * 2],
          sn = headCS[o * 2 + 1];
        if (bridged && sliding && landingCS !== null && _landingHeading) {
          // Sliding across a bridge the frame faces as the carried path does where it lands:
          // the heading equaliseStrides lays each cycle's chord by. Its own heading turned by
          // the slide heading's change drifts off that by what the two bridges disagree, and
          // the root's offset swings round with it (cmu_131_01, 4 handles, handle 1 moved
          // 12 cm: 4° at 38 cm off the spline strode a shuffle at 0.79 of its λ, laid at 0.98).
          const hl = lerpHeading(landingCS, F, L);
          refNew[o * 3 + 2] = hl;
          headCS[o * 2] = Math.cos(hl);
          headCS[o * 2 + 1] = Math.sin(hl);
        } else {
          refNew[o * 3 + 2] = turnedHeading(
            h,
            e,
            refNew[o * 3 + 2],
            c,
            sn,
            headCS,
            o * 2,
            bridged ? TANGENT_SNAP : Math.PI / 2,
          );
        }
      }
      let turned = false; // the heading is no longer the tangent's: headCS is stale
      if (limitTurn) {
        // Where the edited curve turns faster than the clip ever did (a cusp where a handle
        // was pulled back past its neighbour) the heading lags the tangent instead of
        // snapping the whole body round in one frame. At a seam the pose's own reference
        // jumps, so the step is not measured there: the lag behind the tangent carries over.
        const wanted = refNew[o * 3 + 2];
        const d = angleDiff(wanted, h);
        // Within what the root's own turning leaves of the input's largest joint step (half
        // of it in a seam window, where the root's seam blend takes the other half).
        const limit =
          turnRoom === null
            ? maxTurn
            : Math.min(maxTurn, seamShare[o] * Math.min(turnRoom[a], turnRoom[b]));
        if (o > 0 && tl.jump[o] === 0) {
          const step = angleDiff(d, prevTurn);
          if (step > limit || step < -limit) {
            refNew[o * 3 + 2] = h + prevTurn + (step > 0 ? limit : -limit);
            turned = true;
          }
        } else if (o > 0) {
          // Across a seam the heading itself turns at most as far as a step may, from the
          // frame before: the edited tangent can turn sharply there (16 handles on bandai2's
          // turn: 34° from one frame to the next at an inserted cycle's seam).
          const target = wanted - lag;
          const prev = refNew[(o - 1) * 3 + 2];
          const jump = angleDiff(target, prev);
          const heading = jump > limit ? prev + limit : jump < -limit ? prev - limit : target;
          if (heading !== wanted) {
            refNew[o * 3 + 2] = heading;
            turned = true;
          }
        }
        prevTurn = angleDiff(refNew[o * 3 + 2], h);
        lag = angleDiff(wanted, refNew[o * 3 + 2]);
      }
      // Measured from the heading as placed (turn limit included): the body faces exactly
      // there, whatever the limit made of the landing's heading.
      if (bodyTurn !== null && !Number.isNaN(bodyHeading))
        bodyTurn[o] = angleDiff(bodyHeading, refNew[o * 3 + 2]);
      if (shift !== null) {
        // The slow part of the root's offset from the carried path's frame (see mapGlobally).
        if (turned) {
          headCS[o * 2] = Math.cos(refNew[o * 3 + 2]);
          headCS[o * 2 + 1] = Math.sin(refNew[o * 3 + 2]);
        }
        const c = headCS[o * 2],
          sn = headCS[o * 2 + 1];
        const lat = shift[o * 2],
          along = shift[o * 2 + 1];
        refNew[o * 3] += lat * c + along * sn;
        refNew[o * 3 + 1] += -lat * sn + along * c;
      }
    } else {
      refNew[o * 3] = ref[a * 3] + shiftX;
      refNew[o * 3 + 1] = ref[a * 3 + 1] + shiftZ;
      refNew[o * 3 + 2] = ref[a * 3 + 2];
    }
    const nx = refNew[o * 3],
      nz = refNew[o * 3 + 1],
      nh = refNew[o * 3 + 2];
    referenceTransform(xf, o * 3, cx, cz, h, nx, nz, nh);
    if (w === 0) {
      if (xf[o * 3] === 0 && nx === cx && nz === cz) {
        rootWorld[o * 3] = base.rootPos[a * 3];
        rootWorld[o * 3 + 1] = base.rootPos[a * 3 + 1];
        rootWorld[o * 3 + 2] = base.rootPos[a * 3 + 2];
        rootRotW[o * 4] = base.rootRot[a * 4];
        rootRotW[o * 4 + 1] = base.rootRot[a * 4 + 1];
        rootRotW[o * 4 + 2] = base.rootRot[a * 4 + 2];
        rootRotW[o * 4 + 3] = base.rootRot[a * 4 + 3];
        continue;
      }
      placeDelta(
        _p2,
        0,
        base.rootPos[a * 3],
        base.rootPos[a * 3 + 2],
        cx,
        cz,
        h,
        nx,
        nz,
        h + xf[o * 3],
      );
      rootWorld[o * 3] = _p2[0];
      rootWorld[o * 3 + 1] = base.rootPos[a * 3 + 1];
      rootWorld[o * 3 + 2] = _p2[1];
      fromYaw(_q, 0, xf[o * 3]);
      multiply(rootRotW, o * 4, _q, 0, base.rootRot, a * 4);
      flags.rootChanged[o] = 1;
      continue;
    }
    composite[o] = 1;
    interpolateRel(base, rel, relRot, o, a, b, w);
  }
  if (blend) {
    const joints = seamJoints(base);
    const half = base.blendHalf;
    const srcRot = base.analysis.pose.lrot;
    const F = base.frames;
    for (let k = 0; k < tl.seams.length; k++) {
      const seam = tl.seams[k];
      blendSeamJoints(pose.lrot, Fo, srcRot, F, J, joints, seam.output, seam.x, seam.y, half);
      const x1 = Math.min(F - 1, seam.x + 1),
        y0 = Math.max(0, seam.y - 1);
      const halfRoot = rootHalf[k];
      for (let d = 0; d < halfRoot; d++) {
        const wgt = seamWeight(d, half);
        const wgtRoot = seamWeight(d, halfRoot);
        for (const [o, ao, bo] of [
          [seam.output + d, x1, seam.y],
          [seam.output - 1 - d, y0, seam.x],
        ]) {
          if (o < 0 || o >= Fo) continue;
          if (!composite[o]) {
            composite[o] = 1;
            interpolateRel(base, rel, relRot, o, tl.fa[o], tl.fb[o], tl.w[o]);
          }
          if (d < half) {
            // Beyond the seam half-width only the root's rotation is blended (rootSeamHalf).
            raw[o] = 0;
            flags.blended[o] = 1;
            for (let c = 0; c < 3; c++)
              rel[o * 3 + c] += wgt * (base.rel[ao * 3 + c] - base.rel[bo * 3 + c]);
          }
          if (shift !== null && d < half) {
            // The slow part of the offset is continuous across the seam already (mapGlobally
            // swaps it for the landing point's): blend only the sway.
            const sl = base.relSlow;
            rel[o * 3] -= wgt * (sl[ao * 2] - sl[bo * 2]);
            rel[o * 3 + 2] -= wgt * (sl[ao * 2 + 1] - sl[bo * 2 + 1]);
          }
          conjugate(_q, 0, base.relRot, bo * 4);
          multiply(_q, 0, base.relRot, ao * 4, _q, 0);
          slerp(_q, 0, IDENTITY, 0, _q, 0, wgtRoot);
          multiply(relRot, o * 4, _q, 0, relRot, o * 4);
        }
      }
    }
  }
  for (let o = 0; o < Fo; o++) {
    if (composite[o]) {
      const nh = refNew[o * 3 + 2];
      // The heading is unchanged since the shift was applied: reuse its cos / sin.
      const known = S > 0 && shift !== null;
      const c = known ? headCS[o * 2] : Math.cos(nh),
        s = known ? headCS[o * 2 + 1] : Math.sin(nh);
      const lat = rel[o * 3],
        along = rel[o * 3 + 2];
      rootWorld[o * 3] = refNew[o * 3] + lat * c + along * s;
      rootWorld[o * 3 + 1] = rel[o * 3 + 1];
      rootWorld[o * 3 + 2] = refNew[o * 3 + 1] - lat * s + along * c;
      fromYaw(_q, 0, nh);
      multiply(rootRotW, o * 4, _q, 0, relRot, o * 4);
      flags.rootChanged[o] = 1;
    }
  }
  if (bodyTurn !== null) {
    easeBodyTurns(bodyTurn, Fo, tl.jump, BODY_TURN_EASE * base.blendHalf);
    turnBodies(bodyTurn, Fo, xf, rootWorld, rootRotW, flags.rootChanged);
  }
  if (smoothPops) {
    const limit = ROOT_POP_LIMIT * sourceRootStep(base);
    const half = Math.max(2, Math.round(ROOT_POP_HALF_WIDTH * base.blendHalf));
    smoothVelocitySteps(rootWorld, Fo, limit, half, ROOT_POP_SWEEPS, flags.rootChanged);
  }
  if (smoothPops && _turnChords) keepTurnChords(base, tl, xf, rootWorld, flags);
  for (let o = 0; o < Fo; o++) {
    if (flags.rootChanged[o])
      setRootLocal(base, pose, o, tl.nearest[o], rootWorld, o * 3, rootRotW, o * 4);
  }
  return { tl, pose, lazy, xf, rootWorld, flags };
}

let _turnChords = true;
let _landingHeading = true;
/** Test hook: off turns a frame sliding across a bridge by the slide heading's change, as before. */
export function setLandingHeading(on: boolean): void {
  _landingHeading = on;
}
/** Test hook: off leaves a turn on the spot path-relative (keepTurnChords), as before. */
export function setTurnChords(on: boolean): void {
  _turnChords = on;
}

/** A special cycle whose chord is under this many leg lengths turns on the spot. */
export const ON_THE_SPOT_LEGS = 0.5;

const _srcRoot = new Float64Array(3);
const _srcRoot0 = new Float64Array(3);

/** The ground distance the root covers from frame o0 to o1. */
function travelled(rootWorld: Float64Array, o0: number, o1: number): number {
  let d = 0;
  for (let o = o0 + 1; o <= o1; o++)
    d += len2(rootWorld[o * 3] - rootWorld[o * 3 - 3], rootWorld[o * 3 + 2] - rootWorld[o * 3 - 1]);
  return d;
}

/** The source root position output frame o shows (between its two source frames). */
function sourceRootAt(base: EditBase, tl: Timeline, o: number, out: Float64Array): void {
  const a = tl.fa[o];
  const b = tl.fb[o] === a + 1 ? a + 1 : a;
  const w = b === a ? 0 : tl.w[o];
  const p = base.rootPos;
  for (let c = 0; c < 3; c++) out[c] = p[a * 3 + c] + w * (p[b * 3 + c] - p[a * 3 + c]);
}

/**
 * A special cycle that turns on the spot (its chord under ON_THE_SPOT_LEGS leg lengths),
 * shown whole, keeps its source chord: the least root translation that restores the chord's
 * length, taken before and after the cycle as the root travels there, eased across it and
 * ramped out over half a cycle either side; after the pop smoothing, which would undo part
 * of it. Path-relative placement turns the root's offset from the spline with the edit's turn
 * across the cycle, and a chord of a few centimetres cannot absorb that: cmu_01_01's 163°
 * turn (24 cm, its root up to 1 m off a 4-handle spline) strode ×0.67–0.83 in 8 of its 50
 * random edits. Walking cycles keep their strides by the splices and the landing instead.
 */
function keepTurnChords(
  base: EditBase,
  tl: Timeline,
  xf: Float64Array,
  rootWorld: Float64Array,
  flags: OutputFlags,
): void {
  const { analysis } = base;
  const Fo = tl.count;
  for (const cycle of analysis.cycles) {
    if (cycle.general || !(cycle.lambda < ON_THE_SPOT_LEGS * analysis.legLength)) continue;
    let o0 = -1,
      o1 = -1;
    for (let o = 0; o < Fo; o++) {
      const at = tl.fb[o] === tl.fa[o] + 1 ? tl.fa[o] + tl.w[o] : tl.nearest[o];
      if (at < cycle.start || at > cycle.end) continue;
      if (o0 < 0) o0 = o;
      else if (tl.jump[o] === 1 || o !== o1 + 1) {
        o0 = -1; // broken by a seam: left path-relative
        break;
      }
      o1 = o;
    }
    if (o0 < 0 || o1 <= o0) continue;
    // δ: what the chord lacks of the source's between the same source instants.
    sourceRootAt(base, tl, o0, _srcRoot0);
    sourceRootAt(base, tl, o1, _srcRoot);
    const want = Math.hypot(_srcRoot[0] - _srcRoot0[0], _srcRoot[2] - _srcRoot0[2]);
    const cx = rootWorld[o1 * 3] - rootWorld[o0 * 3],
      cz = rootWorld[o1 * 3 + 2] - rootWorld[o0 * 3 + 2];
    const have = Math.hypot(cx, cz);
    if (!(have > 1e-9)) continue;
    const dx = (want / have - 1) * cx,
      dz = (want / have - 1) * cz;
    const ramp = Math.max(base.blendHalf, (o1 - o0) >> 1);
    const from = Math.max(0, o0 - ramp),
      to = Math.min(Fo - 1, o1 + ramp);
    let rigid = true; // one transform over the span already (an untouched part of the clip)
    for (let o = from; o <= to && rigid; o++)
      for (let c = 0; c < 3; c++) if (xf[o * 3 + c] !== xf[o0 * 3 + c]) rigid = false;
    if (rigid) continue;
    // The ramps share δ by how far the root travels in each, so a stand beside the cycle
    // takes little of it and does not glide.
    const before = travelled(rootWorld, from, o0),
      after = travelled(rootWorld, o1, to);
    const share = before + after > 0 ? before / (before + after) : 0.5;
    for (let o = from; o <= to; o++) {
      // −share·δ before the cycle, (1 − share)·δ after, each ramped in over `ramp` frames,
      // eased between.
      const k =
        o < o0
          ? -share * smoothstep((o - (o0 - ramp)) / ramp)
          : o > o1
            ? (1 - share) * smoothstep((o1 + ramp - o) / ramp)
            : smoothstep((o - o0) / (o1 - o0)) - share;
      if (k === 0) continue;
      rootWorld[o * 3] += k * dx;
      rootWorld[o * 3 + 2] += k * dz;
      xf[o * 3 + 1] += k * dx;
      xf[o * 3 + 2] += k * dz;
      flags.rootChanged[o] = 1;
    }
  }
}

let _seamShare = new Float64Array(0);

/**
 * Per seam, the half-width of the root's rotation blend (rootSeamHalf); per output frame
 * (F'), the share of the turn room the heading may take: ½ in those windows, else 1.
 */
function seamWindows(
  base: EditBase,
  tl: Timeline,
  turnRoom: Float64Array | null,
): { share: Float64Array; rootHalf: Int32Array } {
  const Fo = tl.count;
  if (_seamShare.length < Fo) _seamShare = new Float64Array(Fo + (Fo >> 2));
  const share = _seamShare.subarray(0, Fo);
  share.fill(1);
  const rootHalf = new Int32Array(tl.seams.length);
  for (let k = 0; k < tl.seams.length; k++) {
    const seam = tl.seams[k];
    const h = rootSeamHalf(base, seam.x, seam.y, base.blendHalf, turnRoom);
    rootHalf[k] = h;
    if (turnRoom === null) continue;
    for (let o = Math.max(0, seam.output - h); o < Math.min(Fo, seam.output + h); o++)
      share[o] = 0.5;
  }
  return { share, rootHalf };
}

/** Widest a root's seam blend grows, in seam half-widths (rootSeamHalf). */
const ROOT_SEAM_HALF_MAX = 4;

/**
 * Half-width of the motion root's rotation blend at a seam from source frame x to y: the
 * seam half-width, widened so that spreading the root's mismatch there (its rotation
 * relative to the reference heading) steps by at most half the turn room either side (the
 * blend's steepest step is ¾ of the mismatch over the half-width), up to ROOT_SEAM_HALF_MAX
 * times. With handles every few frames the spline's heading follows the sway and the
 * mismatch grows: 17° over 3 frames turned bandai2's hips 20° a frame against the input's 17.2°.
 */
function rootSeamHalf(
  base: EditBase,
  x: number,
  y: number,
  half: number,
  turnRoom: Float64Array | null,
): number {
  if (turnRoom === null) return half;
  const F = base.frames;
  const x1 = Math.min(F - 1, x + 1),
    y0 = Math.max(0, y - 1);
  const mismatch = Math.max(
    angleBetween(base.relRot, x1 * 4, base.relRot, y * 4),
    angleBetween(base.relRot, y0 * 4, base.relRot, x * 4),
  );
  const room = 0.5 * Math.min(turnRoom[x], turnRoom[y]);
  if (!(room > 0)) return ROOT_SEAM_HALF_MAX * half;
  const wanted = Math.ceil((0.75 * mismatch) / room);
  return Math.min(ROOT_SEAM_HALF_MAX * half, Math.max(half, wanted));
}

const turnRoomCache = new WeakMap<EditBase, { cap: number; room: Float64Array }>();

/**
 * F (radians): how much the edit's turn may change between output frames showing source
 * frame f and its neighbours so that the motion root's local rotation step stays within
 * `cap` (the input's largest per-frame joint change): cap minus the larger of its own source
 * steps either side, at least 0. Its local rotation is P⁻¹·yaw(e)·P·L (parent P, source
 * local L), whose step is at most |Δe| + step(L) + 2·step(P) (rotation distance is
 * invariant under left multiplication). Handles closer than a step let the spline's tangent,
 * and so the edit's turn, swing fast: 16 handles on bandai2's 102-frame turn turned the hips
 * 18.6–32.6° a frame against the input's 17.2°.
 */
export function rootTurnRoom(base: EditBase, cap: number): Float64Array {
  const cached = turnRoomCache.get(base);
  if (cached && cached.cap === cap) return cached.room;
  const F = base.frames;
  const J = base.joints;
  const lrot = base.analysis.pose.lrot;
  const m = base.motionRoot;
  const room = new Float64Array(F);
  let before = 0;
  for (let f = 0; f < F; f++) {
    let after = 0;
    if (f + 1 < F) {
      after = angleBetween(lrot, (f * J + m) * 4, lrot, ((f + 1) * J + m) * 4);
      if (base.rootParent >= 0)
        after += 2 * angleBetween(base.parentRot, f * 4, base.parentRot, (f + 1) * 4);
    }
    room[f] = Math.max(0, cap - Math.max(before, after));
    before = after;
  }
  turnRoomCache.set(base, { cap, room });
  return room;
}

/** True when flags[⌊x⌋] or flags[⌈x⌉] (of n) is set. */
function near(flags: Uint8Array, n: number, x: number): boolean {
  const i = Math.max(0, Math.min(n - 1, Math.floor(x)));
  return flags[i] === 1 || (i + 1 < n && x > i && flags[i + 1] === 1);
}

/** The heading of cos, sin pairs (F×2) at fractional frame x, lerped along the shorter arc. */
function lerpHeading(cs: Float64Array, n: number, x: number): number {
  const i = Math.max(0, Math.min(n - 2, Math.floor(x)));
  const t = x - i;
  const h0 = Math.atan2(cs[i * 2 + 1], cs[i * 2]);
  return t === 0 ? h0 : h0 + t * angleDiff(Math.atan2(cs[i * 2 + 3], cs[i * 2 + 2]), h0);
}

/** values[0..n) (angles, one per source frame) at fractional frame x: linear, the shorter way. */
function lerpAngle(values: Float64Array, n: number, x: number): number {
  const i = Math.max(0, Math.min(n - 2, Math.floor(x)));
  const t = x - i;
  return t === 0 ? values[i] : values[i] + t * angleDiff(values[i + 1], values[i]);
}

/** Root pops: a velocity step above this × the source's largest one is smoothed. */
const ROOT_POP_LIMIT = 1.2;
/** …over ± this × the seam blend's half-width of frames, in up to this many sweeps. */
const ROOT_POP_HALF_WIDTH = 3;
const ROOT_POP_SWEEPS = 3;

const _rootStep = new WeakMap<EditBase, number>();

/** Largest change of the source root's ground velocity between consecutive frames (cached). */
function sourceRootStep(base: EditBase): number {
  let worst = _rootStep.get(base);
  if (worst === undefined) {
    const p = base.rootPos;
    worst = 0;
    for (let f = 1; f + 1 < base.frames; f++) {
      const ax = p[f * 3 + 3] - 2 * p[f * 3] + p[f * 3 - 3],
        az = p[f * 3 + 5] - 2 * p[f * 3 + 2] + p[f * 3 - 1];
      worst = Math.max(worst, Math.sqrt(ax * ax + az * az));
    }
    _rootStep.set(base, worst);
  }
  return worst;
}

const IDENTITY = Float64Array.of(0, 0, 0, 1);

function interpolateRel(
  base: EditBase,
  rel: Float64Array,
  relRot: Float64Array,
  o: number,
  a: number,
  b: number,
  w: number,
): void {
  for (let c = 0; c < 3; c++)
    rel[o * 3 + c] = base.rel[a * 3 + c] + w * (base.rel[b * 3 + c] - base.rel[a * 3 + c]);
  slerp(relRot, o * 4, base.relRot, a * 4, base.relRot, b * 4, w);
}

/**
 * Paper placement (§3.3) with its deletion and retiming (§3.5): output frame o shows source
 * pose[o]; its root goes ON the edited spline at u of new-path frame root[o] (u = frame·step),
 * keeping the source root's height, turned by the change of slope there.
 */
export function placePaper(
  base: EditBase,
  edited: EditCurve,
  deletions: readonly PaperDeletion[],
): Placed {
  const { pose: poseIdx, root: rootIdx } = paperFrames(base, deletions);
  const Fo = poseIdx.length;
  const tl: Timeline = {
    ...identityTimeline(Fo),
    fa: poseIdx,
    fb: poseIdx,
    nearest: poseIdx,
  };
  const jump = tl.jump;
  for (let o = 1; o < Fo; o++) if (poseIdx[o] !== poseIdx[o - 1] + 1) jump[o] = 1;
  const { pose, raw, lazy } = assemblePose(base, tl);
  const xf = new Float64Array(Fo * 3);
  const rootWorld = new Float64Array(Fo * 3);
  const rootRotW = new Float64Array(Fo * 4);
  const flags: OutputFlags = {
    raw,
    blended: new Uint8Array(Fo),
    rootChanged: new Uint8Array(Fo),
    legChanged: new Uint8Array(Fo * 2),
  };
  const N = base.curve.count;
  const step = paperStep(base.frames, N);
  for (let o = 0; o < Fo; o++) {
    const f = poseIdx[o];
    const px = base.rootPos[f * 3],
      pz = base.rootPos[f * 3 + 2];
    let nx = px,
      nz = pz,
      d = 0;
    if (N >= 2) {
      const uNew = paperParameter(rootIdx[o], step, N);
      const uOld = paperParameter(f, step, N);
      curveAt(_ref, edited, uNew);
      nx = _ref[0];
      nz = _ref[1];
      const hNew = _ref[2];
      curveAt(_ref, base.curve, uOld);
      d = angleDiff(hNew, _ref[2]);
    } else if (N === 1) {
      nx = px + edited.points[0] - base.curve.points[0];
      nz = pz + edited.points[1] - base.curve.points[1];
    }
    const c = Math.cos(d),
      s = Math.sin(d);
    xf[o * 3] = d;
    xf[o * 3 + 1] = nx - (c * px + s * pz);
    xf[o * 3 + 2] = nz - (-s * px + c * pz);
    rootWorld[o * 3] = nx;
    rootWorld[o * 3 + 1] = base.rootPos[f * 3 + 1];
    rootWorld[o * 3 + 2] = nz;
    fromYaw(_q, 0, d);
    multiply(rootRotW, o * 4, _q, 0, base.rootRot, f * 4);
    flags.rootChanged[o] = 1;
    setRootLocal(base, pose, o, f, rootWorld, o * 3, rootRotW, o * 4);
  }
  return { tl, pose, lazy, xf, rootWorld, flags };
}

/** Point (x, z) and tangent heading of a curve at global u. */
function curveAt(out: Float64Array, curve: EditCurve, u: number): void {
  curve.spline.evaluate(_p2, u);
  out[0] = _p2[0];
  out[1] = _p2[1];
  curve.spline.derivative(_p2, u);
  out[2] = _p2[0] === 0 && _p2[1] === 0 ? 0 : Math.atan2(_p2[0], _p2[1]);
}
